# SPDX-License-Identifier: MIT
# The Debian packages (cmake/packaging.cmake), built by cpack into build/packages and read back with dpkg-deb
# (check_packages.cmake), in the native and both cross builds; the emulated board installs the arm64 `fixel`.
if(FIXEL_SANITIZE)
  message(STATUS "FIXEL_SANITIZE: no package tests (a sanitizer build's programs are not what a package ships)")
  return()
endif()
# The architecture they must carry, by Debian's name for the processor the build is for:
set(deb_arch_x86_64 amd64)
set(deb_arch_aarch64 arm64)
set(deb_arch_arm armhf)
set(deb_arch ${deb_arch_${CMAKE_SYSTEM_PROCESSOR}})
find_program(FIXEL_DPKG_ARCHITECTURE dpkg-architecture)  # without it there are no packages (cmake/packaging.cmake)
set(fixel_packages_dir ${CMAKE_BINARY_DIR}/packages)
set(fixel_deb ${fixel_packages_dir}/fixel_${PROJECT_VERSION}_${deb_arch}.deb)
if(deb_arch AND FIXEL_DPKG_ARCHITECTURE)
  # deb_fixel makes both packages and checks fixel, deb_libfixel_core_dev checks the other.
  foreach(package fixel libfixel-core-dev)
    string(REPLACE "-" "_" test deb_${package})
    add_test(NAME ${test}
             COMMAND ${CMAKE_COMMAND} -DPACKAGE=${package} -DCPACK=${CMAKE_CPACK_COMMAND} -DBUILD=${CMAKE_BINARY_DIR}
                     -DOUT=${fixel_packages_dir} -DSOURCE=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
                     -DARCH=${deb_arch} -DCROSS=${CMAKE_CROSSCOMPILING}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/check_packages.cmake)
    set_tests_properties(${test} PROPERTIES LABELS packaging TIMEOUT 600)
  endforeach()
  set_tests_properties(deb_fixel PROPERTIES FIXTURES_SETUP fixel_deb)
  set_tests_properties(deb_libfixel_core_dev PROPERTIES FIXTURES_REQUIRED fixel_deb)
else()
  message(STATUS "no dpkg-architecture (dpkg-dev), or no Debian architecture known for ${CMAKE_SYSTEM_PROCESSOR}: "
                 "no package tests")
endif()

# fixel-run.service as systemd reads it (systemd-analyze verify: clean means no output at all), pointed at this
# build's fixel-run, as the build machine has no /usr/bin/fixel-run; a misspelt key must be caught.
find_program(FIXEL_SYSTEMD_ANALYZE systemd-analyze)
foreach(check systemd_unit systemd_unit_check_catches_typo)
  add_test(NAME ${check}
           COMMAND ${CMAKE_COMMAND} -DANALYZE=${FIXEL_SYSTEMD_ANALYZE} -DPROGRAM=$<TARGET_FILE:fixel-run>
                   -DUNIT=${PROJECT_SOURCE_DIR}/platform/systemd/fixel-run.service
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${check}
                   -DTYPO=$<STREQUAL:${check},systemd_unit_check_catches_typo>
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_unit.cmake)
  set_tests_properties(${check} PROPERTIES LABELS packaging SKIP_REGULAR_EXPRESSION "systemd-analyze not found")
endforeach()
set_tests_properties(systemd_unit_check_catches_typo PROPERTIES WILL_FAIL TRUE)

# lintian: nothing but the tags cmake/packaging.cmake explains (FIXEL_LINTIAN_EXPLAINED).
find_program(FIXEL_LINTIAN lintian)
if(deb_arch AND FIXEL_DPKG_ARCHITECTURE AND FIXEL_LINTIAN)
  add_test(NAME deb_lintian
           COMMAND ${FIXEL_LINTIAN} --fail-on error,warning,info --display-info --tag-display-limit 0
                   --suppress-tags-from-file ${CMAKE_BINARY_DIR}/packaging/lintian-explained
                   ${fixel_deb} ${fixel_packages_dir}/libfixel-core-dev_${PROJECT_VERSION}_${deb_arch}.deb)
  set_tests_properties(deb_lintian PROPERTIES FIXTURES_REQUIRED fixel_deb LABELS packaging)
elseif(deb_arch AND FIXEL_DPKG_ARCHITECTURE)
  message(STATUS "lintian not found: the Debian packages are not checked with it (apt-get install lintian)")
endif()
