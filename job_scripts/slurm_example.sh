#!/usr/bin/env bash
#SBATCH --job-name=sphdem
#SBATCH --ntasks=32
#SBATCH --time=04:00:00
#SBATCH --signal=B:USR1@300
#SBATCH --output=sphdem-%j.log
# A Slurm batch job that outlives its time limit:
#   sbatch job_scripts/slurm_example.sh CASE.opts [sphdem options]
# and the same command again until the run is done. Each job continues from the newest checkpoint
# in the output directory, if there is one, and stops with a checkpoint before its limit:
#   * -ts_max_walltime: the time the job has left (Slurm's end time, else squeue's %L, else
#     SPHDEM_WALLTIME) less SPHDEM_MARGIN for the set-up, the last step and the checkpoint;
#   * else at the SIGUSR1 Slurm sends this script 300 s before the limit (--signal=B:USR1@300),
#     which it forwards to sphdem through srun; sphdem ends the step, writes the checkpoint, exits 3;
#   * at the limit Slurm sends SIGTERM to every task itself (sphdem stops the same way within
#     Slurm's KillWait), and this script waits for it instead of ending the job at once.
# Environment:
#   OUT              output directory (default runs/<case>: the same for every job of a case)
#   SPHDEM_BIN       the sphdem binary (default: build/sphdem of the checkout holding this script,
#                    else of the submit directory, else sphdem on PATH)
#   SPHDEM_WALLTIME  time the job has left, seconds or [D-]HH:MM:SS, when Slurm does not say
#   SPHDEM_MARGIN    seconds kept before the limit (default 600, or a quarter of the time left if
#                    that is less than twice 600)
# Exit status: sphdem's (doc/usage.md, "Batch jobs"): 0 finished or stopped at -ts_max_walltime,
# 3 stopped by a signal with a checkpoint; submit again to continue from either.
set -euo pipefail

OPTS=${1:-examples/dam_break/dam_break.opts}
shift || true
OUT=${OUT:-runs/$(basename "$OPTS" .opts)}

# seconds of [D-]HH:MM:SS, MM:SS or SS (Slurm's and PBS's forms); nothing for UNLIMITED and the like
to_seconds() {
  local t=$1 d=0 p
  if [[ $t =~ ^([0-9]+)-(.+)$ ]]; then
    d=${BASH_REMATCH[1]} t=${BASH_REMATCH[2]}
  fi
  [[ $t =~ ^[0-9]+(:[0-9]+){0,2}$ ]] || return 0
  IFS=: read -r -a p <<<"$t"
  if [[ $d != 0 || $1 == *-* ]]; then # D-HH[:MM[:SS]]
    p+=(0 0)
    echo $((10#$d * 86400 + 10#${p[0]} * 3600 + 10#${p[1]} * 60 + 10#${p[2]}))
  else
    case ${#p[@]} in
      1) echo $((10#${p[0]})) ;;
      2) echo $((10#${p[0]} * 60 + 10#${p[1]})) ;;
      3) echo $((10#${p[0]} * 3600 + 10#${p[1]} * 60 + 10#${p[2]})) ;;
    esac
  fi
}

# the job's time left [s], or nothing if nobody says
time_left() {
  local s
  if [[ ${SLURM_JOB_END_TIME:-} =~ ^[0-9]+$ ]]; then
    echo $((SLURM_JOB_END_TIME - $(date +%s)))
    return
  fi
  if [ -n "${SLURM_JOB_ID:-}" ] && command -v squeue >/dev/null; then
    s=$(to_seconds "$(squeue -h -j "$SLURM_JOB_ID" -o %L 2>/dev/null | head -n 1 | tr -d ' ')")
    if [ -n "$s" ]; then
      echo "$s"
      return
    fi
  fi
  if [ -n "${SPHDEM_WALLTIME:-}" ]; then
    s=$(to_seconds "$SPHDEM_WALLTIME")
    [ -n "$s" ] || { echo "job: SPHDEM_WALLTIME=$SPHDEM_WALLTIME is not seconds or [D-]HH:MM:SS" >&2; exit 1; }
    echo "$s"
  fi
}

# the binary: SPHDEM_BIN, else build/sphdem next to this script's checkout (sbatch runs a copy of
# the script from its spool directory: scontrol names the original), the submit directory's, PATH
find_sphdem() {
  local src=${BASH_SOURCE[0]} c
  if [ -n "${SPHDEM_BIN:-}" ]; then
    echo "$SPHDEM_BIN"
    return
  fi
  if [ -n "${SLURM_JOB_ID:-}" ] && command -v scontrol >/dev/null; then
    c=$(scontrol show job "$SLURM_JOB_ID" 2>/dev/null | sed -n 's/^ *Command=\([^ ]*\).*/\1/p' | head -n 1)
    [[ -n $c && $c != /* ]] && c=${SLURM_SUBMIT_DIR:-.}/$c
    [ -n "$c" ] && [ -f "$c" ] && src=$c
  fi
  for c in "$(dirname "$src")/../build/sphdem" "${SLURM_SUBMIT_DIR:-.}/build/sphdem"; do
    if [ -x "$c" ]; then
      echo "$c"
      return
    fi
  done
  command -v sphdem || { echo "job: no sphdem binary found: set SPHDEM_BIN" >&2; exit 1; }
}

# the newest checkpoint*.h5 in $1 (checkpoint.h5, or copies kept by hand), nothing if none
newest_checkpoint() {
  local f newest=
  for f in "$1"/checkpoint*.h5; do
    [ -f "$f" ] || continue
    if [ -z "$newest" ] || [ "$f" -nt "$newest" ]; then newest=$f; fi
  done
  echo "$newest"
}

BIN=$(find_sphdem)
args=(-options_file "$OPTS" -out_dir "$OUT")
left=$(time_left)
if [ -n "$left" ]; then
  margin=${SPHDEM_MARGIN:-600}
  [ -n "${SPHDEM_MARGIN:-}" ] || ((left > 2 * margin)) || margin=$((left / 4))
  limit=$((left - margin > 1 ? left - margin : 1)) # 0 would mean no limit
  args+=(-ts_max_walltime "$limit")
  echo "job: ${left} s left; sphdem stops with a checkpoint after ${limit} s in its time loop"
else
  echo "job: the time left is unknown (set SPHDEM_WALLTIME); sphdem stops on the batch system's signal only"
fi
ckpt=$(newest_checkpoint "$OUT")
if [[ " $* " == *" -ts_restart "* ]]; then
  echo "job: -ts_restart given on the command line"
elif [ -n "$ckpt" ]; then
  args+=(-ts_restart "$ckpt")
  echo "job: continuing from $ckpt"
else
  echo "job: no checkpoint in $OUT: a new run"
fi

echo "job: srun $BIN ${args[*]} -log_view $*"
srun "$BIN" "${args[@]}" -log_view "$@" &
pid=$!
# srun forwards the signal to every task
trap 'echo "job: SIGUSR1 (the time limit is near): forwarded to sphdem"; kill -USR1 "$pid" 2>/dev/null || :' USR1
# Slurm signals the tasks itself; ending this shell now would end the job before the checkpoint
trap 'echo "job: SIGTERM: waiting for sphdem to write its checkpoint"' TERM
rc=0
while :; do
  wait "$pid" || rc=$?
  kill -0 "$pid" 2>/dev/null || break # a signal ended the wait, not srun: wait again
  rc=0
done
case $rc in
  0) echo "job: sphdem exited 0: finished, or stopped at -ts_max_walltime with a checkpoint in $OUT (submit again to continue)" ;;
  3) echo "job: sphdem stopped by a signal with a checkpoint in $OUT: submit again to continue" ;;
  *) echo "job: sphdem exited with status $rc$([ -n "$(newest_checkpoint "$OUT")" ] && echo "; a checkpoint is in $OUT")" ;;
esac
exit "$rc"
