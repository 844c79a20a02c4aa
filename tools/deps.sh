#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs the Debian packages the project needs, in three nested sets:
#   tools/deps.sh board   building and running fixel-run, fixel-sim and fixel-bench (configured -DFIXEL_TESTS=OFF):
#                         what an arm64 or armhf board needs (tools/setup.sh on one). Only -dev names, which
#                         pull the runtime libraries in: libgpiod-dev is libgpiod 1.6 on Debian 12 and libgpiod 2
#                         (runtime libgpiod3) on Debian 13 / Raspberry Pi OS, both bound (platform/gpio_v*.cpp).
#   tools/deps.sh tests   board, and the native test suite: Catch2 2.x, the assimp test models (test_mesh_io).
#   tools/deps.sh dev     (the default) tests, and the rest of tools/test.sh on Debian 12: Ninja (its generator),
#                         the armhf and arm64 cross compilers with qemu-user (cross suites), arm-none-eabi (bare
#                         metal), qemu-system-arm with kmod, cpio and xz (the emulated board), clang-14 with libFuzzer
#                         and clang-tidy-14 (the sanitizer and fuzz build, tools/tidy.sh), valgrind and glib for the
#                         benchmarks and QEMU's counting plugin (tools/bench.sh, tools/qemu-plugin), file and lintian
#                         for the Debian packages (cmake/packaging.cmake). The cross builds' own libraries are not
#                         installed but unpacked by tools/cross/sysroot.sh, which needs the two foreign
#                         architectures known to dpkg and apt (added here, for dev only).
# Used by tools/setup.sh and .ci/run (dev).
set -euo pipefail
set_name=${1:-dev}
board=(build-essential cmake pkg-config libgpiod-dev libdrm-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  libpng-dev libopenmesh-dev libglm-dev)
tests=(catch2 assimp-testmodels)
dev=(
  ninja-build  # tools/test.sh's generator
  crossbuild-essential-armhf crossbuild-essential-arm64 qemu-user
  gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib binutils-arm-none-eabi
  qemu-system-arm kmod cpio xz-utils
  clang-14 libclang-rt-14-dev clang-tidy-14
  valgrind libglib2.0-dev
  file lintian  # CPack's Debian packages (cmake/packaging.cmake) and their check
)
case $set_name in
  board) packages=("${board[@]}") ;;
  tests) packages=("${board[@]}" "${tests[@]}") ;;
  dev) packages=("${board[@]}" "${tests[@]}" "${dev[@]}") ;;
  *) echo "usage: tools/deps.sh [board|tests|dev]" >&2; exit 2 ;;
esac
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
if [ "$set_name" = dev ]; then
  $sudo dpkg --add-architecture armhf
  $sudo dpkg --add-architecture arm64
fi
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${packages[@]}" >/dev/null
