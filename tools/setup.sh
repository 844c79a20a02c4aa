#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Fresh Debian machine → dependencies installed, everything built, the demo scene rendered to build/demo.png:
#   tools/setup.sh [--board|--dev]
# --board (the default on arm64 and armhf, i.e. on the board itself): tools/deps.sh board, and the programs only
# (-DFIXEL_TESTS=OFF). --dev (the default elsewhere): tools/deps.sh dev, and everything with the test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
case ${1:-} in
  --board) kind=board ;;
  --dev) kind=dev ;;
  "") case $(dpkg --print-architecture) in arm64 | armhf) kind=board ;; *) kind=dev ;; esac ;;
  *) echo "usage: tools/setup.sh [--board|--dev]" >&2; exit 2 ;;
esac
tools/deps.sh "$kind"
tests=ON
[ "$kind" = board ] && tests=OFF
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFIXEL_TESTS=$tests >/dev/null
cmake --build build -j"$(nproc)"
build/bin/fixel-sim render scenes/demo.toml --frames 1 -o build/demo.png
echo "rendered build/demo.png"
