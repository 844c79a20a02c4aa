# SPDX-License-Identifier: MIT
# The device pipeline: no heap, no exceptions, no RTTI, no floating point, no global mutable state.
#
# A project of its own, so a firmware can take the core alone: add_subdirectory(firmware_core), FetchContent with
# SOURCE_SUBDIR firmware_core, or `cmake -S firmware_core` with any toolchain and `cmake --install`, which installs
# the headers, libfixel_core.a, the CMake package (find_package(Fixel 0.2 REQUIRED) gives fixel::core) and
# fixel-core.pc. Nothing here needs more than a C++20 compiler.
cmake_minimum_required(VERSION 3.21)
include(${CMAKE_CURRENT_LIST_DIR}/cmake/version.cmake)
project(fixel_core VERSION ${FIXEL_VERSION} DESCRIPTION "Fixel's fixed-point, allocation-free 3D pipeline"
        LANGUAGES CXX)
include(GNUInstallDirs)
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "the core taken alone is built optimized unless told otherwise" FORCE)
endif()

# The pixel formats compiled in (target.h: bit i is PixelFormat i; empty: all seven). One format is a third of the
# code of all seven, which matters in a microcontroller's flash.
set(FIXEL_PIXEL_FORMATS "" CACHE STRING "pixel formats compiled into firmware_core, a mask of target.h's bits")

file(GLOB FIXEL_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fixel_core STATIC ${FIXEL_CORE_SOURCES})
add_library(fixel::core ALIAS fixel_core)
set_target_properties(fixel_core PROPERTIES EXPORT_NAME core)
target_include_directories(fixel_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(fixel_core PUBLIC cxx_std_20)
# FIXEL_WARNINGS: the project's warnings when built as part of the whole tree (the top-level CMakeLists.txt).
target_compile_options(fixel_core PRIVATE ${FIXEL_WARNINGS} -fno-exceptions -fno-rtti)
set(fixel_pc_cflags "")
if(FIXEL_PIXEL_FORMATS)
  target_compile_definitions(fixel_core PUBLIC FIXEL_PIXEL_FORMATS=${FIXEL_PIXEL_FORMATS})
  set(fixel_pc_cflags " -DFIXEL_PIXEL_FORMATS=${FIXEL_PIXEL_FORMATS}")
endif()

include(${CMAKE_CURRENT_LIST_DIR}/cmake/install.cmake)
