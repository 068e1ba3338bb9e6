#!/usr/bin/env python3
"""Compare runs of one scene on different rank counts: check_ranks.py [--rtol R] REF_DIR DIR [DIR ...]

Every DIR is the -out_dir of a run of the same scene with the same fixed time step. The last output
of each (the last grid of its sphdem.xmf) is matched to REF_DIR's particle by particle through /id,
and must have the same time, step, ids and kinds, and position, velocity, density and pressure equal
to within R times the field's scale (the largest |value| of that field in REF_DIR's last output),
which is round-off for a decomposition that does not change the arithmetic beyond summation order.
The particles are all of them, the walls that the run wrote apart (walls.h5) included. Below
1e-6 the files must hold float64 reals (runs with -out_precision double): float32's rounding
alone is 6e-8 of a value. The final diagnostics.csv rows must agree to the same relative
tolerance. A multi-rank run must have fluid particles on at least two ranks (read from /rank), or
the comparison would not test the halo between them. Prints the largest differences; exits 1 on
the first failure."""
import argparse
import csv
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples", "common"))
import sphio  # noqa: E402

FIELDS = ("position", "velocity", "density", "pressure")


def fail(msg):
    print("check_ranks.py: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def last_output(d):
    """File name of the last step of d/sphdem.xmf (the XDMF index is the run's own list): the file
    of its (first) grid's topology."""
    xmf = os.path.join(d, "sphdem.xmf")
    if not os.path.isfile(xmf):
        fail(f"{xmf} does not exist: did the run on this rank count fail?")
    try:
        root = ET.parse(xmf).getroot()
    except ET.ParseError as e:
        fail(f"{xmf} does not parse: {e}")
    steps = root.findall("./Domain/Grid/Grid")
    items = [it.text.strip() for it in steps[-1].iter("DataItem")] if steps else []
    if not items:
        fail(f"{xmf} lists no particle file")
    return os.path.join(d, items[0].split(":")[0])


def load(d, rtol):
    path = last_output(d)
    s = sphio.read_step(path, FIELDS + ("kind", "rank", "mass", "id"))
    for k in FIELDS + ("mass",):
        if rtol < 1e-6 and s[k].dtype != np.float64:
            fail(f"{path}: /{k} is {s[k].dtype}: a comparison to {rtol:g} needs float64 files (-out_precision double)")
    order = np.argsort(s["id"], kind="stable")
    out = {k: s[k][order] for k in FIELDS + ("kind", "rank", "mass", "id")}
    out["time"] = s["time"]
    with h5py.File(path, "r") as f:
        out["step"] = int(f.attrs["step"])
    out["path"] = path
    with open(os.path.join(d, "diagnostics.csv")) as fp:
        rows = list(csv.DictReader(fp))
    if not rows:
        fail(f"{d}/diagnostics.csv has no rows")
    out["diag"] = rows[-1]
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rtol", type=float, default=1e-9)
    ap.add_argument("ref")
    ap.add_argument("dirs", nargs="+")
    a = ap.parse_args()
    ref = load(a.ref, a.rtol)
    n = ref["id"].size
    scale = {k: float(np.abs(ref[k]).max()) for k in FIELDS}
    nranks_ref = np.unique(ref["rank"]).size
    print(f"reference {ref['path']}: {n} particles ({int((ref['kind'] == 0).sum())} fluid), "
          f"t = {ref['time']:.6g} s, step {ref['step']}, on {nranks_ref} rank(s)")
    print(f"tolerance: |difference| <= {a.rtol:g} x field scale; scales: "
          + ", ".join(f"{k} {scale[k]:.4g}" for k in FIELDS))
    if len(np.unique(ref["id"])) != n:
        fail(f"{ref['path']}: repeated ids")
    worst = 0.0
    failures = []
    for d in a.dirs:
        run = load(d, a.rtol)
        print(f"{run['path']}:")
        if run["id"].size != n or not np.array_equal(run["id"], ref["id"]):
            missing = np.setdiff1d(ref["id"], run["id"]).size
            extra = np.setdiff1d(run["id"], ref["id"]).size
            fail(f"{d}: {run['id'].size} particles, ids differ from the reference "
                 f"({missing} missing, {extra} not in the reference)")
        if run["step"] != ref["step"] or abs(run["time"] - ref["time"]) > 1e-12 * max(1.0, ref["time"]):
            fail(f"{d}: last output at step {run['step']}, t = {run['time']!r}; "
                 f"reference step {ref['step']}, t = {ref['time']!r}")
        if not np.array_equal(run["kind"], ref["kind"]):
            fail(f"{d}: /kind differs for {(run['kind'] != ref['kind']).sum()} particles")
        if not np.array_equal(run["mass"], ref["mass"]):
            fail(f"{d}: /mass differs")
        fluid_ranks = np.unique(run["rank"][run["kind"] == 0])
        print(f"  ranks: {np.bincount(run['rank']).tolist()} particles per rank, "
              f"fluid on ranks {fluid_ranks.tolist()}")
        if np.unique(run["rank"]).size > 1 and fluid_ranks.size < 2:
            fail(f"{d}: all the fluid is on one rank, the comparison would not test the halo")
        bad = []
        for k in FIELDS:
            diff = np.abs(run[k] - ref[k])
            if diff.ndim > 1:
                diff = diff.max(axis=1)
            i = int(np.argmax(diff))
            rel = float(diff[i]) / scale[k] if scale[k] > 0 else float(diff[i])
            worst = max(worst, rel)
            nover = int((diff > a.rtol * scale[k]).sum())
            print(f"  {k:9s} max |diff| {diff[i]:.3e} ({rel:.2e} of scale) at id {run['id'][i]} "
                  f"(kind {run['kind'][i]}, rank {run['rank'][i]}, x = {np.round(ref['position'][i], 4).tolist()}); "
                  f"{nover} particle(s) over the tolerance")
            if nover:
                bad.append(f"{k} ({rel:.2e} of scale, {nover} particles)")
        if run["diag"]["step"] != ref["diag"]["step"]:
            bad.append(f"last diagnostics row at step {run['diag']['step']}, reference {ref['diag']['step']}")
        for k in ("ekin", "epot", "vmax", "rhomin", "rhomax"):
            r, x = float(ref["diag"][k]), float(run["diag"][k])
            if abs(r - x) > a.rtol * max(abs(r), 1e-300) + 1e-300:
                bad.append(f"diagnostics {k} {x!r} against {r!r}")
        print(f"  diagnostics at step {run['diag']['step']}: ekin {float(run['diag']['ekin']):.10e} "
              f"(reference {float(ref['diag']['ekin']):.10e})")
        if bad:
            failures.append(f"{d} differs from {a.ref} beyond {a.rtol:g} x scale in: " + "; ".join(bad))
    if failures:
        fail(f"largest difference {worst:.2e} of the field's scale (tolerance {a.rtol:g}):\n  " + "\n  ".join(failures))
    print(f"check_ranks.py: OK: largest difference {worst:.2e} of the field's scale (tolerance {a.rtol:g})")


if __name__ == "__main__":
    main()
