#!/usr/bin/env bash
#PBS -N sphdem
#PBS -l select=1:ncpus=32:mpiprocs=32
#PBS -l walltime=04:00:00
#PBS -j oe
# A PBS Pro or Torque batch job that outlives its walltime:
#   qsub -v SPHDEM_OPTS=CASE.opts[,SPHDEM_ARGS="sphdem options"] job_scripts/pbs_example.sh
#   (Torque also: qsub -F "CASE.opts [sphdem options]" job_scripts/pbs_example.sh;
#    Torque's resource request is -l nodes=N:ppn=P instead of select)
# and the same command again until the run is done. Each job continues from the newest checkpoint
# in the output directory, if there is one, and stops with a checkpoint before its walltime:
#   * -ts_max_walltime: the time the job has left (qstat -f: Resource_List.walltime less
#     resources_used.walltime, else Torque's PBS_WALLTIME, else SPHDEM_WALLTIME) less SPHDEM_MARGIN
#     for the set-up, the last step and the checkpoint;
#   * else SPHDEM_SIGNAL_LEAD s (default 300) before the walltime this script sends SIGUSR1 to
#     mpiexec, which forwards it to every rank (PBS has no such warning signal of its own); sphdem
#     ends the step, writes the checkpoint and exits 3;
#   * at the walltime PBS sends SIGTERM to the job's processes, then SIGKILL after its kill_delay;
#     sphdem stops the same way if it can within that delay. Open MPI's mpiexec, signalled too,
#     SIGKILLs the ranks twice its odls_base_sigkill_timeout (1 s) later: SPHDEM_KILL_TIMEOUT sets
#     that timeout (mpiexec then also waits twice as long before it exits after a rank's non-zero
#     exit status, 3 included).
# Environment:
#   SPHDEM_OPTS, SPHDEM_ARGS  the scene and further sphdem options, when not given as arguments
#   OUT              output directory (default runs/<case>: the same for every job of a case)
#   SPHDEM_BIN       the sphdem binary (default: build/sphdem of the checkout holding this script,
#                    else of the submit directory, else sphdem on PATH)
#   SPHDEM_MPIEXEC   the launcher (default mpiexec: Open MPI and MPICH read PBS's node list)
#   SPHDEM_WALLTIME  time the job has left, seconds or [D-]HH:MM:SS, when PBS does not say
#   SPHDEM_MARGIN    seconds kept before the walltime (default 600, or a quarter of the time left
#                    if that is less than twice 600)
# Exit status: sphdem's (doc/usage.md, "Batch jobs"): 0 finished or stopped at -ts_max_walltime,
# 3 stopped by a signal with a checkpoint; submit again to continue from either.
set -euo pipefail

# PBS starts the job in the home directory: relative paths are the submit directory's
cd "${PBS_O_WORKDIR:-.}"
if [ $# -eq 0 ] && [ -n "${SPHDEM_OPTS:-}" ]; then
  # shellcheck disable=SC2086 # SPHDEM_ARGS is a list of options
  set -- "$SPHDEM_OPTS" ${SPHDEM_ARGS:-}
fi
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
  local q lim used s
  if [ -n "${PBS_JOBID:-}" ] && command -v qstat >/dev/null; then
    q=$(qstat -f "$PBS_JOBID" 2>/dev/null || :)
    lim=$(to_seconds "$(sed -n 's/^ *Resource_List\.walltime = *\([^ ]*\).*/\1/p' <<<"$q" | head -n 1)")
    used=$(to_seconds "$(sed -n 's/^ *resources_used\.walltime = *\([^ ]*\).*/\1/p' <<<"$q" | head -n 1)")
    if [ -n "$lim" ]; then
      echo $((lim - ${used:-0}))
      return
    fi
  fi
  if [[ ${PBS_WALLTIME:-} =~ ^[0-9]+$ ]]; then
    echo "$PBS_WALLTIME"
    return
  fi
  if [ -n "${SPHDEM_WALLTIME:-}" ]; then
    s=$(to_seconds "$SPHDEM_WALLTIME")
    [ -n "$s" ] || { echo "job: SPHDEM_WALLTIME=$SPHDEM_WALLTIME is not seconds or [D-]HH:MM:SS" >&2; exit 1; }
    echo "$s"
  fi
}

# the binary: SPHDEM_BIN, else build/sphdem next to this script's checkout (PBS runs a copy of the
# script from its spool directory, hence the submit directory next), PATH
find_sphdem() {
  local c
  if [ -n "${SPHDEM_BIN:-}" ]; then
    echo "$SPHDEM_BIN"
    return
  fi
  for c in "$(dirname "${BASH_SOURCE[0]}")/../build/sphdem" "${PBS_O_WORKDIR:-.}/build/sphdem"; do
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
read -r -a MPIEXEC <<<"${SPHDEM_MPIEXEC:-mpiexec}"
[ -z "${SPHDEM_KILL_TIMEOUT:-}" ] || export OMPI_MCA_odls_base_sigkill_timeout=$SPHDEM_KILL_TIMEOUT
args=(-options_file "$OPTS" -out_dir "$OUT")
left=$(time_left)
lead=${SPHDEM_SIGNAL_LEAD:-300}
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

echo "job: ${MPIEXEC[*]} $BIN ${args[*]} -log_view $*"
"${MPIEXEC[@]}" "$BIN" "${args[@]}" -log_view "$@" &
pid=$!
timer=
if [ -n "$left" ] && ((left > lead)); then
  # the warning signal PBS does not send: SIGUSR1 to mpiexec, which forwards it to every rank
  (
    trap 'kill "$sp" 2>/dev/null; exit 0' TERM
    sleep $((left - lead)) &
    sp=$!
    wait "$sp"
    echo "job: ${lead} s before the walltime: SIGUSR1 to sphdem"
    kill -USR1 "$pid" 2>/dev/null || :
  ) &
  timer=$!
fi
# PBS signals every process of the job itself; ending this shell now would end the job before the
# checkpoint
trap 'echo "job: SIGTERM: waiting for sphdem to write its checkpoint"' TERM
trap 'echo "job: SIGUSR1: forwarded to sphdem"; kill -USR1 "$pid" 2>/dev/null || :' USR1
rc=0
while :; do
  wait "$pid" || rc=$?
  kill -0 "$pid" 2>/dev/null || break # a signal ended the wait, not mpiexec: wait again
  rc=0
done
[ -z "$timer" ] || kill "$timer" 2>/dev/null || :
case $rc in
  0) echo "job: sphdem exited 0: finished, or stopped at -ts_max_walltime with a checkpoint in $OUT (submit again to continue)" ;;
  3) echo "job: sphdem stopped by a signal with a checkpoint in $OUT: submit again to continue" ;;
  *) echo "job: sphdem exited with status $rc$([ -n "$(newest_checkpoint "$OUT")" ] && echo "; a checkpoint is in $OUT")" ;;
esac
exit "$rc"
