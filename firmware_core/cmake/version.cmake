# SPDX-License-Identifier: MIT
# FIXEL_VERSION ("0.2.0") from include/fixel/version.h, the version's one place, for project(... VERSION ...).
file(STRINGS ${CMAKE_CURRENT_LIST_DIR}/../include/fixel/version.h fixel_version_lines
     REGEX "^#define FIXEL_VERSION_(MAJOR|MINOR|PATCH) [0-9]+$")
foreach(part MAJOR MINOR PATCH)
  string(REGEX MATCH "FIXEL_VERSION_${part} ([0-9]+)" match "${fixel_version_lines}")
  if(NOT match)
    message(FATAL_ERROR "firmware_core/include/fixel/version.h: no '#define FIXEL_VERSION_${part} N' line")
  endif()
  set(fixel_version_${part} ${CMAKE_MATCH_1})
endforeach()
set(FIXEL_VERSION ${fixel_version_MAJOR}.${fixel_version_MINOR}.${fixel_version_PATCH})
