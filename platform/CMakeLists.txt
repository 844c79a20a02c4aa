# SPDX-License-Identifier: MIT
# The hosted Linux layer: scene files, displays, GPIO, the on-board program. Depends on firmware_core only.
find_package(tomlplusplus REQUIRED)
find_package(Threads REQUIRED)  # band_threads.cpp
# GPIO for SPI panels: gpio_v1.cpp binds libgpiod 1.x (Debian 12 has 1.6.3), gpio_v2.cpp libgpiod 2 (Debian 13,
# Raspberry Pi OS), chosen after the version pkg-config reports; the test gpio_libgpiod2_build builds the other one.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBGPIOD REQUIRED IMPORTED_TARGET libgpiod)
# DRM/KMS displays (drm.cpp): libdrm's KMS calls; its types are in drm.h's interface, so the headers go with it.
pkg_check_modules(LIBDRM REQUIRED IMPORTED_TARGET libdrm)
if(LIBGPIOD_VERSION VERSION_GREATER_EQUAL 2)
  set(FIXEL_GPIO_BINDING gpio_v2.cpp)
else()
  set(FIXEL_GPIO_BINDING gpio_v1.cpp)
endif()
message(STATUS "libgpiod ${LIBGPIOD_VERSION}: GPIO through platform/${FIXEL_GPIO_BINDING}")
file(GLOB FIXEL_PLATFORM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM FIXEL_PLATFORM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fixel_run.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/gpio_v1.cpp ${CMAKE_CURRENT_SOURCE_DIR}/gpio_v2.cpp)
list(APPEND FIXEL_PLATFORM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${FIXEL_GPIO_BINDING})
add_library(fixel_platform STATIC ${FIXEL_PLATFORM_SOURCES})
target_include_directories(fixel_platform PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fixel_platform PUBLIC fixel_core tomlplusplus::tomlplusplus Threads::Threads PkgConfig::LIBDRM
                      PRIVATE PkgConfig::LIBGPIOD)
target_compile_options(fixel_platform PRIVATE ${FIXEL_WARNINGS})

# fixel-run: the on-board program. Its default scene draws the compiled-in icosphere of meshes/.
add_executable(fixel-run fixel_run.cpp)
target_link_libraries(fixel-run PRIVATE fixel_platform)
target_include_directories(fixel-run PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(fixel-run PRIVATE ${FIXEL_WARNINGS})

include(GNUInstallDirs)
install(TARGETS fixel-run RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tools)
