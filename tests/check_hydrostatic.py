#!/usr/bin/env python3
"""Water at rest in the tank: check_hydrostatic.py DIR --tank Lx,Ly,Lz --dp DP [options]

DIR is the -out_dir of a run of examples/hydrostatic_tank (tank inner box [0,Lx]x[0,Ly]x[0,Lz],
walls of fixed particles, water from z = 0 up). Checks, and prints each measured figure with its
tolerance:
  * no particle lost: the last output has the first output's count and the same ids, each once;
  * every fluid particle of the last output inside the tank's inner box, widened by dp/2;
  * the largest fluid speed of the last output below --vmax-frac sqrt(g H);
  * hydrostatic pressure: fluid pressure averaged over horizontal layers 2 dp thick and over the
    outputs of the second half of the run (the acoustic oscillation of a weakly compressible fluid
    has a period of 4 H / c0, a few hundredths of a second here), compared with rho0 g (H - z) at
    the layer's mean height. The layers start one particle layer (dp) above the bottom and reach
    --depth-frac H; the relative error of each must be below --ptol. Layers of two particle
    layers average out the odd-even (checkerboard) pressure mode of the lattice; the particle layer
    against the bottom wall is checked separately, in the layer [0, 2 dp), with --ptol-wall. The
    same layers of the last output alone are checked with --ptol-last.
    H is the depth of the water's volume, sum(m) / (rho0 Lx Ly) (the lattice's 0.13 m for a 0.131 m
    block at dp = 0.01 m); the error against the block's nominal depth --h-nominal is printed too.
  * diagnostics.csv: every row finite, the particle count constant, the kinetic energy below
    --ekin-frac M g H (M the water's mass) and the potential energy within --epot-tol (relative)
    of that of the first output; with --vmax-all-frac, the largest fluid speed of every row (the
    start transient included) below that fraction of sqrt(g H).
Exits 1 with the list of failed checks."""
import argparse
import csv
import math
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples", "common"))
import sphio  # noqa: E402

failures = []


def check(ok, what):
    print(("  ok    " if ok else "  FAIL  ") + what)
    if not ok:
        failures.append(what)


def fail(msg):
    print("check_hydrostatic.py: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def outputs(d):
    xmf = os.path.join(d, "sphdem.xmf")
    if not os.path.isfile(xmf):
        fail(f"{xmf} does not exist: did the run fail?")
    files = []
    for g in ET.parse(xmf).getroot().findall("./Domain/Grid/Grid"):  # the steps; a step's first item is in its file
        files.append(os.path.join(d, next(g.iter("DataItem")).text.strip().split(":")[0]))
    if len(files) < 2:
        fail(f"{xmf} lists {len(files)} output(s); need the first state and later ones")
    return files


def read(path):
    """Every particle of the output, the walls written apart included."""
    return sphio.read_step(path, ("position", "velocity", "pressure", "density", "mass", "kind", "id"))


def layer_means(s, edges):
    fl = s["kind"] == 0
    z, p = s["position"][fl, 2], s["pressure"][fl]
    out = []
    for lo, hi in edges:
        sel = (z >= lo) & (z < hi)
        out.append((z[sel].mean(), p[sel].mean(), int(sel.sum())) if sel.any() else (np.nan, np.nan, 0))
    return np.array(out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--tank", required=True, help="Lx,Ly,Lz [m]")
    ap.add_argument("--dp", type=float, required=True)
    ap.add_argument("--h-nominal", type=float, default=None, help="depth of the water block [m]")
    ap.add_argument("--g", type=float, default=9.81)
    ap.add_argument("--rho0", type=float, default=1000.0)
    ap.add_argument("--vmax-frac", type=float, default=0.05)
    ap.add_argument("--vmax-all-frac", type=float, default=None, help="bound on vmax / sqrt(g H) over every diagnostics row")
    ap.add_argument("--depth-frac", type=float, default=0.7)
    ap.add_argument("--ptol", type=float, default=0.05)
    ap.add_argument("--ptol-wall", type=float, default=0.12)
    ap.add_argument("--ptol-last", type=float, default=0.10)
    ap.add_argument("--ekin-frac", type=float, default=1e-4)
    ap.add_argument("--epot-tol", type=float, default=5e-3)
    a = ap.parse_args()
    L = [float(v) for v in a.tank.split(",")]
    dp, g, rho0 = a.dp, a.g, a.rho0

    files = outputs(a.dir)
    first, last = read(files[0]), read(files[-1])
    T = last["time"]
    fl0, fl = first["kind"] == 0, last["kind"] == 0
    M = float(first["mass"][fl0].sum())
    H = M / (rho0 * L[0] * L[1])
    print(f"{len(files)} outputs, t = {first['time']:.4g} .. {T:.4g} s; {first['id'].size} particles, "
          f"{int(fl0.sum())} fluid; water depth H = {H:.5g} m from its volume"
          + (f" (nominal {a.h_nominal:g} m)" if a.h_nominal else ""))

    print("particles:")
    n0, n1 = first["id"].size, last["id"].size
    same = n0 == n1 and np.array_equal(np.sort(first["id"]), np.sort(last["id"]))
    check(same and np.unique(last["id"]).size == n1,
          f"no particle lost: {n1} at t = {T:.4g} s, {n0} at t = 0, same ids each once")
    check(int(fl.sum()) == int(fl0.sum()), f"fluid count {int(fl.sum())} (at t = 0: {int(fl0.sum())})")
    x = last["position"][fl]
    lo = x.min(axis=0)
    hi = x.max(axis=0)
    inside = bool(np.all(lo >= -0.5 * dp) and np.all(hi <= np.array(L) + 0.5 * dp))
    check(inside, "fluid inside the tank's inner box within dp/2: x in [%.4f, %.4f], y in [%.4f, %.4f], "
          "z in [%.4f, %.4f] m; box [0, %g] x [0, %g] x [0, %g] m, tolerance %g m"
          % (lo[0], hi[0], lo[1], hi[1], lo[2], hi[2], L[0], L[1], L[2], 0.5 * dp))
    vmax = float(np.linalg.norm(last["velocity"][fl], axis=1).max())
    vref = math.sqrt(g * H)
    check(vmax <= a.vmax_frac * vref, f"largest fluid speed {vmax:.4g} m/s = {100 * vmax / vref:.2f} % of "
          f"sqrt(g H) = {vref:.4g} m/s; bound {100 * a.vmax_frac:g} %")

    print("hydrostatic pressure, layers of 2 dp, relative error against rho0 g (H - z):")
    edges = []
    z0 = dp
    while z0 + 2 * dp <= a.depth_frac * H + 1e-12:
        edges.append((z0, z0 + 2 * dp))
        z0 += 2 * dp
    if not edges:
        fail(f"no layer of 2 dp between dp and {a.depth_frac} H")
    wall_edge = [(0.0, 2 * dp)]
    late = [f for f in files if read(f)["time"] >= 0.5 * T - 1e-12]
    if len(late) < 5:
        fail(f"only {len(late)} outputs in the second half of the run; use a smaller -out_interval")
    stack = np.array([layer_means(read(f), edges + wall_edge) for f in late])
    zm, pm = stack[:, :, 0].mean(axis=0), stack[:, :, 1].mean(axis=0)
    lastl = layer_means(last, edges + wall_edge)
    worst = worst_last = 0.0
    for k, (zlo, zhi) in enumerate(edges + wall_edge):
        wall = k == len(edges)
        ex = rho0 * g * (H - zm[k])
        err = (pm[k] - ex) / ex
        err_last = (lastl[k, 1] - rho0 * g * (H - lastl[k, 0])) / (rho0 * g * (H - lastl[k, 0]))
        tol = a.ptol_wall if wall else a.ptol
        nom = ""
        if a.h_nominal:
            exn = rho0 * g * (a.h_nominal - zm[k])
            nom = f", {100 * (pm[k] - exn) / exn:+.2f} % against the nominal depth"
        check(abs(err) <= tol, f"{'wall layer' if wall else 'layer'} z in [{zlo:.3f}, {zhi:.3f}) m, mean z "
              f"{zm[k]:.4f} m: p {pm[k]:.1f} Pa over {len(late)} outputs, rho0 g (H - z) {ex:.1f} Pa, "
              f"error {100 * err:+.2f} % (tolerance {100 * tol:g} %){nom}")
        tol_last = max(a.ptol_last, tol)
        check(abs(err_last) <= tol_last, f"    at the last output alone: {100 * err_last:+.2f} % "
              f"(tolerance {100 * tol_last:g} %)")
        if not wall:
            worst, worst_last = max(worst, abs(err)), max(worst_last, abs(err_last))
    print(f"  largest layer error {100 * worst:.2f} % time-averaged, {100 * worst_last:.2f} % at the last output")

    print("diagnostics.csv:")
    with open(os.path.join(a.dir, "diagnostics.csv")) as fp:
        rows = list(csv.DictReader(fp))
    if not rows:
        fail("diagnostics.csv has no rows")
    vals = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
    check(all(np.all(np.isfinite(v)) for v in vals.values()), f"{len(rows)} rows, all finite")
    check(bool(np.all(vals["nparticles"] == n0)), f"nparticles {int(vals['nparticles'].min())}..{int(vals['nparticles'].max())}, expected {n0}")
    MgH = M * g * H
    ek = float(vals["ekin"].max())
    check(ek <= a.ekin_frac * MgH, f"kinetic energy at most {ek:.4g} J = {ek / MgH:.3g} M g H "
          f"(M g H = {MgH:.4g} J), bound {a.ekin_frac:g} M g H; last {vals['ekin'][-1]:.4g} J")
    epot0 = float(-(first["mass"][fl0] * (-g) * first["position"][fl0, 2]).sum())
    drift = float(np.abs(vals["epot"] - epot0).max()) / epot0
    check(drift <= a.epot_tol, f"potential energy within {100 * drift:.3f} % of its initial {epot0:.5g} J, "
          f"tolerance {100 * a.epot_tol:g} %")
    if a.vmax_all_frac is not None:
        vm = float(vals["vmax"].max())
        tm = float(vals["time"][int(np.argmax(vals["vmax"]))])
        check(vm <= a.vmax_all_frac * vref, f"largest fluid speed over all {len(rows)} rows {vm:.4g} m/s = "
              f"{100 * vm / vref:.2f} % of sqrt(g H), at t = {tm:.4g} s; bound {100 * a.vmax_all_frac:g} %")
    if failures:
        fail(f"{len(failures)} check(s) failed:\n  " + "\n  ".join(failures))
    print("check_hydrostatic.py: OK")


if __name__ == "__main__":
    main()
