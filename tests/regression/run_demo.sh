#!/usr/bin/env bash
# End-to-end: `mogras run input/demo.toml` at 1 rank x 2 threads and 2 ranks x 1 thread must
# both produce a valid file and identical datasets. Also checks --version/--help and that a
# bad configuration fails cleanly without touching an existing output file.
# usage: run_demo.sh MOGRAS MPIEXEC "PREFLAGS" SOURCE_DIR WORK_DIR
set -euo pipefail
trap 'echo "$(basename "$0"): failed at line $LINENO: $BASH_COMMAND" >&2' ERR
mogras=$1 mpiexec=$2 preflags=$3 src=$4 work=$5
rm -rf "$work" && mkdir -p "$work" && cd "$work"
py=/usr/bin/python3

# A smaller library than the demo's (the object SDFs dominate start-up), same stages.
# Broken clip and object sources are recorded in /library_failures and the run goes on.
amass="$src/tests/data/amass"
small=(--set 'objects.builtin=["can", "apple", "box"]' --set clips.procedural=6
       --set scenes.count=6 --set run.progress_interval=0
       --set "clips.amass=[\"$amass/babel_long_poses.npz\", \"$amass/broken_missing_trans_poses.npz\"]"
       --set "clips.bvh=[\"$work/missing.bvh\"]" --set "objects.files=[\"$work/missing.ply\"]")
# shellcheck disable=SC2086
OMP_NUM_THREADS=2 $mpiexec -n 1 $preflags "$mogras" run "$src/input/demo.toml" "${small[@]}" \
  --set run.output="$work/np1.h5"
# shellcheck disable=SC2086
OMP_NUM_THREADS=1 $mpiexec -n 2 $preflags "$mogras" run "$src/input/demo.toml" "${small[@]}" \
  --set run.output="$work/np2.h5" | tee np2.log
$py "$src/tests/regression/check_output.py" np1.h5 np2.h5 --expect-skipped 0 --expect-approaches
# Every dataset and attribute is documented in docs/output-format.md and every documented one
# exists; the same file against the documentation without the /grasps/success row must fail.
doc="$src/docs/output-format.md"
$py "$src/tests/checks/check_output_doc.py" np1.h5 "$doc"
grep -v '^| `success` |' "$doc" > doc_minus_one.md
[ "$(wc -l < doc_minus_one.md)" -eq $(($(wc -l < "$doc") - 1)) ] || { echo "FAIL: no success row"; exit 1; }
if $py "$src/tests/checks/check_output_doc.py" np1.h5 doc_minus_one.md > doc_minus_one.log; then
  echo "FAIL: an undocumented dataset passed the output documentation check"; exit 1
fi
grep -q "dataset /grasps/success is in np1.h5 but not documented" doc_minus_one.log ||
  { echo "FAIL: output documentation check"; cat doc_minus_one.log; exit 1; }
# The run summary counts what the file holds.
$py - <<'PY'
import h5py, re, sys
f = h5py.File("np2.h5")
line = [l for l in open("np2.log") if "done:" in l][-1]
m = re.search(r"(\d+) approaches, (\d+) grasps \((\d+) meet every hard limit\)", line)
want = (len(f["approaches/clip"]), len(f["grasps/success"]), int(f["grasps/success"][:].sum()))
print("run summary:", line.strip())
sys.exit(0 if m and tuple(map(int, m.groups())) == want and want[1] > 0 else 1)
PY
$py - <<'PY'
import h5py, sys
f = h5py.File("np1.h5")
fails = [x.decode() for x in f["library_failures/file"][:]]
kinds = [x.decode() for x in f["library_failures/kind"][:]]
reasons = [x.decode() for x in f["library_failures/reason"][:]]
clips = [x.decode() for x in f["clips/id"][:]]
ok = (any(p.endswith("broken_missing_trans_poses.npz") for p in fails)
      and any(p.endswith("missing.bvh") for p in fails)
      and any(p.endswith("missing.ply") and k == "object" for p, k in zip(fails, kinds))
      and any("trans" in r for r in reasons)
      and "amass/babel_long_poses" in clips and len(clips) == 7)
if not ok:
    print("FAIL: library failures / clips:", list(zip(kinds, fails, reasons)), clips)
    sys.exit(1)
PY

# The CLI answers --version and --help.
"$mogras" --version | grep -q "mogras [0-9]"
"$mogras" run --help | grep -q "CONFIG"

# A bad key fails with a suggestion, and leaves an existing output file untouched.
cp np1.h5 keep.h5
sum_before=$(md5sum keep.h5 | cut -d' ' -f1)
if "$mogras" run "$src/input/demo.toml" --set run.output="$work/keep.h5" \
     --set collision.voxel_sise=0.1 2> err.txt; then
  echo "FAIL: bad configuration accepted"; exit 1
fi
grep -q "did you mean 'collision.voxel_size'" err.txt || { echo "FAIL: no suggestion"; cat err.txt; exit 1; }
[ "$(md5sum keep.h5 | cut -d' ' -f1)" = "$sum_before" ] || { echo "FAIL: output modified"; exit 1; }
# A body model that cannot be loaded stops the run before any scene work, naming the file.
rc=0
"$mogras" run "$src/input/demo.toml" "${small[@]}" --set run.output="$work/keep.h5" \
  --set body.model="$work/no_such_model.npz" 2> body.err || rc=$?
[ "$rc" -eq 2 ] || { echo "FAIL: bad body model exit status $rc"; exit 1; }
grep -q "no_such_model.npz" body.err || { echo "FAIL: body error does not name the file"; exit 1; }
[ "$(md5sum keep.h5 | cut -d' ' -f1)" = "$sum_before" ] || { echo "FAIL: output modified"; exit 1; }
# The file records the body model of the run.
$py -c "import h5py,sys; a=h5py.File('np1.h5').attrs; sys.exit(0 if a['body_model'] in (b'built-in','built-in') and a['body_joints']==55 and a['body_vertices']>8000 else 1)"
echo "run_demo: all checks passed"
