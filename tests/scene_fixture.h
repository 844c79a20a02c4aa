// Test scenes built in code: the standard scene and a mesh baked from a HostMesh, for the renderer's tests.
#pragma once
#include <string>
#include <vector>

#include "baked_mesh_file.h"
#include "bake.h"
#include "host_mesh.h"
#include "mesh_gen.h"
#include "scene.h"
#include "scene_file.h"

namespace fixel::test {

// The standard scene of the benchmark (README "Performance"), without a mesh path.
inline platform::Scene standard_scene() {
  platform::Scene s = platform::default_scene();
  s.mesh = "icosphere-4";
  s.model.translate = {0, 0, -3};
  s.frames = 1;
  s.spin_y_degrees = 2;
  s.material.ambient = s.material.diffuse = {1, 0.75, 0.45};
  s.material.specular = {0, 0, 0};
  platform::Light l;
  l.vector = {1, 1, 1};
  l.ambient = {0.15, 0.15, 0.15};
  l.diffuse = {0.85, 0.85, 0.85};
  s.lights = {l};
  return s;
}

inline platform::BakedMeshFile baked(const host::HostMesh& mesh) {
  const std::vector<uint8_t> blob = host::bake_mesh(mesh, "test mesh");
  return platform::BakedMeshFile(blob.data(), blob.size(), "test mesh");
}

}  // namespace fixel::test
