# SPDX-License-Identifier: MIT
# Fails when an archive references the heap or the exception runtime: firmware_core must do without both.
# Usage: cmake -DNM=<nm> -DARCHIVE=<lib.a> -P check_core_symbols.cmake
execute_process(COMMAND ${NM} -u -C --format=posix ${ARCHIVE} OUTPUT_VARIABLE undefined RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "nm failed on ${ARCHIVE}")
endif()
set(forbidden malloc calloc realloc free aligned_alloc posix_memalign "operator new" "operator delete"
    __cxa_throw __cxa_allocate_exception __cxa_begin_catch __cxa_end_catch __gxx_personality_v0 _Unwind_Resume
    __cxa_rethrow typeinfo)
set(found "")
string(REPLACE "\n" ";" lines "${undefined}")
foreach(line ${lines})
  foreach(name ${forbidden})
    string(FIND "${line}" "${name}" at)
    if(at EQUAL 0)
      list(APPEND found "${line}")
    endif()
  endforeach()
endforeach()
if(found)
  message(FATAL_ERROR "${ARCHIVE} references forbidden symbols:\n  ${found}")
endif()
message(STATUS "${ARCHIVE}: no heap or exception symbols")
