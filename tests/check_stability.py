#!/usr/bin/env python3
"""Checks of the hard cases that must stay numerically stable (tests/stability.cmake runs the small
versions, job_scripts/stress.sh the full ones) from what sphdem wrote: the particle
files, diagnostics.csv, bodies.csv and, where said, the run's log. Every check states its physics
and its tolerance; it prints `ok`/`FAIL name = value (allowed [lo, hi])` and exits non-zero when one
fails. The tolerances are options (their defaults are the ctest scenes'), so that a full-size run at
another dp passes its own.

  tank_rest DIR          water at rest for >= 20,000 steps: none lost, speeds and pressure noise
                         bounded, no drift of the centre of mass or of the free surface
  dam_break DIR          violent dam break: finite, no water through a wall, density in a band,
                         no energy created; with --dry-wall-p, walls the water left hold no pressure
  dense_solid DIR        heavy box thrown down through water: no tunnelling into the floor, rests on
                         it, no water inside it, finite
  light_solid DIR        light box released at the bottom: rises and floats at its Archimedes height
                         (check_bodies.py float), finite, in the tank, the walls holding their water
  stack DIR              three boxes stacked in water: no creep, no growing jitter
  bodies_in_flow DIR     many spheres and boxes in a dam break: finite, none through another or a wall
  splash_out DIR LOG     water leaving the domain is removed and counted; the run goes on
  empty_rank DIR         a rank that owns no particle: finite, nothing lost, the rank really empty
  body_all_ranks DIR...  a body spanning every rank: its particles on every rank of each multi-rank run
                         (the trajectories are compared by check_bodies.py agree)
"""
import argparse
import glob
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_bodies as cb  # noqa: E402  (its bodies.csv reader, check() and fluid_inside_box)

G = 9.81
RHO0 = 1000.0
check = cb.check
failures = cb.failures


def vec(s):
    return [float(c) for c in s.split(",")]


def particle_files(d):
    files = sorted(glob.glob(os.path.join(d, "particles_*.h5")))
    if not files:
        sys.exit(f"no particles_*.h5 in {d}: did the run fail?")
    return files


def read_files(d, fields=("position", "velocity", "density", "pressure", "kind", "mass", "id")):
    """Every particle file of d, in order: a dict of the fields of every particle (the walls written
    apart included), the time and the step."""
    import h5py
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples", "common"))
    import sphio
    out = []
    for fn in particle_files(d):
        r = sphio.read_step(fn, fields)
        with h5py.File(fn, "r") as f:
            r["step"] = int(f.attrs["step"])
        r["path"] = fn
        out.append(r)
    return out


def diagnostics(d):
    path = os.path.join(d, "diagnostics.csv")
    a = np.genfromtxt(path, delimiter=",", names=True)
    if a.size == 0:
        sys.exit(f"{path} has no rows")
    return np.atleast_1d(a)


def nonfinite_particles(files):
    """Number of non-finite values in the position, velocity, density and pressure of every file."""
    return sum(int(np.count_nonzero(~np.isfinite(f[k]))) for f in files
               for k in ("position", "velocity", "density", "pressure") if k in f)


def energy0(f0, g):
    """Fluid kinetic + potential energy of a particle file, as diagnostics.csv defines them."""
    w = f0["kind"] == 0
    m, x, v = f0["mass"][w], f0["position"][w], f0["velocity"][w]
    return float(0.5 * (m * (v ** 2).sum(axis=1)).sum() - (m * (x @ np.asarray(g))).sum())


def rotation(qw, qx, qy, qz):
    """Rotation matrices (body to world) of arrays of unit quaternions: shape [..., 3, 3]."""
    return np.stack([
        np.stack([1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)], axis=-1),
        np.stack([2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)], axis=-1),
        np.stack([2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)], axis=-1)], axis=-2)


def body_arrays(b):
    """t, centre [rows, 3], velocity [rows, 3], rotation [rows, 3, 3] of one body of cb.read()."""
    c = lambda n: cb.col(b, n)  # noqa: E731
    X = np.stack([c("x"), c("y"), c("z")], axis=1)
    V = np.stack([c("vx"), c("vy"), c("vz")], axis=1)
    return c("t"), X, V, rotation(c("qw"), c("qx"), c("qy"), c("qz"))


def box_extent(R, size):
    """Half extent along the world axes of a box with edges size (body axes) at rotations R."""
    return np.abs(R) @ (0.5 * np.asarray(size))


# ---------------------------------------------------------------------------------------------------
def tank_rest(d, a):
    """Water at rest in an open tank (depth H) for a.min_steps steps or more. Particles kept: the
    count of every diagnostics row and the fluid count of every file as at the start. Speed: the
    largest fluid speed (diagnostics, every monitor row) after the start-up transient (the first
    a.skip of the run: the lattice settles) and the RMS speed sqrt(2 E_kin / M) over the same time,
    relative to sqrt(g H), the speed of any real motion of that water (a runaway reaches it in a
    few hundred steps). Pressure noise: p - rho0 g (H - z) over the fluid particles of the last file,
    its mean and its spread (standard deviation) relative to rho0 g H. Drift: the centre of mass
    from the first to the last file, and the mean height of the top layer (the highest particle of
    each lattice column) over that time, in dp."""
    files = read_files(d)
    dg = diagnostics(d)
    f0, f1 = files[0], files[-1]
    w0, w1 = f0["kind"] == 0, f1["kind"] == 0
    M = float(f0["mass"][w0].sum())
    U = np.sqrt(G * a.depth)
    steps = int(dg["step"][-1])
    print(f"tank_rest: {int(w0.sum())} fluid of {w0.size} particles, {steps} steps to t = {dg['time'][-1]:.4g} s, "
          f"{len(files)} files; sqrt(g H) = {U:.4f} m/s, rho0 g H = {RHO0 * G * a.depth:.1f} Pa")
    check("steps run", steps, a.min_steps, 1e12)
    check("particle count change over the run (diagnostics)", float(np.ptp(dg["nparticles"])), 0, 0)
    check("fluid count change, last file - first", float(w1.sum() - w0.sum()), 0, 0)
    check("non-finite values in the particle files", nonfinite_particles(files), 0, 0)
    late = dg["time"] >= a.skip * dg["time"][-1]
    check(f"largest speed after the first {a.skip:g} of the run / sqrt(g H)", dg["vmax"][late].max() / U, 0, a.vmax)
    vrms = np.sqrt(2 * dg["ekin"][late] / M)
    check(f"largest RMS speed sqrt(2 Ekin / M) after the first {a.skip:g} / sqrt(g H)", vrms.max() / U, 0, a.vrms)
    x = f1["position"][w1]
    dev = (f1["pressure"][w1] - RHO0 * G * (a.depth - x[:, 2])) / (RHO0 * G * a.depth)
    check("last file: mean of p - rho0 g (H - z), / rho0 g H", dev.mean(), -a.p_mean, a.p_mean)
    check("last file: spread (std) of p - rho0 g (H - z), / rho0 g H", dev.std(), 0, a.p_spread)
    com = lambda f: (f["mass"][f["kind"] == 0][:, None] * f["position"][f["kind"] == 0]).sum(0) / M  # noqa: E731
    dc = com(f1) - com(f0)
    check("centre of mass drift, first to last file, horizontal [dp]", np.hypot(dc[0], dc[1]) / a.dp, 0, a.drift)
    check("centre of mass drift, first to last file, vertical [dp]", abs(dc[2]) / a.dp, 0, a.drift)

    def top(f):
        p = f["position"][f["kind"] == 0]
        col = np.floor(p[:, :2] / a.dp).astype(np.int64)  # the lattice column of each particle
        _, inv = np.unique(col, axis=0, return_inverse=True)
        hi = np.full(inv.max() + 1, -np.inf)
        np.maximum.at(hi, inv.ravel(), p[:, 2])
        return hi.mean()
    tops = np.array([top(f) for f in files])
    check("free surface (mean top of the columns) drift from the first file, largest [dp]", np.abs(tops - tops[0]).max() / a.dp, 0, a.surface)


def fluid_count_change(files):
    """The largest change of the fluid particle count from the first file over the files."""
    n0 = int((files[0]["kind"] == 0).sum())
    return float(max(abs(int((f["kind"] == 0).sum()) - n0) for f in files))


def water_beyond_walls(files, lo, hi):
    """The largest distance of a water centre beyond the inner face of a wall of the tank [lo, hi]
    over the files [m], and the most water centres in one file over the top of a side wall. The side
    walls end at the tank's top (hi[2]): above it a centre outside the inner box is over a wall (a
    run-up that overtops it), not through it; below it, it is through one."""
    out, over = -np.inf, 0
    for f in files:
        x = f["position"][f["kind"] == 0]
        side = np.concatenate([lo[:2] - x[:, :2], x[:, :2] - hi[:2]], axis=1).max(axis=1)
        under = x[:, 2] < hi[2]
        beyond = max(float((lo[2] - x[:, 2]).max()), float(side[under].max()) if under.any() else -np.inf)
        out = max(out, beyond)
        over = max(over, int(np.count_nonzero(~under & (side > 0))))
    return out, over


# ---------------------------------------------------------------------------------------------------
def dam_break(d, a):
    """A violent dam break in a tank with inner box [lo, hi] (open top). In every particle file:
    every value finite, no water particle centre more than a.margin dp beyond a wall, and every
    fluid density in [a.rho_lo, a.rho_hi] rho0; the
    same band for the density range of every diagnostics row. No particle leaves (the tank is tall
    enough, or the run-up only overtops its far wall). Energy: the fluid's kinetic + potential energy (diagnostics.csv) never above its value
    in the first file by more than a.energy_tol of the potential energy the collapse can release,
    E0 - M g h_flat / 2 (h_flat: the water spread flat over the floor); viscosity, XSPH and the
    impacts only take energy out, and the elastic energy the weakly compressible water can hand
    back is small: that of the start's hydrostatic compression, about (rho0 g H)^2 V / (6 rho0 c0^2),
    1.3e-3 of it in the ctest scene (the rise measured there: 0.4 %). The surge must have reached
    the far wall and run up it (the case did happen).
    The wall surface is the tank's inner face; the first wall layer's plane is dp/2 behind it, the
    second's 3 dp/2. A centre 1 dp beyond the face (the default margin) is halfway between the two
    layers: beyond that it is nearer the second layer than the first, so it has got through the
    first. Short of that lie the hollows of the first layer (between four of its particles, 0.71 dp
    from each at the layer's plane): the full-size run (dp = 5 mm) pushes 2-4 particles of the pool
    that forms after the plunge into them, 0.5-0.66 dp beyond the floor's face, at rest (a few cm/s,
    rho0 to 1.002 rho0); the dynamic wall is porous at that scale, and they go no further. A
    splash particle drawn through a wall goes out of the tank, several dp beyond it. The side walls
    end at the tank's top: a run-up that rises above it and leans out is over a wall, not through it (it is printed, not failed: the extrapolated walls' run-up
    at dp = 5 mm puts up to 50 particles on the far wall's top, which the water-wall repulsion holds
    there as on a floor); water that overtops and falls outside is below the top again, and fails."""
    files = read_files(d)
    dg = diagnostics(d)
    lo, hi = np.asarray(a.lo), np.asarray(a.hi)
    f0 = files[0]
    w0 = f0["kind"] == 0
    M = float(f0["mass"][w0].sum())
    E0 = energy0(f0, (0, 0, -G))
    V = M / RHO0
    h_flat = V / ((hi[0] - lo[0]) * (hi[1] - lo[1]))
    Erel = E0 - M * G * (lo[2] + 0.5 * h_flat)
    print(f"dam_break: {int(w0.sum())} fluid particles, {len(files)} files to t = {files[-1]['time']:.4g} s, "
          f"{len(dg)} diagnostics rows; E0 = {E0:.5g} J, releasable {Erel:.5g} J")
    check("non-finite values in the particle files", nonfinite_particles(files), 0, 0)
    check("non-finite values in diagnostics.csv", float(sum(np.count_nonzero(~np.isfinite(dg[n])) for n in dg.dtype.names)), 0, 0)
    check("fluid count change, any file - first", fluid_count_change(files), 0, 0)
    out, over = water_beyond_walls(files, lo, hi)
    rlo, rhi = np.inf, -np.inf
    for f in files:
        w = f["kind"] == 0
        rlo, rhi = min(rlo, f["density"][w].min()), max(rhi, f["density"][w].max())
    check("largest distance of a water particle beyond a wall, any file [dp]", out / a.dp, -1, a.margin)
    print(f"  (water over the top of a side wall, outside the inner box: at most {over} particle(s) in a file)")
    check("smallest fluid density, any file / rho0", rlo / RHO0, a.rho_lo, a.rho_hi)
    check("largest fluid density, any file / rho0", rhi / RHO0, a.rho_lo, a.rho_hi)
    check("smallest fluid density, any diagnostics row / rho0", dg["rhomin"].min() / RHO0, a.rho_lo, a.rho_hi)
    check("largest fluid density, any diagnostics row / rho0", dg["rhomax"].max() / RHO0, a.rho_lo, a.rho_hi)
    E = dg["ekin"] + dg["epot"]
    check("largest (Ekin + Epot - E0) / releasable energy", (E.max() - E0) / Erel, -1, a.energy_tol)
    # the collapse did happen and was violent: the surge reached the far wall (the water next to a
    # wall of dynamic boundary particles keeps about 1.4 dp off it, measured) and ran up it above
    # the column's first top
    far = lambda f: f["position"][f["kind"] == 0][f["position"][f["kind"] == 0][:, 0] > hi[0] - a.column_width]  # noqa: E731
    def reach(f):  # the water's largest x below the walls' top (water over the far wall is past it)
        x = f["position"][f["kind"] == 0]
        x = x[x[:, 2] < hi[2]]
        return float(x[:, 0].max()) if len(x) else lo[0]
    gap = min(hi[0] - reach(f) for f in files)
    runup = max((float(far(f)[:, 2].max()) if len(far(f)) else lo[2]) for f in files)
    top0 = float(f0["position"][w0][:, 2].max())
    check("closest approach of the water to the far wall [dp] (the surge reached it)", gap / a.dp, -a.margin, 2.0)
    check("highest water within a column width of the far wall / the column's first top (run-up)", (runup - lo[2]) / (top0 - lo[2]), a.runup_min, 1e9)
    check("energy dissipated by the end / releasable energy", (E0 - E[-1]) / Erel, a.dissipated, 1.0)
    print(f"  (largest speed {dg['vmax'].max():.3f} m/s)")
    if a.dry_wall_p is not None:
        dry_walls(files, a)


def dry_walls(files, a):
    """Walls the water has left forget it: every fixed boundary particle that starts at rest density
    (above the water: no pressure in the first file) with no water within the kernel support 2h
    (h = hfac sqrt(3) dp), has some in a later file and none in the last holds a pressure of at most
    a.dry_wall_p rho0 g dp there. Continuity (eq. 4) brings it back to rho0 when its water
    neighbours leave, if the water moved with the velocity eq. 4 sees: without XSPH, or with
    -sph_boundary_xsph up to the time integration's share; with the paper's XSPH what drifted stays."""
    r2 = (2.0 * a.hfac * np.sqrt(3.0) * a.dp) ** 2

    def wet(f):
        x, k = f["position"], f["kind"]
        xw, walls = x[k == 0], np.flatnonzero(k == 1)
        near = np.zeros(len(walls), bool)
        for c in range(0, len(walls), 1024):  # blocks: walls x water distances in bounded memory
            b = walls[c:c + 1024]
            near[c:c + 1024] = ((x[b, None, :] - xw[None, :, :]) ** 2).sum(axis=2).min(axis=1) < r2
        return dict(zip(f["id"][walls].tolist(), near))

    last = files[-1]
    f0 = files[0]
    start = wet(f0)
    p0 = dict(zip(f0["id"].tolist(), f0["pressure"].tolist()))
    start = {i: w or p0[i] != 0.0 for i, w in start.items()}  # wet or hydrostatic at the start: not counted
    ever = {}
    for f in files[1:-1]:
        for i, w in wet(f).items():
            ever[i] = ever.get(i, False) or w
    now = wet(last)
    left = {i for i, w in now.items() if not w and not start.get(i, True) and ever.get(i, False)}
    ids = last["id"]
    sel = np.isin(ids, np.fromiter(left, dtype=np.int64, count=len(left)))
    pd = last["pressure"][sel]
    print(f"walls the water left by t = {last['time']:.4g} s: {int(sel.sum())} wall particles (of {len(now)}) started dry at rho0, "
          f"had water within 2h later and none now; their pressure: mean {pd.mean() if len(pd) else 0:.4g} Pa, "
          f"largest {pd.max() if len(pd) else 0:.4g} Pa (rho0 g dp = {RHO0 * G * a.dp:.4g} Pa)")
    check("walls the water left: how many", float(sel.sum()), 1, 1e9)
    check("walls the water left: largest pressure / (rho0 g dp)", (pd.max() if len(pd) else 0.0) / (RHO0 * G * a.dp), 0, a.dry_wall_p)


# ---------------------------------------------------------------------------------------------------
def dense_solid(d, a):
    """A heavy box thrown down through water onto the floor (z = floor). Its lowest corner (from
    the centre, the quaternion and the edges in bodies.csv) never goes below the floor by more
    than the largest overlap a linear contact spring allows at the body's largest speed,
    v_max sqrt(M / kn) (undamped; the damping only lowers it), times a.overlap_factor. At the end
    (the last a.window s) it rests on the floor: its lowest corner within a.rest_tol dp of the floor,
    its speed below a.rest_speed m/s. No water particle deeper than dp/2 inside it in any file
    (check_bodies.py fluid_inside_box); every value finite."""
    B = cb.read(d)[0]
    t, X, V, R = body_arrays(B)
    ext = box_extent(R, a.size)
    low = X[:, 2] - ext[:, 2] - a.floor
    vmax = np.sqrt((V ** 2).sum(axis=1)).max()
    M = a.density * np.prod(a.size)
    dmax = vmax * np.sqrt(M / a.kn)
    print(f"dense_solid: {len(t)} rows to t = {t[-1]:.4g} s; M = {M:.4g} kg, largest speed {vmax:.3f} m/s, "
          f"spring overlap bound v sqrt(M/kn) = {dmax:.3e} m")
    arr = np.concatenate([X, V, R.reshape(len(t), -1)], axis=1)
    check("non-finite values in bodies.csv", float(np.count_nonzero(~np.isfinite(arr))), 0, 0)
    files = read_files(d)
    check("non-finite values in the particle files", nonfinite_particles(files), 0, 0)
    check("deepest lowest corner below the floor / (v_max sqrt(M/kn))", -low.min() / dmax, -1e9, a.overlap_factor)
    late = t >= t[-1] - a.window
    check(f"lowest corner over the last {a.window:g} s, largest |height above the floor| [dp]", np.abs(low[late]).max() / a.dp, 0, a.rest_tol)
    check(f"largest speed over the last {a.window:g} s [m/s]", np.sqrt((V[late] ** 2).sum(axis=1)).max(), 0, a.rest_speed)
    check(f"largest move of the centre over the last {a.window:g} s [dp]", np.sqrt(((X[late] - X[late][0]) ** 2).sum(axis=1)).max() / a.dp, 0, a.rest_tol)
    check("it reached the floor: largest speed / throw speed", vmax / max(a.throw, 1e-12), 0.5, 10)
    cb.fluid_inside_box(d, a.size, a.dp)


# ---------------------------------------------------------------------------------------------------
def light_solid(d, a):
    """A light box released near the floor of a water tank rises and floats: check_bodies.py float
    (its centre over the last 0.3 s at the Archimedes height of the run's own water within a.tol dp,
    the water on its top face counted as load, its heave range below a.heave_tol dp (default
    a.tol), no water inside it), every value finite, its centre inside the tank's inner box
    [lo, hi] at every row (it did not jump out), and the walls held their water: no fluid particle
    lost and none more than a.margin dp beyond a wall's face in any file (as dam_break)."""
    B = cb.read(d)[0]
    t, X, V, R = body_arrays(B)
    arr = np.concatenate([X, V, R.reshape(len(t), -1)], axis=1)
    print(f"light_solid: {len(t)} rows to t = {t[-1]:.4g} s; rose from z = {X[0, 2]:.4f} m to {X[-1, 2]:.4f} m")
    check("non-finite values in bodies.csv", float(np.count_nonzero(~np.isfinite(arr))), 0, 0)
    files = read_files(d)
    check("non-finite values in the particle files", nonfinite_particles(files), 0, 0)
    lo, hi = np.asarray(a.lo), np.asarray(a.hi)
    # the walls hold their water: at dp = 5 mm both dynamic rules alone let it through the floor's
    # first layer as the box settles
    check("fluid count change, any file - first", fluid_count_change(files), 0, 0)
    out, _ = water_beyond_walls(files, lo, hi)
    check("largest distance of a water particle beyond a wall, any file [dp]", out / a.dp, -1, a.margin)
    inside = np.minimum(X - lo, hi - X).min()
    check("smallest distance of the centre inside the tank's box [m]", inside, 0, 1e9)
    check("highest centre - start [dp] (it rose)", (X[:, 2].max() - X[0, 2]) / a.dp, 1, 1e9)
    cb.float_(d, a)


# ---------------------------------------------------------------------------------------------------
def stack(d, a):
    """Boxes stacked on the floor in water: over the last half of the run each centre stays within
    a.creep dp of where it was at the half (no creep), and the largest speed of each box in the last
    quarter is not above that in the second quarter (no growing jitter), or below a.jitter m/s
    (1 mm/s: 0.05 dp in a 0.5 s half, half the creep allowed). The stack stands on its springs: the
    top box's drop from where it was stacked (a.top) is the sum of the contacts' compressions F/kn
    within a.creep dp, F the load on each contact from the boxes above it, sum of (m g - fluid force
    z), mean over the last quarter (a.box_mass, a.box_kn: every box's; the harmonic mean of two equal kn is
    kn, and the floor uses the body's own). The fluid force, not the buoyancy rho0 V g, is the load:
    water does not get between flush faces, so the upper boxes are pressed down by the water above
    them (measured: the top box's fluid force is downward)."""
    Bs = cb.read(d)
    T = None
    print(f"stack: {len(Bs)} bodies")
    check("non-finite values in bodies.csv", float(sum(np.count_nonzero(~np.isfinite(np.stack(b))) for b in Bs.values())), 0, 0)
    for k in sorted(Bs):
        t, X, V, _ = body_arrays(Bs[k])
        T = t[-1]
        half = t >= 0.5 * T
        i0 = int(np.argmax(half))
        creep = np.sqrt(((X[half] - X[i0]) ** 2).sum(axis=1)).max()
        sp = np.sqrt((V ** 2).sum(axis=1))
        q2 = sp[(t >= 0.25 * T) & (t < 0.5 * T)].max()
        q4 = sp[t >= 0.75 * T].max()
        print(f"  body {k}: centre at the end ({X[-1, 0]:.5f}, {X[-1, 1]:.5f}, {X[-1, 2]:.5f}) m, "
              f"largest speed in the 2nd quarter {q2:.3e} m/s, in the 4th {q4:.3e} m/s")
        check(f"body {k}: largest move over the last half [dp]", creep / a.dp, 0, a.creep)
        check(f"body {k}: largest speed, last quarter / second quarter (or below {a.jitter:g} m/s: 0)",
              0.0 if q4 <= a.jitter else q4 / max(q2, 1e-300), 0, 1.0)
    # the stack stands: the top box down by its springs' compression under the loads (a toppled box
    # would be down by a box height)
    zq, fq = {}, {}
    for k in Bs:
        t, X, _, _ = body_arrays(Bs[k])
        q = t >= 0.75 * t[-1]
        zq[k], fq[k] = X[q, 2].mean(), cb.col(Bs[k], "fz")[q].mean()
    load, comp = 0.0, 0.0
    for k in sorted(Bs, key=lambda k: -zq[k]):  # from the top down
        load += a.box_mass * G - fq[k]
        comp += load / a.box_kn
    top = max(zq, key=lambda k: zq[k])
    drop = a.top - zq[top]
    print(f"  top box down {drop * 1e3:.4f} mm from where it was stacked; contacts' compression under "
          f"the loads {comp * 1e3:.4f} mm (floor load {load:.4f} N, kn {a.box_kn:g} N/m)")
    check("the stack stands: top box's drop - the contacts' compression under the loads [dp]", (drop - comp) / a.dp, -a.creep, a.creep)


# ---------------------------------------------------------------------------------------------------
def parse_shapes(opts):
    """Shape of every body from an options file: {k: ('sphere', R) or ('box', (a, b, c))}."""
    shapes, count = {}, 0
    vals = {}
    for ln in open(opts):
        ln = ln.split("#")[0].split()
        if len(ln) >= 2:
            vals[ln[0]] = ln[1]
    count = int(vals.get("-body_count", 0))
    for k in range(count):
        s = vals.get(f"-body{k}_shape", "sphere")
        if s == "sphere":
            shapes[k] = ("sphere", float(vals[f"-body{k}_radius"]))
        elif s == "box":
            shapes[k] = ("box", tuple(vec(vals[f"-body{k}_size"])))
        else:
            sys.exit(f"{opts}: body {k} is a {s}; this check knows spheres and boxes")
    return shapes


def sat_penetration(Xa, Ra, ha, Xb, Rb, hb):
    """Penetration depth of two boxes (centres X [n, 3], rotations R [n, 3, 3], half edges h [3])
    by the separating axis test: the smallest overlap of their projections over the 15 axes (<= 0:
    apart). For each of n rows."""
    axes = [Ra[:, :, i] for i in range(3)] + [Rb[:, :, i] for i in range(3)]
    for i in range(3):
        for j in range(3):
            c = np.cross(Ra[:, :, i], Rb[:, :, j])
            n = np.linalg.norm(c, axis=1, keepdims=True)
            axes.append(np.where(n > 1e-9, c / np.maximum(n, 1e-300), Ra[:, :, 0]))
    D = Xb - Xa
    pen = np.full(len(D), np.inf)
    for L in axes:
        ra = (np.abs(np.einsum("nij,ni->nj", Ra, L)) * ha).sum(axis=1)
        rb = (np.abs(np.einsum("nij,ni->nj", Rb, L)) * hb).sum(axis=1)
        pen = np.minimum(pen, ra + rb - np.abs((D * L).sum(axis=1)))
    return pen


def sphere_box_penetration(Xs, r, Xb, Rb, hb):
    """Penetration of a sphere (centre Xs, radius r) into a box: r - distance from the centre to the
    box (for a centre inside the box: r + its depth inside)."""
    p = np.einsum("nij,ni->nj", Rb, Xs - Xb)  # sphere centre in the box frame
    q = np.abs(p) - hb
    outside = np.sqrt((np.maximum(q, 0) ** 2).sum(axis=1))
    inside = np.minimum(q.max(axis=1), 0)
    return r - (outside + inside)


def bodies_in_flow(d, a):
    """Many spheres and boxes tumbling in a dam break (tank inner box [lo, hi], open top). At every
    row of bodies.csv: every value finite; no body into a wall by more than a.tol of its own
    smallest half size (sphere: radius; box: half its shortest edge), the extents of a box along the
    walls' normals from its quaternion; no two bodies into each other by more than a.tol of the
    smaller one's: sphere-sphere from the centre distance, sphere-box from the distance of the
    centre to the box, box-box by the separating axis test. A contact's spring allows v sqrt(m*/kn),
    about 0.1 of a radius at the speeds of this flow (measured: see the scene file)."""
    shapes = parse_shapes(a.opts)
    B = cb.read(d)
    ks = sorted(B)
    if sorted(shapes) != ks:
        sys.exit(f"bodies.csv has bodies {ks}, {a.opts} {sorted(shapes)}")
    data = {k: body_arrays(B[k]) for k in ks}
    t = data[ks[0]][0]
    lo, hi = np.asarray(a.lo), np.asarray(a.hi)
    small = {k: (s[1] if s[0] == "sphere" else 0.5 * min(s[1])) for k, s in shapes.items()}
    print(f"bodies_in_flow: {len(ks)} bodies ({sum(s[0] == 'sphere' for s in shapes.values())} spheres), "
          f"{len(t)} rows to t = {t[-1]:.4g} s")
    nonfin = sum(np.count_nonzero(~np.isfinite(np.concatenate([X, V, R.reshape(len(X), -1)], axis=1))) for _, X, V, R in data.values())
    check("non-finite values in bodies.csv", float(nonfin), 0, 0)
    wall_worst, wall_k = -np.inf, -1
    for k in ks:
        _, X, _, R = data[k]
        ext = np.full_like(X, shapes[k][1]) if shapes[k][0] == "sphere" else box_extent(R, shapes[k][1])
        pen = np.concatenate([lo - (X - ext), ((X + ext) - hi)[:, :2]], axis=1).max() / small[k]
        if pen > wall_worst:
            wall_worst, wall_k = pen, k
    check(f"deepest body into a wall / its smallest half size (body {wall_k})", wall_worst, -1e9, a.tol)
    worst, pair = -np.inf, None
    for i in ks:
        for j in ks:
            if j <= i:
                continue
            (_, Xi, _, Ri), (_, Xj, _, Rj) = data[i], data[j]
            si, sj = shapes[i], shapes[j]
            if si[0] == "sphere" and sj[0] == "sphere":
                pen = si[1] + sj[1] - np.sqrt(((Xi - Xj) ** 2).sum(axis=1))
            elif si[0] == "sphere":
                pen = sphere_box_penetration(Xi, si[1], Xj, Rj, 0.5 * np.asarray(sj[1]))
            elif sj[0] == "sphere":
                pen = sphere_box_penetration(Xj, sj[1], Xi, Ri, 0.5 * np.asarray(si[1]))
            else:
                pen = sat_penetration(Xi, Ri, 0.5 * np.asarray(si[1]), Xj, Rj, 0.5 * np.asarray(sj[1]))
            v = pen.max() / min(small[i], small[j])
            if v > worst:
                worst, pair = v, (int(i), int(j))
    check(f"deepest pair of bodies into each other / the smaller's smallest half size (bodies {pair})", worst, -1e9, a.tol)
    files = read_files(d, fields=("position", "velocity", "density", "pressure", "kind"))
    check("non-finite values in the particle files", nonfinite_particles(files), 0, 0)
    moved = max(np.sqrt(((data[k][1][-1] - data[k][1][0]) ** 2).sum()) for k in ks)
    check("largest displacement of a body [dp] (the flow carried them)", moved / a.dp, 1, 1e9)


# ---------------------------------------------------------------------------------------------------
def splash_out(d, log):
    """Water leaving the domain is removed, counted and reported, and the run goes on to its end:
    the log's `Run:` line (the loop finished) and its `Domain: N particles at the end, R removed
    after leaving the domain` line, R > 0, N + R the count of the first particle file, N the count
    of the last file and of the last diagnostics row, and the drop of the diagnostics count from the
    first file's equal to R."""
    text = open(log).read()
    m = re.search(r"Domain: (\d+) particles at the end, (\d+) removed after leaving the domain", text)
    if not m:
        sys.exit(f"{log}: no 'Domain: ... removed after leaving the domain' line: did the run end?")
    N, R = int(m.group(1)), int(m.group(2))
    ran = re.search(r"Run: (\d+) steps, ([0-9.]+) s simulated", text)
    files = read_files(d, fields=("position", "kind"))
    dg = diagnostics(d)
    n0, n1 = len(files[0]["kind"]), len(files[-1]["kind"])
    print(f"splash_out: log: {N} particles at the end, {R} removed; first file {n0}, last file {n1} "
          f"(t = {files[-1]['time']:.4g} s); diagnostics {int(dg['nparticles'][0])} -> {int(dg['nparticles'][-1])}")
    check("the loop finished (a Run: line in the log)", 1.0 if ran else 0.0, 1, 1)
    check("particles removed after leaving the domain (log)", R, 1, 1e12)
    check("first file count - (at the end + removed)", n0 - (N + R), 0, 0)
    check("last file count - at the end (log)", n1 - N, 0, 0)
    check("drop of the diagnostics count from the first file - removed", (n0 - int(dg["nparticles"][-1])) - R, 0, 0)
    check("diagnostics count never rises", float(np.diff(dg["nparticles"]).max(initial=0)), -1e12, 0)
    check("non-finite values in the particle files", float(sum(np.count_nonzero(~np.isfinite(f["position"])) for f in files)), 0, 0)


# ---------------------------------------------------------------------------------------------------
def empty_rank(d, np_):
    """A run on np_ ranks whose particles do not fill np_ ranks' cells (fewer occupied cells than
    ranks): in at least one particle file fewer than np_ ranks own a particle (/rank), nothing is
    lost (every file has the first one's count), every value finite. (check_ranks.py compares the
    run with the 1-rank one particle by particle.)"""
    files = read_files(d, fields=("position", "velocity", "density", "pressure", "kind", "rank"))
    owners = [np.unique(f["rank"]).size for f in files]
    print(f"empty_rank: {len(files)} files; ranks owning particles per file: {owners}")
    check(f"fewest ranks owning a particle in a file (of {np_})", min(owners), 1, np_ - 1)
    check("particle count change, any file - first", float(max(abs(len(f["kind"]) - len(files[0]["kind"])) for f in files)), 0, 0)
    check("non-finite values in the particle files", nonfinite_particles(files), 0, 0)


def body_all_ranks(dirs, nps):
    """A body large enough to span every rank: in every file of each multi-rank run its surface
    particles (/kind 3) are owned by every rank; every value finite."""
    for d, n in zip(dirs, nps):
        files = read_files(d, fields=("position", "velocity", "density", "pressure", "kind", "rank"))
        owners = [np.unique(f["rank"][f["kind"] == 3]).size for f in files]
        print(f"body_all_ranks: {d} on {n} rank(s): ranks owning body particles per file: {owners}")
        check(f"{n} ranks: fewest ranks owning body particles in a file", min(owners), n, n)
        check(f"{n} ranks: non-finite values in the particle files", nonfinite_particles(files), 0, 0)
        B = cb.read(d)
        check(f"{n} ranks: non-finite values in bodies.csv", float(sum(np.count_nonzero(~np.isfinite(np.stack(b))) for b in B.values())), 0, 0)


# ---------------------------------------------------------------------------------------------------
def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("case", choices=["tank_rest", "dam_break", "dense_solid", "light_solid", "stack", "bodies_in_flow",
                                    "splash_out", "empty_rank", "body_all_ranks"])
    p.add_argument("dirs", nargs="+", help="the runs' -out_dir (splash_out: DIR LOG)")
    p.add_argument("--dp", type=float, default=0.01, help="particle spacing [m]")
    # tank_rest
    p.add_argument("--depth", type=float, help="tank_rest: water depth H [m]")
    p.add_argument("--min-steps", type=int, default=20000, help="tank_rest: steps the run must have made")
    p.add_argument("--skip", type=float, default=0.1, help="tank_rest: start-up fraction of the run left out of the speed checks")
    p.add_argument("--vmax", type=float, default=0.05, help="tank_rest: largest speed / sqrt(g H)")
    p.add_argument("--vrms", type=float, default=0.02, help="tank_rest: largest RMS speed / sqrt(g H)")
    p.add_argument("--p-mean", type=float, default=0.15, help="tank_rest: |mean pressure deviation| / rho0 g H")
    p.add_argument("--p-spread", type=float, default=0.1, help="tank_rest: std of the pressure deviation / rho0 g H")
    p.add_argument("--drift", type=float, default=0.1, help="tank_rest: centre of mass drift [dp]")
    p.add_argument("--surface", type=float, default=0.5, help="tank_rest: free surface drift [dp]")
    # dam_break, light_solid, bodies_in_flow
    p.add_argument("--lo", type=vec, default=[0, 0, 0], help="inner lower corner of the tank [m]")
    p.add_argument("--hi", type=vec, help="inner upper corner of the tank [m]")
    p.add_argument("--margin", type=float, default=1.0, help="dam_break, light_solid: distance of a water centre beyond a wall's face allowed [dp] (1: halfway to the second wall layer)")
    p.add_argument("--rho-lo", type=float, default=0.9, help="dam_break: lowest density / rho0")
    p.add_argument("--rho-hi", type=float, default=1.2, help="dam_break: highest density / rho0")
    p.add_argument("--energy-tol", type=float, default=0.01, help="dam_break: energy rise allowed / releasable energy")
    p.add_argument("--runup-min", type=float, default=0.8,
                   help="dam_break: the smallest run-up on the far wall, in the column's first heights, that shows the surge struck it")
    p.add_argument("--column-width", type=float, default=0.06, help="dam_break: the water column's width [m] (the run-up is measured within it of the far wall)")
    p.add_argument("--dissipated", type=float, default=0.2, help="dam_break: least energy dissipated by the end / releasable")
    p.add_argument("--dry-wall-p", type=float, help="dam_break: also check that the wall particles the water reached and left (dry at rho0 at the start, water within 2h later, none in the last file) hold at most this pressure / (rho0 g dp) there")
    p.add_argument("--hfac", type=float, default=1.2, help="dam_break --dry-wall-p: the run's -sph_hfac")
    # dense_solid, light_solid (check_bodies.py float)
    p.add_argument("--size", type=vec, help="box edges a,b,c [m]")
    p.add_argument("--density", type=float, help="dense_solid: body density [kg/m^3]")
    p.add_argument("--kn", type=float, default=1e5, help="dense_solid: contact stiffness [N/m]")
    p.add_argument("--floor", type=float, default=0.0, help="dense_solid: floor height [m]")
    p.add_argument("--throw", type=float, default=2.0, help="dense_solid: initial speed [m/s]")
    p.add_argument("--overlap-factor", type=float, default=1.0, help="dense_solid: largest overlap / v_max sqrt(M/kn)")
    p.add_argument("--window", type=float, default=0.05, help="dense_solid: the end window [s]")
    p.add_argument("--rest-tol", type=float, default=0.05, help="dense_solid: lowest corner at rest, |height| [dp]")
    p.add_argument("--rest-speed", type=float, default=0.02, help="dense_solid: speed at rest [m/s]")
    p.add_argument("--mass", type=float, help="light_solid: body mass [kg]")
    p.add_argument("--tank-area", type=float, help="light_solid: inner tank area [m^2]")
    p.add_argument("--body-area", type=float, help="light_solid: waterplane area of the body [m^2]")
    p.add_argument("--height", type=float, help="light_solid: body height [m]")
    p.add_argument("--tol", type=float, default=0.25, help="light_solid: float tolerance [dp]; bodies_in_flow: overlap / half size")
    p.add_argument("--heave-tol", type=float, help="light_solid: heave range allowed [dp] (default: --tol)")
    p.add_argument("--level", choices=["fill", "pressure"], default="fill", help="light_solid: the water level checked: a flat fill of the tank (default) or the pressure beside the body (both are printed)")
    # stack
    p.add_argument("--creep", type=float, default=0.1, help="stack: largest move over the last half [dp]")
    p.add_argument("--jitter", type=float, default=1e-3, help="stack: speed below which jitter is not counted [m/s]")
    p.add_argument("--top", type=float, help="stack: the top box's centre height as stacked [m]")
    p.add_argument("--box-kn", type=float, default=5e3, help="stack: every box's contact stiffness [N/m] (the scene's)")
    p.add_argument("--box-mass", type=float, default=0.096, help="stack: every box's mass [kg] (the scene's: 2000 kg/m^3, 40 x 40 x 30 mm)")
    # bodies_in_flow
    p.add_argument("--opts", help="bodies_in_flow: the scene's options file (the bodies' shapes)")
    # empty_rank, body_all_ranks
    p.add_argument("--np", type=vec, help="empty_rank: the rank count; body_all_ranks: that of each DIR")
    a = p.parse_args()
    d = a.dirs[0]
    if a.case == "tank_rest":
        tank_rest(d, a)
    elif a.case == "dam_break":
        dam_break(d, a)
    elif a.case == "dense_solid":
        dense_solid(d, a)
    elif a.case == "light_solid":
        light_solid(d, a)
    elif a.case == "stack":
        stack(d, a)
    elif a.case == "bodies_in_flow":
        bodies_in_flow(d, a)
    elif a.case == "splash_out":
        splash_out(d, a.dirs[1])
    elif a.case == "empty_rank":
        empty_rank(d, int(a.np[0]))
    else:
        body_all_ranks(a.dirs, [int(n) for n in a.np])
    if failures:
        sys.exit(f"FAILED: {', '.join(failures)}")
    print("PASS")


if __name__ == "__main__":
    main()
