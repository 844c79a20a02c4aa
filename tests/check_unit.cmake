# SPDX-License-Identifier: MIT
# systemd-analyze verify of a unit whose ExecStart program is replaced by PROGRAM; any message fails the check, as
# systemd only warns of unknown keys and bad values. TYPO misspells KillSignal, which must then fail.
#   cmake -DANALYZE=... -DUNIT=FILE -DPROGRAM=FILE -DOUT=DIR [-DTYPO=1] -P check_unit.cmake
if(NOT ANALYZE)
  message(STATUS "systemd-analyze not found: ${UNIT} is not checked (apt-get install systemd)")
  return()
endif()
file(READ ${UNIT} unit)
string(REGEX REPLACE "\nExecStart=[^ \n]+" "\nExecStart=${PROGRAM}" unit "${unit}")
if(TYPO)
  string(REPLACE "\nKillSignal=" "\nKilSignal=" unit "${unit}")
endif()
get_filename_component(name ${UNIT} NAME)
file(REMOVE_RECURSE ${OUT})
file(WRITE ${OUT}/${name} "${unit}")
execute_process(COMMAND ${ANALYZE} verify ${OUT}/${name} RESULT_VARIABLE status OUTPUT_VARIABLE output
                ERROR_VARIABLE output)
if(NOT status EQUAL 0 OR output)
  message(FATAL_ERROR "systemd-analyze verify ${name} (ExecStart: ${PROGRAM}): status ${status}\n${output}")
endif()
