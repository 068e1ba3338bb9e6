#!/usr/bin/env python3
"""A run that must fail: check_fails.py [--timeout S] --expect=REGEX -- COMMAND [ARG ...]

Runs COMMAND (an mpiexec line), and passes only if it exits with a non-zero status within S seconds
(a hang, or a rank left waiting, is a failure) and its standard output or error has a line matching
the extended regular expression REGEX (the message that names the bad option). Prints the exit
status and the line that matched, or the end of the output when the check fails."""
import argparse
import re
import subprocess
import sys
import time


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--timeout", type=float, default=50.0)
    ap.add_argument("--expect", required=True, dest="regex", help="use --expect=REGEX when REGEX starts with -")
    ap.add_argument("command", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    cmd = a.command[1:] if a.command[:1] == ["--"] else a.command
    if not cmd:
        sys.exit("check_fails.py: no command")
    print("command: " + " ".join(cmd))
    t0 = time.monotonic()
    try:
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=a.timeout)
    except subprocess.TimeoutExpired as e:
        out = (e.stdout or b"").decode(errors="replace")
        print(out[-3000:])
        print(f"check_fails.py: FAIL: no exit within {a.timeout:g} s (a hang)", file=sys.stderr)
        sys.exit(1)
    out = r.stdout.decode(errors="replace")
    pat = re.compile(a.regex)
    seen = [ln for ln in out.splitlines() if pat.search(ln)]
    wall = time.monotonic() - t0
    print(f"exit status {r.returncode} after {wall:.1f} s")
    if wall > 5:
        # PETSc's traceback handler makes every rank but 0 of an error's communicator sleep 10 s and
        # exit(0) without MPI_Finalize; sphdem's set-up errors are raised on PETSC_COMM_WORLD
        print("note: the failure took more than 5 s: the ranks did not return from the error together")
    if seen:
        print("message seen: " + seen[0].strip())
    if r.returncode == 0 or not seen:
        print("---- output (last 3000 characters) ----\n" + out[-3000:])
        why = "it exited with status 0" if r.returncode == 0 else ""
        if not seen:
            why += (" and " if why else "") + f"no line matches /{a.regex}/"
        print(f"check_fails.py: FAIL: {why}", file=sys.stderr)
        sys.exit(1)
    print(f"check_fails.py: OK: non-zero exit and a message matching /{a.regex}/")


if __name__ == "__main__":
    main()
