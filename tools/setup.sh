#!/usr/bin/env bash
# Fresh Debian 12 machine → dependencies installed, everything built, the demo scene rendered to build/demo.png.
set -euo pipefail
cd "$(dirname "$0")/.."
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends \
  build-essential cmake catch2 libglm-dev libopenmesh-dev libpng-dev libcli11-dev libtomlplusplus-dev \
  nlohmann-json3-dev libgpiod-dev pkg-config assimp-testmodels valgrind >/dev/null
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j"$(nproc)"
build/bin/fixel-sim render scenes/demo.toml --frames 1 -o build/demo.png
echo "rendered build/demo.png"
