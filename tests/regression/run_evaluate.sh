#!/usr/bin/env bash
# `mogras evaluate` and `mogras baseline` end to end on a small demo run:
# - the dataset's own grasps (--self) on 1 and 2 ranks: the same report and per-sample rows;
#   the ground-truth contact rule is the one the dataset used (contact F1 exactly 1), the
#   dataset-grid and plane-floor figures equal the /grasps columns, exact <= fine <= coarse;
# - the dataset's grasps through .npz files and tools/npz_to_predictions.py score exactly as
#   --self (the converter and the predictions layout round-trip);
# - the scene-agnostic baseline: a predictions file, identical on 1 and 2 ranks, whose scene
#   penetration is clearly higher than the dataset's;
# - bad predictions: NaN, absurd, duplicated, unknown and missing samples are skipped one by
#   one with a reason naming the sample, a method with a misshapen column is skipped whole,
#   the others are scored; --strict fails; another dataset's file, a non-HDF5 predictions
#   file (exit 1) and a non-mogras dataset (exit 2) are refused.
# usage: run_evaluate.sh MOGRAS MPIEXEC "PREFLAGS" SOURCE_DIR WORK_DIR
set -euo pipefail
trap 'echo "$(basename "$0"): failed at line $LINENO: $BASH_COMMAND" >&2' ERR
mogras=$1 mpiexec=$2 preflags=$3 src=$4 work=$5
rm -rf "$work" && mkdir -p "$work" && cd "$work"
py=/usr/bin/python3

# shellcheck disable=SC2086
OMP_NUM_THREADS=2 $mpiexec -n 1 $preflags "$mogras" -q run "$src/input/demo.toml" \
  --set 'objects.builtin=["can", "apple", "box", "mug", "bowl"]' --set clips.procedural=6 \
  --set scenes.count=4 --set run.progress_interval=0 --set splits.train=2 --set splits.val=1 \
  --set splits.test=1 --set run.output="$work/run.h5"

# shellcheck disable=SC2086
OMP_NUM_THREADS=2 $mpiexec -n 1 $preflags "$mogras" evaluate run.h5 --self --split all \
  -o self1.json --csv self1.csv | tee self1.log
# shellcheck disable=SC2086
OMP_NUM_THREADS=1 $mpiexec -n 2 $preflags "$mogras" -q evaluate run.h5 --self --split all \
  -o self2.json --csv self2.csv
grep -q "Table 4" self1.log || { echo "FAIL: no table"; exit 1; }
cmp self1.csv self2.csv || { echo "FAIL: per-sample rows differ between 1 and 2 ranks"; exit 1; }
$py - <<'PY'
import csv, json
import h5py, numpy as np
a, b = json.load(open("self1.json")), json.load(open("self2.json"))
a.pop("timing"); b.pop("timing")
assert a == b, "reports differ between 1 and 2 ranks"
m = a["methods"][0]
assert m["name"] == "dataset" and m["scored"] == a["split_samples"] > 5, m
assert not m["skipped"], m["skipped"]
for kind in ("object_contact", "floor_contact"):
    for avg in ("micro", "macro"):
        for fig in ("precision", "recall", "f1"):
            assert m[kind][f"{avg}_{fig}"] == 1.0, (kind, avg, fig, m[kind])
f = h5py.File("run.h5")
rows = list(csv.DictReader(open("self1.csv")))
seq_grasp = f["sequences/grasp_row"][()]
nv = f.attrs["body_vertices"]
for r in rows:
    g = seq_grasp[int(r["sequence_row"])]
    grid, stored = float(r["scene_grid"]), f["grasps/scene_penetration"][g]
    assert abs(grid - stored) * nv <= 2.5, (r["sequence_row"], grid, stored)
    assert abs(float(r["floor"]) - f["grasps/floor_penetration"][g]) < 1e-8, r["sequence_row"]  # %.9g
    exact, fine, worst = float(r["scene_exact"]), float(r["scene_fine"]), float(r["scene_offset_worst"])
    assert exact <= fine + 1e-12 and float(r["scene_grid"]) <= worst + 1e-12, r
print("self: %d samples, grid %.4f%% worst %.4f%% exact %.4f%%, F1 1" % (
    len(rows), 100 * m["scene_penetration"], 100 * m["scene_penetration_offset_worst"],
    100 * m["scene_penetration_exact"]))

# The dataset's grasps as GOAL-style per-sample .npz files (a directory) and as one .npz.
import os
os.makedirs("npz", exist_ok=True)
seq = [int(r["sequence_row"]) for r in rows]
cols = {k: f["grasps/" + k][()][seq_grasp[seq]] for k in
        ("transl", "global_orient", "body_pose", "left_hand_pose", "right_hand_pose")}
for i, q in enumerate(seq):
    np.savez(f"npz/{q}.npz", transl=cols["transl"][i][None], global_orient=cols["global_orient"][i],
             body_pose=cols["body_pose"][i].reshape(21, 3), left_hand_pose=cols["left_hand_pose"][i],
             right_hand_pose=cols["right_hand_pose"][i].reshape(15, 3))
np.savez("all.npz", sequence_row=np.array(seq), **cols)
# A pickled object array: refused, never loaded.
np.savez("pickled.npz", sequence_row=np.array(seq), transl=np.array([{"x": 1}] * len(seq), dtype=object))
PY
$py "$src/tools/npz_to_predictions.py" run.h5 npz -o conv.h5 --method from_dir
$py "$src/tools/npz_to_predictions.py" run.h5 all.npz -o conv.h5 --method from_file --append
if $py "$src/tools/npz_to_predictions.py" run.h5 pickled.npz -o bad.h5 --method p 2> pickled.err; then
  echo "FAIL: a pickled npz was converted"; exit 1
fi
grep -q "object arrays are not read" pickled.err || { cat pickled.err; exit 1; }
"$mogras" -q evaluate run.h5 --self --predictions conv.h5 --split all -o conv.json
$py - <<'PY'
import json
r = json.load(open("conv.json"))
ms = {m["name"]: m for m in r["methods"]}
assert sorted(ms) == ["dataset", "from_dir", "from_file"], sorted(ms)
for name in ("from_dir", "from_file"):
    a, b = dict(ms["dataset"]), dict(ms[name])
    for k in ("name", "description"):
        a.pop(k); b.pop(k)
    assert a == b, (name, [k for k in a if a[k] != b[k]])
print("npz round trip: both conversions score exactly as --self")
PY

# The scene-agnostic ablation.
# shellcheck disable=SC2086
OMP_NUM_THREADS=2 $mpiexec -n 1 $preflags "$mogras" baseline run.h5 -o base1.h5 --split all | tee base.log
# shellcheck disable=SC2086
OMP_NUM_THREADS=1 $mpiexec -n 2 $preflags "$mogras" -q baseline run.h5 -o base2.h5 --split all
"$mogras" -q evaluate run.h5 --self --predictions base1.h5 --split all -o base.json | tee base_table.txt
$py - <<'PY'
import json
import h5py, numpy as np
a, b = h5py.File("base1.h5"), h5py.File("base2.h5")
g, h = a["methods/scene_agnostic"], b["methods/scene_agnostic"]
assert sorted(g) == sorted(h)
for k in g:
    assert np.array_equal(g[k][()], h[k][()]), k
assert a.attrs["dataset_fingerprint"] == b.attrs["dataset_fingerprint"]
r = json.load(open("base.json"))
ms = {m["name"]: m for m in r["methods"]}
own, blind = ms["dataset"], ms["scene_agnostic"]
assert blind["scored"] == own["scored"], (blind["scored"], own["scored"])
for k in ("scene_penetration", "scene_penetration_offset_worst", "scene_penetration_exact"):
    assert blind[k] > 2 * own[k] + 0.002, (k, own[k], blind[k])
print("baseline: scene %.3f%% vs dataset %.3f%%" % (100 * blind["scene_penetration"],
                                                    100 * own["scene_penetration"]))
PY

# Bad predictions.
$py - <<'PY'
import h5py, numpy as np, json
r = json.load(open("self1.json"))
f = h5py.File("run.h5")
kept = f["sequences/kept"][()]
samples = np.flatnonzero(kept == 1)
dropped = np.flatnonzero(kept != 1)
g = f["sequences/grasp_row"][()]
src = {k: f["grasps/" + k][()] for k in
       ("transl", "global_orient", "body_pose", "left_hand_pose", "right_hand_pose")}
with h5py.File("bad.h5", "w") as out:
    out.attrs["predictions_version"] = np.int64(1)
    m = out.create_group("methods/bad")
    rows = [samples[0], samples[1], samples[2], samples[3], samples[0], 99999]
    if dropped.size:
        rows.append(dropped[0])
    rows = np.array(rows, np.int64)
    m["sequence_row"] = rows
    safe = np.where(rows < kept.size, rows, samples[0])
    for k, v in src.items():
        m[k] = v[g[safe]].astype(np.float32 if k == "body_pose" else np.float64)
    m["body_pose"][1, 4] = np.nan        # sample 1: NaN
    m["transl"][2, 0] += 10.0            # sample 2: 10 m from its object
    m["global_orient"][3] = [40.0, 0, 0] # sample 3: absurd rotation
    w = out.create_group("methods/wrong_shape")
    w["sequence_row"] = samples[:2]
    for k, v in src.items():
        w[k] = v[g[samples[:2]]]
    del w["body_pose"]
    w["body_pose"] = np.zeros((2, 21))
with h5py.File("other.h5", "w") as out:
    out.attrs["predictions_version"] = np.int64(1)
    out.attrs["dataset_fingerprint"] = "0123456789abcdef"
    out.create_group("methods/x")
open("samples.txt", "w").write(" ".join(str(s) for s in samples[:4]))
PY
"$mogras" -q evaluate run.h5 --predictions bad.h5 --split all -o bad.json | tee bad.log
$py - <<'PY'
import json
r = json.load(open("bad.json"))
s0, s1, s2, s3 = map(int, open("samples.txt").read().split())
ms = {m["name"]: m for m in r["methods"]}
bad, wrong = ms["bad"], ms["wrong_shape"]
assert bad["scored"] == 1, bad["scored"]  # only sample 0, once
reasons = {}
for s in bad["skipped"]:
    reasons.setdefault(s["sequence_row"], []).append(s["reason"])
assert any("non-finite value in body_pose" in x for x in reasons[s1]), reasons[s1]
assert any("from the object" in x for x in reasons[s2]), reasons[s2]
assert any("joint rotation" in x for x in reasons[s3]), reasons[s3]
assert any("predicted twice" in x for x in reasons[s0]), reasons[s0]
assert any("not a row of /sequences" in x for x in reasons[99999]), reasons
n_missing = sum(1 for s in bad["skipped"] if s["reason"] == "no prediction")
assert n_missing == r["split_samples"] - 4, (n_missing, r["split_samples"])
assert wrong["scored"] == 0 and any("body_pose has shape (2, 21)" in s["reason"] for s in wrong["skipped"]), wrong["skipped"][:2]
print("bad predictions: skipped with reasons, sample", s0, "scored")
PY
grep -q "skipped" bad.log
if "$mogras" -q evaluate run.h5 --predictions bad.h5 --split all --strict 2> strict.err; then
  echo "FAIL: --strict accepted skipped samples"; exit 1
fi
grep -q "(--strict;" strict.err || { cat strict.err; exit 1; }
set +e
"$mogras" -q evaluate run.h5 --predictions other.h5 2> other.err; rc_other=$?
echo "not hdf5" > notes.txt
"$mogras" -q evaluate run.h5 --predictions notes.txt 2> nothdf.err; rc_nothdf=$?
"$mogras" -q evaluate notes.txt --self 2> notmogras.err; rc_notmogras=$?
"$mogras" -q evaluate run.h5 2> nomethod.err; rc_nomethod=$?
"$mogras" -q evaluate run.h5 --self --split val 2> val.err; rc_val=$?
# shorten IN OUT COLUMN (h5_edit.sh): a copy of IN with COLUMN one row short.
source "$(dirname "${BASH_SOURCE[0]}")/h5_edit.sh"
shorten run.h5 short.h5 scenes/occupied_voxels
"$mogras" -q evaluate short.h5 --self 2> short.err; rc_short=$?
shorten run.h5 shortseq.h5 sequences/object_yaw
"$mogras" -q evaluate shortseq.h5 --self 2> shortseq.err; rc_shortseq=$?
set -e
[ $rc_short -eq 1 ] && grep -q "/scenes/occupied_voxels has" short.err || { cat short.err; exit 1; }
[ $rc_shortseq -eq 1 ] && grep -q "/sequences/object_yaw has" shortseq.err || { cat shortseq.err; exit 1; }
[ $rc_other -eq 1 ] && grep -q "predictions for another dataset" other.err || { cat other.err; exit 1; }
[ $rc_nothdf -eq 1 ] && grep -q "not an HDF5 file" nothdf.err || { cat nothdf.err; exit 1; }
[ $rc_notmogras -eq 2 ] && grep -q "not an HDF5 file" notmogras.err || { cat notmogras.err; exit 1; }
[ $rc_nomethod -eq 2 ] && grep -q "\-\-self or \-\-predictions" nomethod.err || { cat nomethod.err; exit 1; }
[ $rc_val -eq 1 ] && grep -q "no kept sample in split val" val.err || { cat val.err; exit 1; }
echo "evaluate: all checks passed"
