#!/usr/bin/env bash
# Accuracy against cost: runs sphdem over a ladder of resolutions and numerical
# choices (sphere drop: dt; hydrostatic tank: dp and one option at a time; dam break: dp; rising
# block: dp), times each run, measures its error with the examples' scripts and writes
# OUTROOT/results.csv, doc/reports/accuracy-cost.md and doc/figures/accuracy_cost_<case>.png.
#   quick:   about 10 minutes on 2 cores (a smoke test: coarse and short, no rising block)
#   default: at most 2 hours on 2 cores (points whose estimated cost does not fit are skipped)
# Usage: bash job_scripts/accuracy_cost.sh [quick|default] [OUTROOT] [driver options, e.g. --cases sphere_drop]
#        NP=1 bash job_scripts/accuracy_cost.sh ...  (ranks per run, default 2)
# Driver options: python3 job_scripts/accuracy_cost.py --help
set -euo pipefail
cd "$(dirname "$0")/.."
SPHDEM_MPI_LOCAL=${SPHDEM_MPI_LOCAL:-1} # this machine only: shared memory, oversubscription (env.sh)
source job_scripts/env.sh
[ -x build/sphdem ] || bash job_scripts/build.sh
LADDER=default
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then LADDER=$1; shift; fi
case "$LADDER" in quick|default) ;; *) echo "usage: $0 [quick|default] [OUTROOT] [driver options]" >&2; exit 2 ;; esac
OUTROOT=out/accuracy_cost
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then OUTROOT=$1; shift; fi
exec python3 job_scripts/accuracy_cost.py --ladder "$LADDER" --out "$OUTROOT" --np "${NP:-2}" "$@"
