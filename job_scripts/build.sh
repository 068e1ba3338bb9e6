#!/usr/bin/env bash
# Install what is missing, then configure and build sphdem in build/ (Release).
set -euo pipefail
cd "$(dirname "$0")/.."
bash job_scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j 2
