#!/usr/bin/env bash
# Hard cases stay numerically stable, full size: the scenes of tests/stability.cmake
# (tests/scenes/stability_*.opts) at dp = 5 mm and run longer, each run timed and checked by
# tests/check_stability.py (tests/check_ranks.py, tests/check_bodies.py agree for the rank cases);
# writes OUTROOT/<case>/{run.log,check.log} and doc/reports/stability-full.md (quick:
# doc/reports/stability.md): a table of every check (case, what is checked, measured value, allowed
# range, pass/fail), the wall times and the exact commands.
#   full:  the full-size suite, about an hour on 2 cores (84 min measured, with other jobs sharing them)
#   quick: the ctest sizes (dp = 10 mm, the scene files as they are), to try the script
# Usage: bash job_scripts/stress.sh [full|quick] [OUTROOT] [case ...]
#        NP=2 (ranks of the single-run cases); cases: tank_rest dam_break dense_solid light_solid
#        stack bodies_in_flow splash_out empty_rank body_all_ranks (default: all)
# A failed run or check does not stop the suite: it is a FAIL row; the script exits 1 if any failed.
set -euo pipefail
cd "$(dirname "$0")/.."
SPHDEM_MPI_LOCAL=${SPHDEM_MPI_LOCAL:-1} # this machine only: shared memory, oversubscription (env.sh)
source job_scripts/env.sh
[ -x build/sphdem ] || bash job_scripts/build.sh
SIZE=full
if [ $# -gt 0 ] && { [ "$1" = full ] || [ "$1" = quick ]; }; then SIZE=$1; shift; fi
ALL="tank_rest dam_break dense_solid light_solid stack bodies_in_flow splash_out empty_rank body_all_ranks"
OUTROOT=out/stress_$SIZE
if [ $# -gt 0 ] && [[ " $ALL " != *" $1 "* ]]; then OUTROOT=$1; shift; fi
CASES=("$@")
[ ${#CASES[@]} -gt 0 ] || read -r -a CASES <<< "$ALL"
NP=${NP:-2}
SPHDEM=${SPHDEM:-build/sphdem} # another build: SPHDEM=path
SC=tests/scenes
CHK="python3 tests/check_stability.py"
mkdir -p "$OUTROOT"
RESULTS=$OUTROOT/results.txt
: > "$RESULTS"

# Full-size parameters (options after the scene file override it; the check's tolerances that are
# in dp follow -dp). quick: the ctest scene as it is.
if [ "$SIZE" = full ]; then
  DP=0.005
  # 20,000 steps of 1.5e-4 s (the CFL 0.2 step at dp = 5 mm is 1.48e-4 s): 3 s, 1000 fluid particles
  TANK_REST="-dp $DP -ts_dt 1.5e-4 -ts_max_steps 20000 -out_interval 0.3"
  TANK_REST_CHK=""
  # 2880 fluid particles, 0.8 s: the surge, the run-up, the plunge and the wave back to x = 0
  DAM_BREAK="-dp $DP -ts_max_time 0.8 -out_interval 0.02"
  DENSE_SOLID="-dp $DP -ts_max_time 0.4"
  # the scene's flat light box (100 x 100 x 60 mm, 100 kg/m^3) at this size: its 6 mm draft is
  # 1.2 dp, which the particles resolve (at the ctest size it is 0.6 dp, below what they resolve),
  # so the centre and the heave are asked to within half a spacing.
  # 2 s: the heave has died down.
  LIGHT_SOLID="-dp $DP -ts_max_time 2"
  LIGHT_SOLID_TOL="--tol 0.5"
  STACK="-dp $DP -ts_max_time 1.2"
  BODIES_IN_FLOW="-dp $DP -ts_max_time 0.4"
  SPLASH_OUT="-dp $DP"
  # 0.15 s: the drop falls 0.11 m of its 0.13 m to the bottom of the domain
  EMPTY_RANK="-ts_max_time 0.15"
  BODY_ALL_RANKS="-dp $DP -ts_dt 1e-4 -ts_max_time 0.3"
  # 3000 steps of 8x the particles: summation-order differences grow; 1e-6 is still far below
  # anything physical (1e-8 in ctest, measured 1e-11)
  AGREE_RTOL=1e-6
else
  DP=0.01
  TANK_REST="" TANK_REST_CHK="" DAM_BREAK="" DENSE_SOLID="" LIGHT_SOLID="" STACK="" BODIES_IN_FLOW=""
  # ctest's tolerances (tests/stability.cmake): the draft is 0.6 dp at this size
  LIGHT_SOLID_TOL="--tol 1.5 --heave-tol 0.25"
  SPLASH_OUT="" EMPTY_RANK="" BODY_ALL_RANKS="" AGREE_RTOL=1e-8
fi

# run CASE TAG NP [sphdem options]: one sphdem run into OUTROOT/CASE/TAG, its log run.log, its wall
# time appended to OUTROOT/CASE/wall.txt; a failed run is recorded (the check then fails on it).
run() {
  local case=$1 tag=$2 np=$3; shift 3
  local d=$OUTROOT/$case/$tag
  rm -rf "$d"; mkdir -p "$d"
  local cmd="mpiexec --oversubscribe -n $np $SPHDEM $* -out_dir $d"
  echo "$cmd" >> "$OUTROOT/$case/commands.txt"
  echo "[$case] $cmd"
  local t0 t1 rc=0
  t0=$(date +%s.%N)
  $cmd > "$d/run.log" 2>&1 || rc=$?
  t1=$(date +%s.%N)
  echo "$tag $np $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') $rc" >> "$OUTROOT/$case/wall.txt"
  [ $rc -eq 0 ] || { echo "[$case] $tag: sphdem exited $rc (tail of $d/run.log:)"; tail -5 "$d/run.log"; }
}

# check CASE COMMAND...: a check of CASE's runs, its output appended to OUTROOT/CASE/check.log
check() {
  local case=$1; shift
  echo "$*" >> "$OUTROOT/$case/commands.txt"
  echo "\$ $*" >> "$OUTROOT/$case/check.log"
  local rc=0
  "$@" >> "$OUTROOT/$case/check.log" 2>&1 || rc=$?
  echo "[$case] check: exit $rc"
  echo "$case $rc" >> "$RESULTS"
}

begin() { rm -rf "$OUTROOT/$1"; mkdir -p "$OUTROOT/$1"; }

for c in "${CASES[@]}"; do
  begin "$c"
  case $c in
    tank_rest)
      run $c np$NP $NP -options_file $SC/stability_tank_rest.opts $TANK_REST
      check $c $CHK tank_rest $OUTROOT/$c/np$NP --depth 0.05 --dp $DP $TANK_REST_CHK ;;
    dam_break)
      run $c np$NP $NP -options_file $SC/stability_dam_break.opts $DAM_BREAK
      check $c $CHK dam_break $OUTROOT/$c/np$NP --hi 0.18,0.05,0.16 --column-width 0.06 --dp $DP ;;
    dense_solid)
      run $c np$NP $NP -options_file $SC/stability_dense_solid.opts $DENSE_SOLID
      check $c $CHK dense_solid $OUTROOT/$c/np$NP --size 0.03,0.03,0.03 --density 7800 --throw 2 --dp $DP ;;
    light_solid)
      run $c np$NP $NP -options_file $SC/stability_light_solid.opts $LIGHT_SOLID
      check $c $CHK light_solid $OUTROOT/$c/np$NP --size 0.1,0.1,0.06 --mass 0.06 --tank-area 0.0196 \
        --body-area 0.01 --height 0.06 --hi 0.14,0.14,0.13 $LIGHT_SOLID_TOL --dp $DP ;;
    stack)
      run $c np$NP $NP -options_file $SC/stability_stack.opts $STACK
      check $c $CHK stack $OUTROOT/$c/np$NP --top 0.075 --dp $DP ;;
    bodies_in_flow)
      run $c np$NP $NP -options_file $SC/stability_bodies_in_flow.opts $BODIES_IN_FLOW
      check $c $CHK bodies_in_flow $OUTROOT/$c/np$NP --opts $SC/stability_bodies_in_flow.opts --hi 0.24,0.08,0.16 --tol 0.5 --dp $DP ;;
    splash_out)
      run $c np$NP $NP -options_file $SC/stability_splash_out.opts $SPLASH_OUT
      check $c $CHK splash_out $OUTROOT/$c/np$NP $OUTROOT/$c/np$NP/run.log ;;
    empty_rank)
      for n in 1 3; do run $c np$n $n -options_file $SC/stability_empty_rank.opts $EMPTY_RANK; done
      check $c $CHK empty_rank $OUTROOT/$c/np3 --np 3
      check $c python3 tests/check_ranks.py --rtol 1e-9 $OUTROOT/$c/np1 $OUTROOT/$c/np3 ;;
    body_all_ranks)
      for n in 1 2 3; do run $c np$n $n -options_file $SC/stability_body_all_ranks.opts $BODY_ALL_RANKS; done
      check $c $CHK body_all_ranks $OUTROOT/$c/np2 $OUTROOT/$c/np3 --np 2,3
      for n in 2 3; do check $c python3 tests/check_bodies.py agree $OUTROOT/$c/np1 $OUTROOT/$c/np$n --rtol $AGREE_RTOL; done ;;
    *) echo "unknown case $c" >&2; exit 2 ;;
  esac
done

# the report covers every case run into OUTROOT so far (in the suite's order), so a suite run in
# pieces into one OUTROOT gets one report; full size goes to its own page
REPORT=()
for c in $ALL; do [ -f "$OUTROOT/$c/check.log" ] && REPORT+=("$c"); done
DOC=doc/reports/stability.md
[ "$SIZE" = full ] && DOC=doc/reports/stability-full.md
python3 job_scripts/stress_report.py "$OUTROOT" --size "$SIZE" --cases "${REPORT[@]}" --out $DOC
! grep -qv ' 0$' "$RESULTS"
