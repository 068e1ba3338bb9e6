#!/usr/bin/env python3
"""A run that must fail: check_fails.py [--timeout S] [--status N|abort] [--ranks N] --expect=REGEX -- COMMAND [ARG ...]

Runs COMMAND (an mpiexec line), and passes only if
  - it exits within S seconds: mpiexec returns only once every rank has exited, so a rank left
    waiting in a collective is a failure (the whole process group is killed then);
  - its exit status is non-zero, and with --status the one expected: a number (1, sphdem's status for
    an error found while setting up: doc/usage.md, "Exit behaviour"), or `abort` for an error during
    the run, which ends through MPI_Abort with the PETSc error code (55 to 99, never 0, 1, 3 or 4);
  - its standard output or error has a line matching the extended regular expression REGEX (the
    message that names the bad option), and with --ranks N such a line from each of the ranks 0 to
    N-1 ("[rank] sphdem ERROR: ..."): every rank raised the error, none was left behind.
Prints the exit status and the line that matched, or the end of the output when the check fails."""
import argparse
import os
import re
import signal
import subprocess
import sys
import time


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--timeout", type=float, default=50.0)
    ap.add_argument("--status", default=None, help="expected exit status: a number, or abort (55-99)")
    ap.add_argument("--ranks", type=int, default=0, help="every rank 0..N-1 must print a matching line")
    ap.add_argument("--expect", required=True, dest="regex", help="use --expect=REGEX when REGEX starts with -")
    ap.add_argument("command", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    cmd = a.command[1:] if a.command[:1] == ["--"] else a.command
    if not cmd:
        sys.exit("check_fails.py: no command")
    print("command: " + " ".join(cmd))
    t0 = time.monotonic()
    # a process group of its own, so that a hang is ended for every rank, not only for mpiexec
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, process_group=0)
    try:
        raw, _ = p.communicate(timeout=a.timeout)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        raw, _ = p.communicate()
        print((raw or b"").decode(errors="replace")[-3000:])
        print(f"check_fails.py: FAIL: no exit within {a.timeout:g} s (a hang: a rank left waiting)", file=sys.stderr)
        sys.exit(1)
    out = raw.decode(errors="replace")
    rc = p.returncode
    pat = re.compile(a.regex)
    seen = [ln for ln in out.splitlines() if pat.search(ln)]
    wall = time.monotonic() - t0
    print(f"exit status {rc} after {wall:.1f} s")
    if wall > 5:
        # PETSc's traceback handler makes every rank but 0 of an error's communicator sleep 10 s and
        # exit(0) without MPI_Finalize; sphdem's set-up errors are raised on PETSC_COMM_WORLD
        print("note: the failure took more than 5 s: the ranks did not return from the error together")
    if seen:
        print("message seen: " + seen[0].strip())
    why = []
    if rc == 0:
        why.append("it exited with status 0")
    elif a.status == "abort":
        if not 55 <= rc <= 99:
            why.append(f"exit status {rc}, expected an MPI_Abort with a PETSc error code (55 to 99)")
    elif a.status is not None and rc != int(a.status):
        why.append(f"exit status {rc}, expected {a.status}")
    if not seen:
        why.append(f"no line matches /{a.regex}/")
    missing = [r for r in range(a.ranks) if not any(ln.lstrip().startswith(f"[{r}]") for ln in seen)]
    if seen and missing:
        why.append("no matching line from rank(s) " + ", ".join(map(str, missing)) + " (did every rank raise the error?)")
    if why:
        print("---- output (last 3000 characters) ----\n" + out[-3000:])
        print("check_fails.py: FAIL: " + "; ".join(why), file=sys.stderr)
        sys.exit(1)
    print(f"check_fails.py: OK: exit status {rc}" + (f" on {a.ranks} ranks" if a.ranks else "") + f" and a message matching /{a.regex}/")


if __name__ == "__main__":
    main()
