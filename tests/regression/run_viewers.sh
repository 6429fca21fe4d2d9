#!/usr/bin/env bash
# End-to-end of the viewer files and the run report (docs/pictures.md): a small run, then `mogras render --export
# DIR --format xdmf` of a sequence (a time series) and of a grasp, each loaded by ParaView's own
# XDMF readers under pvbatch (check_xdmf.py) and compared with figures from the run's output
# file: the scene's vertex and face counts from /scenes, the body's vertex count, the frame
# count and times from /sequences, the object-contact vertices of the first and last frame from
# /sequence_frames (or the grasp's from /grasps).
# Then the run report the run wrote (run.report) in headless Chromium, and `mogras report`.
# usage: run_viewers.sh MOGRAS PVBATCH CHROMIUM PNG_PROBE MPIEXEC "PREFLAGS" SOURCE_DIR WORK_DIR
set -euo pipefail
trap 'echo "$(basename "$0"): failed at line $LINENO: $BASH_COMMAND" >&2' ERR
mogras=$1 pvbatch=$2 chromium=$3 probe=$4 mpiexec=$5 preflags=$6 src=$7 work=$8
rm -rf "$work" && mkdir -p "$work" && cd "$work"
py=/usr/bin/python3
"$mogras" -q make-body "$work/body.npz"
# shellcheck disable=SC2086
OMP_NUM_THREADS=1 $mpiexec -n 2 $preflags "$mogras" -q run "$src/input/demo.toml" \
  --set 'objects.builtin=["can", "box"]' --set clips.procedural=3 --set scenes.count=2 \
  --set alignment.max_receptacles=2 --set clips.per_receptacle=2 \
  --set body.model="$work/body.npz" --set run.progress_interval=0 --set run.output="$work/run.h5" \
  --set "clips.amass=[\"$src/tests/data/amass/tiny_smplx_stageii.npz\"]" --set clips.min_duration=0.1
# /clips/betas: the AMASS clip's own shape (nonzero betas in that file), zeros for the others.
$py - "$src/tests/regression" <<'PY'
import sys
import h5py
sys.path.insert(0, sys.argv[1])
import check_output
f = h5py.File("run.h5")
check_output.check_clip_betas(f)
b = f["clips/betas"][:]
ids = [x.decode() for x in f["clips/id"][:]]
k = ids.index("amass/tiny_smplx_stageii")
if not b[k].any() or check_output.failures:
    sys.exit(f"FAIL: /clips/betas {b[k]} for amass/tiny_smplx_stageii, failures {check_output.failures}")
print("clips/betas: the AMASS clip's own shape, zeros elsewhere")
PY
read -r grasp seq < <($py -c "
import h5py, numpy as np
f = h5py.File('run.h5')
print(np.nonzero(f['grasps/success'][:])[0][0], np.nonzero(f['sequences/kept'][:])[0][0])")

"$mogras" render run.h5 --sequence "$seq" --export seq --format xdmf
"$mogras" render run.h5 --grasp "$grasp" --export grasp --format xdmf
$py - "$seq" "$grasp" <<'PY'
import h5py, json, sys
f = h5py.File("run.h5")
q, g = int(sys.argv[1]), int(sys.argv[2])
def scene(row):
    return [int(f["scenes/num_vertices"][row]), int(f["scenes/num_faces"][row])]
first, n = int(f["sequences/first_frame"][q]), int(f["sequences/num_frames"][q])
oc = f["sequence_frames/num_object_contacts"][first:first + n]
nv = int(f.attrs["body_vertices"])
json.dump({"scene": scene(int(f["sequences/scene_row"][q])), "body_points": nv, "frames": n,
           "fps": float(f["sequences/fps"][q]), "object_contacts": [int(oc[0]), int(oc[-1])],
           "object": True}, open("seq/expect.json", "w"))
json.dump({"scene": scene(int(f["grasps/scene_row"][g])), "body_points": nv, "frames": 0,
           "fps": 30.0, "object_contacts": [int(f["grasps/num_contacts"][g])], "object": True},
          open("grasp/expect.json", "w"))
PY
# The body is posed with the shape of its clip (/clips/betas): the same grasp from a copy whose
# clip has another shape gives another body, the same scene and object.
cp run.h5 shaped.h5
$py - "$grasp" <<'PY'
import sys
import h5py
f = h5py.File("shaped.h5", "a")
clip = f["approaches/clip"][int(f["grasps/approach_row"][int(sys.argv[1])])]
b = f["clips/betas"]
row = b[clip]
row[0] = 2.0
b[clip] = row
PY
"$mogras" -q render shaped.h5 --grasp "$grasp" --export shaped --format xdmf
$py - <<'PY'
import sys
import h5py
import numpy as np
a, b = h5py.File("grasp/sample.h5"), h5py.File("shaped/sample.h5")
moved = np.abs(a["body/points"][:] - b["body/points"][:]).max()
same = all(np.array_equal(a[k][:], b[k][:]) for k in ("scene/points", "object/points"))
if not (moved > 0.005 and same):
    sys.exit(f"FAIL: betas of the clip moved the body by {moved} m (scene and object same: {same})")
print(f"clips/betas: another shape moves the grasp's body by up to {moved * 1000:.0f} mm")
PY
for d in seq grasp; do
  # pvbatch prints VTK's start-up chatter; the script's own lines and status are what count.
  "$pvbatch" "$src/tests/regression/check_xdmf.py" "$d/sample.xmf" "$d/expect.json" \
    > "$d/check.log" 2>&1 || { cat "$d/check.log"; exit 1; }
  grep -E '^(Xdmf|XDMF|xdmf)' "$d/check.log"
done
echo "viewers: the XDMF files of a sequence and a grasp load in ParaView as the output says"

# The run report the run wrote next to its output (run.report), in a real browser: headless
# Chromium loads it in a frame of a harness page, which records what the page holds - every
# image decoded at its stated size, no script, nothing loaded from outside the page - and a
# screenshot of the page shows the previews (skin-coloured pixels).
[ -s run.report.html ] || { echo "FAIL: no run.report.html after the run"; exit 1; }
$py - <<'PY'
import h5py, re, sys
f = h5py.File("run.h5")
kept, n = int(f["sequences/kept"][:].sum()), len(f["sequences/kept"])
ok, g = int(f["grasps/success"][:].sum()), len(f["grasps/success"])
page = open("run.report.html", encoding="utf-8").read()
want = [f"<th>samples kept</th><td>{kept} of {n} ", f"<th>grasps meeting every limit</th><td>{ok} of {g} "]
bad = [w for w in want if w not in page]
if bad: sys.exit(f"FAIL: the report does not say {bad}")
print("report: its counts are the output file's")
PY
cat > harness.html <<'HTML'
<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>harness</title></head><body>
<pre id="out">PENDING</pre>
<iframe id="f" src="run.report.html" width="1200" height="3000"></iframe>
<script>
window.addEventListener('load', () => {
  const out = document.getElementById('out');
  const d = document.getElementById('f').contentDocument;
  if (!d) { out.textContent = 'RESULT no-access'; return; }
  const imgs = [...d.images];
  const decoded = imgs.filter(i => i.complete && i.naturalWidth > 0 &&
                                   i.naturalWidth == Number(i.getAttribute('width')) &&
                                   i.naturalHeight == Number(i.getAttribute('height')));
  const outside = [...d.querySelectorAll('[src],[href]')].filter(e => {
    const u = e.getAttribute('src') || e.getAttribute('href');
    return !u.startsWith('data:') && !u.startsWith('#');
  });
  const sections = [...d.querySelectorAll('h2')].map(h => h.textContent).join('|');
  out.textContent = 'RESULT images=' + imgs.length + ' decoded=' + decoded.length +
    ' scripts=' + d.scripts.length + ' outside=' + outside.length +
    ' svgs=' + d.querySelectorAll('svg').length + ' title=' + JSON.stringify(d.title) +
    ' sections=' + sections;
});
</script></body></html>
HTML
chrome=("$chromium" --headless --no-sandbox --disable-gpu --hide-scrollbars)
"${chrome[@]}" --allow-file-access-from-files --virtual-time-budget=20000 \
  --dump-dom "file://$work/harness.html" > harness.dom 2> chromium.log ||
  { cat chromium.log; echo "FAIL: chromium could not load the harness"; exit 1; }
result=$(grep -o 'RESULT images=[0-9][^<]*' harness.dom || true)
echo "report in chromium: $result"
previews=$($py -c "print(open('run.report.html').read().count('<img '))")
[ "$previews" -eq 2 ] || { echo "FAIL: $previews previews in the run report, run.report_previews = 2"; exit 1; }
for want in "images=2 " "decoded=2 " "scripts=0 " "outside=0 " 'title="mogras run report: run.h5"' \
            "sections=Dataset|Where samples were lost|Quality of the kept samples|Time|Previews|Configuration"; do
  case "$result" in *"$want"*) ;; *) echo "FAIL: the report in chromium: expected '$want'"; exit 1 ;; esac
done
"${chrome[@]}" --window-size=1200,5000 --screenshot="$work/report.png" \
  "file://$work/run.report.html" >> chromium.log 2>&1 || { cat chromium.log; exit 1; }
"$probe" report.png --size 1200 5000 --colour 205 170 138 40 300 --colour 240 200 40 45 15

# `mogras report` later, elsewhere, without previews; and its refusals (status 2, no page).
"$mogras" report run.h5 -o later/report.html --previews 0
grep -q 'none (no kept samples, or previews = 0)' later/report.html
! grep -q '<img ' later/report.html
refused() {  # refused PATTERN ARGS...
  local pattern=$1 rc=0
  shift
  "$mogras" report "$@" -o refused.html > refused.log 2>&1 || rc=$?
  [ "$rc" -eq 2 ] && grep -q -- "$pattern" refused.log ||
    { echo "FAIL: report $*: status $rc, expected 2 and '$pattern'"; cat refused.log; exit 1; }
  [ ! -e refused.html ] || { echo "FAIL: report $* wrote a page"; exit 1; }
}
refused "not an HDF5 file" body.npz
refused "expected 0 .. 12" run.h5 --previews 13
# A damaged output (a column of the wrong type) at 2 ranks: an error naming the dataset on
# every rank (status 1, no hang, no page).
cp run.h5 damaged.h5
$py -c "
import h5py
f = h5py.File('damaged.h5', 'a')
del f['timing/total']
f['timing/total'] = ['x'] * len(f['timing/rank'])"
rc=0
# shellcheck disable=SC2086
timeout 120 $mpiexec -n 2 $preflags "$mogras" report damaged.h5 -o damaged.html > damaged.log 2>&1 || rc=$?
[ "$rc" -eq 1 ] && grep -q "damaged.h5: cannot be read for the report: .*/timing/total" damaged.log &&
  [ ! -e damaged.html ] || { echo "FAIL: report of a damaged file: status $rc"; cat damaged.log; exit 1; }
echo "report: written by the run, checked in chromium; mogras report; refusals; a damaged file"
