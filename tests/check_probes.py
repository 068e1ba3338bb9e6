#!/usr/bin/env python3
"""The probes of a still tank (tests/scenes/probe_tank.opts): check_probes.py DIR1 [DIR2 ...]
or, for the same tank with a 20 mm cube on its floor at its centre, check_probes.py --obstacle DIR
or, for the first 60 steps of the dam break with obstacles (tests/scenes/dam_break_obstacle.opts) on
several rank counts, check_probes.py --dam DIR1 DIR2 ...

Reads gauges.csv, probes.csv, wall_probes.csv and wall_forces.csv of each run directory (the same
scene on different rank counts) and checks, in every sample of the first:
  - the pressure probes read rho0 g (H - z) within 2 %, the water at rest, the kernel sum about 1;
  - the gauges read the water depth H within dp (and print their error);
  - the wall probes on the floor and on the wall x = 0 read rho0 g (H - z) within 3 %;
  - the floor carries the water's weight within 2 %, straight down, without moment about the
    floor's centre; the side walls push outwards, opposite walls equal and opposite, the walls
    x = 0, L within 10 % of rho0 g H^2 W / 2 and the four together within 12 % of 4 times it (the
    vertical edges of the tank belong to the x walls), the centre of pressure within 15 % of H / 3;
and that every other run's files equal the first's to 1e-9 of each column's largest value (the
sums are integers, so only the particles' own round-off may differ with the rank count), with one
row per step (no step twice, none missing: also across a restart), and that each run's probes.h5
holds its CSV tables (columns, units and values).
With --obstacle: the walls and the cube together carry the water's weight within 2 %, the cube
rho0 g (H - 20 mm) times its top face within 3 %, with no horizontal force and no moment about its
centre (the moment point of that run).
With --dam: the gauge in the water column reads its height 0.12 m within dp, the one ahead of it
the floor (dry), the obstacle ahead of the front feels nothing; the tables of the runs agree as
above, with the water starting to fall and a repartition on the way."""
import sys

import h5py
import numpy as np

RHO0, G, H, DP, L = 1000.0, 9.81, 0.06, 0.005, 0.06
NFLUID = 12 * 12 * 12
PROBES = [(0.03, 0.03, 0.02), (0.0125, 0.0475, 0.04)]
WPROBES = [(0.03, 0.03, 0.0), (0.0, 0.03, 0.02)]
FILES = ["gauges", "probes", "wall_probes", "wall_forces"]
fails = []


def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + what)
    if not ok:
        fails.append(what)


def read(d, name):
    with open(f"{d}/{name}.csv") as f:
        head = f.readline().strip().split(",")
    a = np.loadtxt(f"{d}/{name}.csv", delimiter=",", skiprows=1, ndmin=2)
    return head, a


def col(head, a, name):
    return a[:, head.index(name)]


def physics(d):
    hg, g = read(d, "gauges")
    check(len(g) > 100, f"{len(g)} samples, one per step")
    for k in range(2):
        e = np.abs(col(hg, g, f"gauge{k}_z [m]") - H).max()
        check(e < DP, f"gauge {k}: depth error at most {e * 1e3:.3f} mm (dp = {DP * 1e3:g} mm)")
    hp, p = read(d, "probes")
    for k, x in enumerate(PROBES):
        pe = RHO0 * G * (H - x[2])
        e = np.abs(col(hp, p, f"probe{k}_p [Pa]") / pe - 1).max()
        check(e < 0.02, f"probe {k} at z = {x[2]} m: pressure error at most {100 * e:.2f} % of {pe:.1f} Pa")
        v = max(np.abs(col(hp, p, f"probe{k}_{c} [m/s]")).max() for c in "uvw")
        check(v < 0.01 * np.sqrt(G * H), f"probe {k}: speed at most {v:.2e} m/s")
        s = col(hp, p, f"probe{k}_sum [-]")
        check(np.all(np.abs(s - 1) < 0.05), f"probe {k}: kernel sum in [{s.min():.4f}, {s.max():.4f}]")
    hw, w = read(d, "wall_probes")
    for k, x in enumerate(WPROBES):
        pe = RHO0 * G * (H - x[2])
        e = np.abs(col(hw, w, f"wprobe{k}_p [Pa]") / pe - 1).max()
        check(e < 0.03, f"wall probe {k} at {x}: pressure error at most {100 * e:.2f} % of {pe:.1f} Pa")
    hf, f = read(d, "wall_forces")
    weight = NFLUID * RHO0 * DP**3 * G
    fz = col(hf, f, "floor_Fz [N]")
    e = np.abs(-fz / weight - 1).max()
    check(e < 0.02, f"floor: Fz within {100 * e:.2f} % of minus the weight {weight:.4f} N (range {fz.min():.4f} .. {fz.max():.4f} N)")
    side = max(np.abs(col(hf, f, f"floor_F{c} [N]")).max() for c in "xy")
    mom = max(np.abs(col(hf, f, f"floor_M{c} [N m]")).max() for c in "xyz")
    check(side < 1e-3 * weight and mom < 1e-3 * weight * L, f"floor: |Fx|, |Fy| <= {side:.2e} N, |M| about its centre <= {mom:.2e} N m")
    fs = RHO0 * G * H**2 * L / 2
    tot = sum(np.abs(col(hf, f, f"{w}_F{c} [N]")) for w, c in (("wall_x0", "x"), ("wall_x1", "x"), ("wall_y0", "y"), ("wall_y1", "y")))
    e = np.abs(tot / (4 * fs) - 1).max()
    check(e < 0.12, f"side walls: together within {100 * e:.1f} % of 4 rho0 g H^2 W / 2")
    for c, lo, hi in (("x", "wall_x0", "wall_x1"), ("y", "wall_y0", "wall_y1")):
        flo, fhi = col(hf, f, f"{lo}_F{c} [N]"), col(hf, f, f"{hi}_F{c} [N]")
        e = np.abs(fhi / fs - 1).max()
        check(np.all(flo < 0) and np.all(fhi > 0) and (c == "y" or e < 0.10), f"{lo}, {hi}: F{c} outwards, {100 * e:.1f} % from rho0 g H^2 W / 2 = {fs:.4f} N")
        a = np.abs(flo + fhi).max()
        check(a < 1e-6 * fs, f"{lo}, {hi}: equal and opposite to {a:.1e} N")
        # moments about (L/2, L/2, 0): M = r x F, so for the wall x = 0 My = z Fx, for y = 0 Mx = -z Fy
        m = col(hf, f, f"{lo}_My [N m]") if c == "x" else -col(hf, f, f"{lo}_Mx [N m]")
        zc = m / flo
        check(np.all(np.abs(zc / (H / 3) - 1) < 0.15), f"{lo}: centre of pressure at z = {zc.min() * 1e3:.2f} .. {zc.max() * 1e3:.2f} mm (H / 3 = {H / 3 * 1e3:.1f} mm)")


def tables(d):
    with h5py.File(f"{d}/probes.h5", "r") as f:
        for name in FILES:
            head, a = read(d, name)
            steps = a[:, 1]
            check(np.array_equal(steps, np.arange(1, len(a) + 1)), f"{d} {name}: steps 1 .. {len(a)}, each once")
            t = f[name]
            cols = [f"{c} [{'-' if u == '1' else u}]" for c, u in zip(t.attrs["columns"].decode().split(","), t.attrs["units"].decode().split(","))]
            e = np.abs(t[:] - a).max() / max(np.abs(a).max(), 1e-300) if t.shape == a.shape else np.inf
            check(cols == head and e < 1e-11, f"{d} {name}: probes.h5 {t.shape} holds the CSV's columns and values (to {e:.1e})")


def ranks(dirs):
    for name in FILES:
        h0, a0 = read(dirs[0], name)
        scale = np.maximum(np.abs(a0).max(axis=0), 1e-300)
        for d in dirs[1:]:
            h, a = read(d, name)
            if h != h0 or a.shape != a0.shape:
                check(False, f"{name}: {d} has header/shape {a.shape}, {dirs[0]} {a0.shape}")
                continue
            r = (np.abs(a - a0) / scale).max()
            check(r <= 1e-9, f"{name}: {d} equals {dirs[0]} to {r:.1e} of each column's scale")


def obstacle(d):
    hf, f = read(d, "wall_forces")
    weight = (NFLUID - 4**3) * RHO0 * DP**3 * G
    walls = ["floor", "wall_x0", "wall_x1", "wall_y0", "wall_y1", "obstacle0"]
    fz = sum(col(hf, f, f"{w}_Fz [N]") for w in walls)
    e = np.abs(-fz / weight - 1).max()
    check(e < 0.02, f"walls and cube: Fz within {100 * e:.2f} % of minus the weight {weight:.4f} N")
    top = RHO0 * G * (H - 0.02) * 0.02**2
    oz = col(hf, f, "obstacle0_Fz [N]")
    e = np.abs(-oz / top - 1).max()
    check(e < 0.03, f"cube: Fz within {100 * e:.2f} % of -rho0 g (H - 0.02) A_top = {-top:.4f} N (range {oz.min():.4f} .. {oz.max():.4f} N)")
    side = max(np.abs(col(hf, f, f"obstacle0_F{c} [N]")).max() for c in "xy")
    mom = max(np.abs(col(hf, f, f"obstacle0_M{c} [N m]")).max() for c in "xyz")
    check(side < 1e-6 * top and mom < 1e-6 * top * 0.02, f"cube: |Fx|, |Fy| <= {side:.1e} N, |M| about its centre <= {mom:.1e} N m")


def dam(d):
    hg, g = read(d, "gauges")
    e = np.abs(col(hg, g, "gauge0_z [m]") - 0.12).max()
    check(e < 0.01, f"dam: the column's gauge within {e * 1e3:.2f} mm of 0.12 m")
    check(np.all(col(hg, g, "gauge1_z [m]") == 0), "dam: the gauge ahead of the column reads the floor (dry)")
    hf, f = read(d, "wall_forces")
    check(np.all(f[:, -6:] == 0) and hf[-6] == "obstacle1_Fx [N]", "dam: no force on the obstacle ahead of the front")
    check(np.all(col(hf, f, "obstacle0_Fz [N]") < 0), "dam: the water presses the obstacle in the column down")


def main():
    args = sys.argv[1:]
    if args[:1] == ["--dam"] and len(args) >= 3:
        dam(args[1])
        for d in args[1:]:
            tables(d)
        ranks(args[1:])
    elif args[:1] == ["--obstacle"] and len(args) == 2:
        obstacle(args[1])
        tables(args[1])
    elif args and not args[0].startswith("-"):
        physics(args[0])
        for d in args:
            tables(d)
        ranks(args)
    else:
        sys.exit(__doc__)
    if fails:
        print(f"check_probes.py: FAIL: {len(fails)} check(s)")
        sys.exit(1)
    print("check_probes.py: OK")


if __name__ == "__main__":
    main()
