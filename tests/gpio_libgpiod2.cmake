# SPDX-License-Identifier: MIT
# The libgpiod 2 binding (platform/gpio_v2.cpp), on a machine whose own libgpiod is 1.6: libgpiod 2 is built from
# Debian's source package into GPIOD_DIR (tools/gpiod2/build.sh, once), the project configured against it through
# PKG_CONFIG_PATH in a build tree of its own (TREE), fixel-run and gpio-probe built there. CMake must have chosen
# gpio_v2.cpp; the platform library must call libgpiod 2's request API and none of 1.6's; and gpio-probe, run
# through each binding on the same chips, must print the same message: the v2 build's against the native one's
# (PROBE_V1). This machine has no GPIO chip, so the chips are the failures it can show: a missing one, and a device
# that is not a chip. The emulated board (tools/board-vm) has a chip for the rest.
foreach(var SOURCE_DIR TREE GPIOD_DIR GENERATOR CXX NM PROBE_V1 WERROR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "gpio_libgpiod2.cmake: -D${var}=... is required")
  endif()
endforeach()

include(${CMAKE_CURRENT_LIST_DIR}/run_command.cmake)

run(${SOURCE_DIR}/tools/gpiod2/build.sh ${GPIOD_DIR})
string(STRIP "${run_out}" prefix)
run(${CMAKE_COMMAND} -E env PKG_CONFIG_PATH=${prefix}/lib/pkgconfig
    ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${TREE} -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX} -DFIXEL_WERROR=${WERROR}
    -DFIXEL_PIXEL_FORMATS=0x1 -DCMAKE_BUILD_TYPE=Debug)  # one pixel format, unoptimized: the binding is what this
    # tree is for, and the rasterizer's seven formats at -O2 cost it two minutes of compiling
if(NOT run_out MATCHES "libgpiod 2[.][0-9.]*: GPIO through platform/gpio_v2.cpp")
  message(FATAL_ERROR "configured against ${prefix}, CMake did not choose gpio_v2.cpp:\n${run_out}")
endif()
run(${CMAKE_COMMAND} --build ${TREE} --target fixel-run gpio-probe -j2)

# The binding compiled: libgpiod 2's calls undefined in the platform library (fixel-run defines them, from the
# static libgpiod.a), 1.6's absent.
run(${NM} ${TREE}/platform/libfixel_platform.a)
foreach(symbol gpiod_chip_request_lines gpiod_line_request_set_value gpiod_chip_get_info gpiod_chip_get_line_info)
  if(NOT run_out MATCHES "U ${symbol}\n")
    message(FATAL_ERROR "libfixel_platform.a built against ${prefix} does not call ${symbol}")
  endif()
endforeach()
if(run_out MATCHES "gpiod_line_request_output|gpiod_chip_get_line\n")
  message(FATAL_ERROR "libfixel_platform.a built against ${prefix} calls libgpiod 1.6's API")
endif()
run(${NM} ${TREE}/bin/fixel-run)
if(NOT run_out MATCHES "T gpiod_chip_request_lines\n")
  message(FATAL_ERROR "${TREE}/bin/fixel-run does not hold libgpiod 2's gpiod_chip_request_lines")
endif()

foreach(chip gpiochip-fixel-none /dev/null)
  set(said "")
  foreach(probe ${PROBE_V1} ${TREE}/bin/gpio-probe)
    execute_process(COMMAND ${probe} ${chip} 0 OUTPUT_VARIABLE out RESULT_VARIABLE rc)
    if(NOT rc EQUAL 1)
      message(FATAL_ERROR "${probe} ${chip} 0 exited ${rc}, not 1 (its output: ${out})")
    endif()
    string(STRIP "${out}" out)
    list(APPEND said "${out}")
  endforeach()
  list(GET said 0 v1)
  list(GET said 1 v2)
  message(STATUS "both bindings: ${v2}")
  if(NOT v1 STREQUAL v2)
    message(FATAL_ERROR "${chip}: libgpiod 1.6's binding says\n  ${v1}\nlibgpiod 2's says\n  ${v2}")
  endif()
  if(NOT v2 MATCHES "^${chip}: (no such GPIO chip|not a usable GPIO chip)")
    message(FATAL_ERROR "${chip}: unexpected message ${v2}")
  endif()
endforeach()
