# The hosted Linux layer: scene files, displays, GPIO, the on-board program. Depends on firmware_core only.
find_package(tomlplusplus REQUIRED)
file(GLOB FIXEL_PLATFORM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(fixel_platform STATIC ${FIXEL_PLATFORM_SOURCES})
target_include_directories(fixel_platform PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fixel_platform PUBLIC fixel_core tomlplusplus::tomlplusplus)
target_compile_options(fixel_platform PRIVATE ${FIXEL_WARNINGS})
