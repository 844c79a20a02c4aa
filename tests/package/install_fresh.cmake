# SPDX-License-Identifier: MIT
# cmake -DPREFIX=DIR [-DBUILD=TREE -DCOMPONENT=C] [-DSOURCE=DIR -DOPTIONS=...] [-DCLEAN=DIRS] -P install_fresh.cmake
# Installs into an emptied PREFIX: BUILD's component COMPONENT; or, given SOURCE, that project configured and built
# in BUILD (emptied too, with OPTIONS) and then installed whole. A failed step fails the test with its output.
# CLEAN: the build trees of the consumers of PREFIX, removed so that none keeps what it found in an earlier run.
function(step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "${ARGN}\nfailed (${status}):\n${out}")
  endif()
endfunction()

file(REMOVE_RECURSE ${PREFIX} ${CLEAN})
if(SOURCE)
  file(REMOVE_RECURSE ${BUILD})
  separate_arguments(options UNIX_COMMAND "${OPTIONS}")
  step(${CMAKE_COMMAND} -Werror=dev -S ${SOURCE} -B ${BUILD} ${options})
  step(${CMAKE_COMMAND} --build ${BUILD})
  step(${CMAKE_COMMAND} --install ${BUILD} --prefix ${PREFIX})
else()
  step(${CMAKE_COMMAND} --install ${BUILD} --component ${COMPONENT} --prefix ${PREFIX})
endif()
