#!/usr/bin/env python3
"""Walls, obstacles and water stand where the options put them: check_geometry.py DIR --dp DP
--tank x0,y0,z0,Lx,Ly,Lz --layers L [--obstacle x0,y0,z0,x1,y1,z1]

DIR is the -out_dir of a run whose tank size is not a whole number of dp. From its first particle
file and walls.h5 (h5py), checked independently of sphdem's code:
  * the tank's wall particles lie outside its inner box, the innermost layer of each side wall and
    of the floor dp/2 behind the asked face, the outermost (L - 1/2) dp behind it;
  * the water lies inside the tank, spaced dp, with the same gap (< dp/2) beside the two walls of a
    direction (centred), its first layer dp/2 above the floor;
  * the obstacle's particles lie inside its asked box, the outermost half a spacing inside each
    face, spaced w / round(w / dp) across a width w, each of mass rho0 x its cell's volume; no water
    closer than dp/2 to it.
Exits 1 with a message on the first failure."""
import argparse
import glob
import os
import sys

import h5py
import numpy as np


def fail(msg):
    print("check_geometry.py: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def near(a, b, tol):
    return abs(a - b) <= tol


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--dp", type=float, required=True)
    ap.add_argument("--tank", required=True)
    ap.add_argument("--layers", type=int, required=True)
    ap.add_argument("--obstacle")
    ap.add_argument("--rho0", type=float, default=1000.0)
    a = ap.parse_args()
    dp, L = a.dp, a.layers
    t = np.array([float(v) for v in a.tank.split(",")])
    lo, hi = t[:3], t[:3] + t[3:]
    tol = 4e-7 * max(1.0, np.abs(hi).max() + L * dp)  # particle files hold single-precision reals by default

    files = sorted(glob.glob(os.path.join(a.dir, "particles_*.h5")))
    if not files:
        fail(f"no particles_*.h5 in {a.dir}")
    with h5py.File(os.path.join(a.dir, "walls.h5"), "r") as w:
        wx, wm = w["position"][:].astype(float), w["mass"][:].astype(float)
    with h5py.File(files[0], "r") as f:
        x, k = f["position"][:].astype(float), f["kind"][:]
    water = x[k == 0]
    if len(water) == 0:
        fail("no water in the first file")
    ob = np.array([float(v) for v in a.obstacle.split(",")]) if a.obstacle else None
    inob = np.zeros(len(wx), bool) if ob is None else np.all((wx >= ob[:3] - tol) & (wx <= ob[3:] + tol), axis=1)
    tank = wx[~inob]

    # tank walls: none inside the inner box; layers at dp/2 ... (L - 1/2) dp behind each face
    inside = np.all((tank[:, :2] > lo[:2] + tol) & (tank[:, :2] < hi[:2] - tol), axis=1) & (tank[:, 2] > lo[2] + tol)
    if inside.any():
        fail(f"{inside.sum()} tank wall particles inside the tank's inner box")
    for d in range(2):
        left = tank[tank[:, d] < lo[d], d]
        right = tank[tank[:, d] > hi[d], d]
        for side, v, face, sgn in (("lower", left, lo[d], -1), ("upper", right, hi[d], 1)):
            if len(v) == 0:
                fail(f"no wall particles beyond the {side} {'xy'[d]} face")
            inner, outer = sgn * (v - face), sgn * (v - face)
            if not near(inner.min(), 0.5 * dp, tol) or not near(outer.max(), (L - 0.5) * dp, tol):
                fail(f"{side} {'xy'[d]} wall: layers from {inner.min():.6g} to {outer.max():.6g} m behind the face, "
                     f"expected {0.5 * dp:.6g} to {(L - 0.5) * dp:.6g}")
    floor = tank[tank[:, 2] < lo[2], 2]
    if not near((lo[2] - floor).min(), 0.5 * dp, tol) or not near((lo[2] - floor).max(), (L - 0.5) * dp, tol):
        fail(f"floor: layers from {(lo[2] - floor).min():.6g} to {(lo[2] - floor).max():.6g} m below it")
    top = tank[:, 2].max() + 0.5 * dp
    if abs(top - hi[2]) > 0.5 * dp + tol:
        fail(f"side walls end at {top:.6g} m, more than dp/2 from the tank's top {hi[2]:.6g} m")
    print(f"tank walls: {len(tank)} particles, layers dp/2 to {L - 0.5} dp behind every face, top {top:.6g} m (asked {hi[2]:.6g})")

    # water: inside, centred, spaced dp, first layer dp/2 above the floor
    if np.any(water < lo - tol) or np.any(water[:, :2] > hi[:2] + tol):
        fail("water outside the tank's inner box")
    for d in range(2):
        g0, g1 = water[:, d].min() - 0.5 * dp - lo[d], hi[d] - water[:, d].max() - 0.5 * dp
        if g0 < -tol or g0 >= 0.5 * dp or not near(g0, g1, tol):
            fail(f"water in {'xy'[d]}: gaps {g0:.6g} and {g1:.6g} m to the walls, expected equal and below dp/2")
        cols = np.unique(np.round((water[:, d] - water[:, d].min()) / dp, 4))
        if np.any(np.abs(cols - np.round(cols)) > 1e-4):
            fail(f"water in {'xy'[d]} not spaced dp")
        print(f"water in {'xy'[d]}: {len(cols)} columns, gap {g0 * 1e3:.4g} mm beside each wall")
    if not near(water[:, 2].min(), lo[2] + 0.5 * dp, tol):
        fail(f"water's first layer at {water[:, 2].min():.6g} m, expected dp/2 above the floor")

    if ob is not None:
        o = wx[inob]
        om = wm[inob]
        if len(o) == 0:
            fail("no obstacle particles inside its box")
        s = []
        for d in range(3):
            w = ob[3 + d] - ob[d]
            m = max(1, int(np.floor(w / dp + 0.5)))
            sd = w / m
            s.append(sd)
            if not near(o[:, d].min(), ob[d] + 0.5 * sd, tol) or not near(o[:, d].max(), ob[3 + d] - 0.5 * sd, tol):
                fail(f"obstacle in {'xyz'[d]}: particles from {o[:, d].min():.6g} to {o[:, d].max():.6g} m, "
                     f"expected {ob[d] + 0.5 * sd:.6g} to {ob[3 + d] - 0.5 * sd:.6g} (spacing {sd:.6g})")
        vol = a.rho0 * s[0] * s[1] * s[2]
        if np.any(np.abs(om - vol) > 1e-6 * vol):
            fail(f"obstacle particle masses {om.min():.6g}-{om.max():.6g} kg, expected rho0 x cell = {vol:.6g}")
        dist = np.max(np.maximum(ob[:3] - water, water - ob[3:]), axis=1)
        if dist.min() < 0.5 * dp * (1 - 1e-6):
            fail(f"water {dist.min():.6g} m from the obstacle, closer than dp/2")
        print(f"obstacle: {len(o)} particles spaced {s[0]:.6g} x {s[1]:.6g} x {s[2]:.6g} m inside its box, "
              f"water at least {dist.min() * 1e3:.4g} mm away")
    print("check_geometry.py: PASS")


if __name__ == "__main__":
    main()
