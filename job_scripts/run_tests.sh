#!/usr/bin/env bash
# Quick start 2: install what is missing, build, and run the test suite (ctest, 2 ranks per test).
set -euo pipefail
cd "$(dirname "$0")/.."
bash job_scripts/install_deps.sh
source job_scripts/env.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j 2
cd build
ctest --output-on-failure "$@"
