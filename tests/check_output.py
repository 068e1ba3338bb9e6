#!/usr/bin/env python3
"""Read back a whole run's output: check_output.py DIR LOG --nranks P --dt DT --interval I --max-time T
                                 --fluid F --wall W --obstacle O --dp DP [--rho0 R] [--monitor K]

DIR is the -out_dir of a fixed-step run (-ts_dt DT) of P ranks, LOG its standard output. Checks:
  * the log's "Scene: ... F fluid, W wall, O obstacle and B body particles (N in all)" against the counts
    given (counted by hand from the scene's lattice), N = F + W + O, and its end-of-run particle count;
  * the files particles_00000.h5 ... are consecutive, one per output time: 0, I, 2 I, ... up to T,
    and T itself (the forced final write) when T is not a multiple of I;
  * each file: the eight datasets with their shapes and dtypes, N particles, ids 0..N-1 each once,
    F of kind 0 and W + O of kind 1, each id's kind the same in every file, every mass rho0 dp^3,
    fixed particles at rest where they started, finite fields, /rank within [0, P), in rank blocks
    (HDF5 rows are written in rank order), every rank present; the root attributes time (the output
    time to 1e-9 I) and step (time / DT), increasing;
  * sphdem.xmf parses, is one temporal collection with one Uniform grid per file, in order, with the
    file's time, a Polyvertex topology of N elements on the file's /connectivity (int32 0..N-1: one
    vertex cell per particle) and XYZ geometry, and every "file.h5:/dataset" it references exists,
    with the stated Dimensions and a NumberType/Precision matching the dtype;
  * diagnostics.csv: its header, one row every K steps, nparticles N, time = step DT.
Exits 1 with a message on the first failure."""
import argparse
import csv
import math
import os
import re
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np

DTYPES = {"position": np.float64, "velocity": np.float64, "density": np.float64, "pressure": np.float64,
          "mass": np.float64, "kind": np.int32, "id": np.int64, "rank": np.int32,
          "normal": np.float64, "surface_distance": np.float64}
VECTORS = ("position", "velocity", "normal")
XDMF_TYPES = {np.dtype(np.float64): ("Float", "8"), np.dtype(np.int32): ("Int", "4"), np.dtype(np.int64): ("Int", "8")}
HEADER = "time,dt,step,ekin,epot,vmax,rhomin,rhomax,nparticles"


def fail(msg):
    print("check_output.py: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def check_normals(path, d, dp):
    """tests/scenes/tiny_tank.opts: the water box [0, 0.05] x [0, 0.04] x [0, ...], an obstacle
    [0.02, 0.04] x [0.01, 0.03] x [0, 0.02] standing on the floor. The water has no normal; every
    wall and obstacle particle a unit normal towards the water's side of its nearest wet surface,
    at least dp/2 from it; the floor's top layer away from the walls and the obstacle points up at
    dp/2, the floor-wall edge's first particle along the bisector, the obstacle's top layer up."""
    x, kind, n, s = d["position"], d["kind"], d["normal"], d["surface_distance"]
    fl, fx = kind == 0, kind == 1
    if np.any(n[fl] != 0) or np.any(s[fl] != 0):
        fail(f"{path}: water particles with a normal or a surface distance")
    if np.abs(np.linalg.norm(n[fx], axis=1) - 1).max() > 1e-12 or s[fx].min() < 0.5 * dp * (1 - 1e-9):
        fail(f"{path}: wall normals not unit ({np.abs(np.linalg.norm(n[fx], axis=1) - 1).max():.2e}) or a wall particle nearer than dp/2 to its surface ({s[fx].min():.4g} m)")
    eps = 1e-9
    top = fx & (np.abs(x[:, 2] + 0.5 * dp) < eps) & (x[:, 0] > 0) & (x[:, 0] < 0.05) & (x[:, 1] > 0) & (x[:, 1] < 0.04)
    edge = fx & (np.abs(x[:, 2] + 0.5 * dp) < eps) & (np.abs(x[:, 0] + 0.5 * dp) < eps) & (x[:, 1] > 0) & (x[:, 1] < 0.04)
    obst = fx & (x[:, 0] > 0.02) & (x[:, 0] < 0.04) & (x[:, 1] > 0.01) & (x[:, 1] < 0.03) & (x[:, 2] > 0) & (x[:, 2] < 0.02)
    otop = obst & (np.abs(x[:, 2] - (0.02 - 0.5 * dp)) < eps)
    r2, r3 = 1 / np.sqrt(2), 1 / np.sqrt(3)
    # the 2 x 2 x 2 obstacle's particles are all corners: the top ones mirror through the top corners
    # (1/sqrt 3 each way), the bottom ones through the side edges, never into the floor it stands on
    oc = np.array([0.03, 0.02, 0.01])
    if not obst.any() or np.any(n[obst][:, 2] < 0) or np.any(np.sum(n[obst] * (x[obst] - oc), axis=1) <= 0):
        fail(f"{path}: obstacle normals {np.round(n[obst], 6).tolist()}: expected away from its centre and never down into the floor")
    if np.abs(np.abs(n[otop]) - r3).max() > 1e-12 or np.abs(s[otop] - 0.5 * dp * np.sqrt(3)).max() > 1e-12:
        fail(f"{path}: obstacle top corners: normals {np.round(n[otop], 6).tolist()}, distances {s[otop].tolist()}, expected 1/sqrt(3) each way at sqrt(3) dp/2")
    for name, sel, want, dist in (("floor top layer", top, (0, 0, 1), 0.5 * dp), ("floor-wall edge", edge, (r2, 0, r2), 0.5 * dp * np.sqrt(2))):
        if not sel.any() or np.abs(n[sel] - want).max() > 1e-12 or np.abs(s[sel] - dist).max() > 1e-12:
            fail(f"{path}: {name} ({sel.sum()} particles): normals {np.unique(np.round(n[sel], 6), axis=0).tolist()}, distances {np.unique(np.round(s[sel], 9)).tolist()}, expected {want} at {dist:g} m")
    print(f"normals: water none; {fx.sum()} wall and obstacle particles unit, at >= dp/2; floor top {top.sum()} up, edge {edge.sum()} on the bisector, obstacle {obst.sum()} outward, its top {otop.sum()} through the corners")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("log")
    for k in ("nranks", "fluid", "wall", "obstacle"):
        ap.add_argument("--" + k, type=int, required=True)
    for k in ("dt", "interval", "max_time", "dp"):
        ap.add_argument("--" + k.replace("_", "-"), dest=k, type=float, required=True)
    ap.add_argument("--rho0", type=float, default=1000.0)
    ap.add_argument("--monitor", type=int, default=4)
    a = ap.parse_args()

    # the run log
    with open(a.log) as fp:
        log = fp.read()
    m = re.search(r"Scene: dp = \S+ m, (\d+) fluid, (\d+) wall, (\d+) obstacle and \d+ body particles \((\d+) in all\)", log)
    if not m:
        fail(f"{a.log}: no 'Scene: ... (N in all)' line")
    F, W, O, N = (int(v) for v in m.groups())
    print(f"log: {F} fluid, {W} wall, {O} obstacle, {N} in all; expected {a.fluid}, {a.wall}, {a.obstacle}")
    if (F, W, O) != (a.fluid, a.wall, a.obstacle):
        fail(f"scene counts ({F}, {W}, {O}) are not the lattice's ({a.fluid}, {a.wall}, {a.obstacle})")
    if N != F + W + O:
        fail(f"'{N} in all' is not {F} + {W} + {O}")
    m = re.search(r"Domain: (\d+) particles at the end, (\d+) removed", log)
    if not m or int(m.group(1)) != N or int(m.group(2)) != 0:
        fail(f"{a.log}: end-of-run line missing or not '{N} particles at the end, 0 removed'")

    # expected output times
    I, T = a.interval, a.max_time
    times = [k * I for k in range(int(math.floor(T / I + 1e-9)) + 1)]
    if times[-1] < T * (1 - 1e-12):
        times.append(T)
    files = sorted(f for f in os.listdir(a.dir) if re.fullmatch(r"particles_\d{5}\.h5", f))
    want = [f"particles_{k:05d}.h5" for k in range(len(times))]
    print(f"{len(files)} particle files; expected {len(want)} at t = {', '.join(f'{t:g}' for t in times)} s")
    if files != want:
        fail(f"{a.dir} holds {files}, expected {want}")

    mass = a.rho0 * a.dp ** 3
    kind_of = x_fixed = None
    attr_times = []
    for k, name in enumerate(files):
        path = os.path.join(a.dir, name)
        with h5py.File(path, "r") as f:
            for ds, dt in DTYPES.items():
                if ds not in f:
                    fail(f"{path}: dataset /{ds} missing")
                shape = (N, 3) if ds in VECTORS else (N,)
                if f[ds].shape != shape or f[ds].dtype != np.dtype(dt):
                    fail(f"{path}: /{ds} is {f[ds].shape} {f[ds].dtype}, expected {shape} {np.dtype(dt)}")
            d = {ds: f[ds][...] for ds in DTYPES}
            conn = f["connectivity"][...] if "connectivity" in f else None
            t, step = float(f.attrs["time"]), int(f.attrs["step"])
        attr_times.append(t)
        if conn is None or conn.dtype != np.int32 or not np.array_equal(conn, np.arange(N)):
            fail(f"{path}: /connectivity is not int32 0..{N - 1}")
        order = np.argsort(d["id"])
        if not np.array_equal(d["id"][order], np.arange(N)):
            fail(f"{path}: /id is not 0..{N - 1} each once")
        kinds = d["kind"][order]
        nk = np.bincount(kinds, minlength=2)
        if set(np.unique(kinds).tolist()) - {0, 1} or nk[0] != F or nk[1] != W + O:
            fail(f"{path}: kinds {dict(zip(*np.unique(kinds, return_counts=True)))}, expected {F} of 0 and {W + O} of 1")
        if kind_of is None:
            kind_of, x_fixed = kinds, d["position"][order][kinds == 1]
        elif not np.array_equal(kinds, kind_of):
            fail(f"{path}: the kinds of {(kinds != kind_of).sum()} ids changed since {files[0]}")
        if np.abs(d["mass"] / mass - 1).max() > 1e-12:
            fail(f"{path}: /mass in [{d['mass'].min()!r}, {d['mass'].max()!r}], expected rho0 dp^3 = {mass!r}")
        if not np.array_equal(d["position"][order][kinds == 1], x_fixed) or np.any(d["velocity"][d["kind"] == 1] != 0):
            fail(f"{path}: fixed particles moved or have a velocity")
        if k == 0:
            check_normals(path, d, a.dp)
        for ds in ("position", "velocity", "density", "pressure"):
            if not np.all(np.isfinite(d[ds])):
                fail(f"{path}: /{ds} is not finite")
        if d["density"].min() <= 0:
            fail(f"{path}: non-positive density")
        r = d["rank"]
        if r.min() < 0 or r.max() >= a.nranks or np.any(np.diff(r) < 0) or np.unique(r).size != a.nranks:
            fail(f"{path}: /rank {np.bincount(r[r >= 0]).tolist()} is not {a.nranks} rank blocks in order")
        if abs(t - times[k]) > 1e-9 * I:
            fail(f"{path}: time attribute {t!r}, expected {times[k]!r} (-out_interval {I:g}, -ts_max_time {T:g})")
        if step != round(t / a.dt):
            fail(f"{path}: step attribute {step}, expected {round(t / a.dt)} (t / dt)")
        print(f"  {name}: t = {t!r} s, step {step}, {N} particles, per rank {np.bincount(r).tolist()}")
    if np.any(np.diff(attr_times) <= 0):
        fail(f"time attributes do not increase: {attr_times}")

    # the XDMF index
    xmf = os.path.join(a.dir, "sphdem.xmf")
    try:
        root = ET.parse(xmf).getroot()
    except (ET.ParseError, OSError) as e:
        fail(f"{xmf} does not parse: {e}")
    if root.tag != "Xdmf" or root.find("Domain") is None:
        fail(f"{xmf}: no Xdmf/Domain")
    coll = root.find("Domain").findall("Grid")
    if len(coll) != 1 or coll[0].get("GridType") != "Collection" or coll[0].get("CollectionType") != "Temporal":
        fail(f"{xmf}: Domain does not hold one temporal Collection grid")
    grids = coll[0].findall("Grid")
    if len(grids) != len(files):
        fail(f"{xmf} lists {len(grids)} grids for {len(files)} files")
    nitems = 0
    for k, g in enumerate(grids):
        tv = g.find("Time")
        if g.get("GridType") != "Uniform" or tv is None or float(tv.get("Value")) != attr_times[k]:
            fail(f"{xmf}: grid {k} is not Uniform with Time {attr_times[k]!r} (has {None if tv is None else tv.get('Value')})")
        top, geo = g.find("Topology"), g.find("Geometry")
        if top is None or top.get("TopologyType") != "Polyvertex" or int(top.get("NumberOfElements")) != N:
            fail(f"{xmf}: grid {k} topology is not Polyvertex of {N} elements")
        conn = top.findall("DataItem")
        if len(conn) != 1 or conn[0].text.strip() != f"{files[k]}:/connectivity":
            fail(f"{xmf}: grid {k} topology does not reference {files[k]}:/connectivity")
        if geo is None or geo.get("GeometryType") != "XYZ":
            fail(f"{xmf}: grid {k} geometry is not XYZ")
        names = {at.get("Name") for at in g.findall("Attribute")}
        if names != set(DTYPES) - {"position"}:
            fail(f"{xmf}: grid {k} attributes {sorted(names)}")
        for item in g.iter("DataItem"):
            fname, _, ds = item.text.strip().partition(":")
            if fname != files[k]:
                fail(f"{xmf}: grid {k} references {fname}, expected {files[k]}")
            path = os.path.join(a.dir, fname)
            with h5py.File(path, "r") as f:
                if ds not in f:
                    fail(f"{xmf}: {item.text.strip()} does not exist")
                shape, dtype = f[ds].shape, f[ds].dtype
            dims = tuple(int(v) for v in item.get("Dimensions").split())
            if dims != shape or (item.get("NumberType"), item.get("Precision")) != XDMF_TYPES[dtype] or item.get("Format") != "HDF":
                fail(f"{xmf}: {item.text.strip()} stated as {dims} {item.get('NumberType')}{item.get('Precision')}, "
                     f"is {shape} {dtype}")
            nitems += 1
    print(f"{xmf}: {len(grids)} grids, {nitems} DataItems, all present with the stated dimensions and types")

    # diagnostics
    with open(os.path.join(a.dir, "diagnostics.csv")) as fp:
        head = fp.readline().strip()
        rows = list(csv.DictReader(fp, fieldnames=head.split(",")))
    if head != HEADER:
        fail(f"diagnostics.csv header {head!r}")
    nsteps = round(T / a.dt)
    steps = list(range(a.monitor, nsteps + 1, a.monitor))
    if nsteps % a.monitor:
        steps.append(nsteps)
    got = [int(r["step"]) for r in rows]
    if got != steps:
        fail(f"diagnostics.csv rows at steps {got}, expected {steps}")
    for r in rows:
        if int(r["nparticles"]) != N or abs(float(r["time"]) - int(r["step"]) * a.dt) > 1e-9 * a.dt * int(r["step"]):
            fail(f"diagnostics.csv row {r}: expected nparticles {N} and time step * dt")
    print(f"diagnostics.csv: {len(rows)} rows at steps {steps[0]}..{steps[-1]}")
    print("check_output.py: OK")


if __name__ == "__main__":
    main()
