# SPDX-License-Identifier: MIT
# fixel_board_frame(TARGET HEADER SYMBOL): adds the board's frame (frame.cpp) to TARGET, rendering the baked mesh
# SYMBOL from HEADER (written by `fixel-sim mesh --header --symbol`). The board project and the host build that
# checks it (tests/CMakeLists.txt) both call this, so both render exactly the same frame.
set(FIXEL_BOARD_FRAME_DIR ${CMAKE_CURRENT_LIST_DIR})

function(fixel_board_frame target header symbol)
  target_sources(${target} PRIVATE ${FIXEL_BOARD_FRAME_DIR}/frame.cpp)
  target_include_directories(${target} PRIVATE ${FIXEL_BOARD_FRAME_DIR})
  target_compile_definitions(${target} PRIVATE FIXEL_MESH_HEADER="${header}" FIXEL_MESH_SYMBOL=${symbol})
  set_property(SOURCE ${FIXEL_BOARD_FRAME_DIR}/frame.cpp APPEND PROPERTY OBJECT_DEPENDS ${header})
endfunction()
