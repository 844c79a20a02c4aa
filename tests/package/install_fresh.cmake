# SPDX-License-Identifier: MIT
# cmake -DPREFIX=DIR [-DBUILD=TREE -DCOMPONENT=C] [-DSOURCE=DIR -DOPTIONS=...] [-DCLEAN=DIRS] -P install_fresh.cmake
# Installs into an emptied PREFIX: BUILD's component COMPONENT; or, given SOURCE, that project configured and built
# in BUILD (emptied too, with OPTIONS) and then installed whole. A failed step fails the test with its output
# (run_command.cmake).
# CLEAN: the build trees of the consumers of PREFIX, removed so that none keeps what it found in an earlier run.
include(${CMAKE_CURRENT_LIST_DIR}/../run_command.cmake)

file(REMOVE_RECURSE ${PREFIX} ${CLEAN})
if(SOURCE)
  file(REMOVE_RECURSE ${BUILD})
  separate_arguments(options UNIX_COMMAND "${OPTIONS}")
  run(${CMAKE_COMMAND} -Werror=dev -S ${SOURCE} -B ${BUILD} ${options})
  run(${CMAKE_COMMAND} --build ${BUILD})
  run(${CMAKE_COMMAND} --install ${BUILD} --prefix ${PREFIX})
else()
  run(${CMAKE_COMMAND} --install ${BUILD} --component ${COMPONENT} --prefix ${PREFIX})
endif()
