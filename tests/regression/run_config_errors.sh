#!/usr/bin/env bash
# Configuration errors stop `mogras run` and `mogras config` with exit status 2 before any
# work, on every rank, and leave an existing output file untouched: schema range errors,
# values the schema admits but a stage refuses, cross-key rules, and a directory given as
# the configuration file.
# Usage: run_config_errors.sh MOGRAS MPIEXEC "PREFLAGS" SOURCE_DIR SCRATCH
set -uo pipefail
mogras=$1 mpiexec=$2 preflags=$3 src=$4 scratch=$5
rm -rf "$scratch" && mkdir -p "$scratch"
out="$scratch/existing.h5"
printf 'previous dataset\n' >"$out"
cp "$out" "$scratch/existing.copy"
fail=0

expect_exit2() {  # expect_exit2 PATTERN ARGS...: exit status 2 and PATTERN in the message
  local pattern=$1
  shift
  # shellcheck disable=SC2086
  timeout 120 "$mpiexec" -n 2 $preflags "$mogras" "$@" >"$scratch/log" 2>&1
  local rc=$?
  if [[ $rc -ne 2 ]]; then
    echo "FAIL (exit $rc, expected 2): mogras $*"
    cat "$scratch/log"
    fail=1
  elif ! grep -q -- "$pattern" "$scratch/log"; then
    echo "FAIL (message lacks '$pattern'): mogras $*"
    cat "$scratch/log"
    fail=1
  else
    echo "ok: mogras $* -> exit 2: $(grep -m1 -- "$pattern" "$scratch/log")"
  fi
}

demo="$src/input/demo.toml"
set_out="run.output=$out"
# Schema range (floor.max_tilt = 1.5 used to pass the schema, skip every scene and exit 0).
expect_exit2 "floor.max_tilt" run "$demo" --set "$set_out" --set run.overwrite=true \
  --set floor.max_tilt=1.5
# A rule inside one stage's options, refused by that stage's validator at start-up.
expect_exit2 "\[floor\]" run "$demo" --set "$set_out" --set run.overwrite=true \
  --set floor.window_size=0.5 --set floor.window_stride=0.6
expect_exit2 "\[alignment\]" run "$demo" --set "$set_out" --set run.overwrite=true \
  --set alignment.min_reach=1.2 --set alignment.max_reach=1.0
expect_exit2 "\[floor\]" config "$demo" --set floor.window_size=0.5 --set floor.window_stride=0.6
# A directory as the configuration file used to run the built-in defaults.
expect_exit2 "not a directory" run "$src/input" --set "$set_out"

if ! cmp -s "$out" "$scratch/existing.copy"; then
  echo "FAIL: the existing output file was changed"
  fail=1
fi
if compgen -G "$out.tmp-*" >/dev/null; then
  echo "FAIL: temporary files left: $(ls "$out".tmp-*)"
  fail=1
fi
exit $fail
