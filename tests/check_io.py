#!/usr/bin/env python3
"""Independent reader for the output of tests/test_io.c: check_io.py DIR NRANKS [--empty]

Checks the two particle files (counts, shapes, dtypes, values as the known function of the global
id, the time/step attributes, the owner ranks, /connectivity 0..n-1), the XDMF index (parses, two
temporal grids with the right times, a Polyvertex topology on the file's /connectivity, every
file.h5:/path it names exists with the stated Dimensions and number type) and
diagnostics.csv (header and two rows). Exits 1 with a message on the first failure."""
import csv
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np

HEADER = "time,dt,step,ekin,epot,vmax,rhomin,rhomax,nparticles"
TIMES = [0.0, 0.5]
STEPS = [0, 10]


def fail(msg):
    print("check_io.py: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def open_h5(path):
    try:
        return h5py.File(path, "r")
    except OSError as e:
        fail(f"{path} is not a readable HDF5 file: {e}")


def local_count(r, size, empty):
    """Same layout as LocalCount() in test_io.c."""
    if empty:
        return 0
    return 0 if (size >= 3 and r == 1) else 10 * r + 3


def expected(ids, t):
    d = ids.astype(np.float64)
    return {
        "position": np.stack([1e-3 * d, 2e-3 * d, 3e-3 * d], axis=1),
        "velocity": np.stack([d + 0.5, -d, 0.25 * d], axis=1),
        "density": 1000 + d,
        "pressure": 1e5 * (((1000 + d) / 1000) ** 7 - 1),  # test_io's equation of state of the density
        "mass": 1e-3 * (1 + d),
        "kind": (ids % 3).astype(np.int32),
    }


DTYPES = {"position": np.float64, "velocity": np.float64, "density": np.float64,
          "pressure": np.float64, "mass": np.float64, "kind": np.int32, "id": np.int64,
          "rank": np.int32, "connectivity": np.int32}


def check_particles(path, k, counts):
    n = sum(counts)
    t = TIMES[k]
    if not os.path.isfile(path):
        fail(f"{path} does not exist")
    with open_h5(path) as f:
        for name, dt in DTYPES.items():
            if name not in f:
                fail(f"{path}: dataset /{name} missing")
            shape = (n, 3) if name in ("position", "velocity") else (n,)
            if f[name].shape != shape:
                fail(f"{path}: /{name} has shape {f[name].shape}, expected {shape}")
            if f[name].dtype != np.dtype(dt):
                fail(f"{path}: /{name} has dtype {f[name].dtype}, expected {np.dtype(dt)}")
        for name, val, dt in (("time", t, np.float64), ("step", STEPS[k], np.int64)):
            if name not in f.attrs:
                fail(f"{path}: root attribute {name} missing")
            a = np.asarray(f.attrs[name])
            if a.dtype != np.dtype(dt) or a.shape != () or a != val:
                fail(f"{path}: attribute {name} = {a!r} ({a.dtype}), expected {val} ({np.dtype(dt)})")
        ids = f["id"][...]
        if not np.array_equal(np.sort(ids), np.arange(n)):
            fail(f"{path}: /id is not a permutation of 0..{n - 1}")
        order = np.arange(n) if k == 0 else np.arange(n)[::-1]
        if not np.array_equal(ids, order):
            fail(f"{path}: /id not in the order the ranks wrote it (offsets by exclusive prefix sum)")
        for name, val in expected(ids, t).items():
            got = f[name][...]
            # the pressure within the round-off of (rho/rho0)^7 (a few 1e-16 of it, times B = 1e5 Pa)
            atol = 1e-8 if name == "pressure" else 0
            if not np.allclose(got, val, rtol=1e-14, atol=atol):
                bad = tuple(int(i) for i in np.argwhere(~np.isclose(got, val, rtol=1e-14, atol=atol))[0])
                fail(f"{path}: /{name} wrong at {bad}: {got[bad]} vs {val[bad]}")
        # the XDMF topology's vertex cells: point i is cell i, across the ranks' blocks
        if not np.array_equal(f["connectivity"][...], np.arange(n)):
            fail(f"{path}: /connectivity is not 0..{n - 1}")
        rank = f["rank"][...]
        # rank r's block starts at the sum of the counts of ranks < r
        want = np.repeat(np.arange(len(counts), dtype=np.int32), counts)
        if not np.array_equal(rank, want):
            fail(f"{path}: /rank is {rank.tolist()}, expected {want.tolist()}")
        owners = sorted(set(rank.tolist()))
        if owners != [r for r, c in enumerate(counts) if c > 0]:
            fail(f"{path}: ranks present {owners}, expected those with particles")
    return n


def check_xdmf(d, n):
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
    grids = coll[0].findall("./Grid")
    if len(grids) != 2:
        fail(f"{path}: {len(grids)} grids in the collection, expected 2")
    for k, g in enumerate(grids):
        tv = g.find("./Time")
        if tv is None or abs(float(tv.get("Value")) - TIMES[k]) > 1e-15:
            fail(f"{path}: grid {k} time {None if tv is None else tv.get('Value')}, expected {TIMES[k]}")
        top = g.find("./Topology")
        if top is None or top.get("TopologyType") != "Polyvertex" or int(top.get("NumberOfElements")) != n:
            fail(f"{path}: grid {k} topology is not Polyvertex with {n} elements")
        conn = top.findall("./DataItem")
        if len(conn) != 1 or (conn[0].text or "").strip() != f"particles_{k:05d}.h5:/connectivity":
            fail(f"{path}: grid {k} topology does not reference its file's /connectivity")
        geo = g.find("./Geometry")
        if geo is None or geo.get("GeometryType") != "XYZ":
            fail(f"{path}: grid {k} geometry is not XYZ")
        names = {a.get("Name"): a.get("AttributeType") for a in g.findall("./Attribute")}
        want = {"velocity": "Vector", "density": "Scalar", "pressure": "Scalar", "mass": "Scalar",
                "kind": "Scalar", "rank": "Scalar", "id": "Scalar"}
        if names != want:
            fail(f"{path}: grid {k} attributes {names}, expected {want}")
        items = g.findall(".//DataItem")
        if len(items) != 9:
            fail(f"{path}: grid {k} has {len(items)} DataItems, expected 9")
        for it in items:
            ref = (it.text or "").strip()
            fname, sep, dset = ref.partition(":")
            if not sep or os.path.isabs(fname) or not dset.startswith("/"):
                fail(f"{path}: DataItem '{ref}' is not a relative file.h5:/path reference")
            if fname != f"particles_{k:05d}.h5":
                fail(f"{path}: grid {k} references {fname}")
            h5 = os.path.join(d, fname)
            if not os.path.isfile(h5):
                fail(f"{path}: referenced file {h5} does not exist")
            with open_h5(h5) as f:
                if dset not in f:
                    fail(f"{path}: {ref} does not exist")
                dims = tuple(int(x) for x in it.get("Dimensions").split())
                if f[dset].shape != dims:
                    fail(f"{path}: {ref} has shape {f[dset].shape}, XDMF says {dims}")
                kind = {"Float": "f", "Int": "i"}[it.get("NumberType")]
                if f[dset].dtype.kind != kind or f[dset].dtype.itemsize != int(it.get("Precision")):
                    fail(f"{path}: {ref} is {f[dset].dtype}, XDMF says {it.get('NumberType')} {it.get('Precision')}")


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
    args = [a for a in sys.argv[1:] if a != "--empty"]
    empty = "--empty" in sys.argv[1:]
    if len(args) != 2:
        fail("usage: check_io.py DIR NRANKS [--empty]")
    d, size = args[0], int(args[1])
    counts = [local_count(r, size, empty) for r in range(size)]
    for k in range(2):
        n = check_particles(os.path.join(d, f"particles_{k:05d}.h5"), k, counts)
    if os.path.exists(os.path.join(d, "particles_00002.h5")):
        fail(f"{d}: unexpected third particle file")
    check_xdmf(d, n)
    check_csv(d, n)
    print(f"check_io.py: OK: {d}: {n} particles from {size} ranks (counts {counts})")


if __name__ == "__main__":
    main()
