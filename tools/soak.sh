#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The soak at full length, on demand: tests/test_soak.cpp's cases with FRAMES frames each (default 100,000), fixel-run's
# loop on the framebuffer display (page flipping, and copying rows) and on an SPI panel into the panel emulator. One
# line of figures per backend; the exit status is the test's (memory grown after the first 100 frames, or a last frame
# unlike fixel-sim's, fails it). CTest runs the same cases with 2,000 frames (label soak).
#   tools/soak.sh [FRAMES [BUILD-DIR]]    (BUILD-DIR: build/, configured RelWithDebInfo if it is not yet)
set -euo pipefail
cd "$(dirname "$0")/.."
frames=${1:-100000}
dir=${2:-build}
log=$(mktemp)
trap 'rm -f "$log"' EXIT
if [ ! -f "$dir/CMakeCache.txt" ]; then
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo >"$log" 2>&1 || { cat "$log" >&2; exit 1; }
fi
cmake --build "$dir" -j"$(nproc)" --target test_soak >"$log" 2>&1 || { cat "$log" >&2; exit 1; }
cache() { sed -n "s/^$1:[A-Z]*=//p" "$dir/CMakeCache.txt"; }
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); $(g++ --version | head -1)"
echo "build: $dir, $(cache CMAKE_BUILD_TYPE), FIXEL_SANITIZE=$(cache FIXEL_SANITIZE)"
status=0
FIXEL_SOAK_FRAMES=$frames "$dir/bin/test_soak" >"$log" 2>&1 || status=$?
sed -n 's/^soak //p' "$log"
if [ "$status" -ne 0 ]; then
  cat "$log" >&2
  echo "tools/soak.sh: the soak failed (status $status)" >&2
fi
exit "$status"
