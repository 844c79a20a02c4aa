# Each tests/test_*.cpp is its own Catch2 executable, registered with CTest test by test.
find_package(Catch2 REQUIRED)
find_package(glm REQUIRED)
include(Catch)

add_library(fixel_catch_main OBJECT catch_main.cpp)
target_link_libraries(fixel_catch_main PUBLIC Catch2::Catch2)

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
  target_compile_definitions(${name} PRIVATE FIXEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             FIXEL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  catch_discover_tests(${name} TEST_PREFIX "${name}: ")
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

# The README's example of firmware use: only firmware_core and a compiled-in mesh.
add_executable(readme_example readme_example.cpp)
target_link_libraries(readme_example PRIVATE fixel_core)
target_include_directories(readme_example PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(readme_example PRIVATE ${FIXEL_WARNINGS})
add_test(NAME readme_example COMMAND readme_example)
