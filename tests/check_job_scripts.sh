#!/usr/bin/env bash
# The batch scripts job_scripts/slurm_example.sh and pbs_example.sh outside a batch system, with
# their commands faked (srun, squeue, scontrol, qstat, mpiexec: small scripts first on PATH):
#   check_job_scripts.sh logic
#       a fake sphdem records its arguments; checks the -ts_max_walltime each script derives from
#       SLURM_JOB_END_TIME, squeue's %L (D-HH:MM:SS, MM:SS, UNLIMITED), qstat -f, PBS_WALLTIME and
#       SPHDEM_WALLTIME less the margin; -ts_restart from the newest checkpoint*.h5 of the output
#       directory (never checkpoint.h5.tmp), none without one or when the arguments have one; the
#       binary found from the script's checkout, also from a spool copy through scontrol; SIGUSR1 to
#       the Slurm script forwarded to sphdem (exit 3), SIGTERM to it not ending the job before
#       sphdem; the PBS script's own SIGUSR1 SPHDEM_SIGNAL_LEAD s before the walltime.
#   check_job_scripts.sh run SPHDEM SCENE MPIEXEC...
#       the real sphdem on 2 ranks (MPIEXEC -n 2): a first Slurm job stops at its -ts_max_walltime
#       (1 s) with a checkpoint, the second continues from it by itself and is stopped by a SIGUSR1
#       to the script (forwarded through srun, here mpiexec, to every rank: exit 3), and a PBS job
#       continues from that and is stopped by the script's own timer (exit 3).
# Prints each check; exits 1 at the first failure.
# shellcheck disable=SC2015 # "A && B || fail": fail when either check does not hold
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
scripts=$here/../job_scripts
work=$(mktemp -d)
# shellcheck disable=SC2046 # one pid per word
trap 'kill $(jobs -p) 2>/dev/null || :; rm -rf "$work"' EXIT
mkdir -p "$work/bin"
export PATH=$work/bin:$PATH
unset SLURM_JOB_ID SLURM_JOB_END_TIME SLURM_SUBMIT_DIR PBS_JOBID PBS_WALLTIME PBS_O_WORKDIR OUT SPHDEM_BIN SPHDEM_WALLTIME SPHDEM_MARGIN SPHDEM_OPTS SPHDEM_ARGS SPHDEM_MPIEXEC

fail() {
  echo "check_job_scripts.sh: FAIL: $*" >&2
  [ -f "$work/log" ] && sed 's/^/  | /' "$work/log" >&2
  exit 1
}
ok() { echo "ok: $*"; }

# fake(name, body): a command first on PATH
fake() {
  printf '#!/usr/bin/env bash\n%s\n' "$2" >"$work/bin/$1"
  chmod +x "$work/bin/$1"
}
nofake() { rm -f "$work/bin/$1"; }

# the value after option $1 in the fake sphdem's last arguments, or "none"
arg() {
  awk -v o="$1" 'p { print; found = 1; exit } $0 == o { p = 1 } END { if (!found) print "none" }' "$work/args"
}

# job(script, ...): run a job script in the foreground, its output in $work/log, status in $rc
job() {
  local s=$1
  shift
  rc=0
  (cd "$work/submit" && bash "$s" "$@") >"$work/log" 2>&1 || rc=$?
}

logic() {
  mkdir -p "$work/submit"
  # the fake sphdem: records its arguments and its own path; FAKE_WAIT=1: writes its pid to
  # $work/started, waits for SIGUSR1 or SIGTERM and exits 3 (9 if none comes within 30 s)
  cat >"$work/sphdem" <<'EOF'
#!/usr/bin/env bash
printf '%s\n' "$@" "$0" >"$FAKE_DIR/args"
if [ -n "${FAKE_WAIT:-}" ]; then
  trap 'echo "fake sphdem: signal caught" >>"$FAKE_DIR/signals"; exit 3' USR1 TERM
  echo $$ >"$FAKE_DIR/started"
  for _ in $(seq 300); do sleep 0.1; done
  exit 9 # no signal within 30 s
fi
EOF
  chmod +x "$work/sphdem"
  export FAKE_DIR=$work
  export SPHDEM_BIN=$work/sphdem
  fake srun 'exec "$@"'
  fake mpiexec 'exec "$@"'

  # --- Slurm: the time left ---
  export SLURM_JOB_ID=42
  SLURM_JOB_END_TIME=$(($(date +%s) + 3600)) job "$scripts/slurm_example.sh" case.opts
  [ $rc = 0 ] || fail "slurm: exit $rc"
  w=$(arg -ts_max_walltime)
  ((w >= 2998 && w <= 3000)) || fail "SLURM_JOB_END_TIME now + 3600 s: -ts_max_walltime $w, expected 3000 (600 s margin)"
  ok "slurm: SLURM_JOB_END_TIME in 3600 s gives -ts_max_walltime $w"
  [ "$(arg -out_dir)" = runs/case ] || fail "default OUT: -out_dir $(arg -out_dir), expected runs/case"
  [ "$(arg -options_file)" = case.opts ] || fail "-options_file $(arg -options_file)"
  [ "$(arg -ts_restart)" = none ] || fail "no checkpoint, yet -ts_restart $(arg -ts_restart)"
  ok "slurm: -options_file case.opts -out_dir runs/case, no -ts_restart without a checkpoint"
  for c in "1-00:00:00 85800" "59:50 2990" "2:00:00 6600" "1-02 93000"; do
    read -r l w <<<"$c"
    fake squeue "[ \"\$*\" = '-h -j 42 -o %L' ] && echo '  $l'"
    job "$scripts/slurm_example.sh" case.opts
    [ "$(arg -ts_max_walltime)" = "$w" ] || fail "squeue %L $l: -ts_max_walltime $(arg -ts_max_walltime), expected $w"
    ok "slurm: squeue %L $l gives -ts_max_walltime $w"
  done
  fake squeue "echo UNLIMITED"
  job "$scripts/slurm_example.sh" case.opts
  [ "$(arg -ts_max_walltime)" = none ] || fail "squeue UNLIMITED: -ts_max_walltime $(arg -ts_max_walltime)"
  SPHDEM_WALLTIME=01:00:00 job "$scripts/slurm_example.sh" case.opts
  [ "$(arg -ts_max_walltime)" = 3000 ] || fail "squeue UNLIMITED, SPHDEM_WALLTIME 01:00:00: -ts_max_walltime $(arg -ts_max_walltime)"
  ok "slurm: squeue UNLIMITED gives no -ts_max_walltime, with SPHDEM_WALLTIME=01:00:00 3000"
  nofake squeue
  SPHDEM_WALLTIME=100 job "$scripts/slurm_example.sh" case.opts
  [ "$(arg -ts_max_walltime)" = 75 ] || fail "SPHDEM_WALLTIME 100: -ts_max_walltime $(arg -ts_max_walltime), expected 75 (a quarter kept)"
  SPHDEM_WALLTIME=100 SPHDEM_MARGIN=90 job "$scripts/slurm_example.sh" case.opts
  [ "$(arg -ts_max_walltime)" = 10 ] || fail "SPHDEM_WALLTIME 100, SPHDEM_MARGIN 90: -ts_max_walltime $(arg -ts_max_walltime)"
  ok "slurm: SPHDEM_WALLTIME=100 gives 75, with SPHDEM_MARGIN=90 10"
  SPHDEM_WALLTIME=soon job "$scripts/slurm_example.sh" case.opts
  [ $rc != 0 ] && grep -q "SPHDEM_WALLTIME=soon is not seconds" "$work/log" || fail "SPHDEM_WALLTIME=soon: exit $rc"
  ok "slurm: SPHDEM_WALLTIME=soon refused"

  # --- the newest checkpoint ---
  export OUT=$work/submit/out
  mkdir -p "$OUT"
  touch -d '-3 hours' "$OUT/checkpoint.h5"
  touch -d '-2 hours' "$OUT/checkpoint_saved.h5"
  touch -d '-1 hours' "$OUT/checkpoint.h5.tmp"
  job "$scripts/slurm_example.sh" case.opts
  [ "$(arg -ts_restart)" = "$OUT/checkpoint_saved.h5" ] || fail "-ts_restart $(arg -ts_restart), expected the newest, $OUT/checkpoint_saved.h5"
  touch "$OUT/checkpoint.h5"
  job "$scripts/slurm_example.sh" case.opts
  [ "$(arg -ts_restart)" = "$OUT/checkpoint.h5" ] || fail "-ts_restart $(arg -ts_restart), expected $OUT/checkpoint.h5"
  [ "$(arg -out_dir)" = "$OUT" ] || fail "-out_dir $(arg -out_dir), expected OUT"
  ok "slurm: -ts_restart the newest checkpoint*.h5 of OUT (not checkpoint.h5.tmp)"
  job "$scripts/slurm_example.sh" case.opts -ts_restart elsewhere.h5
  [ "$(grep -c -x -- -ts_restart "$work/args")" = 1 ] && [ "$(arg -ts_restart)" = elsewhere.h5 ] || fail "a -ts_restart argument: $(tr '\n' ' ' <"$work/args")"
  ok "slurm: a -ts_restart among the arguments is the only one"
  unset OUT

  # --- the binary from the script's checkout, also through a spool copy ---
  mkdir -p "$work/co/job_scripts" "$work/co/build" "$work/spool"
  cp "$scripts/slurm_example.sh" "$work/co/job_scripts/"
  cp "$scripts/slurm_example.sh" "$work/spool/slurm_script"
  cp "$work/sphdem" "$work/co/build/sphdem"
  (
    unset SPHDEM_BIN
    job "$work/co/job_scripts/slurm_example.sh" case.opts
    [ $rc = 0 ] && [ "$(tail -n 1 "$work/args")" = "$work/co/job_scripts/../build/sphdem" ] || fail "SPHDEM_BIN unset: the checkout's build/sphdem did not run"
    fake scontrol "echo '   Command=$work/co/job_scripts/slurm_example.sh case.opts'"
    job "$work/spool/slurm_script" case.opts
    [ $rc = 0 ] && [ "$(tail -n 1 "$work/args")" = "$work/co/job_scripts/../build/sphdem" ] || fail "spool copy: scontrol's Command did not lead to the checkout's build/sphdem"
    nofake scontrol
  )
  ok "slurm: without SPHDEM_BIN, build/sphdem of the script's checkout, also from a spool copy (scontrol)"

  # --- signals: SIGUSR1 forwarded, SIGTERM waited out ---
  rm -f "$work/started" "$work/signals"
  (cd "$work/submit" && FAKE_WAIT=1 exec bash "$scripts/slurm_example.sh" case.opts) >"$work/log" 2>&1 &
  p=$!
  for _ in $(seq 100); do [ -f "$work/started" ] && break; sleep 0.1; done
  [ -f "$work/started" ] || fail "the fake sphdem did not start"
  kill -USR1 $p
  rc=0
  wait $p || rc=$?
  [ $rc = 3 ] && grep -q "signal caught" "$work/signals" || fail "SIGUSR1 to the Slurm script: exit $rc, fake sphdem: $(cat "$work/signals" 2>/dev/null)"
  grep -q "sphdem stopped by a signal with a checkpoint" "$work/log" || fail "no stop message"
  ok "slurm: SIGUSR1 to the script reaches sphdem; the job exits 3"
  rm -f "$work/started" "$work/signals"
  (cd "$work/submit" && FAKE_WAIT=1 exec bash "$scripts/slurm_example.sh" case.opts) >"$work/log" 2>&1 &
  p=$!
  for _ in $(seq 100); do [ -f "$work/started" ] && break; sleep 0.1; done
  kill -TERM $p
  sleep 0.5
  kill -0 $p 2>/dev/null || fail "SIGTERM ended the Slurm script before sphdem"
  [ ! -f "$work/signals" ] || fail "the script passed SIGTERM on (Slurm sends it to the tasks itself)"
  kill -TERM "$(cat "$work/started")" # as Slurm signals each task
  rc=0
  wait $p || rc=$?
  [ $rc = 3 ] || fail "SIGTERM to the script, then to sphdem: exit $rc"
  ok "slurm: SIGTERM to the script: it waits for sphdem, then exits with its status"
  unset SLURM_JOB_ID

  # --- PBS ---
  export PBS_JOBID=7.server PBS_O_WORKDIR=$work/submit
  fake qstat "[ \"\$*\" = '-f 7.server' ] || exit 1
printf 'Job Id: 7.server\n    Job_Name = sphdem\n    resources_used.walltime = 00:10:00\n    Resource_List.walltime = 02:00:00\n'"
  (cd / && bash "$scripts/pbs_example.sh" case.opts) >"$work/log" 2>&1 || fail "pbs: exit $?"
  [ "$(arg -ts_max_walltime)" = 6000 ] || fail "pbs: qstat 02:00:00 less 00:10:00 used: -ts_max_walltime $(arg -ts_max_walltime), expected 6000"
  [ "$(arg -out_dir)" = runs/case ] && [ "$(arg -options_file)" = case.opts ] || fail "pbs: arguments $(tr '\n' ' ' <"$work/args")"
  ok "pbs: qstat -f walltime 02:00:00, 00:10:00 used, gives -ts_max_walltime 6000; relative paths from PBS_O_WORKDIR"
  nofake qstat
  (cd / && PBS_WALLTIME=7200 SPHDEM_OPTS=other.opts SPHDEM_ARGS="-ts_max_time 2 -dp 0.02" bash "$scripts/pbs_example.sh") >"$work/log" 2>&1 || fail "pbs: exit $?"
  [ "$(arg -ts_max_walltime)" = 6600 ] || fail "pbs: PBS_WALLTIME 7200: -ts_max_walltime $(arg -ts_max_walltime)"
  [ "$(arg -options_file)" = other.opts ] && [ "$(arg -ts_max_time)" = 2 ] && [ "$(arg -dp)" = 0.02 ] || fail "pbs: SPHDEM_OPTS, SPHDEM_ARGS: $(tr '\n' ' ' <"$work/args")"
  ok "pbs: PBS_WALLTIME=7200 gives 6600; SPHDEM_OPTS and SPHDEM_ARGS"
  mkdir -p "$work/submit/runs/case"
  touch "$work/submit/runs/case/checkpoint.h5"
  (cd / && bash "$scripts/pbs_example.sh" case.opts) >"$work/log" 2>&1 || fail "pbs: exit $?"
  [ "$(arg -ts_restart)" = runs/case/checkpoint.h5 ] || fail "pbs: -ts_restart $(arg -ts_restart)"
  ok "pbs: -ts_restart runs/case/checkpoint.h5"
  rm -f "$work/started" "$work/signals"
  t0=$(date +%s)
  rc=0
  (cd / && FAKE_WAIT=1 SPHDEM_WALLTIME=302 bash "$scripts/pbs_example.sh" case.opts) >"$work/log" 2>&1 || rc=$?
  [ $rc = 3 ] && grep -q "signal caught" "$work/signals" && grep -q "300 s before the walltime: SIGUSR1" "$work/log" || fail "pbs: 302 s left: exit $rc, no SIGUSR1 from the timer"
  (($(date +%s) - t0 < 10)) || fail "pbs: the timer's SIGUSR1 came late"
  [ "$(arg -ts_max_walltime)" = 227 ] || fail "pbs: 302 s left: -ts_max_walltime $(arg -ts_max_walltime), expected 227"
  ok "pbs: 302 s left: -ts_max_walltime 227, and SIGUSR1 to sphdem 300 s before the walltime (exit 3)"
  unset PBS_JOBID PBS_O_WORKDIR
}

run() {
  local bin=$1 scene=$2 out
  shift 2
  out=$work/submit/runs/tank
  mkdir -p "$work/submit"
  export SPHDEM_BIN=$bin OUT=$out
  # srun is mpiexec here, which forwards SIGUSR1 to every rank as srun does
  printf '#!/usr/bin/env bash\nexec' >"$work/bin/srun"
  printf ' %q' "$@" -n 2 >>"$work/bin/srun"
  printf ' "$@"\n' >>"$work/bin/srun"
  chmod +x "$work/bin/srun"
  # -ts_max_time out of reach; -ts_max_steps ends a run that no stop reaches (about a minute)
  local opts=("$scene" -ts_max_time 100 -ts_max_steps 20000 -out_interval 0.005 -ts_monitor_interval 200)

  # job 1: stops at its wall-time limit (10 s left, 9 s margin: 1 s in the loop)
  SLURM_JOB_ID=1 SPHDEM_WALLTIME=10 SPHDEM_MARGIN=9 job "$scripts/slurm_example.sh" "${opts[@]}"
  [ $rc = 0 ] || fail "job 1: exit $rc"
  grep -q "job: no checkpoint in $out: a new run" "$work/log" && grep -Eq "Stopped at the wall-time limit \(-ts_max_walltime 1\.? s\)" "$work/log" && [ -f "$out/checkpoint.h5" ] || fail "job 1: no wall-time stop with a checkpoint"
  ok "run, job 1 (Slurm): a new run, stopped at -ts_max_walltime 1 with $out/checkpoint.h5 (exit 0)"

  # job 2: continues by itself; SIGUSR1 to the script once it has written a particle file
  local n
  n=$(find "$out" -name 'particles_*.h5' | wc -l)
  (cd "$work/submit" && SLURM_JOB_ID=2 exec bash "$scripts/slurm_example.sh" "${opts[@]}") >"$work/log" 2>&1 &
  p=$!
  for _ in $(seq 300); do (($(find "$out" -name 'particles_*.h5' | wc -l) > n + 1)) && break; sleep 0.1; done
  kill -USR1 $p
  rc=0
  wait $p || rc=$?
  [ $rc = 3 ] || fail "job 2: exit $rc after SIGUSR1, expected 3"
  grep -q "job: continuing from $out/checkpoint.h5" "$work/log" && grep -q "^Restart: $out/checkpoint.h5 at t = " "$work/log" || fail "job 2 did not continue from the checkpoint"
  grep -q "^Stopped by SIGUSR1 (signal 10) at t = .*: checkpoint $out/checkpoint.h5" "$work/log" || fail "job 2: no stop line for SIGUSR1"
  ok "run, job 2 (Slurm): continued from the checkpoint; SIGUSR1 to the script reached every rank: checkpoint, exit 3"

  # job 3 (PBS): continues; the script's own SIGUSR1, 300 s before a walltime 303 s away
  rc=0
  (cd / && PBS_JOBID=3 PBS_O_WORKDIR=$work/submit SPHDEM_WALLTIME=303 SPHDEM_MARGIN=100 SPHDEM_MPIEXEC="$* -n 2" bash "$scripts/pbs_example.sh" "${opts[@]}") >"$work/log" 2>&1 || rc=$?
  [ $rc = 3 ] || fail "job 3: exit $rc, expected 3"
  grep -q "^Restart: $out/checkpoint.h5 at t = " "$work/log" && grep -q "^Stopped by SIGUSR1 (signal 10) at t = " "$work/log" || fail "job 3: no restart or no stop by SIGUSR1"
  ok "run, job 3 (PBS): continued from the checkpoint; the script's timer stopped it with a checkpoint (exit 3)"
}

case ${1:-} in
  logic) logic ;;
  run)
    [ $# -ge 4 ] || { echo "usage: check_job_scripts.sh run SPHDEM SCENE MPIEXEC..." >&2; exit 2; }
    shift
    run "$@"
    ;;
  *) echo "usage: check_job_scripts.sh logic | run SPHDEM SCENE MPIEXEC..." >&2; exit 2 ;;
esac
echo "check_job_scripts.sh: OK"
