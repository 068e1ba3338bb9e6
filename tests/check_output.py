#!/usr/bin/env python3
"""Read back a whole run's output: check_output.py DIR LOG --nranks P --dt DT --interval I --max-time T
                                 --fluid F --wall W --obstacle O --dp DP [--rho0 R] [--monitor K]
                                 [--options-file OPTS] [--double] [--compress L [--compare DIR2]]

DIR is the -out_dir of a fixed-step run (-ts_dt DT) of P ranks, LOG its standard output. Checks:
  * the log's "Scene: ... F fluid, W wall, O obstacle and B body particles (N in all)" against the counts
    given (counted by hand from the scene's lattice), N = F + W + O, and its end-of-run particle count;
  * the files particles_00000.h5 ... are consecutive, one per output time: 0, I, 2 I, ... up to T,
    and T itself (the forced final write) when T is not a multiple of I;
  * the walls (the W + O fixed particles) written once, apart: walls.h5 holds their position,
    connectivity and constant fields (velocity, mass, kind, id, normal, surface_distance), W + O
    rows in id order, older than every particle file; each particle file holds the F others and,
    in its group /walls, the walls' density, pressure and rank in walls.h5's order;
  * each file, walls joined (examples/common/sphio.py): the datasets with their shapes and dtypes
    (reals float32, float64 with --double; with --compress every dataset deflated at L with
    shuffle), N particles, ids 0..N-1 each once, F of kind 0 and W + O of kind 1, each id's kind
    the same in every file, every mass rho0 dp^3, fixed particles at rest where they started,
    finite fields, /rank within [0, P), in rank blocks (HDF5 rows are written in rank order), every
    rank present; the root attributes time (the output time to 1e-9 I) and step (time / DT),
    increasing;
  * every dataset of every file has its "units" attribute (SI, "1" if dimensionless), and every
    file (particle files, walls.h5) the run's attributes: sphdem_version, dp = DP, h = 1.2 sqrt(3)
    DP, rho0 = R, c0, the kernel and the scheme as the log prints them, boundary_walls as the log's rule,
    boundary_bodies "none", and options holding every option of OPTS with its value and -out_dir DIR;
  * sphdem.xmf parses, is one temporal collection with one spatial collection per file, in order,
    with the file's time, of two grids: the particles (F, from the file) and the walls (W + O, from
    walls.h5 and the file's /walls), each a Polyvertex topology on its /connectivity (int32:
    one vertex cell per particle) and XYZ geometry, and every "file.h5:/dataset" it references
    exists, with the stated Dimensions and a NumberType/Precision matching the dtype;
  * diagnostics.csv: its header, one row every K steps, nparticles N, time = step DT;
  * with --compare DIR2 (the same run uncompressed): every file's data equal to DIR2's, and DIR's
    HDF5 files smaller in all.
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

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples", "common"))
import sphio  # noqa: E402

REAL = np.float32  # main() sets np.float64 for --double
DTYPES = {"position": REAL, "velocity": REAL, "density": REAL, "pressure": REAL,
          "mass": REAL, "kind": np.int32, "id": np.int64, "rank": np.int32,
          "normal": REAL, "surface_distance": REAL}
VECTORS = ("position", "velocity", "normal")
# the files' rounding: of a unit normal, and of a length in the tiny tank (|x| < 0.06 m) [m]
TOL = {"normal": 1e-6, "length": 1e-8, "rel": 1e-7}  # float32; main() sets float64's for --double
UNITS = {"position": "m", "velocity": "m/s", "density": "kg/m^3", "pressure": "Pa", "mass": "kg", "kind": "1",
         "id": "1", "rank": "1", "normal": "1", "surface_distance": "m", "connectivity": "1"}
CONSTANT = ("velocity", "mass", "kind", "id", "normal", "surface_distance")  # of a wall: in walls.h5
XDMF_TYPES = {np.dtype(np.float32): ("Float", "4"), np.dtype(np.float64): ("Float", "8"),
              np.dtype(np.int32): ("Int", "4"), np.dtype(np.int64): ("Int", "8")}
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
    x, kind, n, s = (d[k].astype(np.float64) if d[k].dtype.kind == "f" else d[k] for k in ("position", "kind", "normal", "surface_distance"))
    fl, fx = kind == 0, kind == 1
    tn, tx = TOL["normal"], TOL["length"]
    if np.any(n[fl] != 0) or np.any(s[fl] != 0):
        fail(f"{path}: water particles with a normal or a surface distance")
    if np.abs(np.linalg.norm(n[fx], axis=1) - 1).max() > tn or s[fx].min() < 0.5 * dp - tx:
        fail(f"{path}: wall normals not unit ({np.abs(np.linalg.norm(n[fx], axis=1) - 1).max():.2e}) or a wall particle nearer than dp/2 to its surface ({s[fx].min():.4g} m)")
    eps = tx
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
    if np.abs(np.abs(n[otop]) - r3).max() > tn or np.abs(s[otop] - 0.5 * dp * np.sqrt(3)).max() > tx:
        fail(f"{path}: obstacle top corners: normals {np.round(n[otop], 6).tolist()}, distances {s[otop].tolist()}, expected 1/sqrt(3) each way at sqrt(3) dp/2")
    for name, sel, want, dist in (("floor top layer", top, (0, 0, 1), 0.5 * dp), ("floor-wall edge", edge, (r2, 0, r2), 0.5 * dp * np.sqrt(2))):
        if not sel.any() or np.abs(n[sel] - want).max() > tn or np.abs(s[sel] - dist).max() > tx:
            fail(f"{path}: {name} ({sel.sum()} particles): normals {np.unique(np.round(n[sel], 6), axis=0).tolist()}, distances {np.unique(np.round(s[sel], 9)).tolist()}, expected {want} at {dist:g} m")
    print(f"normals: water none; {fx.sum()} wall and obstacle particles unit, at >= dp/2; floor top {top.sum()} up, edge {edge.sum()} on the bisector, obstacle {obst.sum()} outward, its top {otop.sum()} through the corners")


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def check_meta(path, f, compress):
    """The "units" of every dataset of f (its /walls group's too) and its compression."""
    n = 0
    for name, ds in [(k, f[k]) for k in f if isinstance(f[k], h5py.Dataset)] + \
            ([("walls/" + k, f["walls"][k]) for k in f["walls"]] if "walls" in f else []):
        base = name.split("/")[-1]
        if "units" not in ds.attrs or text(ds.attrs["units"]) != UNITS[base]:
            fail(f"{path}: /{name} has units {text(ds.attrs['units']) if 'units' in ds.attrs else None!r}, expected {UNITS[base]!r}")
        if compress and (ds.compression != "gzip" or ds.compression_opts != compress or not ds.shuffle):
            fail(f"{path}: /{name} is not deflated at level {compress} with shuffle ({ds.compression} {ds.compression_opts}, shuffle {ds.shuffle})")
        if not compress and ds.compression is not None:
            fail(f"{path}: /{name} is compressed ({ds.compression}) without -out_compress")
        n += 1
    return n


def check_run(path, f, want, opts):
    """The run's attributes: want's values, and options holding every option of opts."""
    for k, v in want.items():
        if k not in f.attrs:
            fail(f"{path}: run attribute {k} missing")
        got = text(f.attrs[k]) if isinstance(v, str) else float(f.attrs[k])
        ok = got == v if isinstance(v, str) else abs(got - v) <= 5e-4 * abs(v) if k == "c0" else got == v
        if not ok:
            fail(f"{path}: run attribute {k} = {got!r}, expected {v!r}")
    have = text(f.attrs.get("options", b"")).split()
    for name, value in opts:
        if name not in have or (value is not None and (have.index(name) + 1 >= len(have) or have[have.index(name) + 1] != value)):
            fail(f"{path}: options attribute {' '.join(have)!r} lacks {name} {value or ''}")


def read_opts(path, out_dir):
    """The options of an options file (name, value or None), and -out_dir."""
    opts = [("-out_dir", out_dir)]
    if path:
        with open(path) as fp:
            for line in fp:
                w = line.split("#")[0].split()
                if w:
                    opts.append((w[0], w[1] if len(w) > 1 else None))
    return opts


def main():
    global REAL
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("log")
    for k in ("nranks", "fluid", "wall", "obstacle"):
        ap.add_argument("--" + k, type=int, required=True)
    for k in ("dt", "interval", "max_time", "dp"):
        ap.add_argument("--" + k.replace("_", "-"), dest=k, type=float, required=True)
    ap.add_argument("--rho0", type=float, default=1000.0)
    ap.add_argument("--monitor", type=int, default=4)
    ap.add_argument("--options-file", dest="opts")
    ap.add_argument("--double", action="store_true")
    ap.add_argument("--compress", type=int, default=0)
    ap.add_argument("--compare")
    a = ap.parse_args()
    if a.double:
        REAL = np.float64
        TOL.update(normal=1e-12, length=1e-12, rel=1e-12)
        for k, v in DTYPES.items():
            if v == np.float32:
                DTYPES[k] = np.float64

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
    m = re.search(r"Fluid: WCSPH, (\S+) kernel, .* c0 = (\S+) m/s", log)
    rule = re.search(r"Boundary particle pressure: walls (\S+),", log)
    scheme = re.search(r"^Scheme: (\w+)", log, re.M)
    if not m or not rule or not scheme:
        fail(f"{a.log}: no 'Fluid: WCSPH, <kernel> kernel, ... c0 = ... m/s', 'Boundary particle pressure: walls <rule>,' or 'Scheme: <name>' line")
    run = {"dp": a.dp, "h": 1.2 * math.sqrt(3) * a.dp, "rho0": a.rho0, "c0": float(m.group(2)), "kernel": m.group(1),
           "boundary_walls": rule.group(1), "boundary_bodies": "none", "scheme": scheme.group(1)}
    opts = read_opts(a.opts, a.dir)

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

    # the walls, once: their constant part in id order, written before every particle file
    NW = W + O
    wpath = os.path.join(a.dir, "walls.h5")
    if not os.path.isfile(wpath) or os.path.exists(wpath + ".tmp"):
        fail(f"{wpath} missing, or its .tmp left behind")
    if os.stat(wpath).st_mtime_ns > os.stat(os.path.join(a.dir, files[0])).st_mtime_ns:
        fail(f"{wpath} is newer than {files[0]}: written again after the first output")
    with h5py.File(wpath, "r") as f:
        nmeta = check_meta(wpath, f, a.compress)
        check_run(wpath, f, run, opts)
        got = sorted(f)
        if got != sorted(("position", "connectivity") + CONSTANT):
            fail(f"{wpath}: datasets {got}, expected position, connectivity and the constant fields {CONSTANT}")
        if not np.array_equal(f["id"][...], np.arange(NW)) or not np.array_equal(f["connectivity"][...], np.arange(NW)) \
                or f["connectivity"].dtype != np.int32 or np.any(f["kind"][...] != 1):
            fail(f"{wpath}: not the {NW} fixed particles 0..{NW - 1} in id order, of kind 1, with int32 connectivity 0..{NW - 1}")
    print(f"{wpath}: {NW} walls in id order, {nmeta} datasets with units, written before {files[0]}")

    mass = a.rho0 * a.dp ** 3
    kind_of = x_fixed = None
    attr_times = []
    for k, name in enumerate(files):
        path = os.path.join(a.dir, name)
        with h5py.File(path, "r") as f:
            nmeta += check_meta(path, f, a.compress)
            check_run(path, f, run, opts)
            if text(f.attrs.get("walls_file", b"")) != "walls.h5" or "walls" not in f \
                    or sorted(f["walls"]) != ["density", "pressure", "rank"]:
                fail(f"{path}: walls_file is not walls.h5, or /walls does not hold the walls' density, pressure and rank")
            for ds, dt in list(DTYPES.items()) + [("walls/" + x, DTYPES[x]) for x in ("density", "pressure", "rank")]:
                if ds not in f:
                    fail(f"{path}: dataset /{ds} missing")
                n = NW if ds.startswith("walls/") else F
                shape = (n, 3) if ds in VECTORS else (n,)
                if f[ds].shape != shape or f[ds].dtype != np.dtype(dt):
                    fail(f"{path}: /{ds} is {f[ds].shape} {f[ds].dtype}, expected {shape} {np.dtype(dt)}")
            conn = f["connectivity"][...] if "connectivity" in f else None
            t, step = float(f.attrs["time"]), int(f.attrs["step"])
        if conn is None or conn.dtype != np.int32 or not np.array_equal(conn, np.arange(F)):
            fail(f"{path}: /connectivity is not int32 0..{F - 1}")
        own = sphio.read_step(path, tuple(DTYPES), walls=False)
        if np.any(own["kind"] == 1):
            fail(f"{path}: fixed particles among the file's own rows")
        d = sphio.read_step(path, tuple(DTYPES))
        del d["time"]
        attr_times.append(t)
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
        if np.abs(d["mass"] / mass - 1).max() > TOL["rel"]:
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
        if r.min() < 0 or r.max() >= a.nranks or np.any(np.diff(own["rank"]) < 0) or np.unique(r).size != a.nranks:
            fail(f"{path}: /rank {np.bincount(own['rank'][own['rank'] >= 0]).tolist()} is not {a.nranks} rank blocks in order, "
                 f"or the walls' /walls/rank not within [0, {a.nranks})")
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
    steps = coll[0].findall("Grid")
    if len(steps) != len(files):
        fail(f"{xmf} lists {len(steps)} steps for {len(files)} files")
    nitems = 0
    for k, g in enumerate(steps):
        tv = g.find("Time")
        if g.get("GridType") != "Collection" or g.get("CollectionType") != "Spatial" or tv is None or float(tv.get("Value")) != attr_times[k]:
            fail(f"{xmf}: step {k} is not a spatial collection with Time {attr_times[k]!r} (has {None if tv is None else tv.get('Value')})")
        grids = g.findall("Grid")
        if [x.get("Name") for x in grids] != ["particles", "walls"] or any(x.get("GridType") != "Uniform" for x in grids):
            fail(f"{xmf}: step {k} holds grids {[(x.get('Name'), x.get('GridType')) for x in grids]}, expected Uniform particles and walls")
        for grid, n, geo_file in ((grids[0], F, files[k]), (grids[1], NW, "walls.h5")):
            where = f"step {k}, grid {grid.get('Name')}"
            top, geo = grid.find("Topology"), grid.find("Geometry")
            if top is None or top.get("TopologyType") != "Polyvertex" or int(top.get("NumberOfElements")) != n:
                fail(f"{xmf}: {where}: topology is not Polyvertex of {n} elements")
            conn = top.findall("DataItem")
            if len(conn) != 1 or conn[0].text.strip() != f"{geo_file}:/connectivity":
                fail(f"{xmf}: {where}: topology does not reference {geo_file}:/connectivity")
            if geo is None or geo.get("GeometryType") != "XYZ" or geo.find("DataItem").text.strip() != f"{geo_file}:/position":
                fail(f"{xmf}: {where}: geometry is not XYZ from {geo_file}:/position")
            names = {at.get("Name") for at in grid.findall("Attribute")}
            if names != set(DTYPES) - {"position"}:
                fail(f"{xmf}: {where}: attributes {sorted(names)}")
            for at in grid.findall("Attribute"):
                nm = at.get("Name")
                ref = at.find("DataItem").text.strip()
                want_ref = f"{files[k]}:/{nm}" if geo_file != "walls.h5" else f"walls.h5:/{nm}" if nm in CONSTANT else f"{files[k]}:/walls/{nm}"
                if ref != want_ref:
                    fail(f"{xmf}: {where}: attribute {nm} references {ref}, expected {want_ref}")
            for item in grid.iter("DataItem"):
                fname, _, ds = item.text.strip().partition(":")
                with h5py.File(os.path.join(a.dir, fname), "r") as f:
                    if ds not in f:
                        fail(f"{xmf}: {item.text.strip()} does not exist")
                    shape, dtype = f[ds].shape, f[ds].dtype
                dims = tuple(int(v) for v in item.get("Dimensions").split())
                if dims != shape or (item.get("NumberType"), item.get("Precision")) != XDMF_TYPES[dtype] or item.get("Format") != "HDF":
                    fail(f"{xmf}: {item.text.strip()} stated as {dims} {item.get('NumberType')}{item.get('Precision')}, "
                         f"is {shape} {dtype}")
                nitems += 1
    print(f"{xmf}: {len(steps)} steps of two grids (particles, walls), {nitems} DataItems, all present with the stated dimensions and types "
          f"(reals {np.dtype(REAL)}: Precision {XDMF_TYPES[np.dtype(REAL)][1]}); {nmeta} datasets with units, run attributes in every file")

    if a.compare:
        big = 0
        for name in files + ["walls.h5"]:
            with h5py.File(os.path.join(a.dir, name), "r") as f, h5py.File(os.path.join(a.compare, name), "r") as g:
                def datasets(h, p=""):
                    out = {}
                    for x in h:
                        out.update({p + x: h[x][...]} if isinstance(h[x], h5py.Dataset) else datasets(h[x], p + x + "/"))
                    return out
                A, B = datasets(f), datasets(g)
                if sorted(A) != sorted(B) or any(A[x].dtype != B[x].dtype or not np.array_equal(A[x], B[x]) for x in A):
                    fail(f"{a.dir}/{name}: data differ from {a.compare}/{name}")
        size = sum(os.path.getsize(os.path.join(a.dir, x)) for x in files + ["walls.h5"])
        big = sum(os.path.getsize(os.path.join(a.compare, x)) for x in files + ["walls.h5"])
        print(f"compared with {a.compare}: every dataset equal; HDF5 files {size} bytes against {big} ({size / big:.2f})")
        if size >= big:
            fail(f"the HDF5 files of {a.dir} ({size} bytes) are not smaller than those of {a.compare} ({big} bytes)")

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
