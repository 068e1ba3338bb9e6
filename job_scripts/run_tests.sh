#!/usr/bin/env bash
# Quick start 2: install what is missing, build, and run the test suite (ctest, 2 ranks per test).
set -euo pipefail
cd "$(dirname "$0")/.."
bash job_scripts/build.sh
SPHDEM_MPI_LOCAL=${SPHDEM_MPI_LOCAL:-1} # this machine only: shared memory, oversubscription (env.sh)
source job_scripts/env.sh
cd build
ctest -j 2 --output-on-failure "$@"
