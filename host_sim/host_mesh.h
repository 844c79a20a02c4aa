// SPDX-License-Identifier: MIT
// A triangle mesh in double precision on the host: what mesh import produces, baking consumes and the reference
// renderer draws.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

namespace fixel::host {

struct HostMesh {
  std::vector<std::array<double, 3>> positions;
  std::vector<std::array<double, 3>> normals;   // one per position, unit length
  std::vector<std::array<uint8_t, 4>> colors;   // empty, or one RGBA8 per position
  // Empty, or one texture coordinate (s, t) per position: s across from the image's left edge, t down from its top
  // (fixel/texture.h); importers turn OBJ's and PLY's v, which runs up from the bottom, into t = 1 − v.
  std::vector<std::array<double, 2>> uvs;
  std::vector<std::array<uint32_t, 3>> triangles;  // counter-clockwise seen from the front
};

}  // namespace fixel::host
