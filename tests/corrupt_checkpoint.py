#!/usr/bin/env python3
"""corrupt_checkpoint.py IN OUT MODE: copy checkpoint IN to OUT with one defect in the share of the
last rank (the particles are read in even blocks, rank 0 first), so that only that rank can see it:
  body   the last particle's /body index becomes 7 (a scene with fewer bodies)
  short  /body_offset loses its last 5 rows"""
import shutil
import sys

import h5py


def main():
    src, dst, mode = sys.argv[1:4]
    shutil.copyfile(src, dst)
    with h5py.File(dst, "r+") as f:
        if mode == "body":
            f["body"][-1] = 7
        elif mode == "short":
            rows = f["body_offset"][:]
            del f["body_offset"]
            f["body_offset"] = rows[:-5]
        else:
            sys.exit(f"corrupt_checkpoint.py: unknown mode {mode}")
    print(f"{dst}: {mode}")


if __name__ == "__main__":
    main()
