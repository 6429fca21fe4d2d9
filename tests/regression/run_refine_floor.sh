#!/usr/bin/env bash
# End-to-end of `mogras refine-floor`: refines procedural scans written in the ScanNet layout,
# prints Table 1, writes refined scenes that the ScanNet reader loads back with exactly the
# reported floor statistics, and reports a bad input without stopping the others.
# usage: run_refine_floor.sh MOGRAS MPIEXEC "PREFLAGS" SOURCE_DIR WORK_DIR
set -euo pipefail
trap 'echo "$(basename "$0"): failed at line $LINENO: $BASH_COMMAND" >&2' ERR
mogras=$1 mpiexec=$2 preflags=$3 src=$4 work=$5
rm -rf "$work" && mkdir -p "$work" && cd "$work"
py=/usr/bin/python3

"$mogras" -q synth-scenes rooms --count 3 --seed 5
# shellcheck disable=SC2086
$mpiexec -n 2 $preflags "$mogras" refine-floor rooms/proc0000_00 rooms/proc0001_00 \
  rooms/proc0002_00/proc0002_00_vh_clean_2.labels.ply -o refined --plot plots > table.txt
cat table.txt
for id in proc0000_00 proc0001_00 proc0002_00; do
  [ -f "refined/$id/${id}_vh_clean_2.labels.ply" ] || { echo "FAIL: $id not written"; exit 1; }
  [ -f "refined/$id/$id.floor_report.json" ] || { echo "FAIL: $id report missing"; exit 1; }
  # The floor map: a PNG (signature and IHDR) of a plausible size.
  $py -c "
import struct, sys
b = open('plots/$id.floor.png', 'rb').read()
w, h = struct.unpack('>II', b[16:24])
sys.exit(0 if b[:8] == b'\\x89PNG\\r\\n\\x1a\\n' and b[12:16] == b'IHDR' and 400 < w < 2000 and 200 < h < 1200 else 1)
" || { echo "FAIL: plots/$id.floor.png is not a floor map PNG"; exit 1; }
done
grep -q "Average Mean (of |z|)" table.txt && grep -q "Global Standard Deviation" table.txt

# The refined scans, read back without refinement and without re-centring, have the floor
# statistics the reports state, and every scene's floor improved.
"$mogras" -q run "$src/input/scannet.toml" --set scenes.root="$work/refined" \
  --set floor.enabled=false --set scenes.center_on_floor=false --set alignment.enabled=false \
  --set run.output="$work/refined.h5"
$py - <<'PY'
import h5py, json, sys
f = h5py.File("refined.h5")
s = f["scenes"]
bad = []
for i, sid in enumerate(s["id"].asstr()[:]):
    rep = json.load(open(f"refined/{sid}/{sid}.floor_report.json"))
    a, b = rep["after"], rep["before"]
    if abs(s["floor_abs_z_mean"][i] - a["mean_abs_z"]) > 1e-6 or abs(s["floor_z_std"][i] - a["std_z"]) > 1e-6:
        bad.append(f"{sid}: file {s['floor_abs_z_mean'][i]} vs report {a['mean_abs_z']}")
    if not a["mean_abs_z"] < b["mean_abs_z"]:
        bad.append(f"{sid}: not improved {b['mean_abs_z']} -> {a['mean_abs_z']}")
    if len(rep["windows"]) != rep["grid"][0] * rep["grid"][1]:
        bad.append(f"{sid}: window count")
print("refined scans vs reports:", bad or "consistent")
sys.exit(1 if bad else 0)
PY

# A missing input is reported, the others are still refined, the exit status is 1.
rc=0
"$mogras" refine-floor rooms/proc0000_00 rooms/nonexistent > bad.txt 2> bad.err || rc=$?
[ "$rc" -eq 1 ] || { echo "FAIL: exit status $rc"; exit 1; }
grep -q "nonexistent.*not refined" bad.txt || { echo "FAIL: missing input not reported"; cat bad.txt; exit 1; }
grep -q "^proc0000_00 " bad.txt || { echo "FAIL: good input not refined"; cat bad.txt; exit 1; }
echo "run_refine_floor: all checks passed"
