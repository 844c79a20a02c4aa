// SPDX-License-Identifier: MIT
// Fuzz target (a): mesh import (host_sim/mesh_io.h) of OBJ, PLY (ASCII and binary), OFF, STL (ASCII and binary)
// through the project's guards and OpenMesh, and of baked .fxm; whatever is accepted must be a sound HostMesh, which
// is then inspected, baked (when its values fit the format) and, if asked, simplified.
//
// Input: one byte, then the file. The byte's low three bits pick the format (mod 5: obj, ply, off, stl, fxm), bit 3
// asks for simplification to half the triangles, bit 4 writes the extension in capitals.
// load_mesh reads a path, so the file goes to a per-process temporary folder first.
#pragma once
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "bake.h"
#include "fuzz_common.h"
#include "mesh_io.h"
#include "tool_error.h"

#include <fixel/mesh.h>

namespace fixel::fuzz {

namespace detail {

// What load_mesh promises of a mesh: one unit normal per position, colours for all or none, indices in range,
// finite positions.
inline void check_host_mesh(const host::HostMesh& m) {
  FIXEL_FUZZ_CHECK(!m.triangles.empty());
  FIXEL_FUZZ_CHECK(m.normals.size() == m.positions.size());
  FIXEL_FUZZ_CHECK(m.colors.empty() || m.colors.size() == m.positions.size());
  for (const auto& p : m.positions) FIXEL_FUZZ_CHECK(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]));
  for (const auto& n : m.normals) FIXEL_FUZZ_CHECK(std::fabs(std::hypot(n[0], n[1], n[2]) - 1) < 1e-6);
  for (const auto& t : m.triangles)
    for (const uint32_t i : t) FIXEL_FUZZ_CHECK(i < m.positions.size());
}

}  // namespace detail

inline int mesh_import(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const uint8_t control = data[0];
  static const char* const extensions[2][5] = {{".obj", ".ply", ".off", ".stl", ".fxm"},
                                               {".OBJ", ".PLY", ".OFF", ".STL", ".FXM"}};
  const std::string name = std::string("mesh") + extensions[(control >> 4) & 1][(control & 7) % 5];
  const std::string path = ScratchFolder::write(name, {data + 1, size - 1});

  host::HostMesh mesh;
  bool had_normals = false;
  try {
    mesh = host::load_mesh(path, &had_normals);
  } catch (const host::ToolError& e) {
    // One line naming the file.
    const std::string message = e.what();
    FIXEL_FUZZ_CHECK(message.starts_with(path + ": ") && message.find('\n') == std::string::npos);
    return 0;
  }
  detail::check_host_mesh(mesh);
  const host::MeshReport report = host::inspect_mesh(mesh, had_normals);
  FIXEL_FUZZ_CHECK(report.vertices == mesh.positions.size() && report.triangles == mesh.triangles.size());
  FIXEL_FUZZ_CHECK(report.unused_vertices <= report.vertices && report.degenerate_faces <= report.triangles);

  try {
    const std::vector<uint8_t> blob = host::bake_mesh(mesh, "fuzz");
    std::vector<uint32_t> words((blob.size() + 3) / 4);
    std::memcpy(words.data(), blob.data(), blob.size());
    MeshView view;
    FIXEL_FUZZ_CHECK(validate_mesh(words.data(), blob.size(), &view) == MeshError::ok);
    FIXEL_FUZZ_CHECK(view.vertex_count() == mesh.positions.size() && view.triangle_count() == mesh.triangles.size());
  } catch (const host::ToolError& e) {
    FIXEL_FUZZ_CHECK(std::string(e.what()).starts_with("fuzz: "));
  }

  if (control & 8) {
    try {
      const host::HostMesh simpler = host::simplify_mesh(mesh, mesh.triangles.size() / 2);
      for (const auto& t : simpler.triangles)
        for (const uint32_t i : t) FIXEL_FUZZ_CHECK(i < simpler.positions.size());
      FIXEL_FUZZ_CHECK(simpler.normals.size() == simpler.positions.size());
      FIXEL_FUZZ_CHECK(simpler.colors.empty() || simpler.colors.size() == simpler.positions.size());
    } catch (const host::ToolError& e) {
      FIXEL_FUZZ_CHECK(std::string(e.what()).starts_with("simplify: "));
    }
  }
  return 0;
}

}  // namespace fixel::fuzz
