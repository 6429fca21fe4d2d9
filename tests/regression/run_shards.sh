#!/usr/bin/env bash
# End-to-end shards and merge (docs/cluster.md, "Job arrays"): a reference run; the same
# configuration as 3 shards at different rank and thread counts, one of them stopped by
# SIGUSR1 and restarted from its checkpoint; `mogras merge` of the 3 shard files (given in
# another order) at 2 ranks and at 1 rank. Both merged datasets must equal the reference,
# value by value. Then what a merge must refuse: a missing shard, a shard twice, a shard
# of another configuration, a damaged shard file, a dataset given as a shard, a key that
# changes results - each a clear error, status 2, and no output written.
# usage: run_shards.sh MOGRAS MPIEXEC "PREFLAGS" SOURCE_DIR WORK_DIR
set -euo pipefail
trap 'echo "$(basename "$0"): failed at line $LINENO: $BASH_COMMAND" >&2' ERR
mogras=$1 mpiexec=$2 preflags=$3 src=$4 work=$5
rm -rf "$work" && mkdir -p "$work" && cd "$work"
py=/usr/bin/python3
"$mogras" -q make-body "$work/body.npz"
small=(--set 'objects.builtin=["can", "box"]' --set clips.procedural=3 --set scenes.count=5
       --set alignment.max_receptacles=2 --set clips.per_receptacle=2
       --set body.model="$work/body.npz" --set run.progress_interval=0 --set run.report=false)
run() {  # run NP THREADS OUTPUT [extra args...]
  local np=$1 th=$2 out=$work/$3
  shift 3
  # shellcheck disable=SC2086
  OMP_NUM_THREADS=$th exec $mpiexec -n "$np" $preflags "$mogras" run "$src/input/demo.toml" \
    "${small[@]}" --set run.output="$out" "$@"
}
merge() {  # merge NP OUTPUT SHARD... (status of mogras merge)
  local np=$1
  shift
  # shellcheck disable=SC2086
  OMP_NUM_THREADS=1 $mpiexec -n "$np" $preflags "$mogras" merge "$@"
}
same() {  # same FILE: equal to the reference
  $py "$src/tests/regression/check_output.py" ref.h5 "$1" > "$1.check" ||
    { cat "$1.check"; echo "FAIL: $1 differs from the single run"; exit 1; }
}
refused() {  # refused NAME PATTERN NP OUTPUT SHARD...: status 2, the message, no output
  local name=$1 pattern=$2 np=$3 out=$4
  shift 3
  local rc=0
  merge "$np" "$@" > "$name.log" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] && grep -q -- "$pattern" "$name.log" ||
    { echo "FAIL: merge with $name: status $rc, expected 2 and '$pattern'"; cat "$name.log"; exit 1; }
  [ ! -e "$out" ] || { echo "FAIL: merge with $name wrote $out"; exit 1; }
}

(run 2 1 ref.h5) > ref.log 2>&1
echo "reference: 5 scenes at 2 ranks"

# Shard 0 at 1 rank x 2 threads, shard 1 at 2 ranks, shard 2 (two scenes) at 1 rank stopped by
# SIGUSR1 once it has begun its first scene (it commits that one), and restarted at 2 ranks.
(run 1 2 out.h5 --shard 0/3) > s0.log 2>&1
(run 2 1 out.h5 --shard 1/3) > s1.log 2>&1
run 1 1 out.h5 --shard 2/3 > s2.log 2>&1 & pid=$!
for _ in $(seq 600); do
  [ -e out.h5.shard-2-of-3.checkpoint/attempt-1-rank-0.bin ] && break
  sleep 0.1
done
kill -USR1 "$pid"
rc=0; wait "$pid" || rc=$?
[ "$rc" -eq 4 ] || { echo "FAIL: shard 2/3 after SIGUSR1: exit status $rc, expected 4"; cat s2.log; exit 1; }
[ ! -e out.h5.shard-2-of-3 ] || { echo "FAIL: an interrupted shard wrote its file"; exit 1; }
(run 2 1 out.h5 --shard 2/3 --restart) > s2.restart.log 2>&1
grep -q "interrupted by SIGUSR1: [01] of 2 scenes are committed" s2.log ||
  { echo "FAIL: the shard's interruption message"; cat s2.log; exit 1; }
grep -q "restart: [01] of 2 scenes already committed" s2.restart.log ||
  { echo "FAIL: the shard's restart does not continue"; cat s2.restart.log; exit 1; }
echo "shard 2/3: interrupted (exit 4) and restarted at 2 ranks"
for i in 0 1 2; do
  [ -f out.h5.shard-$i-of-3 ] || { echo "FAIL: no shard file $i"; cat s$i.log; exit 1; }
  [ ! -e out.h5.shard-$i-of-3.checkpoint ] || { echo "FAIL: shard $i kept its checkpoint"; exit 1; }
  cat s$i*.log | grep -q "shard file written" ||
    { echo "FAIL: shard $i does not say it wrote its file"; exit 1; }
done
[ ! -e out.h5 ] || { echo "FAIL: a shard run wrote the dataset"; exit 1; }
# Every scene in exactly one shard (the shards' own summaries).
total=0
for i in 0 1 2; do
  n=$(cat s$i*.log | sed -n 's/.*done: \([0-9]*\) scenes.*/\1/p' | tail -1)
  total=$((total + n))
done
[ "$total" -eq 5 ] || { echo "FAIL: the shards hold $total scenes, expected 5"; exit 1; }

merge 2 merged2.h5 out.h5.shard-2-of-3 out.h5.shard-0-of-3 out.h5.shard-1-of-3 > m2.log 2>&1 ||
  { cat m2.log; echo "FAIL: merge at 2 ranks"; exit 1; }
same merged2.h5
merge 1 merged1.h5 out.h5.shard-*-of-3 --set output.compression=0 > m1.log 2>&1 ||
  { cat m1.log; echo "FAIL: merge at 1 rank"; exit 1; }
same merged1.h5
"$mogras" -q info merged2.h5 > info.txt || { cat info.txt; echo "FAIL: mogras info"; exit 1; }
"$mogras" -q info out.h5.shard-1-of-3 > shard-info.txt
grep -q "shard:     1/3 (2 of the catalogue's 5 scenes" shard-info.txt ||
  { cat shard-info.txt; echo "FAIL: mogras info of a shard file"; exit 1; }
echo "merged at 2 ranks and at 1 rank: identical to the single run"

refused missing "shard 1); give every" 2 bad.h5 out.h5.shard-0-of-3 out.h5.shard-2-of-3
refused twice "given twice" 1 bad.h5 out.h5.shard-0-of-3 out.h5.shard-1-of-3 \
  out.h5.shard-1-of-3 out.h5.shard-2-of-3
(run 1 1 other.h5 --shard 0/3 --set run.seed=7) > other.log 2>&1
refused other-config "different configurations" 1 bad.h5 other.h5.shard-0-of-3 \
  out.h5.shard-1-of-3 out.h5.shard-2-of-3
size=$(stat -c %s out.h5.shard-1-of-3)
head -c $((size - 100)) out.h5.shard-1-of-3 > cut.shard
refused cut "damaged or incomplete record" 2 bad.h5 out.h5.shard-0-of-3 cut.shard \
  out.h5.shard-2-of-3
rc=0; "$mogras" -q info cut.shard > cut-info.txt 2>&1 || rc=$?
[ "$rc" -eq 1 ] && grep -q "damaged or incomplete record" cut-info.txt ||
  { cat cut-info.txt; echo "FAIL: mogras info of a cut shard file: status $rc"; exit 1; }
refused dataset "expected a mogras shard file" 1 bad.h5 ref.h5
refused result-key "changes results" 1 bad.h5 out.h5.shard-*-of-3 --set grasp.scene_margin=0.01
# A merge never replaces its output with overwrite = false.
cp ref.h5 keep.h5
rc=0; merge 1 keep.h5 out.h5.shard-*-of-3 --set run.overwrite=false > keep.log 2>&1 || rc=$?
[ "$rc" -eq 2 ] && grep -q "exists" keep.log ||
  { echo "FAIL: merge onto an existing file with overwrite = false: status $rc"; cat keep.log; exit 1; }
cmp -s ref.h5 keep.h5 || { echo "FAIL: keep.h5 changed"; exit 1; }
echo "merge refused: a missing shard, a shard twice, another configuration, a cut file, a dataset, a result key, an existing output"
