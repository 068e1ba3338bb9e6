#!/usr/bin/env python3
"""How far the floor's dynamic boundary particles have lost track of their water (doc/equations.md).
A fixed wall particle b that integrates continuity (eq. 4) from its water neighbours
keeps rho_b(t) - rho_b(0) = sum_j m_j (W_bj(t) - W_bj(0)) while the water moves with the velocity
that eq. 4 sees and the floor at rho0 is not hit. This script compares the two sides per floor
particle, first file against a later one, layer by layer, under a footprint and beside it.

Usage: wall_memory.py OUTDIR --dp DP --file N [--hfac 1.2] [--rho0 1000] [--layers 2]
                      [--tank 0,0,0.14,0.14] [--footprint x0,y0,x1,y1]
Reads OUTDIR/particles_00000.h5 and OUTDIR/particles_NNNNN.h5 with the walls of walls.h5 (kind 0
water, 1 walls), in float64; the Wendland kernel with h = hfac sqrt(3) dp, as sphdem's default. The
floor's face is z = 0."""
import argparse
import sys

import numpy as np

from water_packing import kernel_sums, sphio, wendland


def load(path):
    p = sphio.read_step(path, ("id", "kind", "position", "density", "pressure", "mass"))
    del p["time"]
    o = np.argsort(p["id"])
    return {k: (v.astype(np.float64) if v.dtype.kind == "f" else v)[o] for k, v in p.items()}


def water_sums(p, sel, h):
    """The water's kernel sum at each particle of sel."""
    water = p["kind"] == 0
    return kernel_sums(p["position"][sel], p["position"][water], p["mass"][water], h)


def box(s, name, n):
    try:
        v = [float(t) for t in s.split(",")]
    except ValueError:
        v = []
    if len(v) != n:
        sys.exit(f"wall_memory.py: {name} expects {n} comma-separated numbers, got '{s}'")
    return v


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("outdir")
    ap.add_argument("--dp", type=float, required=True, help="particle spacing of the run [m]")
    ap.add_argument("--file", type=int, required=True, help="the later particle file's number")
    ap.add_argument("--hfac", type=float, default=1.2, help="the run's -sph_hfac")
    ap.add_argument("--rho0", type=float, default=1000.0, help="the run's -sph_rho0 [kg/m^3]")
    ap.add_argument("--layers", type=int, default=2, help="floor layers to report, from the face down")
    ap.add_argument("--tank", default="0,0,0.14,0.14", help="x0,y0,x1,y1 of the tank's inside [m]")
    ap.add_argument("--footprint", default="0.02,0.02,0.12,0.12", help="x0,y0,x1,y1 reported apart (under a body) [m]")
    a = ap.parse_args()
    if a.dp <= 0 or a.file < 1 or a.layers < 1:
        sys.exit("wall_memory.py: --dp must be > 0, --file >= 1 and --layers >= 1")
    tank, foot = box(a.tank, "--tank", 4), box(a.footprint, "--footprint", 4)
    h = a.hfac * np.sqrt(3.0) * a.dp
    files = [f"{a.outdir}/particles_00000.h5", f"{a.outdir}/particles_{a.file:05d}.h5"]
    try:
        p0, p1 = load(files[0]), load(files[1])
    except OSError as e:
        sys.exit(f"wall_memory.py: cannot read {files}: {e}")
    if not np.array_equal(p0["id"], p1["id"]):
        sys.exit("wall_memory.py: the two files hold different particles (removed ones?): compare files of the same run without removals")
    x = p1["position"]
    inside = (x[:, 0] > tank[0]) & (x[:, 0] < tank[2]) & (x[:, 1] > tank[1]) & (x[:, 1] < tank[3])
    under = (x[:, 0] > foot[0]) & (x[:, 0] < foot[2]) & (x[:, 1] > foot[1]) & (x[:, 1] < foot[3])
    rho0 = a.rho0
    print(f"wall_memory: {files[0]} -> {files[1]}; h = {h:.5g} m; one water particle at 1 dp adds "
          f"{np.median(p0['mass'][p0['kind'] == 0]) * float(wendland(a.dp, h)):.1f} kg/m^3 to a kernel sum")
    for lay in range(a.layers):
        layer = (p1["kind"] == 1) & inside & (np.abs(x[:, 2] + (lay + 0.5) * a.dp) < 0.1 * a.dp)
        for name, s in (("under the footprint", layer & under), ("beside it", layer & ~under)):
            if not s.any():
                continue
            drho = p1["density"][s] - p0["density"][s]
            dsum = water_sums(p1, s, h) - water_sums(p0, s, h)
            free = ~np.isclose(p1["density"][s], rho0, atol=1e-9)  # not at the floor now
            res = (drho - dsum)[free]
            print(f"  layer {lay + 1} {name}: {s.sum()} particles, p {p1['pressure'][s].mean():.0f} Pa "
                  f"(start {p0['pressure'][s].mean():.0f}), {100 * (~free).mean():.0f} % at rho0; "
                  f"drho {drho.mean():+.2f}, kernel-sum change {dsum.mean():+.2f} kg/m^3; "
                  f"residual (off the floor) mean {res.mean():+.2f}, spread (std) {res.std():.1f} kg/m^3")


if __name__ == "__main__":
    main()
