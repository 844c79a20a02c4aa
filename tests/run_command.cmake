# SPDX-License-Identifier: MIT
# For the tests' cmake -P scripts (package/install_fresh.cmake, gpio_libgpiod2.cmake): run(COMMAND...) runs a
# command and stops the script with the command and its output if it fails; its standard output is left in run_out.
function(run)
  execute_process(COMMAND ${ARGN} OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " cmd "${ARGN}")
    message(FATAL_ERROR "${cmd} failed (${rc}):\n${out}${err}")
  endif()
  set(run_out "${out}" PARENT_SCOPE)
endfunction()
