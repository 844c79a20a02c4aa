#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds the instruction-counting QEMU plugin (count.c) into OUTDIR/libcount.so:
#   tools/qemu-plugin/build.sh OUTDIR
# Debian ships no QEMU plugin headers, so qemu-plugin.h comes from Debian's own qemu source package (bookworm, the
# QEMU that qemu-user and qemu-system-arm are), fetched through a private sources list: the machine's lists stay
# untouched. Only the header is kept (OUTDIR/qemu-plugin.h); with it there, nothing is downloaded again.
set -euo pipefail
[ $# -eq 1 ] || { echo "usage: tools/qemu-plugin/build.sh OUTDIR" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
out=$(realpath -m "$1")
mkdir -p "$out"
if [ ! -f "$out/qemu-plugin.h" ]; then
  work="$out/qemu-source"
  rm -rf "$work"
  # shellcheck source=tools/private-apt.sh
  . "$here/../private-apt.sh"
  private_apt "$work" bookworm || { echo "build.sh: apt-get update of the private deb-src list failed" >&2; exit 1; }
  # shellcheck disable=SC2086  # the options, word-split
  (cd "$work" && apt-get $apt_private source --download-only -q qemu >/dev/null) ||
    { echo "build.sh: could not download Debian's qemu source package" >&2; exit 1; }
  tar --no-same-owner -xJf "$work"/qemu_*.orig.tar.xz -C "$work" --wildcards '*/include/qemu/qemu-plugin.h'
  mv "$work"/qemu-*/include/qemu/qemu-plugin.h "$out/qemu-plugin.h"
  rm -rf "$work"
fi
# shellcheck disable=SC2046  # pkg-config prints several flags
gcc -O2 -Wall -Wextra -Werror -fPIC -shared $(pkg-config --cflags glib-2.0) -I"$out" "$here/count.c" \
  -o "$out/libcount.so" $(pkg-config --libs glib-2.0)
