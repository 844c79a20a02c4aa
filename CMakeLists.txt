cmake_minimum_required(VERSION 3.25)
project(fixel VERSION 0.2.0 LANGUAGES CXX)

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

enable_testing()
add_subdirectory(firmware_core)
add_subdirectory(platform)
add_subdirectory(host_sim)
add_subdirectory(tests)
if(FIXEL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
include(cmake/packaging.cmake)
