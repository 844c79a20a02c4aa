#!/usr/bin/env bash
# Builds and runs every test, in four builds:
#   native    build/           the whole suite
#   sanitize  build-sanitize/  the whole suite under AddressSanitizer + UBSan
#   armhf     build-armhf/     the whole suite cross-compiled, run under qemu-arm
#   arm64     build-arm64/     the same under qemu-aarch64, and the emulated arm64 board (label vm)
# Both cross suites include the precision scenes' golden checksums: the output is bit-exact on all three.
#   tools/test.sh [native|sanitize|armhf|arm64]...    (no argument: all four, in that order)
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
run() {  # DIR CMAKE-ARGS...
  local dir=$1
  shift
  cmake -S . -B "$dir" "$@" >/dev/null
  cmake --build "$dir" -j"$jobs"
  ctest --test-dir "$dir" --output-on-failure -j"$jobs"
}
builds=("$@")
[ ${#builds[@]} -gt 0 ] || builds=(native sanitize armhf arm64)
for v in "${builds[@]}"; do
  case $v in
    native) run build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFIXEL_SANITIZE=OFF ;;
    sanitize) run build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFIXEL_SANITIZE=ON ;;
    armhf | arm64)
      tools/cross/sysroot.sh "$v" "build-sysroot/$v"
      run "build-$v" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_TOOLCHAIN_FILE="cmake/toolchains/$v.cmake" \
        -DFIXEL_SYSROOT="$PWD/build-sysroot/$v" ;;
    *) echo "tools/test.sh: unknown build '$v' (native, sanitize, armhf or arm64)" >&2; exit 2 ;;
  esac
done
