#!/usr/bin/env bash
# End-to-end on the ScanNet path: `mogras synth-scenes` writes rooms in the ScanNet v2 layout,
# `mogras run` reads them back; the scene summaries must equal those of the same rooms
# generated in memory. Then broken scans: skipped with their reason (on_error=skip), or the
# run stops with a non-zero status and leaves an existing output untouched (on_error=stop).
# usage: run_scannet.sh MOGRAS MPIEXEC "PREFLAGS" SOURCE_DIR WORK_DIR
set -euo pipefail
trap 'echo "$(basename "$0"): failed at line $LINENO: $BASH_COMMAND" >&2' ERR
mogras=$1 mpiexec=$2 preflags=$3 src=$4 work=$5
rm -rf "$work" && mkdir -p "$work" && cd "$work"
py=/usr/bin/python3
# The scene path is under test here; the approach stage is covered by run_demo.sh.
# The same split weights for both configurations (the /scenes split columns are compared).
common=(--set scenes.count=3 --set run.seed=11 --set alignment.enabled=false -q
        --set splits.train=6 --set splits.val=1 --set splits.test=1)

# shellcheck disable=SC2086
$mpiexec -n 2 $preflags "$mogras" synth-scenes rooms --count 3 --seed 11
"$mogras" run "$src/input/demo.toml" "${common[@]}" --set run.output="$work/mem.h5"
# shellcheck disable=SC2086
$mpiexec -n 2 $preflags "$mogras" run "$src/input/scannet.toml" "${common[@]}" \
  --set scenes.root="$work/rooms" --set run.output="$work/disk.h5"
$py "$src/tests/regression/check_output.py" disk.h5 --expect-scenes 3 --expect-skipped 0
$py - <<'PY'
import h5py, numpy as np, sys
a, b = h5py.File("mem.h5"), h5py.File("disk.h5")
bad = [k for k in a["scenes"] if k != "source" and not np.array_equal(a["scenes"][k][()], b["scenes"][k][()])]
bad += ["receptacles/" + k for k in a["receptacles"] if not np.array_equal(a["receptacles"][k][()], b["receptacles"][k][()])]
print("in-memory vs ScanNet round trip, differing columns:", bad)
sys.exit(1 if bad else 0)
PY

# Break two scans: a truncated labels PLY and a colour mesh with another vertex count.
cp -r rooms broken
lp=broken/proc0001_00/proc0001_00_vh_clean_2.labels.ply
head -c $(( $(stat -c %s "$lp") / 2 )) "$lp" > t && mv t "$lp"
cp broken/proc0000_00/proc0000_00_vh_clean_2.ply broken/proc0002_00/proc0002_00_vh_clean_2.ply
# shellcheck disable=SC2086
$mpiexec -n 2 $preflags "$mogras" run "$src/input/scannet.toml" "${common[@]}" \
  --set scenes.root="$work/broken" --set run.output="$work/broken.h5" 2> skip.err
$py "$src/tests/regression/check_output.py" broken.h5 --expect-scenes 1 --expect-skipped 2
$py - <<'PY'
import h5py, sys
f = h5py.File("broken.h5")
ids = f["skipped/id"].asstr()[:]
why = f["skipped/reason"].asstr()[:]
for i, w in zip(ids, why):
    print("skipped", i, ":", w)
ok = list(ids) == ["proc0001_00", "proc0002_00"]
ok = ok and "proc0001_00_vh_clean_2.labels.ply" in why[0]
ok = ok and "proc0002_00_vh_clean_2.ply" in why[1] and "vertex" in why[1]
sys.exit(0 if ok else 1)
PY
grep -q "proc0001_00" skip.err || { echo "FAIL: no warning naming the skipped scene"; exit 1; }

# on_error=stop: non-zero exit, existing output untouched, no temporary file left behind.
cp disk.h5 keep.h5
before=$(md5sum keep.h5 | cut -d' ' -f1)
# shellcheck disable=SC2086
if $mpiexec -n 2 $preflags "$mogras" run "$src/input/scannet.toml" "${common[@]}" \
     --set scenes.root="$work/broken" --set run.output="$work/keep.h5" --set run.on_error=stop \
     2> stop.err; then
  echo "FAIL: run with a broken scan and on_error=stop succeeded"; exit 1
fi
grep -qE "proc000[12]_00" stop.err || { echo "FAIL: error does not name the scene"; cat stop.err; exit 1; }
[ "$(md5sum keep.h5 | cut -d' ' -f1)" = "$before" ] || { echo "FAIL: output modified"; exit 1; }
ls keep.h5.tmp-* 2>/dev/null && { echo "FAIL: temporary file left"; exit 1; }

# A missing root is a clear error, reported once, exit status 2 on every rank (no abort).
rc=0
# shellcheck disable=SC2086
$mpiexec -n 2 $preflags "$mogras" run "$src/input/scannet.toml" -q \
  --set scenes.root="$work/nonexistent" --set run.output="$work/x.h5" 2> missing.err || rc=$?
[ "$rc" -ne 0 ] || { echo "FAIL: missing root accepted"; exit 1; }
grep -q "nonexistent" missing.err || { echo "FAIL: error does not name the folder"; cat missing.err; exit 1; }
[ "$(grep -c "error:" missing.err)" -eq 1 ] || { echo "FAIL: error not reported exactly once"; cat missing.err; exit 1; }
[ ! -e x.h5 ] || { echo "FAIL: output written"; exit 1; }
echo "run_scannet: all checks passed"
