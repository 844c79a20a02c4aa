# SPDX-License-Identifier: MIT
# Shared part of the Linux cross toolchains (armhf.cmake, arm64.cmake set FIXEL_CROSS_TRIPLE and the processor first).
#
# The target's libraries come from a private sysroot of unpacked Debian packages (tools/cross/sysroot.sh), not from
# multiarch installs: installing libfoo-dev:ARCH pulls in that architecture's libc6, which must match the host's to
# the patch level and otherwise upgrades it, and then qemu can load two mismatched glibcs. The C library itself is
# the cross compiler's own (/usr/TRIPLE, from crossbuild-essential-ARCH).
#
# Tests run under qemu-user (CMAKE_CROSSCOMPILING_EMULATOR), so `ctest` in a cross build runs the whole suite.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_C_COMPILER ${FIXEL_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${FIXEL_CROSS_TRIPLE}-g++)
set(CMAKE_LIBRARY_ARCHITECTURE ${FIXEL_CROSS_TRIPLE})

if(NOT FIXEL_SYSROOT)
  set(FIXEL_SYSROOT "$ENV{FIXEL_SYSROOT}")
endif()
if(NOT IS_DIRECTORY "${FIXEL_SYSROOT}/usr/lib/${FIXEL_CROSS_TRIPLE}")
  message(FATAL_ERROR "FIXEL_SYSROOT (${FIXEL_SYSROOT}) holds no ${FIXEL_CROSS_TRIPLE} libraries: "
                      "make it with tools/cross/sysroot.sh")
endif()
# Passed on to try_compile projects, which re-read this file.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES FIXEL_SYSROOT)

set(CMAKE_FIND_ROOT_PATH "${FIXEL_SYSROOT}" /usr/${FIXEL_CROSS_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config (libgpiod) reads the sysroot's .pc files and prefixes their paths with it.
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${FIXEL_SYSROOT}")
set(ENV{PKG_CONFIG_LIBDIR} "${FIXEL_SYSROOT}/usr/lib/${FIXEL_CROSS_TRIPLE}/pkgconfig:${FIXEL_SYSROOT}/usr/share/pkgconfig")

# -L: the dynamic loader and libc of the cross toolchain; -E: the sysroot's shared libraries.
set(CMAKE_CROSSCOMPILING_EMULATOR ${FIXEL_QEMU};-L;/usr/${FIXEL_CROSS_TRIPLE};-E;LD_LIBRARY_PATH=${FIXEL_SYSROOT}/usr/lib/${FIXEL_CROSS_TRIPLE}:${FIXEL_SYSROOT}/lib/${FIXEL_CROSS_TRIPLE})

# The sysroot's libraries need each other (libpng needs libz.so.1) from folders the linker does not know.
set(CMAKE_EXE_LINKER_FLAGS_INIT
    "-Wl,-rpath-link,${FIXEL_SYSROOT}/lib/${FIXEL_CROSS_TRIPLE}:${FIXEL_SYSROOT}/usr/lib/${FIXEL_CROSS_TRIPLE}")
