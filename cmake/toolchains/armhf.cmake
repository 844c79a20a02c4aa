# SPDX-License-Identifier: MIT
# 32-bit Raspberry Pi class boards (Raspberry Pi OS / Debian armhf: ARMv7, hard float). Compiler from
# crossbuild-essential-armhf; see linux-cross.cmake.
set(CMAKE_SYSTEM_PROCESSOR arm)
set(FIXEL_CROSS_TRIPLE arm-linux-gnueabihf)
set(FIXEL_QEMU qemu-arm)
# GCC notes that the ABI of some argument passing changed in GCC 7.1: nothing in Fixel crosses that ABI boundary.
set(CMAKE_CXX_FLAGS_INIT "-Wno-psabi")
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross.cmake)
