// SPDX-License-Identifier: MIT
// Depth: intersecting and nearly coplanar surfaces resolve as double precision says, wherever their distances differ
// by more than the measured depth resolution.
#include <catch2/catch.hpp>

#include <cmath>

#include "depth_resolution.h"
#include "reference.h"
#include "scene_fixture.h"
#include "scene_renderer.h"

using namespace fixel;

namespace {

// A quad of the plane z = z0 + sx·x + sy·y over |x|, |y| <= half, in one flat colour.
void add_plane(host::HostMesh& m, double z0, double sx, double sy, double half, std::array<uint8_t, 4> colour) {
  const auto base = uint32_t(m.positions.size());
  for (const auto& [x, y] : {std::pair{-half, -half}, {half, -half}, {half, half}, {-half, half}}) {
    m.positions.push_back({x, y, z0 + sx * x + sy * y});
    m.normals.push_back({0, 0, 1});
    m.colors.push_back(colour);
  }
  m.triangles.push_back({base, base + 1, base + 2});
  m.triangles.push_back({base, base + 2, base + 3});
}

platform::Scene unlit(double near, double far) {
  platform::Scene s = test::standard_scene();
  s.width = 160;
  s.height = 120;
  s.pixel_format = "rgb888";
  s.objects[0].culling = platform::Culling::none;
  s.objects[0].shading = platform::Shading::flat;
  s.camera.near = near;
  s.camera.far = far;
  s.objects[0].model.translate = {0, 0, 0};
  s.objects[0].material.ambient = {1, 1, 1};
  s.objects[0].material.diffuse = {0, 0, 0};
  platform::Light l;
  l.ambient = {1, 1, 1};
  l.diffuse = {0, 0, 0};
  s.lights = {l};
  return s;
}

// Renders planes A (red) and B (blue) and checks every pixel where both are in view and their depths differ by more
// than two depth steps: the nearer one's colour is there. The exact depths come from the reference renderer drawing
// each plane alone from the same baked (quantized) mesh, so both sides see the same geometry. Returns how many
// pixels were decided that way.
long check(const platform::Scene& scene, double za, double sxa, double sya, double zb, double sxb, double syb,
           double half = 40) {
  host::HostMesh m, only_a, only_b;
  add_plane(m, za, sxa, sya, half, {255, 0, 0, 255});
  add_plane(m, zb, sxb, syb, half, {0, 0, 255, 255});
  const platform::BakedMeshFile mesh = test::baked(m);
  const host::HostMesh exact = host::dequantize(mesh.view());
  for (host::HostMesh* part : {&only_a, &only_b}) {
    part->positions.assign(exact.positions.begin() + (part == &only_a ? 0 : 4),
                           exact.positions.begin() + (part == &only_a ? 4 : 8));
    part->normals.assign(4, {0, 0, 1});
    part->triangles = {{0, 1, 2}, {0, 2, 3}};
  }
  const host::ReferenceFrame ref_a = host::render_reference(scene, only_a, 0);
  const host::ReferenceFrame ref_b = host::render_reference(scene, only_b, 0);
  platform::SceneRenderer r(scene, mesh.view(), "depth");
  platform::FrameImage f;
  REQUIRE(r.render(0, f) == Status::ok);
  long decided = 0;
  for (int j = 0; j < scene.height; ++j)
    for (int i = 0; i < scene.width; ++i) {
      const size_t k = size_t(j) * size_t(scene.width) + size_t(i);
      if (!ref_a.covered[k] || !ref_b.covered[k]) continue;
      const double wa = ref_a.w[k], wb = ref_b.w[k];
      const double step = host::fixel_depth_step(scene.camera.near, scene.camera.far, std::min(wa, wb));
      if (std::abs(wa - wb) <= 2 * step) continue;
      const Levels l = load_pixel(f.target(), i, j);
      INFO("pixel " << i << "," << j << " wa " << wa << " wb " << wb << " step " << step);
      REQUIRE(l.r == (wa < wb ? 255u : 0u));
      REQUIRE(l.b == (wa < wb ? 0u : 255u));
      ++decided;
    }
  return decided;
}

}  // namespace

TEST_CASE("intersecting planes switch where double precision says") {
  const platform::Scene scene = unlit(0.1, 100);
  REQUIRE(check(scene, -3, 0.3, 0.1, -3, -0.25, 0.05) > 15000);   // drawn A first
  REQUIRE(check(scene, -3, -0.25, 0.05, -3, 0.3, 0.1) > 15000);   // and B first
  REQUIRE(check(scene, -60, 0.9, 0, -60, -0.8, 0.2) > 5000);      // far away (partly beyond far), larger steps
}

TEST_CASE("nearly coplanar surfaces a few depth steps apart resolve correctly") {
  for (const double z : {-0.5, -5.0, -50.0}) {
    const platform::Scene scene = unlit(0.1, 100);
    const double gap = 3 * host::fixel_depth_step(0.1, 100, -z);  // three steps apart at the centre
    // Just wide enough to fill the view, so the mesh's quantization step stays well below the gap.
    const double half = 2 * -z;
    REQUIRE(check(scene, z, 0.05, 0.02, z - gap, 0.05, 0.02, half) > 10000);
    REQUIRE(check(scene, z - gap, 0.05, 0.02, z, 0.05, 0.02, half) > 10000);
  }
}
