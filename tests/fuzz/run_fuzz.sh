#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz/ with Debian's clang and runs each for a bounded
# time on a copy of its seed corpus (docs/robustness.md, "Fuzzing"). Fails if any target finds
# a crash, a sanitizer report, a leak, a hang (10 s per input) or more than 2 GB of memory.
#
#   bash tests/fuzz/run_fuzz.sh [--build-only | --no-build] [--keep] [SECONDS] [BUILD_DIR]
#                               [FORMAT...]
#
# SECONDS per target (default 60); BUILD_DIR (default build-fuzz in the source root) holds the
# build and, under run/<format>/, the corpus (a fresh copy of the seeds; with --keep, the
# corpus the last run grew, plus the seeds), the findings (artifacts/) and the fuzzer's log.
# FORMAT: ply obj bvh npz json toml (default: all, one after the other). --build-only
# configures and builds; --no-build runs targets already built (the two halves of ctest's
# fuzz.build and fuzz.<format> tests). Environment: FUZZ_CXX and FUZZ_CC
# (default clang++ and clang), FUZZ_JOBS (build parallelism, default 2), FUZZ_ARGS (extra
# libFuzzer flags, e.g. "-fork=2" for two processes or "-max_len=65536").
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)

build=1 run=1 keep=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build-only) run=0 ;;
    --no-build) build=0 ;;
    --keep) keep=1 ;;
    *) break ;;
  esac
  shift
done
seconds=${1:-60}
dir=${2:-$root/build-fuzz}
shift $(($# > 2 ? 2 : $#))
formats=("$@")
[ ${#formats[@]} -gt 0 ] || formats=(ply obj bvh npz json toml)
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)

if [ "$build" = 1 ]; then
  start=$(date +%s)
  cmake -S "$here" -B "$dir" -DCMAKE_CXX_COMPILER="${FUZZ_CXX:-clang++}" \
    -DCMAKE_C_COMPILER="${FUZZ_CC:-clang}" > "$dir/configure.log" 2>&1 ||
    { cat "$dir/configure.log"; exit 1; }
  cmake --build "$dir" -j "${FUZZ_JOBS:-2}"
  echo "fuzz targets built in $(($(date +%s) - start)) s ($dir)"
fi
[ "$run" = 1 ] || exit 0

failed=()
for f in "${formats[@]}"; do
  exe=$dir/fuzz_$f
  [ -x "$exe" ] || { echo "run_fuzz.sh: $exe is not built" >&2; exit 2; }
  work=$dir/run/$f
  rm -rf "$work/artifacts" "$work/tmp"
  [ "$keep" = 1 ] || rm -rf "$work/corpus"  # a grown corpus makes the first pass ever longer
  mkdir -p "$work/corpus" "$work/artifacts" "$work/tmp"
  cp "$here/corpus/$f/"* "$work/corpus/"
  status=0 t0=$(date +%s)
  # shellcheck disable=SC2086  # FUZZ_ARGS is a list of flags
  TMPDIR=$work/tmp "$exe" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
    -dict="$here/dict/$f.dict" -artifact_prefix="$work/artifacts/" -print_final_stats=1 \
    ${FUZZ_ARGS:-} "$work/corpus" > "$work/log" 2>&1 || status=$?
  secs=$(($(date +%s) - t0))
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log" | tail -1)
  rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$work/log" | tail -1)
  files=$(find "$work/corpus" -type f | wc -l)
  if [ "$status" = 0 ] && [ -z "$(ls -A "$work/artifacts")" ]; then
    echo "fuzz_$f: ok, $secs s, ${runs:-?} inputs, corpus $files files, peak RSS ${rss:-?} MB"
    rm -rf "$work/tmp"
  else
    echo "fuzz_$f: FAILED (exit status $status) after $secs s, ${runs:-?} inputs; log $work/log"
    grep -E 'ERROR|SUMMARY|FUZZ_CHECK|MOGRAS_ASSERT|terminate|what\(\)' "$work/log" | head -20 || true
    for a in "$work/artifacts/"*; do
      [ -e "$a" ] && echo "  finding: $a (reproduce: $exe $a)"
    done
    failed+=("$f")
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "run_fuzz.sh: findings in: ${failed[*]}"
  exit 1
fi
