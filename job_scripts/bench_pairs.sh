#!/usr/bin/env bash
# The pair sweep against the arithmetic ceiling, side by side on this machine: sphdem_pair_ceiling
# (src/tools/pair_ceiling.c: the WCSPH pair terms over precomputed neighbour lists, one core) and
# T1 setting (b) on 1 rank (examples/bench_t1/t1_paperlike.opts, STEPS steps), whose log gives the
# sweep's pair interactions per second (its "Run:" line; the whole step, all terms). Prints both and
# their ratio, against the symmetric loop (each pair once, as the sweep): the ceiling for the same
# arithmetic. Run on a quiet machine. Usage: bash job_scripts/bench_pairs.sh [extra sphdem options]
set -euo pipefail
cd "$(dirname "$0")/.."
SPHDEM_MPI_LOCAL=${SPHDEM_MPI_LOCAL:-1} # this machine only: shared memory, oversubscription (env.sh)
source job_scripts/env.sh
[ -x build/sphdem ] && [ -x build/sphdem_pair_ceiling ] || bash job_scripts/build.sh
STEPS=${STEPS:-20}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
build/sphdem_pair_ceiling -n 24 -hfac 1.0 -seconds 3 | tee "$tmp/ceiling.log"
mpiexec -n 1 build/sphdem -options_file examples/bench_t1/t1_paperlike.opts -ts_max_steps "$STEPS" \
  -ts_monitor_interval 0 -out_none -log_view "$@" > "$tmp/t1.log" 2>&1 || { cat "$tmp/t1.log"; exit 1; }
grep -E "^Run:" "$tmp/t1.log"
python3 - "$tmp/ceiling.log" "$tmp/t1.log" <<'PY'
import re, sys
c = open(sys.argv[1]).read()
t = open(sys.argv[2]).read()
sym = re.search(r"symmetric \(each pair once\)\s+double ([0-9.e+]+)\s+single ([0-9.e+]+)", c)
run = re.search(r"^Run: .*?([0-9.e+]+) pair interactions/s", t, re.M)
if not sym or not run:
    sys.exit("bench_pairs.sh: no ceiling or no 'Run:' line in the logs")
d, s, p = float(sym.group(1)), float(sym.group(2)), float(run.group(1))
# the sweep's time: its log event, so that the ratio is of the pair loop, not of the whole step
ev = re.search(r"^SphFluidPairs\s+\d+\s+[0-9.]+\s+([0-9.e+-]+)", t, re.M)
loop = re.search(r"^Run: .*?, ([0-9.e+]+) s wall in the loop", t, re.M)
print(f"sweep, whole step: {p:.3e} pair interactions/s = {100 * p / d:.0f} % of the double ceiling "
      f"({d:.3e}), {100 * p / s:.0f} % of the single one ({s:.3e})")
if ev and loop:
    share = float(ev.group(1)) / float(loop.group(1))
    print(f"sweep alone (SphFluidPairs, {100 * share:.0f} % of the loop): {p / share:.3e} pair interactions/s "
          f"= {100 * p / share / d:.0f} % of the double ceiling")
PY
