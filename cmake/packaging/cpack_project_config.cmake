# SPDX-License-Identifier: MIT
# Read by cpack (CPACK_PROJECT_CONFIG_FILE, cmake/packaging.cmake) before it packages. dpkg-shlibdeps, which CPack
# runs for the packages' Depends, takes the architecture of the binaries it reads from DEB_HOST_ARCH: with it a cross
# build's binaries are read with that architecture's objdump and their libraries sought in its multiarch folders.
if(CPACK_GENERATOR STREQUAL "DEB")
  set(ENV{DEB_HOST_ARCH} "${CPACK_DEBIAN_PACKAGE_ARCHITECTURE}")
endif()
