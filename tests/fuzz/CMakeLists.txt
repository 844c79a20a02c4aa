# SPDX-License-Identifier: MIT
# libFuzzer targets (tests/fuzz/README.md): fuzz_NAME for each body fuzz_NAME.h, run by CTest for
# FIXEL_FUZZ_SECONDS on its corpus (label fuzz); tools/fuzz.sh runs one for long. The bodies are also replayed over
# the corpora and regression inputs by tests/test_fuzz_regressions.cpp in every build.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FIXEL_FUZZ needs clang's libFuzzer: configure with CC=clang-14 CXX=clang++-14")
endif()
if(NOT FIXEL_SANITIZE)
  message(FATAL_ERROR "FIXEL_FUZZ needs FIXEL_SANITIZE=ON: the targets run under AddressSanitizer and UBSan")
endif()
set(FIXEL_FUZZ_SECONDS 60 CACHE STRING "Seconds CTest runs each fuzz target")

# Coverage feedback comes from the code under test. The targets' own code (the checks, the panel emulator) is left
# uninstrumented: its per-pixel comparisons would otherwise take most of the time, and guide nothing.
foreach(library fixel_core fixel_platform fixel_host)
  target_compile_options(${library} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()

foreach(name mesh_import baked_mesh baked_texture scene_file raster panel)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE fixel_host)
  target_compile_options(fuzz_${name} PRIVATE ${FIXEL_WARNINGS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_test(NAME fuzz_${name}
           COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:fuzz_${name}> -DSECONDS=${FIXEL_FUZZ_SECONDS}
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/${name} -DCORPUS=${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                   -DREGRESSIONS=${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}
                   -DDICTIONARY=${CMAKE_CURRENT_SOURCE_DIR}/${name}.dict
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
  math(EXPR limit "${FIXEL_FUZZ_SECONDS} + 300")
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT ${limit})
endforeach()
