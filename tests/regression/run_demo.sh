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

# Sequences: the filter's counts per scene equal the drop reasons recorded, every grasp has one
# sample, kept samples own consecutive frames with consistent contact offsets, and the run
# summary counts what the file holds. Then the h5py example of docs/output-format.md runs and
# the kept samples are checked against the stated bounds.
$py - <<'PY'
import h5py, re, sys
import numpy as np
f = h5py.File("np2.h5")
s, sc, fr = f["sequences"], f["scenes"], f["sequence_frames"]
names = sc.attrs["sequence_drop_names"]
names = (names.decode() if isinstance(names, bytes) else names).split(",")
reason = s["drop_reason"].asstr()[:]
rows = s["scene_row"][:]
drops = sc["sequence_drops"][:]
bad = []
for r in range(len(sc["id"])):
    got = [int(np.sum((rows == r) & (reason == n))) for n in names]
    if got != list(drops[r]): bad.append(("scene", r, got, list(drops[r])))
    if sc["sequences"][r] != drops[r].sum() or sc["sequences_kept"][r] != drops[r][0]:
        bad.append(("totals", r))
if len(reason) != len(f["grasps/success"]): bad.append(("one per grasp",))
kept = s["kept"][:] == 1
if not np.array_equal(kept, reason == "kept"): bad.append(("kept flag",))
if kept.sum() == 0: bad.append(("nothing kept",))
nf = s["num_frames"][:]
if np.any(nf[~kept] != 0) or np.any(s["first_frame"][:][~kept] != -1): bad.append(("dropped frames",))
if nf.sum() != len(fr["segment"]): bad.append(("frame count",))
if np.any(nf[kept] != (s["walk_frames"][:] + s["infill_frames"][:] + s["grasp_frames"][:])[kept]):
    bad.append(("segments",))
first = fr["first_contact"][:]
tot = fr["num_object_contacts"][:] + fr["num_floor_contacts"][:]
if np.any(first[1:] != (first + tot)[:-1]) or first[-1] + tot[-1] != len(f["sequence_contacts/vertex"]):
    bad.append(("contact offsets",))
seqrow = fr["sequence_row"][:]
for i in np.flatnonzero(kept):
    lo, n = s["first_frame"][i], s["num_frames"][i]
    if np.any(seqrow[lo:lo + n] != i): bad.append(("sequence_row", i))
    seg = fr["segment"][lo:lo + n]
    w, m = s["walk_frames"][i], s["infill_frames"][i]
    if np.any(seg[:w] != 0) or np.any(seg[w:w + m] != 1) or np.any(seg[w + m:] != 2):
        bad.append(("segment", i))
line = [l for l in open("np2.log") if "sequences:" in l][-1]
m = re.search(r"sequences: (\d+) of (\d+) kept", line)
if not m or (int(m.group(1)), int(m.group(2))) != (int(kept.sum()), len(kept)):
    bad.append(("summary", line))
print("sequences:", int(kept.sum()), "of", len(kept), "kept;", "FAIL" if bad else "ok", bad[:5])
sys.exit(1 if bad else 0)
PY
# Splits (docs/dataset.md): every scene in one split, with the counts of the demo's weights
# 6 / 1 / 1 (6 scenes: 4 / 1 / 1) and of the paper's object weights 37 / 4 / 6 (3 objects:
# 2 / 0 / 1), and every placed object of the split of its scene,
# so the object sets used by the splits are disjoint. (np1 = np2 is checked above.)
$py - <<'PY'
import h5py, sys
import numpy as np
f = h5py.File("np2.h5")
g = f["splits"].attrs
names = g["names"].decode() if isinstance(g["names"], bytes) else g["names"]
src = g["source"].decode() if isinstance(g["source"], bytes) else g["source"]
ss, osp = f["scenes/split"][:], f["objects/split"][:]
ap = f["approaches"]
obj, row = ap["object"][:], ap["scene_row"][:]
placed = obj >= 0
bad = []
if names != "train,val,test" or src != "proportions": bad.append(("attrs", names, src))
if not np.allclose(g["proportions"], np.array([6, 1, 1]) / 8): bad.append(("proportions",))
if not np.allclose(g["object_proportions"], np.array([37, 4, 6]) / 47): bad.append(("objects",))
if list(np.bincount(ss, minlength=3)) != [4, 1, 1]: bad.append(("scene counts", list(ss)))
if list(np.bincount(osp, minlength=3)) != [2, 0, 1]: bad.append(("object counts", list(osp)))
if np.any(osp[obj[placed]] != ss[row[placed]]): bad.append(("object of another split",))
used = [set(obj[placed & (ss[row] == s)].tolist()) for s in range(3)]
if used[0] & used[2] or not used[0]: bad.append(("object sets", used))
gs = f["grasps"]
if np.any(osp[obj[gs["approach_row"][:]]] != ss[gs["scene_row"][:]]): bad.append(("grasps",))
print("splits: scenes", list(np.bincount(ss, minlength=3)), "objects used per split", used,
      "FAIL" if bad else "ok", bad)
sys.exit(1 if bad else 0)
PY
# Statistics (docs/dataset.md): /statistics equals the counts and figures recomputed here from
# the other tables with numpy, per split and for all; the run printed the same table.
$py - <<'PY'
import h5py, sys
import numpy as np
f = h5py.File("np2.h5")
st, seq, gs = f["statistics"], f["sequences"], f["grasps"]
dec = lambda a: [x.decode() if isinstance(x, bytes) else x for x in a]
ss, osp = f["scenes/split"][:], f["objects/split"][:]
split = ss[seq["scene_row"][:]]
kept = seq["kept"][:] == 1
reason = np.array(dec(seq["drop_reason"][:]))
gsplit = ss[gs["scene_row"][:]]
figures = ["scene_depth", "inside_fraction", "object_depth", "surface_depth", "surface_fraction",
           "sole_gap", "walk_skating", "infill_skating", "max_velocity_jump",
           "max_acceleration_jump", "ik_error"]
bad = []
assert dec(st["split"][:]) == ["train", "val", "test", "all"]
for k, name in enumerate(["train", "val", "test", "all"]):
    ins = split == k if k < 3 else np.ones(len(split), bool)
    sel = ins & kept
    want = {
        "scenes": int((ss == k).sum()) if k < 3 else len(ss),
        "objects": int((osp == k).sum()) if k < 3 else len(osp),
        "attempted": int(ins.sum()), "samples": int(sel.sum()),
        "frames": int(seq["num_frames"][:][sel].sum()),
        "scenes_with_samples": len(set(seq["scene_row"][:][sel].tolist())),
        "objects_used": len(set(seq["object"][:][sel & (seq["object"][:] >= 0)].tolist())),
        "grasps": int((gsplit == k).sum()) if k < 3 else len(gsplit),
        "grasp_successes": int(gs["success"][:][(gsplit == k) if k < 3 else slice(None)].sum()),
    }
    for d in ["grasp_limits", "scene_penetration", "velocity_jump", "foot_skating"]:
        want["drop_" + d] = int((ins & (reason == d)).sum())
    n = max(int(sel.sum()), 1)
    want["mean_frames"] = seq["num_frames"][:][sel].sum() / n
    want["mean_seconds"] = (seq["num_frames"][:][sel] / seq["fps"][:][sel]).sum() / n
    for c in figures:
        v = seq[c][:][sel]
        want[c + "_mean"] = v.mean() if len(v) else 0.0
        want[c + "_max"] = v.max() if len(v) else 0.0
    for key, w in want.items():
        got = st[key][k]
        if not np.isclose(got, w, rtol=1e-12, atol=1e-15): bad.append((name, key, got, w))
log = open("np2.log").read()
if "statistics per split" not in log or " all " not in log: bad.append(("not printed",))
print("statistics:", [int(x) for x in st["samples"][:]], "samples,",
      [int(x) for x in st["frames"][:]], "frames (train, val, test, all)",
      "FAIL" if bad else "ok", bad[:5])
sys.exit(1 if bad else 0)
PY
# The page for dataset users: every python example of docs/dataset.md runs on this output (and
# on its export for learned grasp models).
"$mogras" -q export np2.h5 -o gnet.h5
$py "$src/tests/checks/run_doc_examples.py" "$src/docs/dataset.md" output/demo.h5="$work/np2.h5" \
  output/demo_gnet.h5="$work/gnet.h5"
sed -n '/<!-- sequence-example -->/,/^```$/p' "$doc" | sed '1,2d;$d' > sequence_example.py
[ -s sequence_example.py ] || { echo "FAIL: no sequence example in $doc"; exit 1; }
$py sequence_example.py np2.h5
# Kept samples meet the stated bounds (tests/bench/sequence_acceptance.py: both ends' velocity
# jumps within the walk's own, planted soles within 2.5 cm/s, every frame within the walk's
# scene limits, grasp frames = /grasps, the pelvis never moving back, the feet within 5 mm of
# the local floor surface), in clean rooms and in scan-like ones (decimated warped floors, holes,
# floor-labelled clutter).
$py "$src/tests/bench/sequence_acceptance.py" np2.h5
OMP_NUM_THREADS=2 "$mogras" -q run "$src/input/demo.toml" "${small[@]}" \
  --set procedural.scan_like=true --set run.output="$work/scan.h5"
$py "$src/tests/bench/sequence_acceptance.py" scan.h5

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
