// SPDX-License-Identifier: MIT
#include "mesh_uv.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

namespace fixel::host {

namespace {

bool on_axis(const std::array<double, 3>& p) { return p[0] * p[0] + p[2] * p[2] < 1e-24; }

std::array<double, 2> spherical(const std::array<double, 3>& p) {
  const double length = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
  const double s = on_axis(p) ? 0.5 : 0.5 + std::atan2(p[0], p[2]) / (2 * std::numbers::pi);
  const double t = length > 0 ? std::acos(std::clamp(p[1] / length, -1.0, 1.0)) / std::numbers::pi : 0.5;
  return {s, t};
}

// A copy of vertex i with texture coordinate uv: its number in `out`.
uint32_t copy_vertex(HostMesh& out, uint32_t i, std::array<double, 2> uv) {
  const auto position = out.positions[i];  // copied first: push_back may move the element
  const auto normal = out.normals[i];
  out.positions.push_back(position);
  out.normals.push_back(normal);
  if (!out.colors.empty()) {
    const auto color = out.colors[i];
    out.colors.push_back(color);
  }
  out.uvs.push_back(uv);
  return uint32_t(out.positions.size() - 1);
}

}  // namespace

HostMesh with_spherical_uvs(const HostMesh& mesh) {
  HostMesh out = mesh;
  out.uvs.clear();
  for (const auto& p : mesh.positions) out.uvs.push_back(spherical(p));
  std::map<uint32_t, uint32_t> wrapped;  // a vertex's copy at s + 1
  // Positions are read from `out`: once a triangle's corner is a copy, its number is beyond `mesh`'s vertices.
  for (auto& triangle : out.triangles) {
    double low = 2, high = -1;
    for (const uint32_t i : triangle)
      if (!on_axis(out.positions[i])) {
        low = std::min(low, out.uvs[i][0]);
        high = std::max(high, out.uvs[i][0]);
      }
    if (high - low > 0.5)
      for (uint32_t& i : triangle)
        if (!on_axis(out.positions[i]) && out.uvs[i][0] < 0.5) {
          auto [at, added] = wrapped.try_emplace(i, 0);
          if (added) at->second = copy_vertex(out, i, {out.uvs[i][0] + 1, out.uvs[i][1]});
          i = at->second;
        }
    double sum = 0;
    int count = 0;
    for (const uint32_t i : triangle)
      if (!on_axis(out.positions[i])) sum += out.uvs[i][0], ++count;
    for (uint32_t& i : triangle)
      if (on_axis(out.positions[i]) && count > 0) i = copy_vertex(out, i, {sum / count, out.uvs[i][1]});
  }
  return out;
}

}  // namespace fixel::host
