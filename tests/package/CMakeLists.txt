# SPDX-License-Identifier: MIT
# firmware_core as a package, taken the ways a firmware's build takes it: `cmake --install` of this build into a
# fresh prefix (package_install), then tests/package/consumer configured (dev warnings are errors: a standalone
# firmware_core must configure cleanly), built and run through find_package, pkg-config and add_subdirectory; and
# firmware_core configured alone with the Cortex-M4 toolchain, installed, and the consumer cross-built against that
# package and run under qemu-system-arm. Native builds without sanitizers only: a consumer links the library as a
# user's plain build does, and a cross build's package would add nothing the native one does not test.
set(package_dir ${CMAKE_CURRENT_BINARY_DIR})
set(prefix ${package_dir}/prefix)
set(consumer ${CMAKE_CURRENT_SOURCE_DIR}/consumer)

add_test(NAME package_install
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DPREFIX=${prefix} -DCOMPONENT=core_dev
                 "-DCLEAN=${package_dir}/package_find_package;${package_dir}/package_pkg_config"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_fresh.cmake)
set_tests_properties(package_install PROPERTIES FIXTURES_SETUP package)

# NAME WAY [EXTRA-OPTIONS...] [TEST COMMAND...]: the consumer taking Fixel the WAY, built in its own tree, then run.
function(consumer_test name way)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "" "OPTIONS;RUN")
  add_test(NAME ${name}
           COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${consumer} ${package_dir}/${name}
                   --build-generator ${CMAKE_GENERATOR} --build-makeprogram ${CMAKE_MAKE_PROGRAM}
                   --build-options -Werror=dev -DFIXEL_TAKE=${way} -DFIXEL_REPOSITORY=${PROJECT_SOURCE_DIR}
                                   ${arg_OPTIONS}
                   --test-command ${arg_RUN})
  set_tests_properties(${name} PROPERTIES LABELS package)
endfunction()

set(host_compiler -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER})
consumer_test(package_find_package find_package
              OPTIONS ${host_compiler} -DCMAKE_PREFIX_PATH=${prefix} -DFIXEL_EXPECT_PREFIX=${prefix}
              RUN ${package_dir}/package_find_package/consumer)
consumer_test(package_pkg_config pkg-config OPTIONS ${host_compiler} -DFIXEL_EXPECT_PREFIX=${prefix}
              RUN ${package_dir}/package_pkg_config/consumer)
set_tests_properties(package_pkg_config
                     PROPERTIES ENVIRONMENT PKG_CONFIG_PATH=${prefix}/${CMAKE_INSTALL_LIBDIR}/pkgconfig)
set_tests_properties(package_find_package package_pkg_config PROPERTIES FIXTURES_REQUIRED package)
consumer_test(package_add_subdirectory add_subdirectory OPTIONS ${host_compiler}
              RUN ${package_dir}/package_add_subdirectory/consumer)

# The Cortex-M4: firmware_core alone with the board's toolchain and the README example's one pixel format (as a
# firmware for one display builds it, target.h; all seven cost this test four minutes of compiling), installed into
# a prefix of its own; the consumer takes the format from the package. The toolchain
# searches packages only under its sysroot, so the consumer is pointed at the package by Fixel_DIR.
if(FIXEL_ARM_CXX AND FIXEL_QEMU_ARM)
  set(m4_toolchain -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/cmake/toolchains/cortex-m4.cmake)
  set(m4_prefix ${package_dir}/prefix-cortex-m4)
  add_test(NAME package_cortex_m4_install
           COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR}/firmware_core -DBUILD=${package_dir}/core-cortex-m4
                   -DPREFIX=${m4_prefix} "-DOPTIONS=${m4_toolchain} -DFIXEL_PIXEL_FORMATS=0x2" -DCLEAN=${package_dir}/package_cortex_m4
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/install_fresh.cmake)
  set_tests_properties(package_cortex_m4_install PROPERTIES FIXTURES_SETUP package_m4 LABELS "package;bare-metal")
  consumer_test(package_cortex_m4 find_package OPTIONS ${m4_toolchain} -DFixel_DIR=${m4_prefix}/lib/cmake/Fixel
                -DFIXEL_EXPECT_PREFIX=${m4_prefix}
                RUN ${FIXEL_QEMU_ARM} -machine mps2-an386 -cpu cortex-m4 -nographic -semihosting-config
                    enable=on,target=native -kernel ${package_dir}/package_cortex_m4/consumer.elf)
  set_tests_properties(package_cortex_m4
                       PROPERTIES FIXTURES_REQUIRED package_m4 LABELS "package;bare-metal" TIMEOUT 300)
endif()
