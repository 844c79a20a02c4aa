# SPDX-License-Identifier: MIT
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
# A static OpenMesh (the cross builds', tools/cross/sysroot.sh) registers its file readers and writers only where
# OM_STATIC_BUILD has MeshIO.hh include IOInstances.hh; without it every import fails ("OpenMesh rejected the file").
get_target_property(openmesh_type OpenMeshCore TYPE)
if(openmesh_type STREQUAL "STATIC_LIBRARY")
  target_compile_definitions(fixel_host PUBLIC OM_STATIC_BUILD)
endif()

add_executable(fixel-sim main.cpp)
target_link_libraries(fixel-sim PRIVATE fixel_host)
target_compile_options(fixel-sim PRIVATE ${FIXEL_WARNINGS})

add_executable(fixel-bench fixel_bench.cpp)
target_link_libraries(fixel-bench PRIVATE fixel_host)
target_include_directories(fixel-bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(fixel-bench PRIVATE ${FIXEL_WARNINGS})

# Installed with COMPONENT tools (the `fixel` Debian package, cmake/packaging.cmake). The scene's mesh and texture
# paths are relative to the scene file's folder, so share/fixel/scenes/demo.toml finds them in share/fixel/meshes
# (the textures are there too) as it finds meshes/ in the source tree, unchanged.
include(GNUInstallDirs)
install(TARGETS fixel-sim fixel-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tools)
install(FILES ${PROJECT_SOURCE_DIR}/scenes/demo.toml DESTINATION ${CMAKE_INSTALL_DATADIR}/fixel/scenes COMPONENT tools)
file(GLOB FIXEL_MESH_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/meshes/*.fxm ${PROJECT_SOURCE_DIR}/meshes/*.obj
     ${PROJECT_SOURCE_DIR}/meshes/*.fxt ${PROJECT_SOURCE_DIR}/meshes/*.png)
install(FILES ${FIXEL_MESH_FILES} ${PROJECT_SOURCE_DIR}/meshes/README.md
        DESTINATION ${CMAKE_INSTALL_DATADIR}/fixel/meshes COMPONENT tools)
