#!/usr/bin/env bash
# End-to-end checkpoint/restart (docs/checkpoint.md): a reference run; SIGUSR1 to mpirun
# (graceful: exit 4, checkpoint kept, no output) and a restart at another rank and thread
# count; one rank killed (the job ends, no hang) and a restart; a full disk (RLIMIT_FSIZE:
# a clear error, the committed scenes intact) and a restart; then TRIALS kills with SIGKILL of
# every process of the run at random moments (reproducible seed), each followed by a restart
# (which may itself be killed on odd trials). Every final dataset must equal the reference,
# value by value, and no checkpoint folder may remain after a completed run.
# usage: run_restart.sh MOGRAS MPIEXEC "PREFLAGS" SOURCE_DIR WORK_DIR [TRIALS] [SEED]
set -euo pipefail
trap 'echo "$(basename "$0"): failed at line $LINENO: $BASH_COMMAND" >&2' ERR
mogras=$1 mpiexec=$2 preflags=$3 src=$4 work=$5 trials=${6:-20} seed=${7:-16}
rm -rf "$work" && mkdir -p "$work" && cd "$work"
py=/usr/bin/python3
# A small supply (4 rooms, 2 receptacles each, 2 clips per receptacle) and the body model as a
# file (its build is most of a run's start-up), so a run takes a few seconds.
"$mogras" -q make-body "$work/body.npz"
small=(--set 'objects.builtin=["can", "box"]' --set clips.procedural=3 --set scenes.count=4
       --set alignment.max_receptacles=2 --set clips.per_receptacle=2
       --set body.model="$work/body.npz" --set run.progress_interval=0 --set run.report=false)
run() {  # run NP THREADS OUTPUT [extra args...]
  local np=$1 th=$2 out=$work/$3  # absolute: kill_all and gone find the run by it
  shift 3
  # shellcheck disable=SC2086
  OMP_NUM_THREADS=$th exec $mpiexec -n "$np" $preflags "$mogras" run "$src/input/demo.toml" \
    "${small[@]}" --set run.output="$out" "$@"
}
# In the foreground in a subshell; in the background (`start ... & pid=$!`) $! is mpirun.
fg() { (run "$@"); }
same() {  # same FILE: equal to the reference, no checkpoint left
  $py "$src/tests/regression/check_output.py" ref.h5 "$1" > "$1.check" ||
    { cat "$1.check"; echo "FAIL: $1 differs from the uninterrupted run"; exit 1; }
  [ ! -e "$1.checkpoint" ] || { echo "FAIL: $1.checkpoint left after a completed run"; exit 1; }
}
kill_all() {  # kill_all OUTPUT: SIGKILL to mpirun and every rank of this output's run
  pkill -9 -f -- "run.output=$work/$1" 2> /dev/null || true
}
gone() {  # gone OUTPUT: wait up to 2 minutes until no process of this output's run is left
  for _ in $(seq 1200); do
    pgrep -f -- "run.output=$work/$1" > /dev/null || return 0
    sleep 0.1
  done
  return 1
}
committed() {  # committed OUTPUT: bytes in the checkpoint's stores
  cat "$1".checkpoint/attempt-*.bin 2> /dev/null | wc -c
}

start=$(date +%s.%N)
fg 2 1 ref.h5 > ref.log
t_ref=$($py -c "import time; print(time.time() - $start)")
[ ! -e ref.h5.checkpoint ] || { echo "FAIL: checkpoint left after a completed run"; exit 1; }
echo "reference: $t_ref s"

# SIGUSR1 once the first scene is committed: every rank finishes its scene, exit status 4.
run 2 1 sig.h5 > sig.log 2>&1 & pid=$!
for _ in $(seq 600); do [ "$(committed sig.h5)" -gt 0 ] && break; sleep 0.1; done
kill -USR1 "$pid"
rc=0; wait "$pid" || rc=$?
[ "$rc" -eq 4 ] || { echo "FAIL: SIGUSR1 exit status $rc, expected 4"; exit 1; }
[ ! -e sig.h5 ] || { echo "FAIL: an interrupted run wrote its output"; exit 1; }
[ -f sig.h5.checkpoint/manifest.txt ] || { echo "FAIL: no checkpoint kept"; exit 1; }
grep -q "interrupted by SIGUSR1: [0-9]* of 4 scenes are committed" sig.log ||
  { echo "FAIL: no interruption message"; cat sig.log; exit 1; }
n_sig=$(sed -n 's/.*interrupted by SIGUSR1: \([0-9]*\) of 4.*/\1/p' sig.log)
limit_kb=$(( $(committed sig.h5) / n_sig * 3 / 2 / 1024 + 1 ))  # room for about one scene
# The restart at 1 rank x 2 threads says what it continues and completes.
fg 1 2 sig.h5 --restart > sig.restart.log 2>&1
grep -q "restart: [1-9][0-9]* of 4 scenes already committed" sig.restart.log ||
  { echo "FAIL: the restart does not say what it continues"; cat sig.restart.log; exit 1; }
same sig.h5
echo "signal: exit 4, restarted at 1 x 2: identical"

# Another configuration is refused, naming the key; --fresh discards the checkpoint.
run 2 1 cfg.h5 > cfg.log 2>&1 & pid=$!
for _ in $(seq 600); do [ "$(committed cfg.h5)" -gt 0 ] && break; sleep 0.1; done
kill -USR1 "$pid"; wait "$pid" || true
rc=0; fg 2 1 cfg.h5 --set grasp.scene_margin=0.01 2> cfg.err || rc=$?
[ "$rc" -eq 2 ] && grep -q "grasp.scene_margin (checkpoint 0.015, now 0.01)" cfg.err ||
  { echo "FAIL: another configuration's checkpoint: status $rc"; cat cfg.err; exit 1; }
fg 2 1 cfg.h5 --fresh > cfg.fresh.log 2>&1
same cfg.h5

# One rank killed: the job ends without hanging, the restart completes.
run 2 1 rank.h5 > rank.log 2>&1 & pid=$!
for _ in $(seq 600); do [ "$(committed rank.h5)" -gt 0 ] && break; sleep 0.1; done
victim=$(pgrep -P "$pid" -x mogras | tail -n 1)
kill -9 "$victim"
for _ in $(seq 1200); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
if kill -0 "$pid" 2> /dev/null; then
  kill_all rank.h5; echo "FAIL: the job hung after a rank was killed"; exit 1
fi
wait "$pid" 2> /dev/null || true
# The other rank got SIGTERM from mpirun: it may finish and commit its scene, then it ends.
gone rank.h5 || { kill_all rank.h5; echo "FAIL: a rank of the killed job is still alive"; exit 1; }
fg 2 1 rank.h5 > rank.restart.log 2>&1
same rank.h5
echo "one rank killed: job ended, restart identical"

# A full disk: no file can grow past about one scene's record; a clear error naming the store, the
# committed scenes intact, the restart completes.
rc=0
# (The limit applies to the ranks only, not to mpirun's own files.)
# shellcheck disable=SC2086,SC2016
OMP_NUM_THREADS=1 $mpiexec -n 2 $preflags bash -c 'trap "" XFSZ; ulimit -f "$0"; exec "$@"' \
  "$limit_kb" "$mogras" run "$src/input/demo.toml" "${small[@]}" --set run.output="$work/full.h5" \
  > full.err 2>&1 || rc=$?
[ "$rc" -ne 0 ] || { echo "FAIL: a full disk went unnoticed"; exit 1; }
grep -q "cannot store the result of scene" full.err ||
  { echo "FAIL: no clear full-disk error"; cat full.err; exit 1; }
[ ! -e full.h5 ] || { echo "FAIL: output written despite the full disk"; exit 1; }
fg 2 1 full.h5 > full.restart.log 2>&1
same full.h5
echo "full disk: clear error, restart identical"

# kill -9 of every process of the run at random moments.
pass=0
for t in $(seq "$trials"); do
  out="k$t.h5"
  attempts=0
  while :; do
    attempts=$((attempts + 1))
    # The first attempt is killed; on odd trials the first restart is killed too.
    kill_now=0
    if [ "$attempts" -eq 1 ] || { [ "$attempts" -eq 2 ] && [ $((t % 2)) -eq 1 ]; }; then kill_now=1; fi
    run 2 1 "$out" > /dev/null 2>> "$out.log" & pid=$!
    if [ "$kill_now" -eq 1 ]; then
      delay=$($py -c "import random; r = random.Random($seed * 1000 + $t * 10 + $attempts); print(round(r.uniform(0.2, 1.1) * $t_ref, 2))")
      sleep "$delay"
      kill_all "$out"
      wait "$pid" 2> /dev/null || true
      gone "$out" || { echo "FAIL: processes survived kill -9"; exit 1; }
      echo "trial $t attempt $attempts: killed at $delay s, $(committed "$out") bytes committed"
      # The kill came after the run had finished (and removed its checkpoint).
      [ -e "$out" ] && [ ! -e "$out.checkpoint" ] && break
    else
      wait "$pid"
      break
    fi
    [ "$attempts" -lt 5 ] || { echo "FAIL: trial $t did not complete"; exit 1; }
  done
  same "$out"
  pass=$((pass + 1))
  rm -f "$out"
done
echo "kill -9 trials: $pass of $trials identical to the uninterrupted run"
echo "run_restart: all checks passed"
