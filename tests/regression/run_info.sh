#!/usr/bin/env bash
# `mogras info` end to end: on a small demo output (exit 0, the figures recomputed with h5py),
# on damaged copies of it (exit 1, each defect named), with splits added, and on files that
# are not mogras outputs (exit 2, the file named).
# usage: run_info.sh MOGRAS MPIEXEC "PREFLAGS" SOURCE_DIR WORK_DIR
set -euo pipefail
trap 'echo "$(basename "$0"): failed at line $LINENO: $BASH_COMMAND" >&2' ERR
mogras=$1 mpiexec=$2 preflags=$3 src=$4 work=$5
rm -rf "$work" && mkdir -p "$work" && cd "$work"
py=/usr/bin/python3

# shellcheck disable=SC2086
OMP_NUM_THREADS=2 $mpiexec -n 1 $preflags "$mogras" -q run "$src/input/demo.toml" \
  --set 'objects.builtin=["can", "apple", "box"]' --set clips.procedural=6 \
  --set scenes.count=4 --set run.progress_interval=0 --set splits.enabled=false \
  --set run.output="$work/good.h5"
# The same with the splits stage on (the default): its real /splits layout.
# shellcheck disable=SC2086
OMP_NUM_THREADS=2 $mpiexec -n 1 $preflags "$mogras" -q run "$src/input/demo.toml" \
  --set 'objects.builtin=["can", "apple", "box"]' --set clips.procedural=6 \
  --set scenes.count=4 --set run.progress_interval=0 --set run.output="$work/split_run.h5"

# expect STATUS FILE [ARGS...]: runs `mogras info`, checks the exit status, keeps the output.
expect() {
  local want=$1 file=$2 rc=0
  shift 2
  "$mogras" info "$file" "$@" > "$file.out" 2> "$file.err" || rc=$?
  if [ "$rc" -ne "$want" ]; then
    echo "FAIL: mogras info $file $*: exit $rc, expected $want"; cat "$file.out" "$file.err"
    exit 1
  fi
}
has() {  # has FILE TEXT: the text is in the file
  grep -qF -- "$2" "$1" || { echo "FAIL: '$2' not in $1:"; cat "$1"; exit 1; }
}

# A good file: exit 0, and the summary agrees with the file.
expect 0 good.h5
has good.h5.out "no problems found"
has good.h5.out "splits (none)"  # splits.enabled = false: every scene in train
has good.h5.out "schema version 2"
has good.h5.out "statistics per split (/statistics, recomputed from the tables)"
# The run with real splits: exit 0, per-split scene counts as in the file.
expect 0 split_run.h5
has split_run.h5.out "no problems found"
has split_run.h5.out "splits ("
expect 0 split_run.h5 --json
$py - split_run.h5 <<'PY'
import h5py, json, sys
import numpy as np
j = json.load(open(sys.argv[1] + ".out"))
f = h5py.File(sys.argv[1])
split = f["scenes/split"][:]
assert j["splits"]["source"] == "proportions" and len(j["splits"]["splits"]) == 3, j["splits"]
for k, row in enumerate(j["splits"]["splits"]):
    assert row["scenes"] == int((split == k).sum()), (k, row)
print("info on a run with splits:", [r["scenes"] for r in j["splits"]["splits"]])
PY
expect 0 good.h5 --config
has good.h5.out "[run]"
expect 0 good.h5 --json
$py - good.h5 <<'PY'
import h5py, json, sys
import numpy as np
j = json.load(open(sys.argv[1] + ".out"))
f = h5py.File(sys.argv[1])
assert j["problems"] == [], j["problems"]
assert j["schema_version"] == f.attrs["schema_version"]
cfg = f.attrs["config"]
assert j["config"] == (cfg.decode() if isinstance(cfg, bytes) else cfg)
for name, t in j["tables"].items():
    g = f[name]
    cols = [k for k in g if isinstance(g[k], h5py.Dataset)]
    assert t == {"rows": len(g[cols[0]]) if cols else 0, "columns": len(cols)}, (name, t)
s = f["sequences"]
kept = s["kept"][:] == 1
assert kept.sum() > 0, "the demo kept no sequence"
assert j["sequences"]["total"] == len(kept) and j["sequences"]["kept"] == kept.sum()
assert j["sequences"]["frames"] == len(f["sequence_frames/segment"])
reasons, counts = np.unique(s["drop_reason"].asstr()[:], return_counts=True)
assert j["sequences"]["by_outcome"] == dict(zip(reasons, counts.tolist()))
assert j["grasps"]["successes"] == int(f["grasps/success"][:].sum())
floats = [k for k in s if s[k].dtype.kind == "f" and s[k].ndim == 1]
assert sorted(j["quality"]) == sorted(floats) and "ik_error" in floats
for k in floats:
    v = s[k][:][kept]
    v = v[np.isfinite(v)]
    q = j["quality"][k]
    assert q["count"] == len(v) and np.isclose(q["median"], np.median(v)) and \
        q["min"] == v.min() and q["max"] == v.max(), (k, q)
assert j["splits"]["source"] == "none", j["splits"]
assert [r["scenes"] for r in j["splits"]["splits"]] == [len(f["scenes/id"]), 0, 0]
st = f["statistics"]
assert j["statistics_stored"] and [r["split"] for r in j["statistics"]] == ["train", "val", "test", "all"]
for k, r in enumerate(j["statistics"]):
    for c in ("scenes", "samples", "frames", "attempted", "objects_used", "grasp_successes"):
        assert r[c] == st[c][k], (k, c, r[c], st[c][k])
    assert r["quality"]["ik_error"]["max"] == st["ik_error_max"][k]
    assert r["drops"]["grasp_limits"] == st["drop_grasp_limits"][k]
print("info --json agrees with the file:", dict(kept=int(kept.sum()), of=len(kept)))
PY

# Damaged copies: each defect found and named, exit 1.
$py - good.h5 <<'PY'
import h5py, shutil, sys
import numpy as np
def copy(name):
    shutil.copy(sys.argv[1], name)
    return h5py.File(name, "r+")
def replace(g, name, data):
    attrs = dict(g[name].attrs)
    del g[name]
    g[name] = data
    g[name].attrs.update(attrs)
with copy("truncated.h5") as f:      # a column one row short
    replace(f["sequences"], "kept", f["sequences/kept"][:-1])
with copy("offsets.h5") as f:        # a kept sequence starting one frame late
    s = f["sequences"]
    i = np.flatnonzero(s["kept"][:] == 1)[0]
    ff = s["first_frame"][:]; ff[i] += 1; s["first_frame"][:] = ff
with copy("contacts.h5") as f:       # frame contact offsets not ending at the contact rows
    fr = f["sequence_frames"]
    c = fr["num_floor_contacts"][:]; c[-1] += 5; fr["num_floor_contacts"][:] = c
with copy("missing.h5") as f:        # a table gone
    del f["grasps"]
with copy("statistics.h5") as f:     # a stored statistic that the tables do not give
    n = f["statistics/samples"][:]; n[0] += 1; f["statistics/samples"][:] = n
with copy("augmentation.h5") as f:   # augmented points starting one row late
    a = f["augmentation"]
    fp = a["first_point"][:]; fp[1] += 1; a["first_point"][:] = fp
with copy("noaugmentation.h5") as f: # an output from before the augmentation stage
    del f["augmentation"], f["augmentation_points"]
with copy("index.h5") as f:          # an object row out of range
    o = f["sequences/object"][:]; o[0] = 99; f["sequences/object"][:] = o
# Splits in the layout of the splits stage: /scenes/split, /objects/split, /splits.
def drop_splits(f):  # (and the statistics per split, which came with them)
    for name in ("splits", "scenes/split", "objects/split", "statistics"):
        if name in f:
            del f[name]
def add_splits(f, cross):
    drop_splits(f)
    n = len(f["scenes/id"])
    split = (np.arange(n) % 3).astype(np.uint8)
    f["scenes/split"] = split
    s = f["sequences"]
    kept = s["kept"][:] == 1
    used = set(s["object"][:][kept].tolist())
    nobj = len(f["objects/id"])
    osplit = np.full(nobj, 255, np.uint8)
    for k in range(nobj):
        if k not in used:
            osplit[k] = k % 3
    if cross:  # the first kept sequence's object in another split than its scene
        i = np.flatnonzero(kept)[0]
        osplit[s["object"][i]] = (split[s["scene_row"][i]] + 1) % 3
    f["objects/split"] = osplit
    g = f.create_group("splits")
    g.attrs["names"] = np.bytes_("train,val,test")
    g.attrs["proportions"] = np.array([0.8, 0.05, 0.15])
    g.attrs["source"] = np.bytes_("proportions")
    want = []
    for k in range(3):
        rows = kept & (split[s["scene_row"][:]] == k)
        want.append(dict(name=["train", "val", "test"][k], scenes=int((split == k).sum()),
                         sequences_kept=int(rows.sum()),
                         frames=int(s["num_frames"][:][rows].sum()),
                         objects=int((osplit == k).sum())))
    return want
import json
with copy("nosplits.h5") as f:       # an output from before the splits stage
    drop_splits(f)
with copy("splits.h5") as f:
    json.dump(add_splits(f, False), open("splits.want", "w"))
with copy("crossing.h5") as f:
    add_splits(f, True)
PY
expect 0 nosplits.h5
has nosplits.h5.out "no splits"
expect 1 truncated.h5
has truncated.h5.out "/sequences: columns of unequal length"
has truncated.h5.out "kept has"
expect 1 offsets.h5
has offsets.h5.out "/sequences/first_frame + num_frames -> /sequence_frames: row"
expect 1 contacts.h5
has contacts.h5.out "/sequence_frames/first_contact + num_object_contacts + num_floor_contacts -> /sequence_contacts"
expect 1 missing.h5
has missing.h5.out "missing table /grasps"
expect 1 statistics.h5
has statistics.h5.out "1 values of /statistics differ from the statistics of the tables; first: /statistics/samples[train]"
expect 1 augmentation.h5
has augmentation.h5.out "/augmentation/first_point + num_points -> /augmentation_points: row 1"
expect 0 noaugmentation.h5
has noaugmentation.h5.out "no problems found"
expect 1 index.h5
has index.h5.out "/sequences/object -> /objects: 1 values outside"
expect 1 crossing.h5
has crossing.h5.out "kept sequences use an object of another split"
expect 0 splits.h5
has splits.h5.out "splits (proportions)"
expect 0 splits.h5 --json
$py - <<'PY'
import json
j = json.load(open("splits.h5.out"))
got = [{k: s[k] for k in ("name", "scenes", "sequences_kept", "frames", "objects")}
       for s in j["splits"]["splits"]]
want = json.load(open("splits.want"))
assert got == want, (got, want)
assert [s["proportion"] for s in j["splits"]["splits"]] == [0.8, 0.05, 0.15]
assert sum(s["sequences_kept"] for s in got) == j["sequences"]["kept"]
print("splits:", got)
PY

# Not mogras outputs: exit 2, the file named and why.
$py -c 'import h5py; h5py.File("other.h5", "w")["x"] = [1, 2, 3]'
echo "not hdf5" > text.h5
mkdir -p adir.h5
expect 2 other.h5
has other.h5.err "other.h5: an HDF5 file but not a mogras output"
expect 2 text.h5
has text.h5.err "text.h5: not an HDF5 file"
expect 2 adir.h5
has adir.h5.err "adir.h5: is a directory"
expect 2 absent.h5
has absent.h5.err "absent.h5: no such file"
echo "run_info.sh: ok"
