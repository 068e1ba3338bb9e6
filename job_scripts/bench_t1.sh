#!/usr/bin/env bash
# Benchmark T1 (examples/bench_t1/README.md), setting (b) paper-like (Wendland, h = 1.0 sqrt(3) dp,
# symplectic), dp = 0.0085 (about 173,700 particles here), on 1 and 2 ranks, 60 steps each.
# Prints particle-steps/s, pair interactions/s, peak memory per particle, the share of time per phase
# (PETSc log events) and the 1-rank to 2-rank speed-up, against the speed and memory targets of
# job_scripts/bench_report.py; and, from a 3,258-particle run of the same case, the memory that does
# not grow with the particles.
# DualSPHysics side by side (optional): with DSPH=path/to/DualSPHysics5.4CPU_linux64 it also runs
# DualSPHysics 5.4 CPU on its own CaseDambreak (the same case) for the same number of steps on 2
# OpenMP threads, in the same minute, and compares with that instead of the stored figure. GenCase:
# DSPH_GENCASE, else GenCase_linux64 beside DSPH; the case definition: DSPH_CASE (the
# CaseDambreak_Def.xml file), else looked for beside DSPH, one folder up, and in the DualSPHysics
# repository's examples/main/01_DamBreak/. Without DSPH the comparison run is skipped.
# Usage: [DSPH=...] bash job_scripts/bench_t1.sh [extra sphdem options, e.g. -dp 0.011]
set -euo pipefail
cd "$(dirname "$0")/.."
SPHDEM_MPI_LOCAL=${SPHDEM_MPI_LOCAL:-1} # this machine only: shared memory, oversubscription (env.sh)
source job_scripts/env.sh
[ -x build/sphdem ] || bash job_scripts/build.sh
STEPS=${STEPS:-60}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# DualSPHysics: the particle-steps/s of its step loop ("Steps per second" x particles), or nothing
dsph_ps=""
if [ -z "${DSPH:-}" ]; then
  echo "DualSPHysics comparison skipped: set DSPH=path/to/DualSPHysics5.4CPU_linux64 (and DSPH_GENCASE if"
  echo "GenCase_linux64 is not beside it) to time it beside sphdem; comparing with the stored figure instead."
elif [ ! -x "$DSPH" ]; then
  echo "DSPH=$DSPH is not an executable file" >&2
  exit 1
else
  bindir=$(cd "$(dirname "$DSPH")" && pwd)
  gencase=${DSPH_GENCASE:-$bindir/GenCase_linux64}
  casedef=${DSPH_CASE:-}
  if [ -z "$casedef" ]; then
    for c in "$bindir/CaseDambreak_Def.xml" "$bindir/../CaseDambreak_Def.xml" \
             "$bindir/../../examples/main/01_DamBreak/CaseDambreak_Def.xml"; do
      [ -f "$c" ] && { casedef=$c; break; }
    done
  fi
  if [ ! -x "$gencase" ]; then
    echo "DualSPHysics comparison skipped: no GenCase at $gencase (set DSPH_GENCASE=path/to/GenCase_linux64)"
  elif [ -z "$casedef" ] || [ ! -f "$casedef" ]; then
    echo "DualSPHysics comparison skipped: no CaseDambreak_Def.xml found (set DSPH_CASE=path/to/CaseDambreak_Def.xml)"
  else
    "$gencase" "${casedef%.xml}" "$tmp/dsph_case/CaseDambreak" > "$tmp/gencase.log" 2>&1 ||
      { tail -5 "$tmp/gencase.log" >&2; exit 1; }
    dsph_n=$(grep -oP 'Total particles: \K[0-9]+' "$tmp/dsph_case/CaseDambreak.out" || true)
    OMP_NUM_THREADS=2 "$DSPH" "$tmp/dsph_case/CaseDambreak" "$tmp/dsph_out" -cpu -ompthreads:2 -sv:none \
      -nsteps:"$STEPS" -wendland -symplectic > "$tmp/dsph.log" 2>&1 || { tail -5 "$tmp/dsph.log" >&2; exit 1; }
    sps=$(grep -oP 'Steps per second\.*: \K[0-9.]+' "$tmp/dsph.log" | tail -1 || true)
    if [ -z "$dsph_n" ] || [ -z "$sps" ]; then
      echo "no particle count in GenCase's output or no 'Steps per second' in DualSPHysics' log ($tmp kept)" >&2
      trap - EXIT
      exit 1
    fi
    dsph_ps=$(awk -v n="$dsph_n" -v s="$sps" 'BEGIN { printf "%.0f", n * s }')
    echo "DualSPHysics ($DSPH): $dsph_n particles, $STEPS steps, 2 threads: $dsph_ps particle-steps/s"
  fi
fi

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
python3 job_scripts/bench_report.py "$tmp/np1.log" "$tmp/np2.log" --fixed "$tmp/fixed1.log" "$tmp/fixed2.log" \
  --png "${PNG:-doc/figures/bench_t1.png}" ${dsph_ps:+--dsph "$dsph_ps"}
