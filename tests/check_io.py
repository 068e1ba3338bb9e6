#!/usr/bin/env python3
"""Independent reader for the output of tests/test_io.c:
check_io.py DIR NRANKS [--empty] [--walls] [--double] [--compress LEVEL]

Checks the two particle files (counts, shapes, dtypes: float32 reals, float64 with --double;
values as the known function of the global id, to the precision's rounding; the time/step
attributes, the owner ranks, /connectivity 0..n-1), the "units" attribute of every dataset, the
run's attributes (test_io.c's constants, the options with this run's -out_dir), with --compress
every dataset deflated at LEVEL with shuffle (none without), the XDMF index (parses, two temporal
steps with the right times, Polyvertex topologies on /connectivity, every file.h5:/path it names
exists with the stated Dimensions, number type and precision) and diagnostics.csv (header and two
rows). Kinds are id mod 3, whose fixed particles (kind 1) are no range of ids and stay in the
particle files; with --walls the middle third of the ids is fixed and written apart: walls.h5 holds
their position and constant fields in id order, each particle file its other particles and the
walls' density, pressure and rank in its group /walls, and each XDMF step is a spatial collection
of the particles' grid and the walls' grid. Exits 1 with a message on the first failure."""
import argparse
import csv
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np

HEADER = "time,dt,step,ekin,epot,vmax,rhomin,rhomax,nparticles"
TIMES = [0.0, 0.5]
STEPS = [0, 10]
# test_io.c's fluid: the run's attributes (no boundary is given to the writer: no boundary_*)
RUN = {"dp": 0.002, "h": 0.0025, "rho0": 1000.0, "c0": 26.5, "kernel": "cubic"}
VECTORS = ("position", "velocity")
REALS = ("position", "velocity", "density", "pressure", "mass")
INTS = {"kind": np.int32, "id": np.int64, "rank": np.int32, "connectivity": np.int32}
UNITS = {"position": "m", "velocity": "m/s", "density": "kg/m^3", "pressure": "Pa", "mass": "kg",
         "kind": "1", "id": "1", "rank": "1", "connectivity": "1"}
CONSTANT = ("velocity", "mass", "kind", "id")  # of a wall: in walls.h5; the others in /walls


def fail(msg):
    print("check_io.py: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def open_h5(path):
    try:
        return h5py.File(path, "r")
    except OSError as e:
        fail(f"{path} is not a readable HDF5 file: {e}")


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def local_count(r, size, empty):
    """Same layout as LocalCount() in test_io.c."""
    if empty:
        return 0
    return 0 if (size >= 3 and r == 1) else 10 * r + 3


def kinds(ids, n, walls):
    """Same as Kind() in test_io.c."""
    if not walls:
        return (ids % 3).astype(np.int32)
    return np.where(3 * ids < n, 0, np.where(3 * ids < 2 * n, 1, 2)).astype(np.int32)


def expected(ids, n, walls):
    d = ids.astype(np.float64)
    return {
        "position": np.stack([1e-3 * d, 2e-3 * d, 3e-3 * d], axis=1),
        "velocity": np.stack([d + 0.5, -d, 0.25 * d], axis=1),
        "density": 1000 + d,
        "pressure": 1e5 * (((1000 + d) / 1000) ** 7 - 1),  # test_io's equation of state of the density
        "mass": 1e-3 * (1 + d),
        "kind": kinds(ids, n, walls),
        "id": ids.astype(np.int64),
    }


def check_values(path, name, got, want, a):
    """got equals want as the writer rounds it: exact integers; reals to float64 round-off, or
    float32's (half an ulp: 2^-24 of the value, plus the pressure's own round-off)."""
    base = name.split("/")[-1]
    if got.shape != want.shape:
        fail(f"{path}: /{name} has shape {got.shape}, expected {want.shape}")
    if base in REALS:
        dt = np.float64 if a.double else np.float32
        if got.dtype != np.dtype(dt):
            fail(f"{path}: /{name} is {got.dtype}, expected {np.dtype(dt)} ({'-out_precision double' if a.double else 'single precision, the default'})")
        rtol = 1e-14 if a.double else 2.0 ** -24 * (1 + 1e-6)
        atol = 1e-8 if base == "pressure" else 0  # (rho/rho0)^7 to a few 1e-16, times B = 1e5 Pa
        ok = np.abs(got.astype(np.float64) - want) <= rtol * np.abs(want) + atol
        if not np.all(ok):
            bad = tuple(int(i) for i in np.argwhere(~ok)[0])
            fail(f"{path}: /{name} wrong at {bad}: {got[bad]!r} vs {want[bad]!r}")
    else:
        if got.dtype != np.dtype(INTS[base]):
            fail(f"{path}: /{name} is {got.dtype}, expected {np.dtype(INTS[base])}")
        if not np.array_equal(got, want):
            fail(f"{path}: /{name} is {got.tolist()}, expected {want.tolist()}")


def check_dataset_meta(path, f, name, a):
    ds = f[name]
    if "units" not in ds.attrs or text(ds.attrs["units"]) != UNITS[name.split("/")[-1]]:
        fail(f"{path}: /{name} has units {text(ds.attrs['units']) if 'units' in ds.attrs else None!r}, expected {UNITS[name.split('/')[-1]]!r}")
    if a.compress and ds.shape[0] > 0:
        if ds.compression != "gzip" or ds.compression_opts != a.compress or not ds.shuffle:
            fail(f"{path}: /{name} has compression {ds.compression} {ds.compression_opts}, shuffle {ds.shuffle}; expected gzip {a.compress} with shuffle")
    elif ds.compression is not None:
        fail(f"{path}: /{name} is compressed ({ds.compression}) without -out_compress")


def check_run_attrs(path, f, d):
    for k, v in RUN.items():
        if k not in f.attrs:
            fail(f"{path}: run attribute {k} missing")
        got = text(f.attrs[k]) if isinstance(v, str) else float(f.attrs[k])
        if got != v:
            fail(f"{path}: run attribute {k} = {got!r}, expected {v!r}")
    for k in ("sphdem_version", "options"):
        if k not in f.attrs or not text(f.attrs[k]):
            fail(f"{path}: run attribute {k} missing or empty")
    opts = text(f.attrs["options"]).split()
    if "-out_dir" not in opts or opts[opts.index("-out_dir") + 1] != d:
        fail(f"{path}: options attribute {text(f.attrs['options'])!r} does not hold this run's -out_dir {d}")
    if "boundary_walls" in f.attrs or "boundary_bodies" in f.attrs:
        fail(f"{path}: boundary rules recorded, but test_io gives the writer no boundary")


def check_particles(d, k, counts, a):
    path = os.path.join(d, f"particles_{k:05d}.h5")
    n = sum(counts)
    if not os.path.isfile(path):
        fail(f"{path} does not exist")
    # the global rows before the walls are taken out: rank r's block at the sum of the counts of ranks < r
    ids = np.arange(n) if k == 0 else np.arange(n)[::-1]
    owner = np.repeat(np.arange(len(counts), dtype=np.int32), counts)
    kind = kinds(ids, n, a.walls)
    own = kind != 1 if a.walls else np.ones(n, bool)
    with open_h5(path) as f:
        for name, val, dt in (("time", TIMES[k], np.float64), ("step", STEPS[k], np.int64)):
            if name not in f.attrs:
                fail(f"{path}: root attribute {name} missing")
            v = np.asarray(f.attrs[name])
            if v.dtype != np.dtype(dt) or v.shape != () or v != val:
                fail(f"{path}: attribute {name} = {v!r} ({v.dtype}), expected {val} ({np.dtype(dt)})")
        check_run_attrs(path, f, d)
        names = set(REALS) | set(INTS)
        datasets = {x for x in f if isinstance(f[x], h5py.Dataset)}
        if datasets != names:
            fail(f"{path}: datasets {sorted(datasets)}, expected {sorted(names)}")
        want = expected(ids[own], n, a.walls)
        want["rank"] = owner[own]
        want["connectivity"] = np.arange(own.sum(), dtype=np.int32)  # the XDMF topology's vertex cells
        for name in sorted(names):
            check_dataset_meta(path, f, name, a)
            check_values(path, name, f[name][...], want[name], a)
        if a.walls:
            if text(f.attrs.get("walls_file", b"")) != "walls.h5" or "walls" not in f:
                fail(f"{path}: no walls_file attribute naming walls.h5, or no group /walls")
            # in walls.h5's order (the ids'), whatever the ranks' order: the owner of each id now
            wid = np.sort(ids[~own])
            rank_of = dict(zip(ids.tolist(), owner.tolist()))
            ww = expected(wid, n, True)
            ww["rank"] = np.array([rank_of[i] for i in wid.tolist()], dtype=np.int32)
            got = set(f["walls"])
            if got != {"density", "pressure", "rank"}:
                fail(f"{path}: /walls holds {sorted(got)}, expected the walls' changing fields density, pressure, rank")
            for name in sorted(got):
                check_dataset_meta(path, f, "walls/" + name, a)
                check_values(path, "walls/" + name, f["walls"][name][...], ww[name], a)
        elif "walls" in f or "walls_file" in f.attrs:
            fail(f"{path}: walls written apart, but the fixed particles' ids are no range")
    return int(own.sum()), int((~own).sum())


def check_walls(d, nw, n, a):
    path = os.path.join(d, "walls.h5")
    if not a.walls:
        if os.path.exists(path):
            fail(f"{path} written, but the fixed particles' ids are no range")
        return
    if os.path.exists(path + ".tmp"):
        fail(f"{path}.tmp left behind")
    wid = np.sort(np.flatnonzero(kinds(np.arange(n), n, True) == 1))
    if wid.size != nw:
        fail(f"{nw} walls in the particle files' /walls, {wid.size} fixed ids")
    with open_h5(path) as f:
        check_run_attrs(path, f, d)
        names = {"position", "connectivity", *CONSTANT}
        if set(f) != names:
            fail(f"{path}: datasets {sorted(f)}, expected {sorted(names)}")
        want = expected(wid, n, True)
        want["connectivity"] = np.arange(nw, dtype=np.int32)
        for name in sorted(names):
            check_dataset_meta(path, f, name, a)
            check_values(path, name, f[name][...], want[name], a)


def check_item(d, xmf, it, grid, fname, dset):
    ref = (it.text or "").strip()
    if ref != f"{fname}:{dset}":
        fail(f"{xmf}: {grid} references '{ref}', expected '{fname}:{dset}'")
    h5 = os.path.join(d, fname)
    with open_h5(h5) as f:
        if dset not in f:
            fail(f"{xmf}: {ref} does not exist")
        dims = tuple(int(x) for x in it.get("Dimensions").split())
        if f[dset].shape != dims:
            fail(f"{xmf}: {ref} has shape {f[dset].shape}, XDMF says {dims}")
        kind = {"Float": "f", "Int": "i"}[it.get("NumberType")]
        if f[dset].dtype.kind != kind or f[dset].dtype.itemsize != int(it.get("Precision")) or it.get("Format") != "HDF":
            fail(f"{xmf}: {ref} is {f[dset].dtype}, XDMF says {it.get('NumberType')} {it.get('Precision')} {it.get('Format')}")


def check_grid(d, xmf, g, label, n, fname, walls_file):
    """One Uniform grid: Polyvertex of n on connectivity, XYZ geometry, the seven fields; for the walls'
    grid (walls_file) position, connectivity and the constant fields from walls.h5, the others from
    the particle file's /walls."""
    if g.get("GridType") != "Uniform":
        fail(f"{xmf}: {label} is not a Uniform grid")
    top, geo = g.find("./Topology"), g.find("./Geometry")
    if top is None or top.get("TopologyType") != "Polyvertex" or int(top.get("NumberOfElements")) != n:
        fail(f"{xmf}: {label} topology is not Polyvertex with {n} elements")
    if geo is None or geo.get("GeometryType") != "XYZ":
        fail(f"{xmf}: {label} geometry is not XYZ")
    src = walls_file or fname
    check_item(d, xmf, top.find("./DataItem"), label, src, "/connectivity")
    check_item(d, xmf, geo.find("./DataItem"), label, src, "/position")
    names = {at.get("Name"): at.get("AttributeType") for at in g.findall("./Attribute")}
    want = {"velocity": "Vector", "density": "Scalar", "pressure": "Scalar", "mass": "Scalar",
            "kind": "Scalar", "rank": "Scalar", "id": "Scalar"}
    if names != want:
        fail(f"{xmf}: {label} attributes {names}, expected {want}")
    for at in g.findall("./Attribute"):
        name = at.get("Name")
        if walls_file:
            check_item(d, xmf, at.find("./DataItem"), label, walls_file if name in CONSTANT else fname,
                       "/" + name if name in CONSTANT else "/walls/" + name)
        else:
            check_item(d, xmf, at.find("./DataItem"), label, fname, "/" + name)
    if len(g.findall(".//DataItem")) != 9:
        fail(f"{xmf}: {label} has {len(g.findall('.//DataItem'))} DataItems, expected 9")


def check_xdmf(d, n, nw, a):
    path = os.path.join(d, "sphdem.xmf")
    if not os.path.isfile(path):
        fail(f"{path} does not exist")
    if os.path.exists(path + ".tmp"):
        fail(f"{path}.tmp left behind")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        fail(f"{path} is not valid XML: {e}")
    if root.tag != "Xdmf" or root.get("Version") != "3.0":
        fail(f"{path}: root element {root.tag} version {root.get('Version')}, expected Xdmf 3.0")
    coll = root.findall("./Domain/Grid")
    if len(coll) != 1 or coll[0].get("GridType") != "Collection" or coll[0].get("CollectionType") != "Temporal":
        fail(f"{path}: expected one temporal collection grid under Domain")
    steps = coll[0].findall("./Grid")
    if len(steps) != 2:
        fail(f"{path}: {len(steps)} steps in the collection, expected 2")
    for k, g in enumerate(steps):
        fname = f"particles_{k:05d}.h5"
        tv = g.find("./Time")
        if tv is None or abs(float(tv.get("Value")) - TIMES[k]) > 1e-15:
            fail(f"{path}: step {k} time {None if tv is None else tv.get('Value')}, expected {TIMES[k]}")
        if a.walls:
            if g.get("GridType") != "Collection" or g.get("CollectionType") != "Spatial":
                fail(f"{path}: step {k} is not a spatial collection (particles and walls)")
            grids = g.findall("./Grid")
            if [x.get("Name") for x in grids] != ["particles", "walls"]:
                fail(f"{path}: step {k} holds grids {[x.get('Name') for x in grids]}, expected particles, walls")
            check_grid(d, path, grids[0], f"step {k} particles", n, fname, None)
            check_grid(d, path, grids[1], f"step {k} walls", nw, fname, "walls.h5")
        else:
            check_grid(d, path, g, f"step {k}", n, fname, None)


def check_csv(d, n):
    path = os.path.join(d, "diagnostics.csv")
    if not os.path.isfile(path):
        fail(f"{path} does not exist")
    with open(path, newline="") as fp:
        lines = fp.read().splitlines()
    if not lines or lines[0] != HEADER:
        fail(f"{path}: header {lines[:1]}, expected '{HEADER}'")
    rows = list(csv.reader(lines[1:]))
    if len(rows) != 2:
        fail(f"{path}: {len(rows)} rows, expected 2")
    for k, row in enumerate(rows):
        if len(row) != 9:
            fail(f"{path}: row {k} has {len(row)} columns")
        vals = [float(x) for x in row]
        if vals[0] != TIMES[k] or int(row[2]) != STEPS[k] or int(row[8]) != n:
            fail(f"{path}: row {k} is {row}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("nranks", type=int)
    ap.add_argument("--empty", action="store_true")
    ap.add_argument("--walls", action="store_true")
    ap.add_argument("--double", action="store_true")
    ap.add_argument("--compress", type=int, default=0)
    a = ap.parse_args()
    d = a.dir
    counts = [local_count(r, a.nranks, a.empty) for r in range(a.nranks)]
    for k in range(2):
        n, nw = check_particles(d, k, counts, a)
    if os.path.exists(os.path.join(d, "particles_00002.h5")):
        fail(f"{d}: unexpected third particle file")
    check_walls(d, nw, sum(counts), a)
    check_xdmf(d, n, nw, a)
    check_csv(d, sum(counts))
    print(f"check_io.py: OK: {d}: {sum(counts)} particles from {a.nranks} ranks (counts {counts}), "
          f"{nw} walls {'apart' if a.walls else 'in the particle files'}, "
          f"{'float64' if a.double else 'float32'} reals, {'deflate ' + str(a.compress) if a.compress else 'uncompressed'}")


if __name__ == "__main__":
    main()
