#!/usr/bin/env python3
"""A run stopped by a signal, then continued: check_signal.py --signal SIG --to WHOM [--out DIR]
       [--exit N] [--restart-steps K] [--timeout S] -- COMMAND [ARG ...]

COMMAND is an mpiexec line running sphdem with a -ts_max_time it cannot reach within the test. The
checker removes DIR (the run's -out_dir; without --out the run must be -out_none), starts COMMAND,
waits until the run is in its time loop (DIR/particles_00001.h5 exists, the output after t = 0; with
-out_none a monitor line "step N"), and sends SIG (TERM, INT, USR1, USR2) to WHOM:
  mpiexec   the mpiexec process (Open MPI forwards USR1 and USR2 to every rank at once; on TERM and
            INT it sends SIGCONT, then after odls_base_sigkill_timeout SIGTERM, then SIGKILL)
  rankR     only rank R (a rank found by its OMPI_COMM_WORLD_RANK, among mpiexec's descendants):
            the other ranks learn of it in the step's reduction, or they would wait forever
  ranks     every rank, as Slurm and PBS signal each task
Then it checks, within S seconds (default 30):
  * the exit status is N (default 3: stopped by a signal, checkpoint written; 4 with -out_none);
  * the output has exactly one "Stopped by SIG<name> (signal n) at t = T s, step P: ..." line (rank
    0's), naming DIR/checkpoint.h5 (or "no checkpoint written" with -out_none), with T > 0, P > 0;
  * with DIR: DIR/checkpoint.h5 exists, no checkpoint.h5.tmp is left, its attributes time and step
    are T and P; the last particle file is the state at step P (the outputs were written out) and
    sphdem.xmf lists it;
  * with --restart-steps K (DIR only): COMMAND -ts_restart DIR/checkpoint.h5 -ts_max_steps P+K
    exits 0, prints "Restart: ... at t = T s, step P" and "Run: K steps", and its last particle file
    is at step P+K.
Exits 1 with a message on the first failure."""
import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time

import h5py

SIGNALS = {"TERM": signal.SIGTERM, "INT": signal.SIGINT, "USR1": signal.SIGUSR1, "USR2": signal.SIGUSR2}


def fail(msg, out=None):
    if out is not None:
        print("---- output (last 4000 characters) ----\n" + out[-4000:])
    print(f"check_signal.py: FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def descendants(root):
    """Pids below root, from /proc (Linux)."""
    kids = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        kids.setdefault(ppid, []).append(int(d))
    out, todo = [], [root]
    while todo:
        for k in kids.get(todo.pop(), []):
            out.append(k)
            todo.append(k)
    return out


def ranks_of(root):
    """{rank: pid} of the MPI ranks below root."""
    found = {}
    for pid in descendants(root):
        try:
            with open(f"/proc/{pid}/environ", "rb") as f:
                env = f.read().split(b"\0")
        except OSError:
            continue
        for e in env:
            if e.startswith(b"OMPI_COMM_WORLD_RANK="):
                found[int(e.split(b"=", 1)[1])] = pid
    return found


class Run:
    """COMMAND in the background, its standard output and error collected as they come."""

    def __init__(self, cmd):
        self.p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True)
        self.chunks = []
        self.t = threading.Thread(target=self._read, daemon=True)
        self.t.start()

    def _read(self):
        for line in iter(self.p.stdout.readline, b""):
            self.chunks.append(line.decode(errors="replace"))

    def text(self):
        return "".join(self.chunks)

    def kill(self):
        try:
            os.killpg(self.p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def last_particle_file(d):
    names = sorted(n for n in os.listdir(d) if re.fullmatch(r"particles_\d{5}\.h5", n))
    if not names:
        fail(f"no particle file in {d}")
    return names[-1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--signal", required=True, choices=sorted(SIGNALS))
    ap.add_argument("--to", required=True, help="mpiexec, rankR or ranks")
    ap.add_argument("--out", help="the run's -out_dir (none: the run is -out_none)")
    ap.add_argument("--exit", type=int, default=3, dest="status")
    ap.add_argument("--restart-steps", type=int, default=0)
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("command", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    cmd = a.command[1:] if a.command[:1] == ["--"] else a.command
    if not cmd:
        sys.exit("check_signal.py: no command")
    if not re.fullmatch(r"mpiexec|ranks|rank\d+", a.to):
        sys.exit(f"check_signal.py: --to {a.to}: give mpiexec, ranks or rankR")
    if a.restart_steps and not a.out:
        sys.exit("check_signal.py: --restart-steps needs --out")
    sig = SIGNALS[a.signal]
    if a.out:
        shutil.rmtree(a.out, ignore_errors=True)
    print("command: " + " ".join(cmd), flush=True)
    t0 = time.monotonic()
    run = Run(cmd)
    try:
        # 1. wait until the time loop runs
        first = os.path.join(a.out, "particles_00001.h5") if a.out else None
        while not (os.path.exists(first) if first else re.search(r"^step +\d+ ", run.text(), re.M)):
            if run.p.poll() is not None:
                fail(f"the run exited (status {run.p.returncode}) before it was signalled", run.text())
            if time.monotonic() - t0 > a.timeout:
                fail(f"the run did not reach its time loop within {a.timeout:g} s", run.text())
            time.sleep(0.05)
        # 2. signal it
        ranks = ranks_of(run.p.pid)
        if a.to == "mpiexec":
            targets = [run.p.pid]
        elif a.to == "ranks":
            targets = sorted(ranks.values())
        else:
            r = int(a.to[4:])
            if r not in ranks:
                fail(f"no rank {r} among the processes of the run (found ranks {sorted(ranks)})", run.text())
            targets = [ranks[r]]
        if not targets:
            fail("no rank found among the processes of the run", run.text())
        print(f"after {time.monotonic() - t0:.1f} s: SIG{a.signal} to {a.to} (pid {', '.join(map(str, targets))}); ranks {ranks}", flush=True)
        for pid in targets:
            os.kill(pid, sig)
        # 3. it stops
        try:
            rc = run.p.wait(timeout=max(1.0, a.timeout - (time.monotonic() - t0)))
        except subprocess.TimeoutExpired:
            fail(f"no exit within {a.timeout:g} s of the start after SIG{a.signal} (a rank left waiting?)", run.text())
        run.t.join(5)
    finally:
        if run.p.poll() is None:
            run.kill()
    out = run.text()
    print(out, end="" if out.endswith("\n") else "\n")
    print(f"---- exit status {rc} after {time.monotonic() - t0:.1f} s")
    if rc != a.status:
        fail(f"exit status {rc}, expected {a.status}")
    ckpt = os.path.join(a.out, "checkpoint.h5") if a.out else None
    where = re.escape(f"checkpoint {ckpt}; continue with -ts_restart {ckpt}") if ckpt else r"no checkpoint written \(-out_none\)"
    pat = re.compile(rf"^Stopped by SIG{a.signal} \(signal {int(sig)}\) at t = (\S+) s, step (\d+): {where}$", re.M)
    lines = pat.findall(out)
    if len(lines) != 1:
        fail(f"{len(lines)} lines match /{pat.pattern}/, expected one (rank 0's)")
    t, step = float(lines[0][0]), int(lines[0][1])
    if not (t > 0 and step > 0):
        fail(f"stopped at t = {t} s, step {step}: expected both > 0")
    print(f"stop line: t = {t:g} s, step {step}")
    if not a.out:
        print("check_signal.py: OK: exit status and stop line (no checkpoint with -out_none)")
        return
    if not os.path.isfile(ckpt):
        fail(f"no checkpoint {ckpt}")
    if os.path.exists(ckpt + ".tmp"):
        fail(f"{ckpt}.tmp is left behind")
    with h5py.File(ckpt, "r") as f:
        ct, cs = float(f.attrs["time"]), int(f.attrs["step"])
    if cs != step or abs(ct - t) > 1e-5 * max(t, 1e-300):
        fail(f"checkpoint at t = {ct} s, step {cs}; the stop line says t = {t} s, step {step}")
    last = last_particle_file(a.out)
    with h5py.File(os.path.join(a.out, last), "r") as f:
        ls = int(f.attrs["step"])
    if ls != step:
        fail(f"the last particle file {last} is at step {ls}, not the stop's step {step}")
    with open(os.path.join(a.out, "sphdem.xmf")) as f:
        if last not in f.read():
            fail(f"sphdem.xmf does not list {last}")
    print(f"checkpoint {ckpt}: t = {ct:g} s, step {cs}; last particle file {last} at step {ls}, in sphdem.xmf")
    if a.restart_steps:
        k = a.restart_steps
        rcmd = cmd + ["-ts_restart", ckpt, "-ts_max_steps", str(step + k)]
        print("restart: " + " ".join(rcmd), flush=True)
        left = max(5.0, a.timeout - (time.monotonic() - t0))
        try:
            r = subprocess.run(rcmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=left)
        except subprocess.TimeoutExpired:
            fail(f"the restart did not exit within {left:.0f} s")
        rout = r.stdout.decode(errors="replace")
        print(rout, end="" if rout.endswith("\n") else "\n")
        print(f"---- restart exit status {r.returncode}")
        if r.returncode != 0:
            fail(f"the restart exited with status {r.returncode}")
        for p in (rf"Restart: {re.escape(ckpt)} at t = {re.escape(lines[0][0])} s, step {step},", rf"Run: {k} steps"):
            if not re.search(p, rout):
                fail(f"the restart's output has no match for /{p}/")
        last = last_particle_file(a.out)
        with h5py.File(os.path.join(a.out, last), "r") as f:
            ls = int(f.attrs["step"])
        if ls != step + k:
            fail(f"after the restart the last particle file {last} is at step {ls}, not {step + k}")
        print(f"restart: {k} steps from step {step}, last particle file {last} at step {ls}")
    print(f"check_signal.py: OK: SIG{a.signal} to {a.to} stopped the run with exit {a.status} and a checkpoint" + (", and the restart ran on" if a.restart_steps else ""))


if __name__ == "__main__":
    main()
