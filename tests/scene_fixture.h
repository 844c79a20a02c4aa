// SPDX-License-Identifier: MIT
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

// The standard scene of the benchmark (docs/performance.md), without a mesh path.
inline platform::Scene standard_scene() {
  platform::Scene s = platform::default_scene();
  s.objects[0].mesh = "icosphere-4";
  s.objects[0].model.translate = {0, 0, -3};
  s.frames = 1;
  s.objects[0].spin_y_degrees = 2;
  s.objects[0].material.ambient = s.objects[0].material.diffuse = {1, 0.75, 0.45};
  s.objects[0].material.specular = {0, 0, 0};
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

// The standard scene, larger on screen so that triangles cross band boundaries and every band has work, in one
// of the band tests' variants.
struct BandVariant {
  platform::Shading shading;
  const char* format;
  bool dither;
  bool torus;  // else the level-3 icosphere
};
inline constexpr BandVariant band_variants[] = {
    {platform::Shading::gouraud, "rgb565", false, false}, {platform::Shading::phong, "xrgb8888", false, true},
    {platform::Shading::flat, "bgr565", true, true},      {platform::Shading::phong, "rgb565_be", true, false},
    {platform::Shading::gouraud, "rgb888", false, true},
};
inline platform::Scene close_scene(const BandVariant& v) {
  platform::Scene scene = standard_scene();
  scene.objects[0].shading = v.shading;
  scene.pixel_format = v.format;
  scene.dither = v.dither;
  scene.objects[0].model.translate = {0.3, -0.2, -2.2};
  scene.objects[0].model.rotate_degrees = {20, 30, 0};
  scene.objects[0].material.specular = {0.5, 0.5, 0.5};
  return scene;
}
// The two meshes the variants draw.
struct BandMeshes {
  platform::BakedMeshFile sphere = baked(host::make_icosphere(3, 1.0));
  platform::BakedMeshFile torus = baked(host::make_torus(1.0, 0.35, 40, 20));
  const platform::BakedMeshFile& of(const BandVariant& v) const { return v.torus ? torus : sphere; }
};

}  // namespace fixel::test
