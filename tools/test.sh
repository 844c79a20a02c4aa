#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds and runs every test, in four builds, and clang-tidy:
#   native    build/           the whole suite (g++)
#   sanitize  build-sanitize/  the whole suite under AddressSanitizer + UBSan (clang++-14), and each libFuzzer
#                              target for FIXEL_FUZZ_SECONDS on its corpus (label fuzz)
#   armhf     build-armhf/     the whole suite cross-compiled, run under qemu-arm
#   arm64     build-arm64/     the same under qemu-aarch64, and the emulated arm64 board (label vm); built as Release
#                              (-O3), the other builds RelWithDebInfo (-O2 -g), so both optimization levels are tested
#   tidy      build/           tools/tidy.sh: clang-tidy 14 over every translation unit, clean or it fails
#   bench     build/ and       tools/bench.sh --target all: instructions per frame of every benchmark case on x86-64,
#             build-bench-*/   aarch64, armhf and the Cortex-M4, printed as docs/performance.md's tables (figures, no
#                              thresholds: a regression shows in the table's diff)
# The builds are CMakePresets.json's presets default, fuzz, armhf and arm64 (native is `cmake --preset default`).
# Every build treats warnings as errors (FIXEL_WERROR). Both cross suites include the precision scenes' golden
# checksums: the output is bit-exact on all three.
#   tools/test.sh [native|sanitize|armhf|arm64|tidy|bench]...    (no argument: all six, in that order)
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
# Ninja for every tree made here (the presets, the benchmarks' cross trees, the tests' own sub-builds): Make starts
# no object of a target before the libraries it links are built, so while one core compiled raster.cpp (eleven
# minutes under ASan, two at -O2) the other sat idle; Ninja orders only the links.
export CMAKE_GENERATOR=Ninja
fresh() {  # DIR: a build tree made by another generator is made afresh
  [ ! -f "$1/CMakeCache.txt" ] || grep -qs '^CMAKE_GENERATOR:INTERNAL=Ninja$' "$1/CMakeCache.txt" || rm -rf "$1"
}
failure_report() {  # DIR: what a failed suite left, printed last, where the end of a CI log shows it
  local input
  for input in "$1"/tests/fuzz/*/crashes/*; do
    [ -f "$input" ] || continue
    echo "fuzz input that failed, $input ($(stat -c %s "$input") bytes), base64:"
    base64 -w 0 "$input" | head -c 6000
    echo
  done
  grep -E 'ERROR: |SUMMARY: |check failed|runtime error|Test unit written|FAILED:' "$1/Testing/Temporary/LastTest.log" |
    tail -n 25 || true
}
run() {  # PRESET DIR [CMAKE-ARGS...]: configure, build and test with CMakePresets.json's presets of that name
  local preset=$1 dir=$2
  fresh "$dir"
  shift 2
  cmake --preset "$preset" -DFIXEL_WERROR=ON "$@" >/dev/null
  cmake --build --preset "$preset" -j"$jobs"
  ctest --preset "$preset" -j"$jobs" || { failure_report "$dir"; return 1; }
}
builds=("$@")
[ ${#builds[@]} -gt 0 ] || builds=(native sanitize armhf arm64 tidy bench)
for v in "${builds[@]}"; do
  case $v in
    native) run default build ;;
    sanitize)  # clang, for libFuzzer; a build tree configured with another compiler is made afresh
      grep -qs 'CMAKE_CXX_COMPILER:.*clang' build-sanitize/CMakeCache.txt || rm -rf build-sanitize
      run fuzz build-sanitize -DFIXEL_FUZZ_SECONDS="${FIXEL_FUZZ_SECONDS:-60}" ;;
    armhf | arm64)
      tools/cross/sysroot.sh "$v" "build-sysroot/$v"
      run "$v" "build-$v" ;;
    tidy) fresh build; tools/tidy.sh build ;;
    bench)
      for tree in build-bench-arm64 build-bench-armhf build-bench-m4; do fresh "$tree"; done
      tools/bench.sh --target all build ;;
    *) echo "tools/test.sh: unknown build '$v' (native, sanitize, armhf, arm64, tidy or bench)" >&2; exit 2 ;;
  esac
done
