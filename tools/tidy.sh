#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# clang-tidy 14 with the checked-in .clang-tidy over every translation unit of the project (the native build's
# compile_commands.json); any finding fails (WarningsAsErrors: '*').   tools/tidy.sh [BUILD_DIR]   (default build/)
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build}
cmake -S . -B "$dir" -DCMAKE_EXPORT_COMPILE_COMMANDS=ON >/dev/null
cmake --build "$dir" -j"$(nproc)" >/dev/null  # generated headers (the bare-metal mesh) must exist
if run-clang-tidy-14 -quiet -p "$dir" -j"$(nproc)" "$PWD/(firmware_core|platform|host_sim|tests)/" >"$dir/tidy.log" 2>&1; then
  echo "clang-tidy: clean ($(grep -c '^clang-tidy-14 ' "$dir/tidy.log" || true) files)"
else
  grep -v -E '^[0-9]+ warnings? generated\.$|^Suppressed [0-9]+ warnings|^Use -header-filter|^clang-tidy-14 ' \
    "$dir/tidy.log"
  echo "clang-tidy: findings above ($dir/tidy.log)" >&2
  exit 1
fi
