# SPDX-License-Identifier: MIT
# Fails when a linked ELF contains the heap or the exception runtime: a name from the list below in its link map
# (an archive member pulled in, a section or symbol placed) or in its symbol table, defined or undefined.
# Usage: cmake -DNM=<arm-none-eabi-nm> -DELF=<file.elf> -DMAP=<file.map> -P check_link.cmake
foreach(file ELF MAP)
  if(NOT EXISTS "${${file}}")
    message(FATAL_ERROR "check_link.cmake: ${file} (${${file}}) does not exist")
  endif()
endforeach()

set(forbidden "^(malloc|free|calloc|realloc|reallocarray|memalign|aligned_alloc|posix_memalign|_malloc_r|_free_r|\
_calloc_r|_realloc_r|_memalign_r|_sbrk|_sbrk_r|_Znw.*|_Zna.*|_Zdl.*|_Zda.*|__cxa_allocate_exception|\
__cxa_free_exception|__cxa_throw|__cxa_rethrow|__cxa_begin_catch|__cxa_end_catch|__cxa_call_terminate|\
__gxx_personality.*|_Unwind_.*|__aeabi_unwind_cpp_pr[0-9]|_ZSt9terminatev|_ZSt[0-9]+__throw_.*)$")

# The map names symbols, sections (.text.malloc) and archive members (libc_a-malloc.o): split it into identifiers.
# It also writes C++ symbols demangled ("operator new(unsigned int)"), which are matched as such.
file(READ "${MAP}" map)
string(REGEX MATCHALL "[A-Za-z_][A-Za-z0-9_]*" map_names "${map}")
list(FILTER map_names INCLUDE REGEX "${forbidden}")
string(REGEX MATCHALL "operator (new|delete)(\\[\\])?|std::terminate\\(|std::__throw_[a-z_]+" demangled "${map}")
list(APPEND map_names ${demangled})
list(REMOVE_DUPLICATES map_names)

execute_process(COMMAND ${NM} --format=posix "${ELF}" OUTPUT_VARIABLE symbols RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "check_link.cmake: ${NM} failed on ${ELF}")
endif()
string(REGEX MATCHALL "(^|\n)[^ \n]+" symbol_names "${symbols}")
list(TRANSFORM symbol_names STRIP)
list(FILTER symbol_names INCLUDE REGEX "${forbidden}")
list(REMOVE_DUPLICATES symbol_names)

if(map_names OR symbol_names)
  list(JOIN map_names " " in_map)
  list(JOIN symbol_names " " in_symbols)
  message(FATAL_ERROR "${ELF}: heap or exception support linked in\n  link map: ${in_map}\n  symbols: ${in_symbols}")
endif()
message(STATUS "${ELF}: no heap or exception support in the link map or the symbol table")
