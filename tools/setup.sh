#!/usr/bin/env bash
# Fresh Debian 12 machine → dependencies installed, everything built, the demo scene rendered to build/demo.png.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j"$(nproc)"
build/bin/fixel-sim render scenes/demo.toml --frames 1 -o build/demo.png
echo "rendered build/demo.png"
