#!/usr/bin/env python3
"""The walls' shear orders a viscous flow's kinetic energy: check_wall_shear.py NOSLIP OWN FREESLIP
[--margin M]

Three runs of one scene with -sph_boundary_velocity noslip, own and freeslip (diagnostics.csv of
each -out_dir). A no-slip wall shears the water next to it hardest (its mirrored velocity is the
water's reflected through the wall's), a free-slip wall not at all, the boundary particles' own
velocity (zero) in between: the kinetic energy at the last row must fall in that order, each step
by at least the relative margin M. Exits 1 otherwise."""
import argparse
import csv
import os
import sys


def ekin(d):
    with open(os.path.join(d, "diagnostics.csv")) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"check_wall_shear.py: FAIL: no rows in {d}/diagnostics.csv")
    return float(rows[-1]["time"]), float(rows[-1]["ekin"])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("noslip")
    ap.add_argument("own")
    ap.add_argument("freeslip")
    ap.add_argument("--margin", type=float, default=0.02)
    a = ap.parse_args()
    (t0, en), (t1, eo), (t2, ef) = ekin(a.noslip), ekin(a.own), ekin(a.freeslip)
    if not (t0 == t1 == t2):
        sys.exit(f"check_wall_shear.py: FAIL: the runs end at different times {t0}, {t1}, {t2}")
    print(f"kinetic energy at t = {t0:g} s: noslip {en:.6e} J, own {eo:.6e} J, freeslip {ef:.6e} J "
          f"({100 * (en / eo - 1):+.2f} %, {100 * (ef / eo - 1):+.2f} % of own)")
    if not (en < eo * (1 - a.margin) and ef > eo * (1 + a.margin)):
        sys.exit(f"check_wall_shear.py: FAIL: expected noslip < own < freeslip by {100 * a.margin:g} % each")
    print("check_wall_shear.py: PASS")


if __name__ == "__main__":
    main()
