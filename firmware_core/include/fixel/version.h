// SPDX-License-Identifier: MIT
// Fixel's version, in one place: the CMake projects read it from here (firmware_core/cmake/version.cmake), so a
// firmware built without CMake (the sources copied into an IDE's project) has the same version as the package.
// Semantic versioning; while the major version is 0, a new minor version may change the API and the baked mesh
// format, and the CMake package accepts only the same minor version (FixelConfigVersion.cmake).
#pragma once

#define FIXEL_VERSION_MAJOR 0
#define FIXEL_VERSION_MINOR 2
#define FIXEL_VERSION_PATCH 0

#define FIXEL_VERSION_TEXT_(major, minor, patch) #major "." #minor "." #patch
#define FIXEL_VERSION_TEXT(major, minor, patch) FIXEL_VERSION_TEXT_(major, minor, patch)
// "0.2.0": what --version prints after the program's name.
#define FIXEL_VERSION_STRING FIXEL_VERSION_TEXT(FIXEL_VERSION_MAJOR, FIXEL_VERSION_MINOR, FIXEL_VERSION_PATCH)

namespace fixel {

struct Version {
  int major, minor, patch;
};
inline constexpr Version version{FIXEL_VERSION_MAJOR, FIXEL_VERSION_MINOR, FIXEL_VERSION_PATCH};
inline constexpr const char* version_string = FIXEL_VERSION_STRING;

}  // namespace fixel
