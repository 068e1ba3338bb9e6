"""Readers for sphdem output (HDF5 particle files, walls.h5, diagnostics.csv), shared by the plotting
scripts and the tests' checkers."""
import glob
import os
from pathlib import Path

import h5py
import numpy as np

KIND_FLUID, KIND_FIXED, KIND_MOVING = 0, 1, 2


# <repository>/data, found from this file's place (examples/common/sphio.py)
REPO_DATA = Path(__file__).resolve().parents[2] / "data"


def data_dir():
    """The reference data: $SPHDEM_DATA, else the repository's data/ folder."""
    env = os.environ.get("SPHDEM_DATA")
    if env:
        return env
    return str(REPO_DATA)


def particle_files(out_dir):
    files = sorted(glob.glob(os.path.join(out_dir, "particles_*.h5")))
    if not files:
        raise SystemExit(f"no particles_*.h5 files in {out_dir}")
    return files


def attr_str(v):
    """A string attribute as h5py gives it (bytes for sphdem's fixed-length strings) as str."""
    return v.decode() if isinstance(v, bytes) else str(v)


def read_step(path, fields=("position", "velocity", "density", "pressure", "kind", "id"), walls=True):
    """One output time of particle file path: each dataset of fields that the run wrote, one row per
    particle, as stored (float32 reals unless the run had -out_precision double), and "time" [s].
    With walls (the default), the fixed boundary particles that the run wrote apart follow the
    file's own rows: what of them does not change from walls.h5, the rest from the file's /walls
    group. walls=False gives the file's own rows only (without the walls, if written apart)."""
    with h5py.File(path, "r") as f:
        d = {k: f[k][...] for k in fields if k in f and isinstance(f[k], h5py.Dataset)}
        d["time"] = float(f.attrs["time"])
        if walls and "walls_file" in f.attrs:
            with h5py.File(os.path.join(os.path.dirname(path), attr_str(f.attrs["walls_file"])), "r") as w:
                for k in list(d):
                    if k == "time":
                        continue
                    src = f["walls"] if k in f["walls"] else w
                    d[k] = np.concatenate([d[k], src[k][...]])
    return d


def read_csv(path):
    return np.genfromtxt(path, delimiter=",", names=True)
