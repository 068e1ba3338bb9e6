#!/usr/bin/env bash
#SBATCH --job-name=sphdem
#SBATCH --ntasks=32
#SBATCH --time=04:00:00
#SBATCH --output=sphdem-%j.log
# A Slurm batch job: sbatch job_scripts/slurm_example.sh examples/dam_break/dam_break.opts [options]
# One MPI rank per core; sphdem decomposes the domain with METIS and rebalances as the water moves.
set -euo pipefail
OPTS=${1:-examples/dam_break/dam_break.opts}
shift || true
OUT=${OUT:-runs/$(basename "$OPTS" .opts)-$SLURM_JOB_ID}
# Stop 10 minutes before the job's limit with a checkpoint, and continue from it if the directory
# already has one (resubmit the same job with OUT=<that directory> until the run is done).
LIMIT=${LIMIT:-13800}
RESTART=()
[ -f "$OUT/checkpoint.h5" ] && RESTART=(-ts_restart "$OUT/checkpoint.h5")
srun build/sphdem -options_file "$OPTS" -out_dir "$OUT" -ts_max_walltime "$LIMIT" "${RESTART[@]}" -log_view "$@"
