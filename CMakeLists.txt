# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)
include(firmware_core/cmake/version.cmake)  # FIXEL_VERSION, from firmware_core/include/fixel/version.h
project(fixel VERSION ${FIXEL_VERSION} LANGUAGES CXX)
# Libraries install into Debian's multiarch folder (lib/x86_64-linux-gnu) whatever the prefix, not only under /usr as
# GNUInstallDirs does: the packages made from any build tree (cmake/packaging.cmake) then hold them where the
# target's cross pkg-config and linker look, and /usr/local/lib/TRIPLE is on Debian's default search paths too.
if(CMAKE_LIBRARY_ARCHITECTURE AND NOT DEFINED CMAKE_INSTALL_LIBDIR)
  set(CMAKE_INSTALL_LIBDIR lib/${CMAKE_LIBRARY_ARCHITECTURE} CACHE PATH "Object code libraries (LIBDIR)")
endif()

# Fixel: a fixed-point, allocation-free 3D renderer for small devices.
#   firmware_core/  the device pipeline (freestanding C++20, no dependencies)
#   platform/       the hosted Linux layer (scene files, displays, GPIO, fixel-run)
#   host_sim/       simulator, float reference, comparison, mesh tools (fixel-sim)
#   tests/          Catch2 suites, run through CTest

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# The host tools' float arithmetic (baking, the reference renderer) must round alike on every architecture: GCC fuses
# a*b+c into one FMA on aarch64 by default (C++ is not covered by its ISO-mode exception), which moved reference
# pixels on arm64 by up to 2 levels. firmware_core has no floating point; this keeps its references comparable.
add_compile_options(-ffp-contract=off)

option(FIXEL_SANITIZE "Build everything with -fsanitize=address,undefined" OFF)
if(FIXEL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings as errors are the project's own check (tools/test.sh and CI turn it on), not every user's build: a newer
# compiler's new warning must not break someone's build of a release.
option(FIXEL_WERROR "Treat warnings as errors" OFF)
set(FIXEL_WARNINGS -Wall -Wextra -Wconversion -Wshadow)
if(FIXEL_WERROR)
  list(APPEND FIXEL_WARNINGS -Werror)
endif()

# libFuzzer targets (tests/fuzz): needs clang; combine with FIXEL_SANITIZE, as tools/test.sh's sanitize build does.
option(FIXEL_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)

# The test suite needs Catch2 2.x and more (tools/deps.sh tests); a board building only the programs goes without.
option(FIXEL_TESTS "Build the test suite (tests/)" ON)

# Bare metal (cmake --preset cortex-m4): no host, so no platform layer, tools or tests; the board's project builds
# firmware_core its own way (one pixel format compiled in) with its firmware.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  add_subdirectory(firmware_core/boards/cortex_m4)
  return()
endif()

enable_testing()
add_subdirectory(firmware_core)
add_subdirectory(platform)
add_subdirectory(host_sim)
if(FIXEL_TESTS)
  add_subdirectory(tests)
endif()
if(FIXEL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
include(cmake/packaging.cmake)
