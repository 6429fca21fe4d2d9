#!/usr/bin/env bash
# The hostile-input corpus (docs/robustness.md): broken, hostile and careless inputs for every
# reader (through bad_input_probe, which calls them as the pipeline does) and for `mogras run`.
# Every case checks its exit status, a message fragment (the file or key and what was
# expected), a memory bound (peak RSS from /usr/bin/time; the address space is also limited
# with ulimit -v) and a time bound (timeout). Small cases are in tests/data/bad/; large and
# special ones (FIFOs, /dev/zero symlinks, zip bombs) are made by make_bad_corpus.py.
# Usage: run_bad_input.sh PROBE MOGRAS SOURCE_DIR SCRATCH
set -uo pipefail
probe=$1 mogras=$2 src=$3 scratch=$4
rm -rf "$scratch" && mkdir -p "$scratch"
bad="$src/tests/data/bad"
gen="$scratch/gen"
/usr/bin/python3 "$src/tests/regression/make_bad_corpus.py" "$gen" "$src" || exit 1
fail=0 cases=0

# check NAME RC MEM_MB TIME_S FRAGMENT -- COMMAND...: exit status RC, FRAGMENT in the output
# (a fixed string), peak RSS <= MEM_MB, wall time <= TIME_S (the command is killed after it).
check() {
  local name=$1 want_rc=$2 mem_mb=$3 time_s=$4 fragment=$5
  shift 6
  cases=$((cases + 1))
  local log="$scratch/$name.log" tm="$scratch/$name.time"
  (
    ulimit -v $((4 * 1024 * 1024))  # 4 GiB of address space at most (KiB)
    exec /usr/bin/time -f "%M %e" -o "$tm" timeout -s KILL "$time_s" "$@"
  ) >"$log" 2>&1
  local rc=$?
  local rss_kb secs
  read -r rss_kb secs < <(tail -n 1 "$tm" 2>/dev/null || echo "0 0")
  local why=""
  if [[ $rc -ne $want_rc ]]; then
    why="exit $rc, expected $want_rc"
    [[ $rc -eq 137 || $rc -eq 124 ]] && why="$why (killed after ${time_s}s: a hang?)"
    [[ $rc -gt 128 && $rc -ne 137 ]] && why="$why (a signal: a crash?)"
  elif ! grep -qF -- "$fragment" "$log"; then
    why="the output lacks '$fragment'"
  elif [[ ${rss_kb:-0} =~ ^[0-9]+$ ]] && ((rss_kb > mem_mb * 1024)); then
    why="peak RSS $((rss_kb / 1024)) MB > $mem_mb MB"
  fi
  if [[ -n $why ]]; then
    echo "FAIL $name: $why: $*"
    sed 's/^/    /' "$log" | head -n 20
    fail=1
  else
    printf 'ok   %-28s exit %d, %4d MB, %5s s: %s\n' "$name" "$rc" "$((rss_kb / 1024))" "$secs" \
      "$(grep -m1 -F -- "$fragment" "$log" | cut -c1-150)"
  fi
}

P="$probe"
# --- BVH -------------------------------------------------------------------------------------
check bvh_deep_nesting 1 200 20 "nested more than 256 levels" -- $P bvh "$gen/deep_nesting.bvh"
check bvh_deep_nesting_clip 1 300 30 "deep_nesting.bvh" -- $P bvh-clip "$gen/deep_nesting.bvh"
check bvh_frames_huge 1 100 10 "'Frames: 100000000' but the file has 1 frame lines" -- $P bvh "$bad/frames_huge.bvh"
check bvh_frames_huge_clip 1 300 30 "frames_huge.bvh" -- $P bvh-clip "$bad/frames_huge.bvh"
check bvh_truncated 1 100 10 "truncated.bvh" -- $P bvh "$bad/truncated.bvh"
# Found by tests/fuzz/fuzz_bvh.cpp: without channels nothing backed 'Frames:' (the clip library
# retargeted 10^8 empty frames: minutes, 19 GB).
check bvh_no_channels_frames_huge 1 100 10 "but the skeleton has no channels" -- \
  $P bvh "$bad/no_channels_frames_huge.bvh"
check bvh_no_channels_frames_huge_clip 1 300 30 "no_channels_frames_huge.bvh" -- \
  $P bvh-clip "$bad/no_channels_frames_huge.bvh"
# Also by fuzz_bvh: a name "Hips{" was written back as "ROOT Hips{", which reads as "Hips".
check bvh_joint_name_brace 1 100 10 "joint name 'Hips{' ends with '{'" -- \
  $P bvh "$bad/joint_name_brace.bvh"
check bvh_fifo 1 100 10 "is a FIFO (named pipe), expected a regular file" -- $P bvh "$gen/fifo.bvh"
check bvh_fifo_clip 1 300 30 "fifo.bvh: is a FIFO" -- $P bvh-clip "$gen/fifo.bvh"
check bvh_devzero 1 100 10 "devzero.bvh: is a character device" -- $P bvh "$gen/devzero.bvh"
check bvh_directory 1 100 10 "directory.bvh: is a directory" -- $P bvh "$gen/directory.bvh"
check bvh_garbage 1 100 10 "garbage.bvh" -- $P bvh "$gen/garbage.bvh"
# --- meshes and objects ---------------------------------------------------------------------
check ply_vertex_count_huge 1 100 10 "vertex_count_huge.ply" -- $P mesh "$bad/vertex_count_huge.ply"
check ply_face_count_huge 1 100 10 "the header declares 2000000000 rows" -- \
  $P mesh "$bad/face_count_huge.ply"
check ply_devzero 1 100 10 "devzero.ply: is a character device" -- $P mesh "$gen/devzero.ply"
check ply_properties_100k 0 200 10 "ok: 0 vertices" -- $P mesh "$gen/properties_100k.ply"
check ply_elements_100k 0 200 10 "ok: 0 vertices" -- $P mesh "$gen/elements_100k.ply"
check ply_columns_20k 1 200 10 "row 13: unexpected end of file" -- $P mesh "$gen/columns_20k.ply"
check obj_polygon_1m 1 400 30 "more than 4096 vertices" -- $P mesh "$gen/polygon_1m.obj"
check object_polygon_1m 1 400 30 "polygon_1m.obj" -- $P object "$gen/polygon_1m.obj"
check object_flat_sheet 1 200 20 "the mesh is flat" -- $P object "$bad/flat_sheet.obj"
check object_single_triangle 1 200 20 "an object is a closed solid (at least 4 vertices)" -- \
  $P object "$bad/single_triangle.obj"
check object_two_sided_triangle 1 200 20 "encloses a volume of 0" -- \
  $P object "$bad/two_sided_triangle.obj"
check object_fifo 1 100 10 "fifo.obj: is a FIFO" -- $P object "$gen/fifo.obj"
check obj_index_out_of_range 1 100 10 "out of range" -- $P mesh "$bad/index_out_of_range.obj"
check obj_nan_vertex 1 100 10 "nan_vertex.obj" -- $P mesh "$bad/nan_vertex.obj"
# --- npz: body models and AMASS clips -------------------------------------------------------
check npz_claims_4gb 1 100 10 "implausible size" -- $P npz "$gen/claims_4gb.npz"
check npz_bomb_lying 1 100 10 "inflates to more than the stated 1048576 bytes" -- \
  $P npz "$gen/bomb_lying.npz"
check npz_bomb_honest 1 100 10 "implausible size" -- $P npz "$gen/bomb_honest.npz"
check npz_bomb_clip 1 300 30 "bomb_honest.npz" -- $P amass-clip "$gen/bomb_honest.npz"
check npz_not_a_zip 1 100 10 "not a zip" -- $P npz "$bad/not_a_zip.npz"
check npz_truncated 1 100 10 "truncated.npz" -- $P npz "$src/tests/data/npz/truncated.npz"
check npz_fifo 1 100 10 "fifo.npz: is a FIFO" -- $P npz "$gen/fifo.npz"
check npz_members_100k 1 200 10 "the local header names a different member" -- \
  $P npz "$gen/members_100k.npz"
check npz_fortran_dims 1 100 10 "implausible .npy header of 600116 bytes" -- $P npz "$gen/fortran_dims.npz"
check amass_shape_huge 1 300 30 "amass_shape_huge.npz" -- $P amass-clip "$gen/amass_shape_huge.npz"
check body_millimetres 1 200 10 "in millimetres" -- $P body "$gen/body_millimetres.npz"
# --- JSON, scene lists, configurations --------------------------------------------------------
check babel_malformed 1 300 30 "babel_malformed.json" -- $P babel "$bad/babel_malformed.json" "$scratch"
check babel_devzero 1 300 30 "devzero_babel.json: is a character device" -- \
  $P babel "$gen/devzero_babel.json" "$scratch"
# Found with the fuzz targets (tests/fuzz/): a label up to 1e300 s (cut into pieces until memory
# ran out), a number that overflows a double (escaped as nlohmann's out_of_range), a value
# nested a million deep (json::dump overflowed the stack).
check babel_label_1e300 1 300 30 "is longer than any AMASS sequence" -- \
  $P babel "$bad/babel_label_1e300.json" "$scratch"
check babel_number_overflow 1 300 30 "invalid JSON: [json.exception.out_of_range.406]" -- \
  $P babel "$bad/babel_number_overflow.json" "$scratch"
check babel_deep_nesting 1 400 30 "act_cat entry is not a string: [[[[" -- \
  $P babel "$gen/deep_nesting_babel.json" "$scratch"
check scene_list_fifo 1 100 10 "is a FIFO" -- $P scene-list "$gen/fifo_scene_list.txt"
check scene_list_devzero 1 100 10 "is a character device" -- $P scene-list "$gen/devzero_scene_list.txt"
check scene_list_two_ids 1 100 10 "expected one scene id per line" -- \
  $P scene-list "$bad/scene_list_two_per_line.txt"
check config_subnormal 0 200 10 "noise_sigma = 5e-324" -- \
  "$mogras" config "$bad/subnormal.toml"
check config_control_char 0 200 10 'output = "out\u0001put.h5"' -- "$mogras" config "$bad/control_char.toml"
# Found by fuzz_toml: a --set value that is not UTF-8 (taken verbatim, its effective TOML could
# not be read back).
check config_override_not_utf8 2 200 10 "--set run.output: the value is not valid UTF-8" -- \
  "$mogras" config "$bad/subnormal.toml" --set "run.output=out$(printf '\354')t.h5"

# --- ScanNet scenes: special side files, a singular axisAlignment ------------------------------
"$mogras" -q synth-scenes "$scratch/rooms" --count 1 --seed 3 || exit 1
good="$scratch/rooms/proc0000_00"
mkscene() {  # mkscene NAME: a copy of the good scene under $scratch/scenes_NAME/proc0000_00
  local d="$scratch/scenes_$1/proc0000_00"
  mkdir -p "$d" && cp "$good"/* "$d"/
  echo "$d"
}
d=$(mkscene fifo_txt) && rm "$d/proc0000_00.txt" && mkfifo "$d/proc0000_00.txt"
check scannet_fifo_txt 1 300 20 "proc0000_00.txt: is a FIFO" -- $P scannet "$d"
d=$(mkscene fifo_color) && rm "$d/proc0000_00_vh_clean_2.ply" && mkfifo "$d/proc0000_00_vh_clean_2.ply"
check scannet_fifo_colour 1 300 20 "proc0000_00_vh_clean_2.ply: is a FIFO" -- $P scannet "$d"
d=$(mkscene devzero_segs) && ln -sf /dev/zero "$d/proc0000_00_vh_clean_2.0.010000.segs.json"
check scannet_devzero_segs 1 300 20 "segs.json: is a character device" -- $P scannet "$d"
d=$(mkscene devzero_agg) && ln -sf /dev/zero "$d/proc0000_00.aggregation.json"
check scannet_devzero_aggregation 1 300 20 "aggregation.json: is a character device" -- $P scannet "$d"
d=$(mkscene singular) && echo "axisAlignment = 1 0 0 0 0 1 0 0 0 0 0 0 0 0 0 1" >"$d/proc0000_00.txt"
check scannet_singular_alignment 1 300 20 "the upper-left 3x3 block is not a rotation" -- $P scannet "$d"
check scannet_tsv_missing 1 300 20 "file not found" -- $P scannet "$good" "tsv:$scratch/none.tsv"
# Found with the fuzz targets: an overflowing number, a segment index nested a million deep, an
# alignment whose translation sends every vertex to infinity.
d=$(mkscene overflow_agg) && echo '{"segGroups": [{"id": 1e400}]}' >"$d/proc0000_00.aggregation.json"
check scannet_number_overflow 1 300 20 "aggregation.json: malformed JSON: [json.exception.out_of_range.406]" -- $P scannet "$d"
d=$(mkscene deep_segs)
/usr/bin/python3 - "$d/proc0000_00_vh_clean_2.0.010000.segs.json" <<'PY'
import json, sys
segs = json.load(open(sys.argv[1]))["segIndices"]
deep = "[" * 1000000 + "]" * 1000000
open(sys.argv[1], "w").write('{"segIndices": [' + ", ".join([deep] + [str(x) for x in segs[1:]]) + "]}")
PY
check scannet_deep_segs 1 400 30 "segIndices[0]: expected an integer, found '[[[[" -- $P scannet "$d"
d=$(mkscene alignment_overflow) && echo "axisAlignment = 1 0 0 1e39 0 1 0 0 0 0 1 0 0 0 0 1" >"$d/proc0000_00.txt"
check scannet_alignment_overflow 1 300 20 "proc0000_00.txt: vertex 0: is not finite after the axis alignment" -- $P scannet "$d"

# --- mogras run: the output path, empty runs, careless configurations ---------------------------
cfg="$scratch/run.toml"
cat >"$cfg" <<TOML
[run]
output = "$scratch/out/existing.h5"
[scenes]
source = "scannet"
root = "$scratch/rooms"
[objects]
builtin = ["mug"]
[clips]
procedural = 1
TOML
mkdir -p "$scratch/out"
printf 'previous dataset\n' >"$scratch/out/existing.h5"
cp "$scratch/out/existing.h5" "$scratch/existing.copy"
R=("$mogras" run "$cfg")
check run_output_directory 2 300 20 "is a directory" -- "${R[@]}" --set "run.output=$scratch/out"
check run_output_chardev 2 300 20 "is a character device" -- "${R[@]}" --set run.output=/dev/null
check run_output_under_file 2 300 20 "which is a regular file, not a folder" -- \
  "${R[@]}" --set "run.output=$scratch/out/existing.h5/x.h5"
check run_output_is_config 2 300 20 "is the configuration file itself" -- "${R[@]}" --set "run.output=$cfg"
check run_output_exists_no_overwrite 2 300 20 "exists and run.overwrite = false" -- \
  "${R[@]}" --set run.overwrite=false
echo "$$ $(hostname)" >"$scratch/out/existing.h5.lock"  # this shell is alive: a live lock
check run_output_locked 2 300 20 "another run is writing this output" -- "${R[@]}"
rm -f "$scratch/out/existing.h5.lock"
mkdir -p "$scratch/empty_root"
printf 'partial\n' >"$scratch/out/existing.h5.tmp-999999999"  # of a dead process
check run_root_empty 2 300 20 "no ScanNet scenes found" -- "${R[@]}" --set "scenes.root=$scratch/empty_root"
if [[ -e "$scratch/out/existing.h5.tmp-999999999" ]]; then
  echo "FAIL stale_tmp: the temporary file of a dead run was not removed"
  fail=1
fi
check run_root_too_high 2 300 20 "did you mean $scratch/" -- "${R[@]}" --set "scenes.root=$scratch"
check run_tsv_missing 2 300 20 "scenes.labels = tsv:$scratch/none.tsv" -- \
  "${R[@]}" --set "scenes.labels=tsv:$scratch/none.tsv"
check run_export_dir_unwritable 2 300 20 "scenes.export_dir" -- \
  "${R[@]}" --set "scenes.export_dir=$scratch/out/existing.h5/export"
check run_config_directory 2 300 20 "not a directory" -- "$mogras" run "$scratch/out"
mkfifo "$scratch/config.fifo"
check run_config_fifo 2 300 20 "not a FIFO" -- "$mogras" run "$scratch/config.fifo"
check run_body_millimetres 2 300 20 "in millimetres" -- "${R[@]}" --set "body.model=$gen/body_millimetres.npz"
# config printed it (escaped); run reads the same text and gets past the configuration.
check run_control_char 2 300 20 "no ScanNet scenes found" -- "${R[@]}" --set "run.output=$scratch/out/a$(printf '\001')b.h5" \
  --set scenes.root=$scratch/empty_root
check info_fifo 2 300 20 "config.fifo: is not a regular file" -- "$mogras" info "$scratch/config.fifo"
# Every command that reads an output refuses a FIFO before HDF5 opens it (it would block).
check export_fifo 2 300 20 "config.fifo: is not a regular file" -- \
  "$mogras" export "$scratch/config.fifo" -o "$scratch/fifo_export.h5"
check evaluate_fifo 2 300 20 "config.fifo: is not a regular file" -- \
  "$mogras" evaluate "$scratch/config.fifo" --self
check render_fifo 2 300 20 "config.fifo: is not a regular file" -- \
  "$mogras" render "$scratch/config.fifo" --grasp 0 -o "$scratch/fifo.png"
check report_fifo 2 300 20 "config.fifo: is not a regular file" -- \
  "$mogras" report "$scratch/config.fifo" -o "$scratch/fifo.html"
# Every scene skipped (the only scene's labels mesh is broken): exit 3, the output kept.
mkdir -p "$scratch/broken_root/scene0000_00"
printf 'ply\nformat ascii 1.0\nelement vertex 2\nend_header\n' \
  >"$scratch/broken_root/scene0000_00/scene0000_00_vh_clean_2.labels.ply"
check run_all_skipped 3 600 60 "every one of the 1 scenes was skipped" -- \
  "${R[@]}" --set "scenes.root=$scratch/broken_root"

if ! cmp -s "$scratch/out/existing.h5" "$scratch/existing.copy"; then
  echo "FAIL: the existing output file was changed"
  fail=1
fi
if compgen -G "$scratch/out/existing.h5.tmp-*" >/dev/null || [[ -e "$scratch/out/existing.h5.lock" ]]; then
  echo "FAIL: temporary or lock files left: $(ls "$scratch/out")"
  fail=1
fi
echo "$cases cases, $([[ $fail -eq 0 ]] && echo 'all passed' || echo 'FAILURES')"
exit $fail
