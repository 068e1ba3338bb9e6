#!/usr/bin/env bash
# Benchmark T1 of shared/bench/README.md, setting (b) paper-like (Wendland, h = 1.0 sqrt(3) dp,
# symplectic), dp = 0.0085 (about 173,700 particles here), on 1 and 2 ranks, 60 steps each.
# Prints particle-steps/s, pair interactions/s, peak memory per particle, the share of time per phase
# (PETSc log events) and the 1-rank to 2-rank speed-up, against the targets of issue 2; and, from a
# 3,258-particle run of the same case, the memory that does not grow with the particles.
# Usage: bash job_scripts/bench_t1.sh [extra sphdem options, e.g. -dp 0.011]
set -euo pipefail
cd "$(dirname "$0")/.."
source job_scripts/env.sh
[ -x build/sphdem ] || bash job_scripts/build.sh
STEPS=${STEPS:-60}
tmp=$(mktemp -d)
for np in 1 2; do
  mpiexec -n $np build/sphdem -options_file examples/bench_t1/t1_paperlike.opts -ts_max_steps "$STEPS" \
    -ts_monitor_interval 0 -out_none -log_view "$@" > "$tmp/np$np.log" 2>&1 || { cat "$tmp/np$np.log"; exit 1; }
done
# The memory a run takes whatever its size (library code and buffers touched after start-up, per
# rank): the same case at dp = 0.04 m (3,258 particles), so that the report can tell it apart.
for np in 1 2; do
  mpiexec -n $np build/sphdem -options_file examples/bench_t1/t1_paperlike.opts -ts_max_steps 20 \
    -ts_monitor_interval 0 -out_none "$@" -dp 0.04 > "$tmp/fixed$np.log" 2>&1 || { cat "$tmp/fixed$np.log"; exit 1; }
done
mkdir -p doc/figures
python3 job_scripts/bench_report.py "$tmp/np1.log" "$tmp/np2.log" --fixed "$tmp/fixed1.log" "$tmp/fixed2.log" --png "${PNG:-doc/figures/bench_t1.png}"
rm -rf "$tmp"
