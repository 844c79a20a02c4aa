# SPDX-License-Identifier: MIT
# find_package(Fixel 0.2 REQUIRED) → the imported target fixel::core (firmware_core: headers, static library, C++20).
include(${CMAKE_CURRENT_LIST_DIR}/FixelTargets.cmake)
