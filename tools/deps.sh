#!/usr/bin/env bash
# Installs the Debian 12 packages that the build and the whole test suite need: the host libraries, the armhf and
# arm64 cross compilers with qemu-user (cross suites), arm-none-eabi (bare metal), qemu-system-arm (the emulated
# board), clang-14 with libFuzzer and clang-tidy-14 (the sanitizer and fuzz build, tools/tidy.sh), glib for the
# QEMU counting plugin (tools/qemu-plugin, tools/bench.sh), file for CPack's Debian packages (cmake/packaging.cmake)
# and lintian to check them. The cross builds'
# own libraries are not installed but unpacked by tools/cross/sysroot.sh, which needs the two foreign architectures
# known to dpkg and apt (added here). Used by tools/setup.sh and .ci/run.
set -euo pipefail
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo dpkg --add-architecture armhf
$sudo dpkg --add-architecture arm64
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends \
  build-essential cmake pkg-config catch2 libglm-dev libopenmesh-dev libpng-dev libcli11-dev libtomlplusplus-dev \
  nlohmann-json3-dev libgpiod-dev assimp-testmodels valgrind libglib2.0-dev \
  crossbuild-essential-armhf crossbuild-essential-arm64 qemu-user \
  gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib binutils-arm-none-eabi \
  qemu-system-arm kmod cpio xz-utils \
  clang-14 libclang-rt-14-dev clang-tidy-14 file lintian >/dev/null
