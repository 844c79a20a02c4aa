#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Cross-builds an arm64 fixel-run against libgpiod 2 (platform/gpio_v2.cpp, libgpiod linked statically) for the
# emulated board, whose tools/board-vm/run.sh takes it in place of the arm64 build's own (it needs no libgpiod.so):
#   tools/gpiod2/cross.sh SYSROOT OUTDIR     → prints OUTDIR/build/bin/fixel-run
# SYSROOT is the arm64 one of tools/cross/sysroot.sh. The cross toolchain has pkg-config prefix every path with the
# sysroot, so libgpiod 2 (tools/gpiod2/build.sh) goes into a copy of it, OUTDIR/sysroot, under /opt/gpiod2, whose
# paths pkg-config leaves as they are; both are made once. The copy loses libgpiod 1.6: its gpiod.h would otherwise
# be found first, in the sysroot's usr/include, which the other libraries' include paths put before /opt's.
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "usage: tools/gpiod2/cross.sh SYSROOT OUTDIR" >&2
  exit 2
fi
triple=aarch64-linux-gnu
source_dir=$(cd "$(dirname "$0")/../.." && pwd)
out=$(realpath -m "$2")
sysroot="$out/sysroot"
[ -d "$1/usr/lib/$triple" ] || { echo "cross.sh: $1 holds no $triple libraries (tools/cross/sysroot.sh)" >&2; exit 1; }
if [ ! -d "$sysroot/usr" ]; then
  mkdir -p "$sysroot"
  cp -a "$1/." "$sysroot/"
  rm -f "$sysroot"/usr/include/gpiod.h* "$sysroot/usr/lib/$triple"/libgpiod* \
    "$sysroot/usr/lib/$triple"/pkgconfig/libgpiod*
fi
prefix=$("$source_dir/tools/gpiod2/build.sh" "$sysroot/opt/gpiod2" "$triple")
log="$out/build.log"
PKG_CONFIG_PATH="$prefix/lib/pkgconfig" cmake -S "$source_dir" -B "$out/build" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_TOOLCHAIN_FILE="$source_dir/cmake/toolchains/arm64.cmake" -DFIXEL_SYSROOT="$sysroot" -DFIXEL_TESTS=OFF \
  -DFIXEL_WERROR=ON >"$log" 2>&1 || { echo "cross.sh: configuring $out/build failed (log: $log)" >&2; exit 1; }
grep -q "GPIO through platform/gpio_v2.cpp" "$log" ||
  { echo "cross.sh: CMake did not choose gpio_v2.cpp for $prefix (log: $log)" >&2; exit 1; }
cmake --build "$out/build" --target fixel-run -j"$(nproc)" >>"$log" 2>&1 ||
  { echo "cross.sh: building fixel-run failed (log: $log)" >&2; exit 1; }
echo "$out/build/bin/fixel-run"
