#!/usr/bin/env bash
# Builds and runs every test twice: a normal build, then one under AddressSanitizer and UBSan.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
for variant in "build -DFIXEL_SANITIZE=OFF" "build-sanitize -DFIXEL_SANITIZE=ON"; do
  set -- $variant
  dir=$1
  shift
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@" >/dev/null
  cmake --build "$dir" -j"$jobs"
  ctest --test-dir "$dir" --output-on-failure -j"$jobs"
done
