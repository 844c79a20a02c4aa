# SPDX-License-Identifier: MIT
# `cmake --install` of firmware_core, component core_dev (the libfixel-core-dev package): the headers, the static
# library, the CMake package in lib/cmake/Fixel and lib/pkgconfig/fixel-core.pc. Both package files find the rest
# relative to themselves, so an installed tree can be moved (a firmware's vendored prefix, a sysroot).
include(CMakePackageConfigHelpers)
set(fixel_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/Fixel)

install(TARGETS fixel_core EXPORT FixelTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT core_dev)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/fixel DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT core_dev)
install(EXPORT FixelTargets NAMESPACE fixel:: DESTINATION ${fixel_cmake_dir} COMPONENT core_dev)

# While the major version is 0 a new minor version may break the API, so find_package(Fixel 0.2) takes 0.2.x only.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/FixelConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_LIST_DIR}/FixelConfig.cmake ${PROJECT_BINARY_DIR}/FixelConfigVersion.cmake
        DESTINATION ${fixel_cmake_dir} COMPONENT core_dev)

# pkg-config: prefix from the .pc file's own place (pcfiledir), as many levels up as the libdir is deep.
file(RELATIVE_PATH fixel_pc_prefix /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" fixel_pc_prefix "${fixel_pc_prefix}")
configure_file(${CMAKE_CURRENT_LIST_DIR}/fixel-core.pc.in ${PROJECT_BINARY_DIR}/fixel-core.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/fixel-core.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT core_dev)
