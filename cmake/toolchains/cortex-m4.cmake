# SPDX-License-Identifier: MIT
# Bare-metal Cortex-M4F (hard float): arm-none-eabi-gcc from Debian's gcc-arm-none-eabi, with newlib-nano and
# libstdc++-arm-none-eabi-newlib. There is no operating system and no heap: see firmware_core/boards/cortex_m4/.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
# A test program cannot be linked without a board's linker script and startup code; compile-only checks suffice.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# -mfloat-abi=hard with -mcpu=cortex-m4 selects the single-precision FPv4-SP and the thumb/v7e-m+fp/hard multilib.
# -ffunction-sections/-fdata-sections let --gc-sections drop every function and object nothing reaches.
set(CMAKE_C_FLAGS_INIT "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -ffunction-sections -fdata-sections \
-fno-exceptions -fno-rtti -fno-threadsafe-statics")
# newlib-nano for memcpy/memset; no crt0 (the board has its own startup); no system calls are provided, so
# anything that would need one (malloc's _sbrk, stdio) fails to link.
set(CMAKE_EXE_LINKER_FLAGS_INIT "-specs=nano.specs -nostartfiles -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH /usr/lib/arm-none-eabi)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
