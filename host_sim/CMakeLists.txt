# Host tools: may use the heap, GLM, OpenMesh, libpng. Nothing depends on host_sim.
find_package(PNG REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(glm REQUIRED)

file(GLOB FIXEL_HOST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM FIXEL_HOST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/fixel_bench.cpp)
add_library(fixel_host STATIC ${FIXEL_HOST_SOURCES})
target_include_directories(fixel_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fixel_host PUBLIC fixel_platform fixel_core PNG::PNG OpenMeshCore OpenMeshTools glm::glm)
target_compile_options(fixel_host PRIVATE ${FIXEL_WARNINGS})

add_executable(fixel-sim main.cpp)
target_link_libraries(fixel-sim PRIVATE fixel_host)
target_compile_options(fixel-sim PRIVATE ${FIXEL_WARNINGS})

add_executable(fixel-bench fixel_bench.cpp)
target_link_libraries(fixel-bench PRIVATE fixel_host)
target_include_directories(fixel-bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(fixel-bench PRIVATE ${FIXEL_WARNINGS})
