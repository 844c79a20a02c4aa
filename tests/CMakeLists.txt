# SPDX-License-Identifier: MIT
# Each tests/test_*.cpp is its own Catch2 executable, registered with CTest test by test.
find_package(Catch2 REQUIRED)
find_package(glm REQUIRED)
include(Catch)

add_library(fixel_catch_main OBJECT catch_main.cpp)
target_link_libraries(fixel_catch_main PUBLIC Catch2::Catch2)

# Tests that run the built programs (test_cli, test_output_files) start them through the tests' own emulator.
string(REPLACE ";" " " tool_emulator "${CMAKE_CROSSCOMPILING_EMULATOR}")
file(GLOB FIXEL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${FIXEL_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  # test_core_* see firmware_core alone, so the core's tests never depend on the host tools.
  if(name MATCHES "^test_core_")
    target_link_libraries(${name} PRIVATE fixel_catch_main fixel_core glm::glm)
  else()
    target_link_libraries(${name} PRIVATE fixel_catch_main fixel_host ${CMAKE_DL_LIBS})
  endif()
  target_compile_options(${name} PRIVATE ${FIXEL_WARNINGS})
  if(CMAKE_CROSSCOMPILING_EMULATOR)
    target_compile_definitions(${name} PRIVATE FIXEL_UNDER_EMULATOR)
  endif()
  target_compile_definitions(${name} PRIVATE FIXEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             FIXEL_BINARY_DIR="${PROJECT_BINARY_DIR}"
                                             FIXEL_TEST_CXX="${CMAKE_CXX_COMPILER}"
                                             FIXEL_TOOL_EMULATOR="${tool_emulator}")
  if(name STREQUAL "test_output_files")
    add_dependencies(${name} fixel-sim)  # runs the built fixel-sim
    target_compile_definitions(${name} PRIVATE FIXEL_SIM="$<TARGET_FILE:fixel-sim>")
  endif()
  set(properties "")
  if(name STREQUAL "test_soak")
    set(properties PROPERTIES LABELS soak)  # 2,000 frames a backend; tools/soak.sh runs 100,000
  endif()
  # catch_discover_tests splits a name at ';' into two tests that match nothing and so pass without running.
  file(STRINGS ${source} split_names REGEX "TEST_CASE\\(\"[^\"]*;")
  if(split_names)
    message(FATAL_ERROR "${source}: a TEST_CASE name holds ';', which CTest would split: ${split_names}")
  endif()
  catch_discover_tests(${name} TEST_PREFIX "${name}: " ${properties})
endforeach()

# firmware_core's object code must reference no heap and no exception runtime. The probe library (which does
# allocate) shows the check can fail.
add_test(NAME core_symbols_heap_free
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DARCHIVE=$<TARGET_FILE:fixel_core> -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/check_core_symbols.cmake)
add_library(fixel_symbol_probe STATIC symbol_probe.cpp)
add_test(NAME core_symbols_check_catches_new
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DARCHIVE=$<TARGET_FILE:fixel_symbol_probe> -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/check_core_symbols.cmake)
set_tests_properties(core_symbols_check_catches_new PROPERTIES WILL_FAIL TRUE)

# The README's example of firmware use ("In your firmware"): only firmware_core and a compiled-in mesh.
add_executable(readme_example readme_example.cpp)
target_link_libraries(readme_example PRIVATE fixel_core)
target_include_directories(readme_example PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(readme_example PRIVATE ${FIXEL_WARNINGS})
add_test(NAME readme_example COMMAND readme_example)
# The README's code is that file's, verbatim; the twin checks a doctored copy, to show the check can fail.
set(readme_check -DREADME=${PROJECT_SOURCE_DIR}/README.md -DEXAMPLE=${CMAKE_CURRENT_SOURCE_DIR}/readme_example.cpp
    "-DSECTION=In your firmware")
add_test(NAME readme_example_matches COMMAND ${CMAKE_COMMAND} ${readme_check}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/check_readme_example.cmake)
add_test(NAME readme_example_check_catches_drift COMMAND ${CMAKE_COMMAND} ${readme_check} -DDOCTOR=ON
         -P ${CMAKE_CURRENT_SOURCE_DIR}/check_readme_example.cmake)
set_tests_properties(readme_example_check_catches_drift PROPERTIES WILL_FAIL TRUE)

# The emulated board's SPI record replayed into the panel emulator (run by tools/board-vm/run.sh).
add_executable(panel-replay panel_replay.cpp)
target_link_libraries(panel-replay PRIVATE fixel_host)
target_compile_options(panel-replay PRIVATE ${FIXEL_WARNINGS})

# firmware_core with one pixel format compiled in, as the bare-metal firmware builds it. In the plain native build
# only: the format choice is the preprocessor's, the same under a sanitizer or another core (the bare-metal builds
# compile subsets for ARM), and a second copy of the core cost the sanitize build two minutes.
if(NOT CMAKE_CROSSCOMPILING AND NOT FIXEL_SANITIZE)
  get_target_property(core_sources fixel_core SOURCES)
  add_executable(core_format_subset core_format_subset.cpp ${core_sources})
  target_include_directories(core_format_subset PRIVATE ${PROJECT_SOURCE_DIR}/firmware_core/include)
  target_compile_definitions(core_format_subset PRIVATE FIXEL_PIXEL_FORMATS=0x2)
  target_compile_options(core_format_subset PRIVATE ${FIXEL_WARNINGS} -fno-exceptions -fno-rtti)
  add_test(NAME core_format_subset COMMAND core_format_subset)
endif()

# Bare metal (firmware_core/boards/cortex_m4): firmware_core built with arm-none-eabi-g++ for a Cortex-M4F in a
# build tree of its own, its link checked for heap and exception support, run under QEMU, and its frames compared
# with the same frames rendered here on the host. CI installs the tools; without them the tests are left out.
find_program(FIXEL_ARM_CXX arm-none-eabi-g++)
find_program(FIXEL_ARM_NM arm-none-eabi-nm)
find_program(FIXEL_QEMU_ARM qemu-system-arm)
if(CMAKE_CROSSCOMPILING OR FIXEL_SANITIZE)
  # The firmware's frames are compared with the native host's plain build; a cross or sanitized build of the host
  # would build the same firmware again and add nothing (CI builds each).
elseif(NOT FIXEL_ARM_CXX OR NOT FIXEL_ARM_NM)
  message(STATUS "arm-none-eabi-g++ not found: no bare-metal tests "
                 "(apt-get install gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm)")
else()
  set(board_dir ${PROJECT_SOURCE_DIR}/firmware_core/boards/cortex_m4)
  set(board_build ${CMAKE_CURRENT_BINARY_DIR}/bare_metal)
  # The mesh both builds render from flash: the 20,000-triangle torus (10,000 vertices).
  set(board_mesh ${board_build}/torus20k_mesh.h)
  add_custom_command(OUTPUT ${board_mesh}
                     COMMAND ${CMAKE_COMMAND} -E make_directory ${board_build}
                     COMMAND fixel-sim mesh ${PROJECT_SOURCE_DIR}/meshes/torus-20k.obj --header ${board_mesh}
                             --symbol torus20k_mesh
                     DEPENDS fixel-sim ${PROJECT_SOURCE_DIR}/meshes/torus-20k.obj)
  include(${board_dir}/board_frame.cmake)
  add_executable(bare_metal_host ${board_dir}/host_main.cpp)
  target_link_libraries(bare_metal_host PRIVATE fixel_core)
  target_compile_options(bare_metal_host PRIVATE ${FIXEL_WARNINGS})
  fixel_board_frame(bare_metal_host ${board_mesh} torus20k_mesh)

  add_test(NAME bare_metal_build
           COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${board_dir} ${board_build}/build
                   --build-generator ${CMAKE_GENERATOR} --build-makeprogram ${CMAKE_MAKE_PROGRAM} --build-noclean
                   --build-options -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/cmake/toolchains/cortex-m4.cmake
                                   -DFIXEL_MESH_HEADER=${board_mesh} -DFIXEL_MESH_SYMBOL=torus20k_mesh
                                   -DFIXEL_WERROR=${FIXEL_WERROR})
  set_tests_properties(bare_metal_build PROPERTIES FIXTURES_SETUP bare_metal ENVIRONMENT CMAKE_BUILD_PARALLEL_LEVEL=2)
  add_test(NAME bare_metal_link_check_catches_new
           COMMAND ${CMAKE_COMMAND} -DNM=${FIXEL_ARM_NM} -DELF=${board_build}/build/alloc_probe.elf
                   -DMAP=${board_build}/build/alloc_probe.map -P ${board_dir}/check_link.cmake)
  set_tests_properties(bare_metal_link_check_catches_new PROPERTIES WILL_FAIL TRUE FIXTURES_REQUIRED bare_metal)
  set(board_tests bare_metal_build bare_metal_link_check_catches_new)
  if(FIXEL_QEMU_ARM)
    add_test(NAME bare_metal_qemu_matches_host
             COMMAND ${CMAKE_COMMAND} -DQEMU=${FIXEL_QEMU_ARM} -DFIRMWARE=${board_build}/build/firmware.elf
                     -DHOST=$<TARGET_FILE:bare_metal_host> -P ${board_dir}/compare_runs.cmake)
    set_tests_properties(bare_metal_qemu_matches_host PROPERTIES FIXTURES_REQUIRED bare_metal)
    list(APPEND board_tests bare_metal_qemu_matches_host)
  else()
    message(STATUS "qemu-system-arm not found: the Cortex-M4 firmware is built but not run")
  endif()
  set_tests_properties(${board_tests} PROPERTIES LABELS bare-metal)
endif()

include(${CMAKE_CURRENT_SOURCE_DIR}/packaging.cmake)

# The emulated arm64 board (tools/board-vm/run.sh, label vm): a Debian arm64 kernel in qemu-system-aarch64 with a
# virtio-gpu display, the `fixel` package (deb_fixel) installed; fixel-run's frame on the kernel's framebuffer must
# equal fixel-sim's (this build's, through qemu-user), and a SIGTERM run and fixel-run.service's command must leave
# the console in text mode; an SPI panel on simulated wires (board_sim.c) through the kernel's spidev and GPIO chip
# must show the same frame, hold and release its lines, and refuse what the controller refuses. Arm64 cross builds
# only; the kernel, headers and busybox packages are downloaded once into the build tree.
if(CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
  find_program(FIXEL_QEMU_AARCH64 qemu-system-aarch64)
  if(FIXEL_QEMU_AARCH64)
    set(vm_libs ${FIXEL_SYSROOT}/usr/lib/${FIXEL_CROSS_TRIPLE}:${FIXEL_SYSROOT}/lib/${FIXEL_CROSS_TRIPLE})
    add_test(NAME board_vm
             COMMAND ${PROJECT_SOURCE_DIR}/tools/board-vm/run.sh --lib-path ${vm_libs}:/usr/${FIXEL_CROSS_TRIPLE}/lib
                     ${fixel_deb} ${PROJECT_SOURCE_DIR}/scenes/demo.toml ${CMAKE_BINARY_DIR}/board-vm
                     -- ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:fixel-sim>
                     -- ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:panel-replay>)
    # Two processors: the guest's TCG thread, and fixel-sim rendering the reference while the guest boots.
    set_tests_properties(board_vm PROPERTIES LABELS vm TIMEOUT 900 PROCESSORS 2 FIXTURES_REQUIRED fixel_deb)
  else()
    message(STATUS "qemu-system-aarch64 not found: no emulated-board test (apt-get install qemu-system-arm)")
  endif()
endif()

# gpio-probe: a chip's lines requested through this build's GPIO binding, the message printed (for the test below).
add_executable(gpio-probe gpio_probe.cpp)
target_link_libraries(gpio-probe PRIVATE fixel_platform)
target_compile_options(gpio-probe PRIVATE ${FIXEL_WARNINGS})

# The libgpiod 2 binding, where the machine's libgpiod is 1.x (Debian 12): built against libgpiod 2 from Debian's
# source package (downloaded once into the build tree) and compared with this build's (tests/gpio_libgpiod2.cmake).
if(NOT CMAKE_CROSSCOMPILING AND NOT FIXEL_SANITIZE AND LIBGPIOD_VERSION VERSION_LESS 2)
  add_test(NAME gpio_libgpiod2_build
           COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DTREE=${CMAKE_BINARY_DIR}/gpiod2/build
                   -DGPIOD_DIR=${CMAKE_BINARY_DIR}/gpiod2 -DGENERATOR=${CMAKE_GENERATOR}
                   -DCXX=${CMAKE_CXX_COMPILER} -DNM=${CMAKE_NM} -DPROBE_V1=$<TARGET_FILE:gpio-probe>
                   -DWERROR=${FIXEL_WERROR} -P ${CMAKE_CURRENT_SOURCE_DIR}/gpio_libgpiod2.cmake)
  set_tests_properties(gpio_libgpiod2_build PROPERTIES TIMEOUT 900 PROCESSORS 2)
endif()

if(NOT CMAKE_CROSSCOMPILING AND NOT FIXEL_SANITIZE)
  add_subdirectory(package)
endif()

# Every source file names its licence (SPDX); the check run on the licence text itself, which names none, must fail.
add_test(NAME sources_name_licence COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P
                                           ${CMAKE_CURRENT_SOURCE_DIR}/check_spdx.cmake)
add_test(NAME sources_licence_check_catches_missing COMMAND ${CMAKE_COMMAND} -DFILES=${PROJECT_SOURCE_DIR}/LICENSE -P
                                                            ${CMAKE_CURRENT_SOURCE_DIR}/check_spdx.cmake)
set_tests_properties(sources_licence_check_catches_missing PROPERTIES WILL_FAIL TRUE)
