# shellcheck shell=sh
# SPDX-License-Identifier: MIT
# Sourced (POSIX sh) by the tools that fetch Debian source packages: tools/cross/sysroot.sh (OpenMesh),
# tools/qemu-plugin/build.sh (QEMU's plugin header), tools/gpiod2/build.sh (libgpiod 2). A sources list of their own
# in a work folder, so the machine's apt lists and configuration stay untouched.
#   private_apt WORK SUITE   deb-src of Debian's SUITE (bookworm, trixie...) from the machine's own mirror; sets
#                            apt_private to the apt-get options that use it (to be word-split: no spaces in WORK)
#                            and updates its lists; non-zero if the update fails
private_apt() {
  mkdir -p "$1/lists/partial" "$1/cache/archives/partial"
  mirror=$(sed -n 's/^URIs: *\(http[^ ]*debian\)$/\1/p' /etc/apt/sources.list.d/debian.sources 2>/dev/null | head -n 1)
  echo "deb-src ${mirror:-http://deb.debian.org/debian} $2 main" >"$1/sources.list"
  apt_private="-o Dir::Etc::SourceList=$1/sources.list -o Dir::Etc::SourceParts=/nonexistent
    -o Dir::State::Lists=$1/lists -o Dir::Cache=$1/cache -o APT::Sandbox::User=root"
  # shellcheck disable=SC2086  # the options, word-split
  apt-get $apt_private update -q >/dev/null
}
