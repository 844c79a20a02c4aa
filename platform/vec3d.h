// SPDX-License-Identifier: MIT
// Real-valued 3-vectors of the hosted code (scene values, host meshes) and the few operations both need.
#pragma once
#include <array>

namespace fixel::platform {

using Vec3d = std::array<double, 3>;

inline double dot(const Vec3d& a, const Vec3d& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3d cross(const Vec3d& a, const Vec3d& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline Vec3d operator-(const Vec3d& a, const Vec3d& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

}  // namespace fixel::platform
