# SPDX-License-Identifier: MIT
# Runs the firmware under QEMU (mps2-an386; semihosting output goes to QEMU's stderr) and the host build of the
# same frames, and fails unless both print the same checksum lines, with no error: firmware_core is then bit-exact
# on the Cortex-M4. It fails too when the firmware's RAM (bands, scratch, Renderer and the stack's reservation, as
# it prints them) passes 64 KB.
# Usage: cmake -DQEMU=<qemu-system-arm> -DFIRMWARE=<firmware.elf> -DHOST=<bare_metal_host> -P compare_runs.cmake
execute_process(COMMAND ${QEMU} -machine mps2-an386 -cpu cortex-m4 -nographic -monitor none -serial null
                        -semihosting-config enable=on,target=native -kernel ${FIRMWARE}
                OUTPUT_VARIABLE board_out ERROR_VARIABLE board_out RESULT_VARIABLE board_rc TIMEOUT 120)
execute_process(COMMAND ${HOST} OUTPUT_VARIABLE host_out RESULT_VARIABLE host_rc TIMEOUT 60)
message(STATUS "firmware under QEMU (exit ${board_rc}):\n${board_out}")
message(STATUS "host (exit ${host_rc}):\n${host_out}")

# The frame lines: "<mesh> <shading>: crc32 …" or "<mesh> <shading>: error: …".
function(frame_lines text out)
  string(REGEX MATCHALL "[^\n]*: (crc32|error)[^\n]*" lines "${text}")
  set(${out} "${lines}" PARENT_SCOPE)
endfunction()
frame_lines("${board_out}" board_lines)
frame_lines("${host_out}" host_lines)

list(LENGTH host_lines count)
if(NOT board_rc EQUAL 0 OR NOT host_rc EQUAL 0 OR NOT count EQUAL 3)
  message(FATAL_ERROR "a run failed, or printed other than three frames")
endif()
if(NOT board_lines STREQUAL host_lines)
  message(FATAL_ERROR "the Cortex-M4 frames differ from the host's")
endif()
message(STATUS "the Cortex-M4 and the host render the same three frames")
if(NOT board_out MATCHES "RAM ([0-9]+) in all")
  message(FATAL_ERROR "the firmware printed no RAM figure")
endif()
if(CMAKE_MATCH_1 GREATER 65536)
  message(FATAL_ERROR "the firmware's RAM, ${CMAKE_MATCH_1} bytes, is more than 64 KB")
endif()
message(STATUS "the firmware's RAM: ${CMAKE_MATCH_1} bytes, within 64 KB")
