// SPDX-License-Identifier: MIT
// The renderer's API: errors are values, frame statistics add up, renderers are independent of each other.
#include <catch2/catch.hpp>

#include <vector>

#include "scene_fixture.h"
#include "scene_renderer.h"
#include "scene_setup.h"

using namespace fixel;

namespace {
struct Buffers {
  std::vector<uint8_t> color = std::vector<uint8_t>(320 * 240 * 2);
  std::vector<uint16_t> depth = std::vector<uint16_t>(320 * 240);
  std::vector<uint64_t> scratch;
  DrawRecord draws[3];
  RendererConfig config(size_t scratch_bytes) {
    scratch.assign(scratch_bytes / 8 + 1, 0);
    RendererConfig c;
    c.width = 320;
    c.height = 240;
    c.band_height = 240;
    c.color = color.data();
    c.color_stride = 640;
    c.depth = depth.data();
    c.scratch = scratch.data();
    c.scratch_bytes = scratch_bytes;
    return c;
  }
};
}  // namespace

TEST_CASE("bad configurations and out-of-order calls are refused with a status") {
  Buffers b;
  Renderer r;
  RendererConfig c = b.config(1 << 20);
  static DrawRecord record;  // the bad draw counts' array (the lambdas capture nothing)
  REQUIRE(r.begin_frame(FrameSetup{}) == Status::not_in_frame);  // not initialized
  for (auto bad : {+[](RendererConfig& x) { x.width = 0; }, +[](RendererConfig& x) { x.height = 5000; },
                   +[](RendererConfig& x) { x.band_height = 0; }, +[](RendererConfig& x) { x.band_height = 241; },
                   +[](RendererConfig& x) { x.color = nullptr; }, +[](RendererConfig& x) { x.color_stride = 639; },
                   +[](RendererConfig& x) { x.scratch_bytes = 16; },
                   +[](RendererConfig& x) { x.scratch = static_cast<uint8_t*>(x.scratch) + 4; },
                   +[](RendererConfig& x) { x.max_draws = 1; },  // a count without an array
                   +[](RendererConfig& x) { x.draws = &record; },  // an array without its count
                   +[](RendererConfig& x) { x.draws = &record, x.max_draws = max_draws_limit + 1; }}) {
    RendererConfig broken = c;
    bad(broken);
    REQUIRE(r.init(broken) == Status::bad_config);
  }
  REQUIRE(r.init(c) == Status::ok);

  const platform::Scene scene = test::standard_scene();
  platform::SceneSetup setup = platform::make_scene_setup(scene, "api");
  setup.frame.lights = setup.lights;
  const platform::BakedMeshFile mesh = test::baked(host::make_icosphere(2, 1.0));
  REQUIRE(r.draw(mesh.view(), translate({}), setup.objects[0].material,
                 setup.objects[0].shading, setup.objects[0].culling) == Status::not_in_frame);
  REQUIRE(r.end_frame(nullptr, nullptr) == Status::not_in_frame);

  FrameSetup bad_camera = setup.frame;
  bad_camera.camera.far = bad_camera.camera.near;
  REQUIRE(r.begin_frame(bad_camera) == Status::bad_camera);
  bad_camera = setup.frame;
  bad_camera.camera.target = bad_camera.camera.eye;
  REQUIRE(r.begin_frame(bad_camera) == Status::bad_camera);
  bad_camera = setup.frame;
  bad_camera.light_count = max_lights + 1;
  REQUIRE(r.begin_frame(bad_camera) == Status::bad_camera);

  REQUIRE(r.begin_frame(setup.frame) == Status::ok);
  REQUIRE(r.begin_frame(setup.frame) == Status::not_in_frame);  // twice
  REQUIRE(r.end_frame(nullptr, nullptr) == Status::ok);
}

TEST_CASE("a frame takes as many draws as the configuration has records for") {
  Buffers b;
  const platform::Scene scene = test::standard_scene();
  platform::SceneSetup setup = platform::make_scene_setup(scene, "api");
  setup.frame.lights = setup.lights;
  const platform::BakedMeshFile mesh = test::baked(host::make_icosphere(2, 1.0));
  const Affine model = platform::model_matrix(scene.objects[0], 0);
  const Affine behind = translate({q16::from_int(0), q16::from_int(0), q16::from_int(5)});  // rejected whole
  for (const int records : {0, 1, 3}) {
    RendererConfig c = b.config(1 << 20);
    if (records > 0) c.draws = b.draws, c.max_draws = records;
    Renderer r;
    REQUIRE(r.init(c) == Status::ok);
    REQUIRE(r.begin_frame(setup.frame) == Status::ok);
    const int capacity = records > 0 ? records : 1;  // without an array, the Renderer's own record
    const auto draw = [&](const Affine& m) {
      return r.draw(mesh.view(), m, setup.objects[0].material, setup.objects[0].shading, setup.objects[0].culling);
    };
    for (int i = 0; i < capacity; ++i) {
      REQUIRE(draw(model) == Status::ok);
      REQUIRE(draw(behind) == Status::ok);  // takes no record
    }
    REQUIRE(draw(model) == Status::too_many_draws);
    REQUIRE(r.end_frame(nullptr, nullptr) == Status::ok);
    REQUIRE(r.stats().rejected_frustum == uint32_t(capacity) * mesh.view().triangle_count());
  }
}

TEST_CASE("too little scratch memory is reported, never overrun") {
  const platform::BakedMeshFile mesh = test::baked(host::make_icosphere(3, 1.0));
  const platform::Scene scene = test::standard_scene();
  platform::SceneSetup setup = platform::make_scene_setup(scene, "api");
  setup.frame.lights = setup.lights;
  const int32_t bands = band_count(240, 240);
  const size_t enough = scratch_bytes(mesh.view().vertex_count(), mesh.view().triangle_count(), 0, bands);
  // Too small for the vertices; for the binning reserve; for all but 100 visible triangles.
  const size_t vertices_only = mesh.view().vertex_count() * sizeof(FrameVertex) + scratch_bytes(0, 0, 0, bands);
  const size_t per_triangle = triangle_record_bytes + binning_bytes_per_triangle;
  for (size_t bytes : {size_t{20000}, enough / 2, vertices_only + 100 * per_triangle}) {
    Buffers b;
    RendererConfig c = b.config(enough);
    b.scratch.assign(enough / 8 + 2, 0x5A5A5A5A5A5A5A5Aull);  // room to see an overrun past `bytes`
    c.scratch = b.scratch.data();
    c.scratch_bytes = bytes;
    Renderer r;
    REQUIRE(r.init(c) == Status::ok);
    REQUIRE(r.begin_frame(setup.frame) == Status::ok);
    const Status s = r.draw(mesh.view(), platform::model_matrix(scene.objects[0], 0), setup.objects[0].material,
                            setup.objects[0].shading, setup.objects[0].culling);
    REQUIRE(s == Status::scratch_full);
    REQUIRE(r.end_frame(nullptr, nullptr) == Status::ok);
    const auto* raw = reinterpret_cast<const uint8_t*>(b.scratch.data());
    for (size_t i = bytes; i < b.scratch.size() * 8; ++i) REQUIRE(raw[i] == 0x5A);
  }
}

TEST_CASE("exactly scratch_bytes() for the frame's bands is enough, for every band height") {
  const platform::BakedMeshFile mesh = test::baked(host::make_icosphere(3, 1.0));
  const platform::Scene scene = test::standard_scene();
  platform::SceneSetup setup = platform::make_scene_setup(scene, "api");
  setup.frame.lights = setup.lights;
  for (int32_t band_height : {1, 7, 16, 240}) {
    CAPTURE(band_height);
    const size_t exact = scratch_bytes(mesh.view().vertex_count(), mesh.view().triangle_count(), 0,
                                       band_count(240, band_height));
    Buffers b;
    RendererConfig c = b.config(exact);
    c.band_height = band_height;
    Renderer r;
    REQUIRE(r.init(c) == Status::ok);
    REQUIRE(r.begin_frame(setup.frame) == Status::ok);
    // No culling: every triangle of the sphere in view keeps its record, so the estimate has no slack.
    REQUIRE(r.draw(mesh.view(), platform::model_matrix(scene.objects[0], 0), setup.objects[0].material,
                   setup.objects[0].shading, Culling::none) ==
            Status::ok);
    REQUIRE(r.end_frame(nullptr, nullptr) == Status::ok);
    REQUIRE(r.stats().rasterized == mesh.view().triangle_count());
    // Less than the binning words of its bands is refused at init.
    c.scratch_bytes = scratch_bytes(0, 0, 0, band_count(240, band_height)) - 1;
    REQUIRE(r.init(c) == Status::bad_config);
  }
  static_assert(scratch_bytes(100, 200, 0, 15) % triangle_record_bytes == 0 && scratch_bytes(100, 200, 0, 15) % 8 == 0,
                "usable by a static array of records, or of 8-byte words");
}

TEST_CASE("frame statistics add up") {
  const platform::BakedMeshFile mesh = test::baked(host::make_torus(1.0, 0.4, 48, 24));
  for (auto culling : {platform::Culling::back, platform::Culling::front, platform::Culling::none}) {
    platform::Scene scene = test::standard_scene();
    scene.objects[0].culling = culling;
    scene.objects[0].model.translate = {0.8, 0, -1.6};  // partly off screen and through the near plane
    platform::SceneRenderer r(scene, mesh.view(), "stats");
    platform::FrameImage f;
    REQUIRE(r.render(0, f) == Status::ok);
    const FrameStats& s = r.stats();
    REQUIRE(s.triangles_submitted == mesh.view().triangle_count());
    REQUIRE(s.triangles_submitted == s.rejected_frustum + s.rejected_backface + s.rejected_degenerate + s.rasterized);
    REQUIRE(s.clipped > 0);
    REQUIRE(s.clipped <= s.triangles_submitted);
    REQUIRE(s.pixels_tested == s.pixels_written + s.pixels_depth_rejected);
    REQUIRE((culling == platform::Culling::none) == (s.rejected_backface == 0));
    uint64_t covered = 0;
    for (uint16_t d : f.depth) covered += d != depth_clear;
    REQUIRE(covered <= s.pixels_written);  // each covered pixel was written at least once
    REQUIRE(covered > 0);
  }
  // A mesh wholly behind the camera: one bounding-sphere test rejects all of it.
  platform::Scene scene = test::standard_scene();
  scene.objects[0].model.translate = {0, 0, 5};
  platform::SceneRenderer r(scene, mesh.view(), "stats");
  platform::FrameImage f;
  REQUIRE(r.render(0, f) == Status::ok);
  REQUIRE(r.stats().rejected_frustum == mesh.view().triangle_count());
  REQUIRE(r.stats().pixels_tested == 0);
}

TEST_CASE("two renderers render independently, interleaved, as each would alone") {
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(3, 1.0));
  const platform::BakedMeshFile torus = test::baked(host::make_torus(1.0, 0.4, 40, 20));
  platform::Scene a = test::standard_scene(), b = test::standard_scene();
  b.objects[0].shading = platform::Shading::phong;
  b.pixel_format = "xrgb8888";
  b.band_height = 16;
  platform::FrameImage alone_a, alone_b;
  {
    platform::SceneRenderer ra(a, sphere.view(), "a");
    REQUIRE(ra.render(2, alone_a) == Status::ok);
    platform::SceneRenderer rb(b, torus.view(), "b");
    REQUIRE(rb.render(5, alone_b) == Status::ok);
  }
  platform::SceneRenderer ra(a, sphere.view(), "a"), rb(b, torus.view(), "b");
  platform::FrameImage fa, fb;
  for (int f = 0; f < 6; ++f) {
    REQUIRE(ra.render(f < 2 ? f : 2, fa) == Status::ok);
    REQUIRE(rb.render(f, fb) == Status::ok);
  }
  REQUIRE(fa.pixels == alone_a.pixels);
  REQUIRE(fb.pixels == alone_b.pixels);
}
