#!/bin/sh
# SPDX-License-Identifier: MIT
# Builds the private sysroot a cross build links against (see cmake/toolchains/linux-cross.cmake for why private):
#   tools/cross/sysroot.sh armhf|arm64 DIR
# Debian's packages of the target architecture are downloaded and unpacked into DIR, never installed; the
# header-only libraries go there too, so that no host header is ever on the cross compiler's include path.
# OpenMesh is built from Debian's source package, as static libraries: bookworm has no armhf binary of it, so an
# armhf package could not depend on one (arm64 is built the same way, one recipe for both). Needs root once for
# `dpkg --add-architecture` (done by .ci/run and tools/cross/test.sh's caller). Re-running with DIR complete is a no-op.
# For the Debian packages' Depends (cmake/packaging.cmake) the shlibs and symbols files of the unpacked packages are
# kept in DIR/DEBIAN, and the target's libc6, libstdc++6 and libgcc-s1 are unpacked into DIR/runtime with theirs in
# DIR/runtime/DEBIAN: the cross toolchain's copies of those are what builds link and run with (the sysroot has none),
# these only tell dpkg-shlibdeps which packages the binaries need on the target.
set -eu
arch=$1
dir=$(realpath -m "$2")
case $arch in
  armhf) triple=arm-linux-gnueabihf ;;
  arm64) triple=aarch64-linux-gnu ;;
  *) echo "sysroot.sh: unknown architecture '$arch' (armhf or arm64)" >&2; exit 2 ;;
esac
here=$(cd "$(dirname "$0")" && pwd)
# Older sysroots lack DEBIAN or libdrm, or hold OpenMesh as shared libraries: made again.
[ -f "$dir/.complete" ] && [ -f "$dir/runtime/DEBIAN/symbols" ] && [ -f "$dir/usr/include/xf86drmMode.h" ] &&
  ! ls "$dir/usr/lib/$triple"/libOpenMeshCore*.so* >/dev/null 2>&1 && exit 0
rm -rf "$dir" "$dir.work"
mkdir -p "$dir.work/debs" "$dir.work/apt/lists" "$dir.work/apt/cache/archives/partial"

unpack() {  # DEB ROOT: DEB's files into ROOT, its shlibs and symbols files appended to ROOT/DEBIAN's
  rm -rf "$dir.work/control"
  dpkg-deb -x "$1" "$2"
  dpkg-deb -e "$1" "$dir.work/control"
  mkdir -p "$2/DEBIAN"
  for file in shlibs symbols; do
    if [ -f "$dir.work/control/$file" ]; then cat "$dir.work/control/$file" >>"$2/DEBIAN/$file"; fi
  done
}
cd "$dir.work/debs"
apt-get download -q \
  libgpiod-dev:$arch libgpiod2:$arch libdrm-dev:$arch libdrm2:$arch libpng-dev:$arch libpng16-16:$arch \
  zlib1g-dev:$arch zlib1g:$arch \
  libtomlplusplus-dev:$arch libtomlplusplus3:$arch catch2:$arch libglm-dev libcli11-dev nlohmann-json3-dev
for deb in *.deb; do unpack "$deb" "$dir.work/root"; done
mkdir "$dir.work/runtime-debs"
cd "$dir.work/runtime-debs"
apt-get download -q libc6:$arch libstdc++6:$arch libgcc-s1:$arch
for deb in *.deb; do unpack "$deb" "$dir.work/root/runtime"; done
# OpenMesh's source, through a private sources list (tools/private-apt.sh).
cd "$dir.work/apt"
# shellcheck source=tools/private-apt.sh
. "$here/../private-apt.sh"
private_apt "$PWD" bookworm
apt-get $apt_private source --download-only -q openmesh
tar xzf openmesh_*.orig.tar.gz
cmake -S OpenMesh-* -B openmesh-build -DCMAKE_TOOLCHAIN_FILE="$here/../../cmake/toolchains/$arch.cmake" \
  -DFIXEL_SYSROOT="$dir.work/root" -DCMAKE_BUILD_TYPE=Release -DBUILD_APPS=OFF -DOPENMESH_DOCS=OFF \
  -DOPENMESH_BUILD_SHARED=OFF -DCMAKE_POSITION_INDEPENDENT_CODE=ON -DCMAKE_INSTALL_PREFIX="$dir.work/root/usr" \
  -DLIB_SUFFIX=/$triple >/dev/null
cmake --build openmesh-build -j"$(nproc)"
cmake --install openmesh-build >/dev/null
# On Linux OpenMesh builds shared and static libraries whatever OPENMESH_BUILD_SHARED says, and exports the shared
# ones: the shared ones go, and its CMake package is pointed at the static archives.
rm -f "$dir.work/root/usr/lib/$triple"/libOpenMesh*.so*
sed -i -e 's/SHARED IMPORTED/STATIC IMPORTED/' -e '/IMPORTED_SONAME/d' \
  -e 's/\(libOpenMesh[A-Za-z]*\)\.so\.[0-9.]*"/\1.a"/g' "$dir.work/root"/usr/share/OpenMesh/cmake/OpenMeshConfig*.cmake

mv "$dir.work/root" "$dir"
# Debian's -dev symlinks are absolute (libz.so -> /lib/TRIPLE/libz.so.1): point them into the tree they are in.
relink() {  # ROOT: the absolute links below ROOT, outside ROOT/runtime, point into ROOT
  find "$1" -path "$1/runtime" -prune -o -type l -print | while read -r link; do
    target=$(readlink "$link")
    case $target in /*) ln -sfn "$1$target" "$link" ;; esac
  done
}
relink "$dir"
relink "$dir/runtime"
rm -rf "$dir.work"
touch "$dir/.complete"
