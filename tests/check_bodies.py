#!/usr/bin/env python3
"""Checks of the rigid-body scenes (tests/scene_bodies.cmake) from what sphdem wrote: bodies.csv
(and, where said, the particle files). Every check states its physics and its tolerance; each
exits non-zero with the measured value when it fails.

  headon  DIR            two equal spheres head-on: momentum conserved, restitution as given
  rolling DIR [DIR2]     sliding sphere turns to rolling at 5/7 v0; DIR2: another rank count, same
  rest    DIR            box settles at the static overlap M g / kn: no drift, no growing jitter
  float   DIR            box floating in water: heave settles at the draft of the run's own water
  submerged DIR          fixed body under water: the water's force is its buoyancy, nothing sideways
  many    DIR            twenty spheres colliding in a box: finite, inside, none inside another
  agree   DIR DIR2       two runs give the same body trajectories (--forces: and fluid forces)
"""
import argparse
import glob
import os
import sys

import numpy as np

COLS = "t,body,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,fx,fy,fz,mx,my,mz,cfx,cfy,cfz".split(",")
G = 9.81
failures = []


def read(d):
    path = os.path.join(d, "bodies.csv")
    with open(path) as f:
        head = f.readline().strip().split(",")
    if head != COLS:
        sys.exit(f"{path}: header {head} is not the documented one")
    a = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {k: [a[a[:, 1] == k][:, i] for i in range(len(COLS))] for k in np.unique(a[:, 1]).astype(int)}


def col(b, name):
    return b[COLS.index(name)]


def check(name, value, lo, hi, unit=""):
    ok = lo <= value <= hi
    print(f"  {'ok  ' if ok else 'FAIL'} {name} = {value:.6g}{unit} (allowed [{lo:.6g}, {hi:.6g}])")
    if not ok:
        failures.append(name)


def h5_matches_csv(d):
    """bodies.h5 holds the same table as bodies.csv (to the CSV's 10 digits), with its column names."""
    import h5py
    with h5py.File(os.path.join(d, "bodies.h5"), "r") as f:
        t = f["bodies"][:]
        cols = f["bodies"].attrs["columns"]
    cols = cols.decode() if isinstance(cols, bytes) else str(cols)
    c = np.loadtxt(os.path.join(d, "bodies.csv"), delimiter=",", skiprows=1, ndmin=2)
    ok = cols.split(",") == COLS and t.shape == c.shape and np.allclose(t, c, rtol=1e-9, atol=1e-12)
    print(f"  {'ok  ' if ok else 'FAIL'} bodies.h5 {t.shape} against bodies.csv {c.shape}, columns {'as documented' if cols.split(',') == COLS else cols}")
    if not ok:
        failures.append("bodies.h5")


def headon(d, e):
    h5_matches_csv(d)
    B = read(d)
    m = 2600 * 4 / 3 * np.pi * 0.05**3
    v0, v1 = col(B[0], "vz"), col(B[1], "vz")
    p = m * v0 + m * v1
    print(f"headon: {len(v0)} rows, momentum at start {p[0]:.3e}")
    check("largest |total momentum| / (m |v|)", np.abs(p).max() / (m * 1.0), 0, 1e-10)
    approach = v0[0] - v1[0]
    sep = v1[-1] - v0[-1]
    check("restitution / given", sep / approach / e, 0.98, 1.02)
    check("contact force at the end (apart) [N]", np.abs(col(B[0], "cfz")[-1]), 0, 1e-12)
    # the touch happened: the spheres did come to a common speed
    check("smallest relative speed during contact / approach", np.abs(v0 - v1).min() / approach, 0, 0.05)


def rolling(d, d2, v0=1.5, R=0.05):
    B = read(d)[0]
    t, vx, wy = col(B, "t"), col(B, "vx"), col(B, "wy")
    print(f"rolling: {len(t)} rows to t = {t[-1]:.3f} s")
    # analytic: sliding with a = -mu g until v = w R, at t* = 2 v0 / (7 mu g), then v = 5/7 v0
    ts = 2 * v0 / (7 * 0.3 * G)
    late = t > ts + 0.05
    check("rolling speed / (5/7 v0)", vx[late].mean() / (5 / 7 * v0), 0.99, 1.01)
    check("slip |v - w R| / v while rolling", np.abs(vx[late] - wy[late] * R).max() / vx[late].mean(), 0, 0.01)
    early = t < 0.8 * ts
    a = np.polyfit(t[early & (t > 0.005)], vx[early & (t > 0.005)], 1)[0]
    check("sliding deceleration / (mu g)", -a / (0.3 * G), 0.98, 1.02)
    if d2:
        agree(d, d2, 1e-9)
    # the body really changed owners: the rank of each of its particles (by id) in the first and the
    # last particle file of the multi-rank run
    files = sorted(glob.glob(os.path.join(d2, "particles_*.h5"))) if d2 else []
    if files:
        import h5py
        owner = []
        for fn in (files[0], files[-1]):
            with h5py.File(fn, "r") as f:
                sel = f["body"][:] == 0
                ids, ranks = f["id"][:][sel], f["rank"][:][sel]
                owner.append(dict(zip(ids.tolist(), ranks.tolist())))
        common = set(owner[0]) & set(owner[1])
        check("body particles kept", len(common) / len(owner[0]), 1.0, 1.0)
        moved = sum(owner[0][i] != owner[1][i] for i in common) / len(common)
        check("fraction of the body's particles that changed rank", moved, 0.2, 1.0)


def rest(d):
    B = read(d)[0]
    t, x, y, z, vz = col(B, "t"), col(B, "x"), col(B, "y"), col(B, "z"), col(B, "vz")
    m = 2000 * 0.1 * 0.08 * 0.06
    ds = m * G / 1e5
    print(f"rest: {len(t)} rows to t = {t[-1]:.3f} s, static overlap {ds:.4e} m")
    overlap = 0.03 - z
    late = t > t[-1] - 0.2
    check("mean overlap over the last 0.2 s / (M g / kn)", overlap[late].mean() / ds, 0.99, 1.01)
    check("overlap range over the last 0.2 s / (M g / kn)", np.ptp(overlap[late]) / ds, 0, 0.01)
    check("horizontal drift [m]", max(np.abs(x - x[0]).max(), np.abs(y - y[0]).max()), 0, 1e-9)
    mid = (t > 0.3) & (t < 0.5)
    check("|vz| last 0.2 s / |vz| at 0.3-0.5 s (no growing jitter)", np.abs(vz[late]).max() / max(np.abs(vz[mid]).max(), 1e-300), 0, 1.0)
    tilt = np.sqrt(col(B, "qx") ** 2 + col(B, "qy") ** 2 + col(B, "qz") ** 2)
    check("largest rotation (|q_xyz|)", tilt.max(), 0, 1e-6)


def flush(d):
    """tests/scenes/bodies_flush.opts: two boxes stacked face on face from the start settle by their
    static overlaps (the floor under both, the bottom box under the top one), without drifting,
    turning or a growing jitter."""
    B = read(d)
    m0, m1, kn = 2000 * 0.1 * 0.08 * 0.06, 1500 * 0.06 * 0.06 * 0.04, 1e5
    d0, d1 = (m0 + m1) * G / kn, m1 * G / kn
    t = col(B[0], "t")
    late = t > t[-1] - 0.2
    print(f"flush: {len(t)} rows to t = {t[-1]:.3f} s; static overlaps floor {d0:.4e} m, box-box {d1:.4e} m")
    z0, z1 = col(B[0], "z"), col(B[1], "z")
    check("bottom box: mean overlap with the floor, last 0.2 s / ((m0 + m1) g / kn)", (0.03 - z0[late]).mean() / d0, 0.98, 1.02)
    check("top box: mean overlap with the bottom box, last 0.2 s / (m1 g / kn)", ((z0[late] + 0.03) - (z1[late] - 0.02)).mean() / d1, 0.95, 1.05)
    for k in sorted(B):
        b = B[k]
        x, y = col(b, "x"), col(b, "y")
        check(f"box {k}: horizontal drift [m]", max(np.abs(x - x[0]).max(), np.abs(y - y[0]).max()), 0, 1e-6)
        q = np.stack([col(b, c) for c in ("qw", "qx", "qy", "qz")], axis=1)
        check(f"box {k}: largest turn from the start (1 - |q . q0|)", (1 - np.minimum(np.abs(q @ q[0]), 1)).max(), 0, 1e-8)
        vz = col(b, "vz")
        mid = (t > 0.2) & (t < 0.4)
        check(f"box {k}: |vz| last 0.2 s / |vz| at 0.2-0.4 s (no growing jitter)", np.abs(vz[late]).max() / max(np.abs(vz[mid]).max(), 1e-300), 0, 1.0)


def body_frame(B, i, x):
    """Points x (n x 3, world frame) in the frame of the body of bodies.csv row i: centre and
    orientation quaternion of that row."""
    w, qx, qy, qz = (col(B, c)[i] for c in ("qw", "qx", "qy", "qz"))
    R = np.array([[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * w), 2 * (qx * qz + qy * w)],
                  [2 * (qx * qy + qz * w), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * w)],
                  [2 * (qx * qz - qy * w), 2 * (qy * qz + qx * w), 1 - 2 * (qx * qx + qy * qy)]])
    return (x - np.array([col(B, c)[i] for c in ("x", "y", "z")])) @ R


def water_on_top(d, B, size, dp, t0):
    """The water a floating box carries on its top face, in each particle file from t0 on: the mass
    of the water particles above the face (the body's frame) and within its footprint widened by
    dp/2. A box released under water brings a layer up with it, and on a flat top a film of one or
    two particles drains off only over seconds (a light_solid box started under 10 mm of water at
    dp = 5 mm carries about half its own mass for a second; the scene starts it level with the
    water). That mass bears on the body, so
    its draft is (M + m_top) / (rho0 A_body); the level of the rest of the water is unchanged (it
    lost the volume m_top / rho0 and the body displaces that much more). B: the body's rows of
    bodies.csv (read). Returns the masses [kg]."""
    import h5py
    t = col(B, "t")
    hs = 0.5 * np.asarray(size)
    out = []
    for fn in sorted(glob.glob(os.path.join(d, "particles_*.h5"))):
        with h5py.File(fn, "r") as f:
            tf = float(f.attrs["time"])
            if tf <= t0:
                continue
            w = f["kind"][:] == 0
            x, m = f["position"][:][w], f["mass"][:][w]
        xb = body_frame(B, int(np.argmin(np.abs(t - tf))), x)
        on = (xb[:, 2] > hs[2]) & (np.abs(xb[:, 0]) <= hs[0] + 0.5 * dp) & (np.abs(xb[:, 1]) <= hs[1] + 0.5 * dp)
        out.append(float(m[on].sum()))
    return out


def fluid_inside_box(d, size, dp):
    """Water particles deeper than dp/2 inside a box body (the water begins dp/2 outside its
    surface, the boundary layers dp/2 inside: nothing belongs deeper), in every particle file, the
    box placed from the bodies.csv row nearest the file's time."""
    import h5py
    B = read(d)[0]
    t = col(B, "t")
    hs = 0.5 * np.asarray(size)
    worst = 0
    for fn in sorted(glob.glob(os.path.join(d, "particles_*.h5"))):
        with h5py.File(fn, "r") as f:
            x = f["position"][:][f["kind"][:] == 0]
            i = int(np.argmin(np.abs(t - f.attrs["time"])))
        xb = body_frame(B, i, x)
        depth = np.min(hs - np.abs(xb), axis=1)
        worst = max(worst, int(np.count_nonzero(depth > 0.5 * dp)))
    check("water particles deeper than dp/2 inside the body, worst particle file", worst, 0, 0)


def water_level_from_pressure(d, size, dp, t0):
    """The free-surface height that the water beside a floating box stands for, read from its
    pressure: the mean over the particle files from t0 on of z + p / (rho0 g) over the water outside
    the box's footprint (widened by dp) and below its bottom, where the water is at rest and
    hydrostatic. This is the level the box's own support comes from. Where it differs from the flat
    fill, the water's pressure is off its level: in the full-size light_solid case the tank's dynamic
    wall particles hold it 3.4 mm of head up."""
    import h5py
    B = read(d)[0]
    tb, X = col(B, "t"), np.stack([col(B, c) for c in ("x", "y", "z")], axis=1)
    heads, nfiles = [], 0
    for fn in sorted(glob.glob(os.path.join(d, "particles_*.h5"))):
        with h5py.File(fn, "r") as f:
            t = float(f.attrs["time"])
            if t < t0:
                continue
            x, p, k = f["position"][...], f["pressure"][...], f["kind"][...]
        c = X[np.argmin(np.abs(tb - t))]
        w = k == 0
        beside = (np.abs(x[:, 0] - c[0]) > 0.5 * size[0] + dp) | (np.abs(x[:, 1] - c[1]) > 0.5 * size[1] + dp)
        sel = w & beside & (x[:, 2] < c[2] - 0.5 * size[2])
        heads.append(x[sel, 2] + p[sel] / (1000.0 * G))
        nfiles += 1
    if not heads or sum(h.size for h in heads) == 0:
        sys.exit(f"{d}: no water beside the body and below it in the particle files from t = {t0:g} s: cannot read the level from the pressure")
    h = np.concatenate(heads)
    return float(h.mean()), float(h.std()), h.size, nfiles


def float_(d, a):
    """The centre settles where the run's own water holds the body: draft M / (rho0 A_body) (with
    --size: (M + m_top) / (rho0 A_body), m_top the water on its top face, water_on_top), centre
    H - draft + height / 2, with the level H either from a flat fill of the tank (--level fill: water
    volume from the fluid particles of the first file, N dp^3, H = (V_water + M / rho0) / A_tank) or
    from the pressure of the water beside the body (--level pressure, water_level_from_pressure;
    needs --size). Both are printed; the one chosen is checked."""
    import h5py
    B = read(d)[0]
    t, z = col(B, "t"), col(B, "z")
    first = sorted(glob.glob(os.path.join(d, "particles_*.h5")))[0]
    with h5py.File(first, "r") as f:
        nf = int((f["kind"][:] == 0).sum())
    vw = nf * a.dp**3
    Hfill = (vw + a.mass / 1000.0) / a.tank_area
    draft = a.mass / (1000.0 * a.body_area)
    late = t > t[-1] - 0.3
    zm = z[late].mean()
    level = a.level
    print(f"float: {len(t)} rows to t = {t[-1]:.3f} s; {nf} fluid particles, flat-fill level {Hfill:.5f} m,"
          f" draft {draft:.5f} m, mean centre over the last 0.3 s {zm:.5f} m")
    H = Hfill
    if a.size:
        Hp, Hs, n, nfl = water_level_from_pressure(d, a.size, a.dp, t[-1] - 0.3)
        print(f"  level from the pressure beside the body: {Hp:.5f} m (std {Hs:.2e} m over {n} particle values in {nfl} files);"
              f" flat fill {Hfill:.5f} m, {(Hp - Hfill) / a.dp:+.3f} dp from it")
        if level == "pressure":
            H = Hp
    elif level == "pressure":
        sys.exit("float --level pressure needs --size")
    if a.size:
        # the water it carries weighs on it: the draft of each particle file's load, averaged over
        # the files of the window (the load drains off the top over the run)
        tops = water_on_top(d, B, a.size, a.dp, t[-1] - 0.3)
        if tops:
            mtop = float(np.mean(tops))
            print(f"  water on its top face: {mtop * 1e3:.2f} g mean over {len(tops)} files (from {min(tops) * 1e3:.2f} to"
                  f" {max(tops) * 1e3:.2f} g), {mtop / a.mass:.3f} of its mass: draft {draft:.5f} -> {(a.mass + mtop) / (1000.0 * a.body_area):.5f} m")
            draft = (a.mass + mtop) / (1000.0 * a.body_area)
    zc = H - draft + 0.5 * a.height
    print(f"  expected centre ({level} level) {zc:.5f} m")
    check(f"mean centre height over the last 0.3 s - expected ({level} level), in dp", (zm - zc) / a.dp, -a.tol, a.tol)
    check("heave range over the last 0.3 s, in dp", np.ptp(z[late]) / a.dp, 0, a.tol if a.heave_tol is None else a.heave_tol)
    if a.size:
        fluid_inside_box(d, a.size, a.dp)


def submerged(d, a):
    """A body held fixed under water feels its buoyancy rho0 g V upward (mean over the last
    --window s, the start-up waves mostly gone) within --tol of it, and a sideways force below
    1e-3 of it at every row (the scene is symmetric)."""
    B = read(d)[0]
    t, fz = col(B, "t"), col(B, "fz")
    side = np.hypot(col(B, "fx"), col(B, "fy"))
    buoy = 1000.0 * G * a.volume
    late = t > t[-1] - a.window
    print(f"submerged: {len(t)} rows to t = {t[-1]:.3f} s; buoyancy {buoy:.4f} N; fz/buoyancy over the"
          f" last {a.window} s: mean {fz[late].mean() / buoy:.4f}, range [{fz[late].min() / buoy:.4f}, {fz[late].max() / buoy:.4f}]")
    check("mean vertical water force / rho0 g V - 1", fz[late].mean() / buoy - 1, -a.tol, a.tol)
    check("largest sideways water force / rho0 g V", side.max() / buoy, 0, a.side_tol)
    if a.compare:
        C = read(a.compare)[0]
        tc, fc = col(C, "t"), col(C, "fz")
        lc = tc > tc[-1] - a.window
        check(f"mean vertical water force / that of {os.path.basename(a.compare.rstrip('/'))} - 1", fz[late].mean() / fc[lc].mean() - 1, -a.compare_tol, a.compare_tol)
    if a.size:
        fluid_inside_box(d, a.size, a.dp)


def many(d, R, lo, hi):
    """Many spheres colliding in a box: every state finite, every centre at least R/2 inside each
    wall and every pair of centres at least 1.5 R apart (none passes into another), at every row."""
    B = read(d)
    ks = sorted(B)
    t = col(B[ks[0]], "t")
    X = np.stack([np.stack([col(B[k], c) for c in ("x", "y", "z")], axis=1) for k in ks])  # [body, row, 3]
    print(f"many: {len(ks)} bodies, {len(t)} rows to t = {t[-1]:.3f} s")
    check("non-finite values", float(np.count_nonzero(~np.isfinite(X))), 0, 0)
    inside = np.minimum(X - np.array(lo), np.array([hi[0], hi[1], 1e9]) - X).min()
    check("smallest centre distance to a wall / R", inside / R, 0.5, 1e9)
    dmin = np.inf
    for i in range(len(ks)):
        for j in range(i + 1, len(ks)):
            dmin = min(dmin, np.sqrt(((X[i] - X[j]) ** 2).sum(axis=1)).min())
    check("smallest centre distance of two bodies / R", dmin / R, 1.5, 1e9)
    v = np.stack([np.stack([col(B[k], c) for c in ("vx", "vy", "vz")], axis=1) for k in ks])
    sp = np.sqrt((v ** 2).sum(axis=2))
    check("largest speed at the end / at the start (energy not created)", sp[:, -1].max() / sp[:, 0].max(), 0, 1.0)


def agree(d1, d2, rtol, forces=False, prefix=0):
    A, B = read(d1), read(d2)
    if sorted(A) != sorted(B):
        failures.append("bodies")
        print("  FAIL different bodies")
        return
    names = ("x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz") + (("fx", "fy", "fz") if forces else ())
    for k in A:
        for name in names:
            a, b = col(A[k], name), col(B[k], name)
            if prefix:
                # the leading rows at the same times (the shorter run's but its final one, written
                # at its stop): at least `prefix` of them
                n = min(len(a), len(b))
                ta, tb = col(A[k], "t")[:n], col(B[k], "t")[:n]
                same = np.abs(ta - tb) <= 1e-12 * max(1.0, np.abs(ta).max())
                n = int(np.argmin(same)) if not same.all() else n
                if n < prefix:
                    failures.append("rows")
                    print(f"  FAIL body {k}: {n} leading rows at the same times, at least {prefix} asked")
                    return
                a, b = a[:n], b[:n]
            if len(a) != len(b):
                failures.append("rows")
                print(f"  FAIL body {k}: {len(a)} rows against {len(b)}")
                return
            scale = max(np.abs(a).max(), 1e-3 if name[0] in "xyz" else 1e-2)
            if name[0] == "f":
                scale = max(np.abs(col(A[k], c)).max() for c in ("fx", "fy", "fz"))  # of the whole force
            check(f"body {k} {name}: largest difference / scale", np.abs(a - b).max() / scale, 0, rtol)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("case", choices=["headon", "rolling", "rest", "flush", "float", "submerged", "many", "agree"])
    p.add_argument("dirs", nargs="+")
    p.add_argument("--restitution", type=float, default=0.5)
    p.add_argument("--dp", type=float, help="float: particle spacing [m]")
    p.add_argument("--mass", type=float, help="float: body mass [kg]")
    p.add_argument("--tank-area", type=float, help="float: inner tank area [m^2]")
    p.add_argument("--body-area", type=float, help="float: waterplane area of the body [m^2]")
    p.add_argument("--height", type=float, help="float: body height [m]")
    p.add_argument("--size", type=lambda v: [float(c) for c in v.split(",")], help="float, submerged: box edges a,b,c [m]: no water inside (needs --dp)")
    p.add_argument("--tol", type=float, default=0.25, help="float: tolerance [dp]; submerged: relative")
    p.add_argument("--heave-tol", type=float, help="float: heave range allowed [dp] (default: --tol)")
    p.add_argument("--level", choices=["fill", "pressure"], default="fill", help="float: the water level from a flat fill of the tank or from the pressure beside the body (needs --size)")
    p.add_argument("--volume", type=float, help="submerged: body volume [m^3]")
    p.add_argument("--window", type=float, default=0.2, help="submerged: averaging window at the end [s]")
    p.add_argument("--side-tol", type=float, default=1e-3, help="submerged: largest sideways force allowed, / rho0 g V")
    p.add_argument("--compare", help="submerged: another run of the same body whose mean vertical force this one must match")
    p.add_argument("--compare-tol", type=float, default=0.01, help="submerged: relative tolerance of --compare")
    p.add_argument("--rtol", type=float, default=1e-9, help="agree: relative tolerance")
    p.add_argument("--forces", action="store_true", help="agree: compare the fluid forces too")
    p.add_argument("--prefix", type=int, default=0,
                   help="agree: compare the rows of the shorter run (at least this many), for a run stopped earlier")
    a = p.parse_args()
    if a.case == "headon":
        headon(a.dirs[0], a.restitution)
    elif a.case == "rolling":
        rolling(a.dirs[0], a.dirs[1] if len(a.dirs) > 1 else None)
    elif a.case == "rest":
        rest(a.dirs[0])
    elif a.case == "flush":
        flush(a.dirs[0])
    elif a.case == "many":
        many(a.dirs[0], 0.025, (0, 0, 0), (0.3, 0.2))
    elif a.case == "float":
        float_(a.dirs[0], a)
    elif a.case == "submerged":
        submerged(a.dirs[0], a)
    else:
        agree(a.dirs[0], a.dirs[1], a.rtol, a.forces, a.prefix)
    if failures:
        sys.exit(f"FAILED: {', '.join(failures)}")
    print("PASS")


if __name__ == "__main__":
    main()
