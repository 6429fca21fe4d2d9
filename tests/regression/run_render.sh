#!/usr/bin/env bash
# End-to-end of `mogras render` (docs/pictures.md): a small run, then previews from its output
# file alone: a grasp in three views, a sequence strip, one frame in three views, a scene, and
# several grasps at once shared among 2 ranks into a folder. Each PNG is read back (png_probe):
# its size follows from the options, and it shows the object (yellow) and the body (skin).
# The same samples as PLY / OBJ meshes (--export). Then the refusals: a row that does not exist, a dropped sequence, a file that is not an
# output (status 2, no picture).
# usage: run_render.sh MOGRAS PNG_PROBE MPIEXEC "PREFLAGS" SOURCE_DIR WORK_DIR
set -euo pipefail
trap 'echo "$(basename "$0"): failed at line $LINENO: $BASH_COMMAND" >&2' ERR
mogras=$1 probe=$2 mpiexec=$3 preflags=$4 src=$5 work=$6
rm -rf "$work" && mkdir -p "$work" && cd "$work"
py=/usr/bin/python3
"$mogras" -q make-body "$work/body.npz"
# shellcheck disable=SC2086
OMP_NUM_THREADS=1 $mpiexec -n 2 $preflags "$mogras" -q run "$src/input/demo.toml" \
  --set 'objects.builtin=["can", "box"]' --set clips.procedural=3 --set scenes.count=3 \
  --set alignment.max_receptacles=2 --set clips.per_receptacle=2 \
  --set body.model="$work/body.npz" --set run.progress_interval=0 --set run.output="$work/run.h5"
read -r grasp seq dropped ngrasps < <($py -c "
import h5py, numpy as np
f = h5py.File('run.h5')
ok = np.nonzero(f['grasps/success'][:])[0]
kept = np.nonzero(f['sequences/kept'][:])[0]
drop = np.nonzero(f['sequences/kept'][:] == 0)[0]
print(ok[0], kept[0], drop[0] if len(drop) else -1, len(f['grasps/success']))")
# Yellow object (240, 200, 40) and skin (222, 184, 150), shaded: generous tolerances.
object=(--colour 235 195 40 45 15)
skin=(--colour 205 170 138 40 300)
skin_small=(--colour 205 170 138 40 60)  # one frame in three small views

"$mogras" render run.h5 --grasp "$grasp" -o grasp.png --width 200 --height 160
"$probe" grasp.png --size $((3 * 206 + 6)) $((26 + 160 + 22 + 6)) "${object[@]}" "${skin[@]}"
"$mogras" render run.h5 --sequence "$seq" --frames 4 -o strip.png --width 120 --height 160
# each frame of a strip is framed around its body (~750 skin pixels; framing the whole walk: <100)
"$probe" strip.png --size $((4 * 126 + 6)) $((26 + 160 + 22 + 6)) "${skin[@]}"
"$mogras" render run.h5 --sequence "$seq" --frame 0 -o frame.png --width 120 --height 100
"$probe" frame.png --size $((3 * 126 + 6)) $((26 + 100 + 22 + 6)) "${skin_small[@]}"
"$mogras" render run.h5 --grasp "$grasp" --colours scan -o scan.png --width 120 --height 100
"$probe" scan.png --size $((3 * 126 + 6)) $((26 + 100 + 22 + 6)) "${skin_small[@]}"
"$mogras" render run.h5 --scene 0 -o scene.png --width 160 --height 120 --samples 2
"$probe" scene.png --size $((2 * 166 + 6)) $((26 + 120 + 22 + 6))
# Several pictures at once, shared among 2 ranks.
# shellcheck disable=SC2086
OMP_NUM_THREADS=1 $mpiexec -n 2 $preflags "$mogras" render run.h5 --grasp 0 1 2 -o many \
  --width 64 --height 48 --no-shadows
for k in 0 1 2; do "$probe" "many/grasp-$k.png" --size $((3 * 70 + 6)) $((26 + 48 + 22 + 6)); done
echo "render: grasp, strip, frame, scene and 3 grasps at 2 ranks"

# The same samples as meshes: the body with the run's vertex count, the object, a scene crop;
# a sequence as one body per frame.
"$mogras" render run.h5 --grasp "$grasp" --export meshes --scene-crop 0.5
"$mogras" render run.h5 --sequence "$seq" --export frames --format obj
$py - "$grasp" "$seq" <<'PY'
import h5py, os, sys
f = h5py.File("run.h5")
nv = int(f.attrs["body_vertices"])
def ply_vertices(p):
    head = open(p, "rb").read(4096).split(b"end_header")[0].decode()
    return int([l for l in head.splitlines() if l.startswith("element vertex")][0].split()[2])
bad = []
if ply_vertices("meshes/body.ply") != nv: bad.append("body.ply vertex count")
if ply_vertices("meshes/object.ply") < 8: bad.append("object.ply")
if ply_vertices("meshes/scene_crop.ply") < 100: bad.append("scene_crop.ply")
q = int(sys.argv[2])
n = int(f["sequences/num_frames"][q])
objs = sorted(x for x in os.listdir("frames") if x.startswith("body_"))
if len(objs) != n: bad.append(f"{len(objs)} frame meshes for {n} frames")
v = sum(1 for l in open("frames/" + objs[-1]) if l.startswith("v "))
if v != nv: bad.append(f"{objs[-1]}: {v} vertices, expected {nv}")
print("exported meshes:", bad or "consistent")
sys.exit(1 if bad else 0)
PY

refused() {  # refused PATTERN ARGS...: status 2, the message, no picture
  local pattern=$1 rc=0
  shift
  local out=(-o refused.png)
  for a in "$@"; do [ "$a" = --export ] && out=(); done
  "$mogras" render "$@" "${out[@]}" > refused.log 2>&1 || rc=$?
  [ "$rc" -eq 2 ] && grep -q -- "$pattern" refused.log ||
    { echo "FAIL: render $*: status $rc, expected 2 and '$pattern'"; cat refused.log; exit 1; }
  [ ! -e refused.png ] || { echo "FAIL: render $* wrote a picture"; exit 1; }
}
refused "no row $ngrasps" run.h5 --grasp "$ngrasps"
[ "$dropped" -lt 0 ] || refused "was dropped" run.h5 --sequence "$dropped"
refused "not an HDF5 file" body.npz --grasp 0
refused "expected 32 .. 4096" run.h5 --grasp 0 --width 5
refused "expected ply, obj or xdmf" run.h5 --grasp 0 --export x --format stl
refused "expected semantic or scan" run.h5 --grasp 0 --colours rainbow
echo "render refused: a missing row, a dropped sequence, not an output, a bad option"
