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
  std::vector<std::array<uint32_t, 3>> triangles;  // counter-clockwise seen from the front
};

}  // namespace fixel::host
