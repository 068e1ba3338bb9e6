#!/usr/bin/env python3
"""Which physics ran: check_log_events.py --on E1,E2 --off E3,E4 -- COMMAND [ARG ...]

Runs COMMAND (an mpiexec line of sphdem with -log_view), which must exit 0, and reads the event
table of PETSc's -log_view: an event that was never called has no line there. Each event of --on
must have a line with a count > 0 (the effect ran), each of --off none (it was never called: what
the scene does not contain costs nothing). Prints one ok/FAIL line per event."""
import argparse
import re
import subprocess
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--on", default="", help="comma-separated log events that must have run")
    ap.add_argument("--off", default="", help="comma-separated log events that must never have run")
    ap.add_argument("--timeout", type=float, default=100.0)
    ap.add_argument("command", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    cmd = a.command[1:] if a.command[:1] == ["--"] else a.command
    if not cmd or "-log_view" not in cmd:
        sys.exit("check_log_events.py: give a sphdem command with -log_view")
    print("command: " + " ".join(cmd))
    try:
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=a.timeout)
    except subprocess.TimeoutExpired:
        sys.exit(f"check_log_events.py: FAIL: no exit within {a.timeout:g} s")
    out = r.stdout.decode(errors="replace")
    if r.returncode != 0:
        print(out[-3000:])
        sys.exit(f"check_log_events.py: FAIL: exit status {r.returncode}")
    # event lines: name, count, ratio, time, ... (PETSc 3.18 -log_view)
    counts = {}
    for ln in out.splitlines():
        m = re.match(r"^(Sph\w+)\s+(\d+)\s+\d", ln)
        if m:
            counts[m.group(1)] = counts.get(m.group(1), 0) + int(m.group(2))
    if not counts:
        print(out[-3000:])
        sys.exit("check_log_events.py: FAIL: no Sph event in the -log_view output")
    bad = []
    for e in filter(None, a.on.split(",")):
        ok = counts.get(e, 0) > 0
        print(f"  {'ok  ' if ok else 'FAIL'} {e} ran: count {counts.get(e, 0)} (must be > 0)")
        bad += [] if ok else [e]
    for e in filter(None, a.off.split(",")):
        ok = e not in counts
        print(f"  {'ok  ' if ok else 'FAIL'} {e} never called: count {counts.get(e, 0)} (must be 0)")
        bad += [] if ok else [e]
    if bad:
        sys.exit("FAILED: " + ", ".join(bad))


if __name__ == "__main__":
    main()
