#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds libgpiod 2's C library, static, into a prefix of its own, for testing platform/gpio_v2.cpp on a Debian 12
# machine (which has libgpiod 1.6):
#   tools/gpiod2/build.sh OUTDIR [HOST]      → OUTDIR/HOST/{include/gpiod.h,lib/libgpiod.a,lib/pkgconfig/libgpiod.pc}
# and prints that prefix, OUTDIR/HOST, on stdout (all it prints when it succeeds).
# HOST is a GNU triple (default: this machine's, gcc -dumpmachine); another one cross-compiles with HOST-gcc, e.g.
# aarch64-linux-gnu for the emulated board. The source is Debian 13's (trixie) libgpiod package, whose upstream
# tarball carries its configure script: the .orig.tar.xz alone is fetched with apt's own downloader, checked against
# the hash in the signed Sources index of a private sources list (as tools/qemu-plugin/build.sh does), and kept in
# OUTDIR; with it there nothing is downloaded again, and with the prefix there nothing is built again.
set -euo pipefail
if [ $# -lt 1 ] || [ $# -gt 2 ]; then
  echo "usage: tools/gpiod2/build.sh OUTDIR [HOST]" >&2
  exit 2
fi
out=$(realpath -m "$1")
host=${2:-$(gcc -dumpmachine)}
prefix="$out/$host"
[ -f "$prefix/lib/pkgconfig/libgpiod.pc" ] && { echo "$prefix"; exit 0; }
mkdir -p "$out"
tarball=$(find "$out" -maxdepth 1 -name 'libgpiod_2.*.orig.tar.xz' | head -n 1)
if [ -z "$tarball" ]; then
  work="$out/apt"
  rm -rf "$work"
  # shellcheck source=tools/private-apt.sh disable=SC2086  # $apt_private: options, word-split
  . "$(cd "$(dirname "$0")" && pwd)/../private-apt.sh"
  private_apt "$work" trixie ||
    { echo "build.sh: apt-get update of the private deb-src list failed" >&2; exit 1; }
  # One line per file of the source package: 'URI' NAME SIZE SHA256:HASH. Only the upstream tarball is needed.
  read -r uri name _ hash < <(cd "$work" && apt-get $apt_private source --print-uris -q libgpiod 2>/dev/null |
    grep "libgpiod_2\.[^ ]*\.orig\.tar\.xz") ||
    { echo "build.sh: no libgpiod 2 source package in trixie's Sources index" >&2; exit 1; }
  /usr/lib/apt/apt-helper $apt_private download-file "${uri//\'/}" "$work/$name" "$hash" >/dev/null ||
    { echo "build.sh: could not download ${uri//\'/}" >&2; exit 1; }
  mv "$work/$name" "$out/$name"
  rm -rf "$work"
  tarball="$out/$name"
fi
src="$out/source-$host"
rm -rf "$src"
mkdir -p "$src"
tar --no-same-owner -xJf "$tarball" -C "$src" --strip-components=1
# Only the C library (configure's default: no tools, bindings, tests or documentation), static.
(cd "$src" && ./configure -q --host="$host" --prefix="$prefix" --disable-shared >"$src.log" 2>&1 &&
  make -j"$(nproc)" install >>"$src.log" 2>&1) ||
  { echo "build.sh: building libgpiod for $host failed (log: $src.log)" >&2; exit 1; }
rm -rf "$src" "$src.log"
echo "$prefix"
