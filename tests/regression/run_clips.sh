#!/usr/bin/env bash
# End-to-end with a real motion-capture clip and the PETSc backend: the CMU walk
# (../shared/data/real/motions/cmu_walk_example.bvh) as the only clip, retargeted, aligned in
# demo rooms and ended in grasps solved by TAO (grasp.solver = "tao"), at 1 rank x 2 threads
# and 2 ranks x 1 thread: valid files, identical datasets, every approach from the BVH clip,
# grasps that meet the hard limits. Skips (exit 77) when ../shared is absent.
# usage: run_clips.sh MOGRAS MPIEXEC "PREFLAGS" SOURCE_DIR WORK_DIR SHARED_DIR
set -euo pipefail
trap 'echo "$(basename "$0"): failed at line $LINENO: $BASH_COMMAND" >&2' ERR
mogras=$1 mpiexec=$2 preflags=$3 src=$4 work=$5 shared=$6
bvh="$shared/data/real/motions/cmu_walk_example.bvh"
if [[ ! -f "$bvh" ]]; then
  echo "run_clips: $bvh not present, skipped"
  exit 77
fi
rm -rf "$work" && mkdir -p "$work" && cd "$work"
py=/usr/bin/python3

args=(--set clips.procedural=0 --set "clips.bvh=[\"$bvh\"]" --set grasp.solver=tao
      --set 'objects.builtin=["can", "apple", "cup"]' --set scenes.count=4
      --set run.progress_interval=0 --set placement.objects_per_approach=2)
# shellcheck disable=SC2086
OMP_NUM_THREADS=2 $mpiexec -n 1 $preflags "$mogras" run "$src/input/demo.toml" "${args[@]}" \
  --set run.output="$work/np1.h5"
# shellcheck disable=SC2086
OMP_NUM_THREADS=1 $mpiexec -n 2 $preflags "$mogras" run "$src/input/demo.toml" "${args[@]}" \
  --set run.output="$work/np2.h5"
$py "$src/tests/regression/check_output.py" np1.h5 np2.h5 --expect-skipped 0 --expect-approaches
$py - <<'PY'
import h5py, sys
f = h5py.File("np1.h5")
problems = []
clips = [x.decode() for x in f["clips/id"][:]]
if clips != ["bvh/cmu_walk_example"]:
    problems.append(f"clip library {clips}, expected the BVH walk alone")
if len(f["approaches/clip"]) == 0 or set(f["approaches/clip"][:]) != {0}:
    problems.append("no approach, or an approach not from the BVH clip")
cfg = f.attrs["config"]
cfg = cfg.decode() if isinstance(cfg, bytes) else cfg
if 'solver = "tao"' not in cfg:
    problems.append("the effective configuration does not name the TAO solver")
g = f["grasps"]
n, ok = len(g["success"]), int(g["success"][:].sum())
print(f"run_clips: {len(f['approaches/clip'])} approaches from the BVH walk, {ok} / {n} TAO grasps meet every limit")
if n == 0 or ok < 0.75 * n:
    problems.append(f"{ok} of {n} grasps meet the hard limits (expected at least 75 %)")
for p in problems:
    print("FAIL:", p)
sys.exit(1 if problems else 0)
PY
echo "run_clips: all checks passed"
