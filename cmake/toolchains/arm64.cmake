# SPDX-License-Identifier: MIT
# 64-bit Raspberry Pi class boards (Debian arm64). Compiler from crossbuild-essential-arm64; see linux-cross.cmake.
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(FIXEL_CROSS_TRIPLE aarch64-linux-gnu)
set(FIXEL_QEMU qemu-aarch64)
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross.cmake)
