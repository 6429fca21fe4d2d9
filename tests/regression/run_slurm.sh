#!/usr/bin/env bash
# SLURM for real (docs/cluster.md): a single-node cluster (cluster/slurm.sh) runs the jobs/
# scripts. A normal job (jobs/run.sbatch, 2 tasks x 1 CPU) writes the dataset of a plain
# mpirun run; a job of jobs/requeue.sbatch signalled with SIGUSR1 (what --signal=B:USR1@...
# sends before the time limit) after its first committed scene stops with status 4, requeues
# itself, continues from the checkpoint and completes with an identical dataset; a job array
# of jobs/array.sbatch (3 shards, 1 task each) followed by jobs/merge.sbatch (a dependency
# on the array) writes the same dataset.
# usage: run_slurm.sh MOGRAS MPIEXEC "PREFLAGS" SOURCE_DIR WORK_DIR
set -euo pipefail
trap 'echo "$(basename "$0"): failed at line $LINENO: $BASH_COMMAND" >&2' ERR
mogras=$1 mpiexec=$2 preflags=$3 src=$4 work=$5
rm -rf "$work" && mkdir -p "$work" && cd "$work"
py=/usr/bin/python3
cluster=$work/cluster
cleanup() { bash "$src/cluster/slurm.sh" stop "$cluster" || true; }
trap cleanup EXIT
eval "$(bash "$src/cluster/slurm.sh" start "$cluster")"
"$mogras" -q make-body "$work/body.npz"
small=(--set 'objects.builtin=["can", "box"]' --set clips.procedural=3 --set scenes.count=4
       --set alignment.max_receptacles=2 --set clips.per_receptacle=2
       --set body.model="$work/body.npz" --set run.progress_interval=0 --set run.report=false)
export MOGRAS=$mogras MPIRUN_FLAGS=$preflags
# shellcheck disable=SC2086
OMP_NUM_THREADS=1 $mpiexec -n 2 $preflags "$mogras" -q run "$src/input/demo.toml" "${small[@]}" \
  --set run.output="$work/ref.h5"
same() {
  $py "$src/tests/regression/check_output.py" ref.h5 "$1" > "$1.check" ||
    { cat "$1.check"; echo "FAIL: $1 differs from the plain run"; exit 1; }
}
state() { scontrol show job "$1" 2> /dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p'; }
wait_state() {  # wait_state JOB STATE...: until the job is in one of the states (5 min)
  local job=$1
  shift
  for _ in $(seq 3000); do
    local s
    s=$(state "$job")
    for want in "$@"; do [ "$s" = "$want" ] && return 0; done
    sleep 0.1
  done
  echo "FAIL: job $job is $(state "$job"), expected $*"
  scontrol show job "$job"
  exit 1
}

# A normal job.
job=$(sbatch --parsable -n 2 -c 1 -D "$work" -o "$work/run-%j.log" "$src/jobs/run.sbatch" \
  "$src/input/demo.toml" "${small[@]}" --set run.output="$work/run.h5")
wait_state "$job" COMPLETED FAILED CANCELLED TIMEOUT
[ "$(state "$job")" = COMPLETED ] || { cat "run-$job.log"; echo "FAIL: the job $(state "$job")"; exit 1; }
same run.h5
echo "normal job $job: completed, identical to the plain run"

# A job signalled before its time limit: stops, requeues, continues, completes.
job=$(sbatch --parsable -n 2 -c 1 -D "$work" -o "$work/req-%j.log" "$src/jobs/requeue.sbatch" \
  "$src/input/demo.toml" "${small[@]}" --set run.output="$work/req.h5")
for _ in $(seq 3000); do
  [ "$(cat "$work"/req.h5.checkpoint/attempt-*.bin 2> /dev/null | wc -c)" -gt 0 ] && break
  sleep 0.1
done
scancel --batch --signal=USR1 "$job"
# SLURM holds a requeued job back for a while (its begin time); the test lets it start as soon
# as the node is clean again (earlier, the new start finds the old credential revoked).
wait_state "$job" PENDING COMPLETED FAILED CANCELLED TIMEOUT
if [ "$(state "$job")" = PENDING ]; then
  for _ in $(seq 600); do
    [ "$(sinfo -h -N -o %T | head -n 1)" = idle ] && break
    sleep 0.1
  done
  sleep 2
  scontrol update JobId="$job" StartTime=now
fi
wait_state "$job" COMPLETED FAILED CANCELLED TIMEOUT
log="req-$job.log"
[ "$(state "$job")" = COMPLETED ] || { cat "$log"; echo "FAIL: the requeued job $(state "$job")"; exit 1; }
grep -q "mogras ended with status 4" "$log" && grep -q "requeued to continue" "$log" &&
  grep -q "restart count 1" "$log" && grep -q "restart: [1-9][0-9]* of 4 scenes already committed" "$log" ||
  { cat "$log"; echo "FAIL: the job was not stopped, requeued and continued"; exit 1; }
same req.h5
[ ! -e req.h5.checkpoint ] || { echo "FAIL: checkpoint left"; exit 1; }
echo "signalled job $job: status 4, requeued, continued, identical to the plain run"
# A job array over 3 shards, then the merge once every shard has succeeded.
array=$(sbatch --parsable --array=0-2 -n 1 -c 1 -D "$work" -o "$work/array-%A_%a.log" \
  "$src/jobs/array.sbatch" 3 "$src/input/demo.toml" "${small[@]}" --set run.output="$work/arr.h5")
merge=$(sbatch --parsable --dependency=afterok:"$array" -n 2 -c 1 -D "$work" \
  -o "$work/merge-%j.log" "$src/jobs/merge.sbatch" "$work/arr.h5" 3)
wait_state "$merge" COMPLETED FAILED CANCELLED TIMEOUT
[ "$(state "$merge")" = COMPLETED ] ||
  { cat "$work"/array-*.log "merge-$merge.log"; echo "FAIL: the merge job $(state "$merge")"; exit 1; }
for i in 0 1 2; do
  grep -q "shard $i/3" "array-${array}_$i.log" ||
    { cat "array-${array}_$i.log"; echo "FAIL: array task $i did not run shard $i/3"; exit 1; }
done
same arr.h5
echo "array job $array (3 shards) and merge job $merge: identical to the plain run"
echo "run_slurm: all checks passed"
