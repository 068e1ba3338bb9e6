#!/usr/bin/env python3
"""How the water's particles are packed, from a run's particle files:
the nearest-neighbour spacing of the water (a sample of it), and its summation
density sum_j m_j W_ij over every particle but the bodies' surface spheres against the density
that continuity (eq. 4) carries, for the water below a height. In continuous time the two change
alike while the water moves with the velocity that eq. 4 sees; XSPH (eq. 7) moves it with another,
so a summation density above the carried one is water packed tighter than its pressure knows.

Usage: water_packing.py OUTDIR --dp DP --files N [N ...] [--hfac 1.2] [--below 0.02] [--sample 1500]
Reads OUTDIR/particles_NNNNN.h5 with the walls of walls.h5 (kind 0 water, 3 surface spheres), in
float64; Wendland kernel with h = hfac sqrt(3) dp, as sphdem's default."""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples", "common"))
import sphio  # noqa: E402

POISSON_MEDIAN = (3.0 * np.log(2.0) / (4.0 * np.pi)) ** (1.0 / 3.0)  # median nearest spacing of a random gas, in n^(-1/3)


def wendland(r, h):
    """The Wendland kernel W(r) of sphdem (eq. 3, support 2h) [1/m^3]."""
    q = r / h
    return np.where(q < 2, 21.0 / (16.0 * np.pi * h**3) * (1 - q / 2) ** 4 * (2 * q + 1), 0.0)


def kernel_sums(at, x, m, h):
    """sum_j m_j W(|at_i - x_j|) for each point at_i, over the particles x_j of masses m_j, in
    blocks of 100 points [kg/m^3]."""
    out = np.zeros(len(at))
    for s in range(0, len(at), 100):
        out[s:s + 100] = wendland(np.linalg.norm(at[s:s + 100, None, :] - x[None, :, :], axis=2), h) @ m
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("outdir")
    ap.add_argument("--dp", type=float, required=True, help="particle spacing of the run [m]")
    ap.add_argument("--files", type=int, nargs="+", required=True, help="particle file numbers")
    ap.add_argument("--hfac", type=float, default=1.2, help="the run's -sph_hfac")
    ap.add_argument("--below", type=float, default=0.02, help="summation density for the water below this z [m]")
    ap.add_argument("--sample", type=int, default=1500, help="water particles sampled for the spacing")
    a = ap.parse_args()
    if a.dp <= 0 or a.hfac <= 0 or a.sample < 1:
        sys.exit("water_packing.py: --dp and --hfac must be > 0, --sample >= 1")
    h = a.hfac * np.sqrt(3.0) * a.dp
    rng = np.random.default_rng(0)
    for n in a.files:
        path = f"{a.outdir}/particles_{n:05d}.h5"
        try:
            p = sphio.read_step(path, ("kind", "position", "density", "mass"))
            kind, x, rho, m = p["kind"], p["position"].astype(np.float64), p["density"].astype(np.float64), p["mass"].astype(np.float64)
        except (OSError, KeyError) as e:
            sys.exit(f"water_packing.py: cannot read {path}: {e}")
        water = np.where(kind == 0)[0]
        if not len(water):
            sys.exit(f"water_packing.py: {path} holds no water")
        xw = x[water]
        pick = rng.choice(len(water), min(a.sample, len(water)), replace=False)
        nn = []
        for s in range(0, len(pick), 100):
            r = np.linalg.norm(xw[pick[s:s + 100], None, :] - xw[None, :, :], axis=2)
            r[r == 0] = np.inf  # the particle itself
            nn.append(r.min(axis=1))
        nn = np.concatenate(nn) / a.dp
        mass_pts = kind != 3
        low = water[x[water, 2] < a.below]
        summ = kernel_sums(x[low], x[mass_pts], m[mass_pts], h)
        line = (f"{path}: {len(water)} water; nearest water neighbour / dp: median {np.median(nn):.3f}, "
                f"5 % {np.percentile(nn, 5):.3f}, least {nn.min():.3f} (a random gas: median {POISSON_MEDIAN:.3f})")
        if len(low):
            line += (f"; {len(low)} water below z = {a.below:g} m: summation density {summ.mean():.1f}, "
                     f"carried density {rho[low].mean():.2f} kg/m^3")
        print(line)


if __name__ == "__main__":
    main()
