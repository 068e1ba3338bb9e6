#!/usr/bin/env bash
# Quick start 1: install what is missing, build, and run the default scene (3D dam break,
# Martin & Moyce geometry) on 2 ranks. Output: output/dam_break/ (open sphdem.xmf in ParaView).
set -euo pipefail
cd "$(dirname "$0")/.."
bash job_scripts/build.sh
SPHDEM_MPI_LOCAL=${SPHDEM_MPI_LOCAL:-1} # this machine only: shared memory, oversubscription (env.sh)
source job_scripts/env.sh
NP=${NP:-2}
OUT=${OUT:-output/dam_break}
mpiexec -n "$NP" build/sphdem -options_file examples/dam_break/dam_break.opts -out_dir "$OUT" "$@"
echo "Output written to $OUT: particles_NNNNN.h5, sphdem.xmf (ParaView), diagnostics.csv"
