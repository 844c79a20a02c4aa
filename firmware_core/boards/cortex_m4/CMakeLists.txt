# SPDX-License-Identifier: MIT
# Fixel on a bare-metal Cortex-M4F: firmware_core cross-built for the Arm MPS2 AN386 board (QEMU's
# -machine mps2-an386), and a firmware that renders a compiled-in baked mesh in 16-row bands and prints each
# frame's CRC-32 through semihosting (frame.h). A project of its own, configured with the cortex-m4 toolchain:
#
#   cmake -S firmware_core/boards/cortex_m4 -B build-m4 -DCMAKE_TOOLCHAIN_FILE=$PWD/cmake/toolchains/cortex-m4.cmake
#         [-DFIXEL_MESH_HEADER=torus20k_mesh.h -DFIXEL_MESH_SYMBOL=torus20k_mesh]   (default: meshes/icosphere4_mesh.h)
#   cmake --build build-m4      # prints arm-none-eabi-size of firmware.elf
#   qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic -semihosting-config enable=on,target=native \
#                   -kernel build-m4/firmware.elf
#   cmake --build build-m4 --target bench   # bench.elf: the benchmark's scenes, counted by tools/bench.sh
#
# The build fails when firmware.elf's link map or symbol table shows the heap or exception support
# (check_link.cmake). alloc_probe.elf, which allocates, is built without that check, for the test that shows the
# check can fail (tests/CMakeLists.txt runs these as CTests, label bare-metal).
cmake_minimum_required(VERSION 3.25)
project(fixel_cortex_m4 CXX)

if(NOT CMAKE_SYSTEM_NAME STREQUAL "Generic")
  message(FATAL_ERROR "configure with -DCMAKE_TOOLCHAIN_FILE=<repository>/cmake/toolchains/cortex-m4.cmake")
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)  # -O2 -g, as the host builds; -g adds nothing that is loaded
endif()
option(FIXEL_WERROR "Treat warnings as errors (tools/test.sh and CI)" OFF)
set(FIXEL_WARNINGS -Wall -Wextra -Wconversion -Wshadow)
if(FIXEL_WERROR)
  list(APPEND FIXEL_WARNINGS -Werror)
endif()

set(repository ${CMAKE_CURRENT_SOURCE_DIR}/../../..)
cmake_path(ABSOLUTE_PATH repository NORMALIZE)
set(FIXEL_MESH_HEADER ${repository}/meshes/icosphere4_mesh.h CACHE FILEPATH "baked mesh header (fixel-sim --header)")
set(FIXEL_MESH_SYMBOL icosphere4_mesh CACHE STRING "the mesh array's name in FIXEL_MESH_HEADER")
if(NOT EXISTS ${FIXEL_MESH_HEADER})
  message(FATAL_ERROR "FIXEL_MESH_HEADER: ${FIXEL_MESH_HEADER} does not exist")
endif()

# firmware_core for the board with only the pixel formats FORMATS (target.h: bit i is PixelFormat i) compiled in:
# all seven would be two thirds of .text. ARGN: EXCLUDE_FROM_ALL, or nothing.
file(GLOB core_sources CONFIGURE_DEPENDS ${repository}/firmware_core/src/*.cpp)
function(fixel_core_library name formats)
  add_library(${name} STATIC ${ARGN} ${core_sources})
  target_include_directories(${name} PUBLIC ${repository}/firmware_core/include)
  target_compile_options(${name} PRIVATE ${FIXEL_WARNINGS})
  target_compile_definitions(${name} PUBLIC FIXEL_PIXEL_FORMATS=${formats})
endfunction()
fixel_core_library(fixel_core 0x1)  # the frame's format (frame.h: rgb565)

find_program(FIXEL_ARM_SIZE arm-none-eabi-size REQUIRED)
set(linker_script ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld)

# An ELF for the board, with startup code, semihosting, the linker script and a link map NAME.map.
function(board_executable name)
  add_executable(${name} ${ARGN} startup.cpp semihosting.cpp)
  set_target_properties(${name} PROPERTIES SUFFIX .elf LINK_DEPENDS ${linker_script})
  target_compile_options(${name} PRIVATE ${FIXEL_WARNINGS})
  target_link_options(${name} PRIVATE -T${linker_script} -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${name}.map)
endfunction()

include(board_frame.cmake)
board_executable(firmware main.cpp)
target_link_libraries(firmware PRIVATE fixel_core)
fixel_board_frame(firmware ${FIXEL_MESH_HEADER} ${FIXEL_MESH_SYMBOL})
add_custom_command(TARGET firmware POST_BUILD COMMAND ${FIXEL_ARM_SIZE} $<TARGET_FILE:firmware>)

# The check writes a stamp only when it passes, so a failed check fails every build until the link is fixed.
add_custom_command(
  OUTPUT firmware.link-checked
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DELF=$<TARGET_FILE:firmware> -DMAP=${CMAKE_CURRENT_BINARY_DIR}/firmware.map
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_link.cmake
  COMMAND ${CMAKE_COMMAND} -E touch firmware.link-checked
  DEPENDS firmware ${CMAKE_CURRENT_SOURCE_DIR}/check_link.cmake)
add_custom_target(link_check ALL DEPENDS firmware.link-checked)

# newlib's system call stubs (nosys.specs) give operator new's malloc the _sbrk it needs, and `end` (the heap's
# start, which the board's linker script does not have) is put after .bss, so the probe links; it is never run.
board_executable(alloc_probe alloc_probe.cpp)
target_link_options(alloc_probe PRIVATE -specs=nosys.specs -Wl,--defsym=end=__bss_end)

# bench.elf (bench_main.cpp): the benchmark's scenes for tools/bench.sh, which builds it by name (`--target bench`;
# not part of the default build), with meshes/icosphere4_mesh.h, icosphere4_textured.h, quad_mesh.h, cube_mesh.h
# and torus_mesh.h (365 KB of flash) compiled in. RGB565 and XRGB8888 are compiled in, the formats of the cases it
# draws.
fixel_core_library(fixel_core_bench 0x21 EXCLUDE_FROM_ALL)
board_executable(bench bench_main.cpp)
set_target_properties(bench PROPERTIES EXCLUDE_FROM_ALL ON)
target_include_directories(bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/.. ${repository})
target_link_libraries(bench PRIVATE fixel_core_bench)
fixel_board_frame(bench ${FIXEL_MESH_HEADER} ${FIXEL_MESH_SYMBOL})
