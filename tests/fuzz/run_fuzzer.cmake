# SPDX-License-Identifier: MIT
# One fuzz target for SECONDS seconds, as a CTest test: the inputs it finds go to WORK/corpus in the build tree; the
# checked-in CORPUS and REGRESSIONS folders are only read, and DICTIONARY is used if the target has one. Fails when
# the fuzzer finds a crash, a leak, a timeout or a violated check, leaving the input in WORK/crashes.
file(MAKE_DIRECTORY ${WORK}/corpus ${WORK}/crashes)
set(folders ${WORK}/corpus ${CORPUS})
if(EXISTS ${REGRESSIONS})
  list(APPEND folders ${REGRESSIONS})
endif()
set(options -max_total_time=${SECONDS} -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
            -artifact_prefix=${WORK}/crashes/)
if(EXISTS ${DICTIONARY})  # the format's keywords, for the targets that parse text
  list(APPEND options -dict=${DICTIONARY})
endif()
execute_process(COMMAND ${FUZZER} ${options} ${folders}
                RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "${FUZZER} failed (exit status ${result}); the input is in ${WORK}/crashes")
endif()
