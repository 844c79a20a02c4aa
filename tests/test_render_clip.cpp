// SPDX-License-Identifier: MIT
// Clipping: triangles that reach behind the camera or far off screen render only their visible part, only inside
// the target, and as the double-precision reference says.
#include <catch2/catch.hpp>

#include <cstring>
#include <vector>

#include "reference.h"
#include "scene_fixture.h"
#include "scene_setup.h"

using namespace fixel;

namespace {

constexpr uint8_t guard_byte = 0xA5;
constexpr size_t guard = 4096;

struct Result {
  std::vector<uint8_t> covered;  // per pixel, from the depth buffer
  FrameStats stats;
  bool guards_intact;
};

// Renders with the renderer over buffers fenced by guard bytes, band by band.
Result render_fenced(const platform::Scene& scene, const MeshView& mesh, int band_height) {
  platform::SceneSetup setup = platform::make_scene_setup(scene, "clip test");
  setup.frame.lights = setup.lights;
  const int w = scene.width, h = scene.height, bpp = bytes_per_pixel(setup.format);
  std::vector<uint8_t> color(guard + size_t(w * band_height * bpp) + guard, guard_byte);
  std::vector<uint16_t> depth(guard + size_t(w * band_height) + guard, 0xA5A5);
  std::vector<uint64_t> scratch(scratch_bytes(mesh.vertex_count(), mesh.triangle_count(), mesh.triangle_count()) / 8 + 1);
  RendererConfig cfg;
  cfg.width = w;
  cfg.height = h;
  cfg.format = setup.format;
  cfg.band_height = band_height;
  cfg.color = color.data() + guard;
  cfg.color_stride = w * bpp;
  cfg.depth = depth.data() + guard;
  cfg.scratch = scratch.data();
  cfg.scratch_bytes = scratch.size() * 8;
  Renderer r;
  REQUIRE(r.init(cfg) == Status::ok);
  REQUIRE(r.begin_frame(setup.frame) == Status::ok);
  REQUIRE(r.draw(mesh, platform::model_matrix(scene.objects[0], 0), setup.objects[0].material,
                 setup.objects[0].shading, setup.objects[0].culling) == Status::ok);
  Result result;
  result.covered.assign(size_t(w) * size_t(h), 0);
  struct Sink {
    Result* result;
    int width;
  } sink{&result, w};
  REQUIRE(r.end_frame(
              [](void* user, const Band& band) {
                auto* s = static_cast<Sink*>(user);
                for (int32_t y = band.y_begin; y < band.y_end; ++y)
                  for (int x = 0; x < s->width; ++x)
                    s->result->covered[size_t(y * s->width + x)] =
                        band.depth[(y - band.y_begin) * s->width + x] != depth_clear;
              },
              &sink) == Status::ok);
  result.stats = r.stats();
  INFO("stats: submitted " << result.stats.triangles_submitted << " frustum " << result.stats.rejected_frustum
                << " backface " << result.stats.rejected_backface << " degenerate " << result.stats.rejected_degenerate
                << " clipped " << result.stats.clipped << " rasterized " << result.stats.rasterized << " written "
                << result.stats.pixels_written);
  bool intact = true;
  for (size_t i = 0; i < guard; ++i) {
    intact = intact && color[i] == guard_byte && color[color.size() - 1 - i] == guard_byte;
    intact = intact && depth[i] == 0xA5A5 && depth[depth.size() - 1 - i] == 0xA5A5;
  }
  result.guards_intact = intact;
  return result;
}

// Pixels covered by one and not the other; each must lie on the reference's silhouette (a 4-neighbour whose
// coverage differs in the reference): sampling a pixel centre within a subpixel of an edge may go either way.
void require_same_coverage(const std::vector<uint8_t>& got, const host::ReferenceFrame& ref, int w, int h) {
  long mismatches = 0, covered = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * size_t(w) + size_t(x);
      covered += ref.covered[i];
      if (bool(got[i]) == bool(ref.covered[i])) continue;
      ++mismatches;
      bool on_edge = false;
      const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const int nx = x + dx[k], ny = y + dy[k];
        if (nx >= 0 && ny >= 0 && nx < w && ny < h && ref.covered[size_t(ny) * size_t(w) + size_t(nx)] != ref.covered[i]) on_edge = true;
      }
      INFO("pixel " << x << "," << y << " firmware " << int(got[i]) << " reference " << int(ref.covered[i]));
      REQUIRE(on_edge);
    }
  REQUIRE(covered > 0);
  REQUIRE(double(mismatches) <= 0.001 * w * h);  // the coverage target
}

platform::Scene clip_scene() {
  platform::Scene s = test::standard_scene();
  s.width = 160;
  s.height = 120;
  s.pixel_format = "rgb888";
  s.objects[0].culling = platform::Culling::none;
  s.camera.near = 0.5;
  s.camera.far = 40;
  s.objects[0].model.translate = {0, 0, 0};
  return s;
}

}  // namespace

TEST_CASE("a floor reaching behind the camera renders its visible part") {
  host::HostMesh floor = host::make_grid_quad(40, 2);  // 40×40 units in the xz plane, facing +Y, 8 triangles
  platform::Scene scene = clip_scene();
  scene.objects[0].model.translate = {0, -1, 0};  // one unit below the eye, reaching 20 units behind it
  const platform::BakedMeshFile mesh = test::baked(floor);
  for (int band : {120, 16, 1}) {
    const Result r = render_fenced(scene, mesh.view(), band);
    REQUIRE(r.guards_intact);
    REQUIRE(r.stats.clipped > 0);
    const host::ReferenceFrame ref = host::render_reference(scene, host::dequantize(mesh.view()), 0);
    require_same_coverage(r.covered, ref, scene.width, scene.height);
  }
}

TEST_CASE("a triangle reaching far beyond the screen is clipped at the guard band and drawn where visible") {
  host::HostMesh huge;
  huge.positions = {{-3000, -40, -20}, {3000, -35, -25}, {10, 3000, -5}};
  huge.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  huge.triangles = {{0, 1, 2}};
  const platform::BakedMeshFile mesh = test::baked(huge);
  platform::Scene scene = clip_scene();
  scene.camera.far = 1000;
  for (int band : {120, 7}) {
    const Result r = render_fenced(scene, mesh.view(), band);
    REQUIRE(r.guards_intact);
    REQUIRE(r.stats.clipped == 1);
    const host::ReferenceFrame ref = host::render_reference(scene, host::dequantize(mesh.view()), 0);
    require_same_coverage(r.covered, ref, scene.width, scene.height);
  }
}

TEST_CASE("a camera inside a mesh sees its inside, clipped at the near plane all around") {
  const platform::BakedMeshFile mesh = test::baked(host::make_icosphere(2, 1.0));
  platform::Scene scene = clip_scene();
  scene.camera.fovy_degrees = 120;  // wide, with near at 0.6: the near plane cuts the sphere inside the view
  scene.camera.near = 0.6;
  scene.objects[0].model.translate = {0.3, 0.1, -0.2};
  const Result r = render_fenced(scene, mesh.view(), 120);
  REQUIRE(r.guards_intact);
  REQUIRE(r.stats.clipped > 0);
  const host::ReferenceFrame ref = host::render_reference(scene, host::dequantize(mesh.view()), 0);
  // Where the sphere comes nearer than the near plane it is cut open: the reference says where.
  require_same_coverage(r.covered, ref, scene.width, scene.height);
}
