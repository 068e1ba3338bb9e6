#!/usr/bin/env bash
# Fluid validation, not part of ctest: the hydrostatic tank at dp = 5 mm for 1 s of
# simulated time and the 3D dam break at dp = a/20 (dam: the paper's physics; dam_av: the example as
# it is, with artificial viscosity alpha = 0.1), on 2 ranks; writes doc/figures/*.png and prints
# each pass criterion. About 1 hour on 2 cores. Usage: bash job_scripts/validate_fluid.sh [tank|tank_relaxed|dam|dam_av]
set -euo pipefail
cd "$(dirname "$0")/.."
SPHDEM_MPI_LOCAL=${SPHDEM_MPI_LOCAL:-1} # this machine only: shared memory, oversubscription (env.sh)
source job_scripts/env.sh
[ -x build/sphdem ] || bash job_scripts/build.sh
NP=${NP:-2}
OUT=${OUT:-output/validation}
what=${1:-all}
mkdir -p "$OUT" doc/figures
if [ "$what" = all ] || [ "$what" = tank ]; then
  mpiexec -n "$NP" build/sphdem -options_file examples/hydrostatic_tank/hydrostatic_tank.opts \
    -out_dir "$OUT/hydrostatic_dp5" | tee "$OUT/hydrostatic_dp5.log" | grep -E "^(Scene|Run|Memory|step .*0000 )"
  python3 examples/hydrostatic_tank/plot_pressure.py "$OUT/hydrostatic_dp5" --dp 0.005 \
    --png doc/figures/hydrostatic_pressure_dp5.png
fi
if [ "$what" = tank_relaxed ]; then
  # the same tank after the relaxed start (-ts_relax_time, doc/equations.md): 0.3 s of damped
  # settling before t = 0; outputs every 0.02 s and diagnostics every 100 steps for the speed
  mpiexec -n "$NP" build/sphdem -options_file examples/hydrostatic_tank/hydrostatic_tank.opts \
    -ts_relax_time 0.3 -ts_relax_damping 0.05 -out_interval 0.02 -ts_monitor_interval 100 \
    -out_dir "$OUT/hydrostatic_dp5_relaxed" | tee "$OUT/hydrostatic_dp5_relaxed.log" | grep -E "^(Scene|Relaxed|Run|Memory|step .*000 )"
  python3 examples/hydrostatic_tank/plot_pressure.py "$OUT/hydrostatic_dp5_relaxed" --dp 0.005 \
    --png doc/figures/hydrostatic_pressure_dp5_relaxed.png
fi
if [ "$what" = all ] || [ "$what" = dam ]; then
  # the paper's physics: the example without its artificial viscosity
  mpiexec -n "$NP" build/sphdem -options_file examples/dam_break/dam_break.opts -sph_visc_alpha 0 \
    -out_dir "$OUT/dam_break_dp5" | tee "$OUT/dam_break_dp5.log" | grep -E "^(Scene|Run|Memory)"
  python3 examples/dam_break/plot_front.py "$OUT/dam_break_dp5" --a 0.1 --dp 0.005 \
    --png doc/figures/dam_break_front.png
fi
if [ "$what" = all ] || [ "$what" = dam_av ]; then
  # the example as it is: Monaghan's artificial viscosity, alpha = 0.1 (off in the paper;
  # doc/validation.md): 5-6 min on 2 cores
  mpiexec -n "$NP" build/sphdem -options_file examples/dam_break/dam_break.opts \
    -out_dir "$OUT/dam_break_dp5_av01" | tee "$OUT/dam_break_dp5_av01.log" | grep -E "^(Scene|Run|Memory)"
  python3 examples/dam_break/plot_front.py "$OUT/dam_break_dp5_av01" --a 0.1 --dp 0.005 \
    --label "sphdem a/20, artificial viscosity alpha = 0.1" --png doc/figures/dam_break_front_av01.png
fi
