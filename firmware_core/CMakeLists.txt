# The device pipeline: no heap, no exceptions, no RTTI, no floating point, no global mutable state.
file(GLOB FIXEL_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fixel_core STATIC ${FIXEL_CORE_SOURCES})
target_include_directories(fixel_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(fixel_core PRIVATE ${FIXEL_WARNINGS} -fno-exceptions -fno-rtti)
