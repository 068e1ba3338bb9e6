#!/usr/bin/env bash
# Fluid validation, not part of ctest: the hydrostatic tank at dp = 5 mm for 1 s of
# simulated time and the 3D dam break at dp = a/20 (dam: the default scheme, as the example is;
# dam_paper: -sph_scheme paper), on 2 ranks; writes doc/figures/*.png and prints each pass
# criterion. About 1 hour on 2 cores. Usage: bash job_scripts/validate_fluid.sh [tank|dam|dam_paper]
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
if [ "$what" = all ] || [ "$what" = dam ]; then
  mpiexec -n "$NP" build/sphdem -options_file examples/dam_break/dam_break.opts \
    -out_dir "$OUT/dam_break_dp5" | tee "$OUT/dam_break_dp5.log" | grep -E "^(Scene|Scheme|Run|Memory)"
  python3 examples/dam_break/plot_front.py "$OUT/dam_break_dp5" --a 0.1 --dp 0.005 \
    --png doc/figures/dam_break_front.png
fi
if [ "$what" = all ] || [ "$what" = dam_paper ]; then
  # the paper's scheme (equations 1-7, dynamic boundary)
  mpiexec -n "$NP" build/sphdem -options_file examples/dam_break/dam_break.opts -sph_scheme paper \
    -out_dir "$OUT/dam_break_dp5_paper" | tee "$OUT/dam_break_dp5_paper.log" | grep -E "^(Scene|Scheme|Run|Memory)"
  python3 examples/dam_break/plot_front.py "$OUT/dam_break_dp5_paper" --a 0.1 --dp 0.005 \
    --label "sphdem a/20, -sph_scheme paper" --png doc/figures/dam_break_front_paper.png
fi
