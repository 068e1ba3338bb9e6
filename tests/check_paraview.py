#!/usr/bin/env python3
"""Open a run's sphdem.xmf with ParaView's readers: check_paraview.py DIR --pvpython PVPYTHON --nranks P

DIR is the -out_dir of a run on P ranks. pvpython runs pv_dump_xdmf.py, which opens DIR/sphdem.xmf
with Xdmf3ReaderS, Xdmf3ReaderT (ParaView's default XDMF readers) and the legacy XDMFReader and
saves what each gives. For each reader, checked against the HDF5 files (h5py):
  * one time step per particles_NNNNN.h5, with the file's time attribute;
  * per step, its grids in order: the file's own particles, and where the run wrote the walls apart
    (the file's walls_file attribute) the walls, from walls.h5 and the file's group /walls;
  * per grid: as many points as it has particles, at its /position, and as many cells, each a
    vertex (or one-point polyvertex) cell on its own particle (cell i holds point i);
  * every dataset of the grid but /position and /connectivity is a point array equal to it;
  * a Threshold of kind to 0 keeps one cell per water particle;
and the files hold P ranks' rows (/rank). Exits 1 with a message on the first failure, 77 (ctest's
skip) when pvpython was not found."""
import argparse
import os
import re
import subprocess
import sys

import h5py
import numpy as np

READERS = ("Xdmf3ReaderS", "Xdmf3ReaderT", "XDMFReader")
VTK_VERTEX, VTK_POLY_VERTEX = 1, 2


def fail(msg):
    print("check_paraview.py: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--pvpython", required=True)
    ap.add_argument("--nranks", type=int, required=True)
    a = ap.parse_args()
    if not a.pvpython or a.pvpython.endswith("NOTFOUND") or not os.access(a.pvpython, os.X_OK):
        print(f"check_paraview.py: SKIP: no pvpython ({a.pvpython!r}); job_scripts/install_deps.sh installs python3-paraview")
        sys.exit(77)

    files = sorted(f for f in os.listdir(a.dir) if re.fullmatch(r"particles_\d{5}\.h5", f))
    if len(files) < 2:
        fail(f"{a.dir} holds {len(files)} particle files; the run should have written several")
    steps = []  # per step: its time and its grids, each a dict of datasets
    for name in files:
        with h5py.File(os.path.join(a.dir, name), "r") as f:
            grids = [{k: f[k][...] for k in f.keys() if isinstance(f[k], h5py.Dataset)}]
            if "walls_file" in f.attrs:
                wf = f.attrs["walls_file"]
                with h5py.File(os.path.join(a.dir, wf.decode() if isinstance(wf, bytes) else str(wf)), "r") as w:
                    grids.append({k: w[k][...] for k in w.keys()} | {k: f["walls"][k][...] for k in f["walls"].keys()})
            steps.append({"time": float(f.attrs["time"]), "grids": grids})
    ranks = np.unique(np.concatenate([g["rank"] for g in steps[0]["grids"]])).size
    if ranks != a.nranks:
        fail(f"{files[0]}: rows of {ranks} ranks, expected {a.nranks}")

    dump = os.path.join(a.dir, "paraview.npz")
    xmf = os.path.join(a.dir, "sphdem.xmf")
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "pv_dump_xdmf.py")
    try:
        run = subprocess.run([a.pvpython, script, xmf, dump, *READERS], capture_output=True, text=True, timeout=240)
    except subprocess.TimeoutExpired:
        fail(f"pvpython {script} did not finish in 240 s")
    if run.returncode != 0 or not os.path.isfile(dump):
        fail(f"pvpython {script} exited {run.returncode}:\n{(run.stdout + run.stderr)[-3000:]}")
    z = np.load(dump)

    for reader in READERS:
        if f"{reader}:error" in z:
            fail(f"{reader} failed on {xmf}:\n{z[f'{reader}:error']}")
        times = z[f"{reader}:times"]
        if len(times) != len(files):
            fail(f"{reader}: {len(times)} time steps for {len(files)} particle files")
        for k, (name, s) in enumerate(zip(files, steps)):
            where = f"{reader}, step {k} ({name})"
            if times[k] != s["time"]:
                fail(f"{where}: time {times[k]!r}, the file's is {s['time']!r}")
            if int(z[f"{reader}:{k}:ngrids"]) != len(s["grids"]):
                fail(f"{where}: {int(z[f'{reader}:{k}:ngrids'])} grids, the files have {len(s['grids'])} (particles{', walls' if len(s['grids']) > 1 else ''})")
            for b, g in enumerate(s["grids"]):
                p, n = f"{reader}:{k}:{b}:", g["id"].shape[0]
                at = f"{where}, grid {('particles', 'walls')[b]}"
                pts, ncells = z[p + "points"], int(z[p + "ncells"])
                if pts.shape != (n, 3) or ncells != n:
                    fail(f"{at}: {pts.shape[0]} points and {ncells} cells, the file has {n} particles")
                types, conn, offs = z[p + "cell_types"], z[p + "cell_connectivity"], z[p + "cell_offsets"]
                if not np.all((types == VTK_VERTEX) | (types == VTK_POLY_VERTEX)):
                    fail(f"{at}: cell types {np.unique(types).tolist()}, expected vertex cells ({VTK_VERTEX} or {VTK_POLY_VERTEX})")
                if not np.array_equal(offs, np.arange(n + 1)) or not np.array_equal(conn, np.arange(n)):
                    fail(f"{at}: the cells are not one per particle in order (cell i on point i)")
                if not np.array_equal(pts, g["position"]):
                    fail(f"{at}: points differ from /position (largest {np.abs(pts - g['position']).max():.3g} m)")
                want = sorted(set(g) - {"position", "connectivity"})
                got = sorted(str(v) for v in z[p + "arrays"])
                if got != want:
                    fail(f"{at}: point arrays {got}, the file's datasets {want}")
                for ds in want:
                    v = z[p + "array:" + ds]
                    if v.shape != g[ds].shape or not np.array_equal(v, g[ds]):
                        fail(f"{at}: point array {ds} {v.shape} {v.dtype} differs from /{ds} {g[ds].shape} {g[ds].dtype}")
            water = sum(int(np.count_nonzero(g["kind"] == 0)) for g in s["grids"])
            if int(z[f"{reader}:{k}:threshold_water_cells"]) != water:
                fail(f"{where}: Threshold kind 0..0 keeps {int(z[f'{reader}:{k}:threshold_water_cells'])} cells, the files have {water} water particles")
        s = steps[-1]
        print(f"{reader}: {len(times)} steps, each " + " and ".join(f"{g['id'].shape[0]} points, {g['id'].shape[0]} vertex cells, {len(g) - 2} point arrays"
                                                                     for g in s["grids"])
              + f" equal to the HDF5 datasets ({s['grids'][0]['position'].dtype} positions), Threshold kind 0: {sum(np.count_nonzero(g['kind'] == 0) for g in s['grids'])} cells")
    print(f"check_paraview.py: OK: {xmf} ({len(files)} files from {a.nranks} rank(s)) in {', '.join(READERS)}")


if __name__ == "__main__":
    main()
