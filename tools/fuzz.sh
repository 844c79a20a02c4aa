#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs one fuzz target (tests/fuzz/README.md) for long, then prints what it did.
#   tools/fuzz.sh TARGET [LIMIT]
#     TARGET  mesh_import | baked_mesh | baked_texture | scene_file | raster | panel
#     LIMIT   executions (10000000, 10M, 500k) or time (1800s, 30m, 2h); by default 10 million executions or
#             30 minutes, whichever comes first
# Builds build-fuzz/ (clang-14, AddressSanitizer + UBSan + libFuzzer) as needed. The corpus grows in
# build-fuzz/fuzz-corpus/TARGET, seeded from tests/fuzz/corpus/TARGET and tests/fuzz/regressions/TARGET (only read);
# the log is build-fuzz/fuzz-logs/TARGET.log, crash inputs go to build-fuzz/fuzz-crashes/TARGET/. The fuzzer runs in
# fork mode and carries on past a crash, so one run collects them all. It runs under `nice -n 10` (FIXEL_FUZZ_NICE).
set -euo pipefail
cd "$(dirname "$0")/.."
targets="mesh_import baked_mesh baked_texture scene_file raster panel"
target=${1:-}
if [[ " $targets " != *" $target "* ]]; then
  echo "usage: tools/fuzz.sh TARGET [EXECUTIONS|SECONDS]  (TARGET: ${targets// / | })" >&2
  exit 2
fi
runs=10000000 seconds=1800
case ${2:-} in
  '') ;;
  *[0-9]s) seconds=${2%s} runs=-1 ;;
  *[0-9]m) seconds=$((${2%m} * 60)) runs=-1 ;;
  *[0-9]h) seconds=$((${2%h} * 3600)) runs=-1 ;;
  *[0-9]k) runs=$((${2%k} * 1000)) seconds=0 ;;
  *[0-9]M) runs=$((${2%M} * 1000000)) seconds=0 ;;
  *[0-9]) runs=$2 seconds=0 ;;
  *) echo "tools/fuzz.sh: '$2' is neither executions (10M, 500k, 1000) nor a time (30m, 1800s, 2h)" >&2; exit 2 ;;
esac

build=build-fuzz
if [ ! -f "$build/CMakeCache.txt" ]; then
  CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFIXEL_SANITIZE=ON \
    -DFIXEL_FUZZ=ON >/dev/null
fi
cmake --build "$build" -j"$(nproc)" --target "fuzz_$target" >/dev/null

corpus=$build/fuzz-corpus/$target
crashes=$build/fuzz-crashes/$target
log=$build/fuzz-logs/$target.log
mkdir -p "$corpus" "$crashes" "$(dirname "$log")"
seeds=(tests/fuzz/corpus/"$target")
[ -d tests/fuzz/regressions/"$target" ] && seeds+=(tests/fuzz/regressions/"$target")
dictionary=()
[ -f tests/fuzz/"$target".dict ] && dictionary=(-dict=tests/fuzz/"$target".dict)

start=$(date +%s)
status=0
nice -n "${FIXEL_FUZZ_NICE:-10}" "$build/bin/fuzz_$target" -fork=1 -ignore_crashes=1 -ignore_timeouts=1 \
  -ignore_ooms=1 -runs="$runs" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -artifact_prefix="$crashes/" "${dictionary[@]}" "$corpus" "${seeds[@]}" >"$log" 2>&1 || status=$?
elapsed=$(($(date +%s) - start))

# Fork mode's progress lines: "#RUNS: cov: C ft: F corp: N exec/s: E oom/timeout/crash: O/T/K time: Ss ...".
last=$(grep -E '^#[0-9]+: cov:' "$log" | tail -n 1 || true)
echo "target:     $target (fuzzer exit status $status; log $log)"
echo "executions: $(sed -E 's/^#([0-9]+):.*/\1/' <<<"$last") in ${elapsed}s"
echo "coverage:   $(sed -E 's/.*cov: ([0-9]+) ft: ([0-9]+).*/\1 edges, \2 features/' <<<"$last")"
echo "corpus:     $(find "$corpus" -type f | wc -l) inputs, $(du -sh --apparent-size "$corpus" | cut -f1) in $corpus"
echo "problems:   $(sed -E 's/.*oom\/timeout\/crash: ([0-9\/]+).*/\1 (out of memory \/ timeouts \/ crashes)/' <<<"$last")"
found=$(find "$crashes" -type f | sort)
if [ -n "$found" ]; then
  echo "inputs:"
  sed 's/^/  /' <<<"$found"
  exit 1
fi
