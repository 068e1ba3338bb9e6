#!/usr/bin/env python3
"""sphdem -help: check_help.py -- COMMAND [ARG ...]

Runs COMMAND (sphdem with -help), which must exit with status 0 within 50 s, and finds in its output
the help line of each main option, which must state the option's unit (or, for -sph_kernel, its
choices). Prints each line found."""
import re
import subprocess
import sys

# option -> what its help line must contain
EXPECT = {
    "-dp": r"\[m\]",
    "-tank_size": r"\[m\]",
    "-fluid_boxes": r"\[m\]",
    "-obstacle_boxes": r"\[m\]",
    "-sph_kernel": r"wendland.*cubic",
    "-ts_max_time": r"\[s\]",
    "-ts_dt": r"\[s\]",
    "-out_dir": r"[Dd]irectory",
    "-out_interval": r"\[s\]|\bs\b",
}


def main():
    cmd = sys.argv[2:] if sys.argv[1:2] == ["--"] else sys.argv[1:]
    print("command: " + " ".join(cmd))
    try:
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=50)
    except subprocess.TimeoutExpired:
        sys.exit("check_help.py: FAIL: -help did not exit within 50 s")
    out = r.stdout.decode(errors="replace")
    lines = out.splitlines()
    bad = []
    if r.returncode != 0:
        bad.append(f"exit status {r.returncode}, expected 0")
    for opt, unit in EXPECT.items():
        found = [ln for ln in lines if re.match(r"\s+" + re.escape(opt) + r"\b[ <:]", ln)]
        if not found:
            bad.append(f"{opt} is not listed")
            print(f"  missing  {opt}")
        elif not re.search(unit, found[0]):
            bad.append(f"{opt} is listed without its unit (/{unit}/): {found[0].strip()}")
            print(f"  no unit  {found[0].strip()}")
        else:
            print(f"  ok       {found[0].strip()}")
    if bad:
        tail = "\n".join(lines[-25:])
        print(f"---- last lines of the output ----\n{tail}")
        print("check_help.py: FAIL: " + "; ".join(bad), file=sys.stderr)
        sys.exit(1)
    print("check_help.py: OK")


if __name__ == "__main__":
    main()
