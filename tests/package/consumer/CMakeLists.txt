# SPDX-License-Identifier: MIT
# A firmware's own build taking Fixel, one of three ways (FIXEL_TAKE), as tests/CMakeLists.txt's package tests run it:
#   find_package      the installed CMake package (CMAKE_PREFIX_PATH or Fixel_DIR): fixel::core
#   pkg-config        the installed fixel-core.pc (PKG_CONFIG_PATH)
#   add_subdirectory  the source tree's firmware_core
# It builds the README's firmware example (tests/readme_example.cpp). Only the pkg-config way sets the language
# level itself: the other two must carry C++20 from the package.
cmake_minimum_required(VERSION 3.21)
project(fixel_consumer CXX)
set(FIXEL_TAKE find_package CACHE STRING "find_package, pkg-config or add_subdirectory")
set(FIXEL_REPOSITORY "" CACHE PATH "the Fixel repository: the example, its mesh header, firmware_core")
set(FIXEL_EXPECT_PREFIX "" CACHE PATH "find_package and pkg-config must find Fixel under this prefix")

if(FIXEL_TAKE STREQUAL "find_package")
  find_package(Fixel 0.2 REQUIRED)
  set(core fixel::core)
  set(found_at ${Fixel_DIR})
elseif(FIXEL_TAKE STREQUAL "pkg-config")
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(FIXEL REQUIRED IMPORTED_TARGET fixel-core>=0.2)
  set(core PkgConfig::FIXEL)
  set(found_at ${FIXEL_LIBDIR})
  set(CMAKE_CXX_STANDARD 20)  # a .pc file has no way to say it
elseif(FIXEL_TAKE STREQUAL "add_subdirectory")
  add_subdirectory(${FIXEL_REPOSITORY}/firmware_core fixel_core)
  set(core fixel::core)
else()
  message(FATAL_ERROR "FIXEL_TAKE: '${FIXEL_TAKE}' is not find_package, pkg-config or add_subdirectory")
endif()
if(FIXEL_EXPECT_PREFIX)
  cmake_path(IS_PREFIX FIXEL_EXPECT_PREFIX "${found_at}" NORMALIZE under_prefix)
  if(NOT under_prefix)
    message(FATAL_ERROR "Fixel found at '${found_at}', not under ${FIXEL_EXPECT_PREFIX}")
  endif()
endif()

add_executable(consumer ${FIXEL_REPOSITORY}/tests/readme_example.cpp)
target_include_directories(consumer PRIVATE ${FIXEL_REPOSITORY})  # meshes/icosphere4_mesh.h
target_link_libraries(consumer PRIVATE ${core})

# On the bare-metal board the startup code calls board::run(), not main(): the hosted example is renamed and called
# from there (board_run.cpp), with the board's startup, semihosting and linker script, to run under qemu-system-arm.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(board ${FIXEL_REPOSITORY}/firmware_core/boards/cortex_m4)
  set_source_files_properties(${FIXEL_REPOSITORY}/tests/readme_example.cpp
                              PROPERTIES COMPILE_DEFINITIONS main=example_main)
  target_sources(consumer PRIVATE board_run.cpp ${board}/startup.cpp ${board}/semihosting.cpp)
  target_include_directories(consumer PRIVATE ${board})
  target_link_options(consumer PRIVATE -T${board}/mps2_an386.ld)
  set_target_properties(consumer PROPERTIES SUFFIX .elf)
endif()
