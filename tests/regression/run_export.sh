#!/usr/bin/env bash
# `mogras export` end to end: a small demo run with three splits, exported on 1 and 2 ranks
# (the files must be equal), checked against the run's output with h5py
# (tests/regression/check_export.py) and against docs/export-format.md, the documented h5py
# snippet run on it; a ScanNet-layout run exported the same way; and the refusals: not a
# mogras output (exit 2), a file without sequences, a split without frames, conditions no
# frame meets, a scene that does not rebuild as stored (a tampered /scenes row; ScanNet folders
# replaced after the run) (exit 1), an existing export file and a bad option (exit 2).
# usage: run_export.sh MOGRAS MPIEXEC "PREFLAGS" SOURCE_DIR WORK_DIR
set -euo pipefail
trap 'echo "$(basename "$0"): failed at line $LINENO: $BASH_COMMAND" >&2' ERR
mogras=$1 mpiexec=$2 preflags=$3 src=$4 work=$5
rm -rf "$work" && mkdir -p "$work" && cd "$work"
py=/usr/bin/python3

# Four rooms: two train, one val (no object: the val split has none), one test.
# shellcheck disable=SC2086
OMP_NUM_THREADS=2 $mpiexec -n 1 $preflags "$mogras" -q run "$src/input/demo.toml" \
  --set 'objects.builtin=["can", "apple", "box", "mug", "bowl"]' --set clips.procedural=6 \
  --set scenes.count=4 --set run.progress_interval=0 --set splits.train=2 --set splits.val=1 \
  --set splits.test=1 --set run.output="$work/run.h5"

# shellcheck disable=SC2086
OMP_NUM_THREADS=2 $mpiexec -n 1 $preflags "$mogras" export run.h5 -o e1.h5 | tee e1.log
# shellcheck disable=SC2086
OMP_NUM_THREADS=1 $mpiexec -n 2 $preflags "$mogras" -q export run.h5 -o e2.h5
grep -q "export: .* frames (train / val / test" e1.log || { echo "FAIL: no summary"; exit 1; }
$py - <<'PY'
import h5py, numpy as np
a, b = h5py.File("e1.h5"), h5py.File("e2.h5")
def items(f):
    out = {}
    def visit(name, obj):
        out[name] = obj
    f.visititems(visit)
    return out
ia, ib = items(a), items(b)
assert sorted(ia) == sorted(ib), (sorted(ia), sorted(ib))
for obj_a, obj_b in [(a, b)] + [(ia[k], ib[k]) for k in ia]:
    assert sorted(obj_a.attrs) == sorted(obj_b.attrs), obj_a.name
    for k in obj_a.attrs:
        assert np.array_equal(obj_a.attrs[k], obj_b.attrs[k]), (obj_a.name, k)
    if isinstance(obj_a, h5py.Dataset):
        assert obj_a.dtype == obj_b.dtype and obj_a.shape == obj_b.shape, obj_a.name
        assert obj_a.chunks is not None and obj_a.chunks == obj_b.chunks, obj_a.name
        x, y = obj_a[()], obj_b[()]
        same = np.array_equal(x, y, equal_nan=True) if x.dtype.kind == "f" else np.array_equal(x, y)
        assert same, obj_a.name
assert a["crops/voxels"].compression == "gzip" and a["crops/bev"].compression == "gzip"
print("export np1 == np2:", len(ia), "objects")
PY
$py "$src/tests/regression/check_export.py" e1.h5 run.h5
$py "$src/tests/checks/check_output_doc.py" e1.h5 "$src/docs/export-format.md"
# The h5py snippet of docs/dataset.md ("Export for learned grasp models") on this file.
sed -n '/<!-- export-example -->/,/^```$/p' "$src/docs/dataset.md" | sed '1,2d;$d' > example.py
[ -s example.py ] || { echo "FAIL: no export example in docs/dataset.md"; exit 1; }
$py example.py e1.h5

# One split: its frames only, the same rows as in the full export.
"$mogras" -q export run.h5 -o test.h5 --split test
$py "$src/tests/regression/check_export.py" test.h5 run.h5
$py - <<'PY'
import h5py, numpy as np
a, t = h5py.File("e1.h5"), h5py.File("test.h5")
sel = a["frames/split"][:] == 2
assert sel.sum() == t["frames/split"].shape[0] > 0
for k in ("frame_row", "body_pose", "right_hand_pose", "inside_fraction"):
    assert np.array_equal(a["frames"][k][:][sel], t["frames"][k][:]), k
crops = a["frames/crop"][:][sel]
assert np.array_equal(a["crops/voxels"][sorted(set(crops.tolist()))], t["crops/voxels"][:])
PY

# A ScanNet-layout run (rooms written by synth-scenes, read back from disk): the export
# rebuilds its scenes from the folders; after the folders change it refuses.
# shellcheck disable=SC2086
$mpiexec -n 2 $preflags "$mogras" synth-scenes rooms --count 2 --seed 5
# shellcheck disable=SC2086
OMP_NUM_THREADS=2 $mpiexec -n 1 $preflags "$mogras" -q run "$src/input/scannet.toml" \
  --set scenes.root="$work/rooms" --set 'objects.builtin=["can", "apple", "box"]' \
  --set clips.procedural=6 --set clips.per_receptacle=3 --set alignment.max_receptacles=4 \
  --set alignment.max_per_receptacle=2 --set placement.objects_per_approach=1 \
  --set grasp.solver=lm --set run.progress_interval=0 --set splits.enabled=false \
  --set run.output="$work/scannet.h5"
"$mogras" -q export scannet.h5 -o scannet_export.h5 --voxel-extent 1 1.2 0.8 --bev-pixels 32 \
  --bev-size 1.5
$py "$src/tests/regression/check_export.py" scannet_export.h5 scannet.h5

# expect STATUS TEXT ARGS...: `mogras export ARGS` exits with STATUS and says TEXT.
expect() {
  local want=$1 text=$2 rc=0
  shift 2
  "$mogras" export "$@" > out.log 2>&1 || rc=$?
  if [ "$rc" -ne "$want" ] || ! grep -qF -- "$text" out.log; then
    echo "FAIL: mogras export $*: exit $rc (expected $want), expected '$text' in:"; cat out.log
    exit 1
  fi
}
expect 2 "no such file" missing.h5 -o x.h5
$py -c 'import h5py; h5py.File("foreign.h5", "w")["a"] = [1, 2, 3]'
expect 2 "not a mogras output" foreign.h5 -o x.h5
echo "plain text" > text.h5
expect 2 "not an HDF5 file" text.h5 -o x.h5
cp run.h5 noseq.h5
$py -c 'import h5py; f = h5py.File("noseq.h5", "a"); del f["sequences"]'
expect 1 "no /sequences table" noseq.h5 -o x.h5
expect 1 "no kept sequence in split val" run.h5 -o x.h5 --split val
expect 1 "meets the export conditions" run.h5 -o x.h5 --min-hand-contacts 100000
cp run.h5 tampered.h5
$py -c '
import h5py
f = h5py.File("tampered.h5", "a")
v = f["scenes/occupied_voxels"]
v[:] = v[:] + 1'
expect 1 "occupied voxels" tampered.h5 -o x.h5
# shorten IN OUT COLUMN (h5_edit.sh): a copy of IN with COLUMN one row short.
source "$(dirname "${BASH_SOURCE[0]}")/h5_edit.sh"
# A /scenes column one row short (it used to be read past its end): a clear error.
shorten run.h5 short.h5 scenes/num_faces
expect 1 "/scenes/num_faces has" short.h5 -o x.h5
# A /sequences column one row short (fps and object_yaw used to be read past their end).
for col in fps object_yaw; do
  shorten run.h5 short.h5 "sequences/$col"
  expect 1 "/sequences/$col has" short.h5 -o x.h5
done
rm -rf rooms
# shellcheck disable=SC2086
$mpiexec -n 2 $preflags "$mogras" synth-scenes rooms --count 2 --seed 6
expect 1 "the scene data or mogras changed since the run" scannet.h5 -o x.h5
expect 2 "export file exists" run.h5 -o e1.h5
expect 2 "bev_pixels" run.h5 -o y.h5 --bev-pixels 0
[ ! -e x.h5 ] && [ ! -e y.h5 ] || { echo "FAIL: a refused export left a file"; exit 1; }
ls ./*.tmp-* 2> /dev/null && { echo "FAIL: temporary files left"; exit 1; }
echo "run_export: all checks passed"
