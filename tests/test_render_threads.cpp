// SPDX-License-Identifier: MIT
// Band threads: several threads drawing one frame's bands give the one thread's frame bit for bit; the pool's
// errors are statuses (or the sink's exception), and its buffers stop growing once the frames do.
#include <catch2/catch.hpp>

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "band_threads.h"
#include "frame_checks.h"
#include "scene_fixture.h"
#include "scene_renderer.h"

using namespace fixel;

namespace {

void require_same_frame(const platform::FrameImage& got, const FrameStats& got_stats,
                        const platform::FrameImage& expected, const FrameStats& expected_stats) {
  test::require_same_frame(got, got_stats, expected, expected_stats);
  REQUIRE(got_stats.bands == expected_stats.bands);
}

}  // namespace

TEST_CASE("2, 3 and 4 threads give the one thread's pixels, depth and pixel counts at every band height") {
  const test::BandMeshes meshes;
  for (const test::BandVariant& v : test::band_variants)
    for (int band : {1, 7, 16, 100}) {
      platform::Scene scene = test::close_scene(v);
      scene.band_height = band;
      platform::SceneRenderer one(scene, meshes.of(v).view(), "one thread");
      platform::FrameImage expected;
      REQUIRE(one.render(3, expected) == Status::ok);
      REQUIRE(one.stats().pixels_written > 10000);
      for (int threads : {2, 3, 4}) {
        INFO("format " << v.format << " shading " << int(v.shading) << " band height " << band << " threads "
                       << threads);
        platform::SceneRenderer many(scene, meshes.of(v).view(), "threads", false, threads);
        platform::FrameImage got;
        REQUIRE(many.render(3, got) == Status::ok);
        require_same_frame(got, many.stats(), expected, one.stats());
      }
    }
}

TEST_CASE("threads render into a whole-frame target through their bands, as one thread renders it directly") {
  const platform::BakedMeshFile torus = test::baked(host::make_torus(1.0, 0.35, 40, 20));
  platform::Scene scene = test::close_scene({platform::Shading::gouraud, "xrgb8888", false, true});
  scene.band_height = 30;
  platform::SceneRenderer one(scene, torus.view(), "one thread", true);
  platform::SceneRenderer two(scene, torus.view(), "two threads", true, 2);
  platform::FrameImage expected, got;
  REQUIRE(one.render(2, expected) == Status::ok);  // sizes both images
  REQUIRE(two.render(2, got) == Status::ok);
  std::fill(expected.pixels.begin(), expected.pixels.end(), uint8_t{0x5a});
  std::fill(got.pixels.begin(), got.pixels.end(), uint8_t{0xa5});  // every byte must be overwritten
  REQUIRE(one.render(2, expected.target()) == Status::ok);
  REQUIRE(two.render(2, got.target()) == Status::ok);
  REQUIRE(got.pixels == expected.pixels);
  REQUIRE(two.stats().pixels_written == one.stats().pixels_written);
  REQUIRE(two.stats().bands == 8);
}

namespace {

// A Renderer over the standard scene's icosphere in 16-row bands, its frame drawn and ready for binning.
struct RawFrame {
  platform::BakedMeshFile mesh = test::baked(host::make_icosphere(3, 1.0));
  std::vector<uint8_t> color = std::vector<uint8_t>(320 * 16 * 2);
  std::vector<uint16_t> depth = std::vector<uint16_t>(320 * 16);
  std::vector<uint64_t> scratch;
  RendererConfig config;
  Renderer renderer;

  RawFrame() {
    const MeshView m = mesh.view();
    scratch.resize(scratch_bytes(m.vertex_count(), m.triangle_count(), m.triangle_count(), band_count(240, 16)) / 8);
    config = {320, 240, PixelFormat::rgb565, 16, color.data(), 640, depth.data(), scratch.data(),
              scratch.size() * 8};
    REQUIRE(renderer.init(config) == Status::ok);
    const platform::Scene scene = test::standard_scene();
    platform::SceneSetup setup = platform::make_scene_setup(scene, "raw");
    setup.frame.lights = setup.lights;
    REQUIRE(renderer.begin_frame(setup.frame) == Status::ok);
    REQUIRE(renderer.draw(m, platform::model_matrix(scene.objects[0], 0), setup.objects[0].material,
                          setup.objects[0].shading, setup.objects[0].culling) ==
            Status::ok);
  }
};

}  // namespace

TEST_CASE("render_bands and the pool: not_in_frame before finish_geometry, bad_config without buffers") {
  RawFrame f;
  std::vector<uint32_t> lists(2 * 5120);
  BandWorker worker{f.color.data(), 640, f.depth.data(), lists.data(), 0, 1, nullptr, nullptr, {}};
  platform::BandThreads pool(3);
  REQUIRE(f.renderer.render_bands(worker) == Status::not_in_frame);
  REQUIRE(pool.render(f.renderer, f.config, nullptr, nullptr) == Status::not_in_frame);
  REQUIRE(f.renderer.finish_geometry() == Status::ok);
  for (auto clear : {+[](BandWorker& w) { w.color = nullptr; }, +[](BandWorker& w) { w.depth = nullptr; },
                     +[](BandWorker& w) { w.lists = nullptr; }, +[](BandWorker& w) { w.step = 0; }}) {
    BandWorker broken = worker;
    clear(broken);
    REQUIRE(f.renderer.render_bands(broken) == Status::bad_config);
  }
  RendererConfig no_buffers = f.config;  // worker 0 draws into the configuration's buffers
  no_buffers.color = nullptr;
  REQUIRE(pool.render(f.renderer, no_buffers, nullptr, nullptr) == Status::bad_config);
  const uint64_t before = f.renderer.stats().pixels_written;  // the other workers drew their bands even so
  REQUIRE(pool.render(f.renderer, f.config, nullptr, nullptr) == Status::ok);
  REQUIRE(f.renderer.stats().pixels_written > before + 1000);  // every worker's pixels, counted by the renderer
  REQUIRE_THROWS_AS(platform::BandThreads(0), std::invalid_argument);
  REQUIRE_THROWS_AS(platform::BandThreads(platform::max_band_threads + 1), std::invalid_argument);
}

TEST_CASE("every band reaches the sink once, and a sink's exception comes back from render() with the pool usable") {
  RawFrame f;
  REQUIRE(f.renderer.finish_geometry() == Status::ok);
  platform::BandThreads pool(4);
  struct Seen {
    std::vector<int> rows = std::vector<int>(240);
    int throw_at = -1;
  } seen;
  const BandSink sink = [](void* user, const Band& band) {
    Seen& s = *static_cast<Seen*>(user);
    for (int32_t y = band.y_begin; y < band.y_end; ++y) ++s.rows[size_t(y)];
    if (band.y_begin == s.throw_at) throw std::runtime_error("display gone");
  };
  REQUIRE(pool.render(f.renderer, f.config, sink, &seen) == Status::ok);
  REQUIRE(seen.rows == std::vector<int>(240, 1));
  seen.throw_at = 16 * 5;
  REQUIRE_THROWS_WITH(pool.render(f.renderer, f.config, sink, &seen), "display gone");
  seen.throw_at = -1;
  seen.rows.assign(240, 0);
  REQUIRE(pool.render(f.renderer, f.config, sink, &seen) == Status::ok);
  REQUIRE(seen.rows == std::vector<int>(240, 1));
}

TEST_CASE("the pool is reused across frames: its buffers grow to the largest frame and then stay") {
  const platform::BakedMeshFile torus = test::baked(host::make_torus(1.0, 0.35, 40, 20));
  platform::Scene scene = test::close_scene({platform::Shading::phong, "rgb565", false, false});
  scene.band_height = 16;
  platform::SceneRenderer renderer(scene, torus.view(), "threads", false, 3);
  platform::SceneRenderer one(scene, torus.view(), "one thread");
  platform::FrameImage frame;
  for (int f = 0; f < 10; ++f) REQUIRE(renderer.render(f, frame) == Status::ok);  // the list memory follows the
  const size_t bytes = renderer.memory_bytes();                                   // frame's triangle count
  REQUIRE(bytes > one.memory_bytes() + 2 * 320 * 16 * 2);  // two more band buffers, and every worker's lists
  for (int f = 0; f < 10; ++f) {
    REQUIRE(renderer.render(f, frame) == Status::ok);
    REQUIRE(renderer.memory_bytes() == bytes);
  }
}

namespace {

// A whole 320×240 RGB565 frame assembled from the bands a sink receives, and which bands came.
struct Assembled {
  std::vector<uint8_t> pixels = std::vector<uint8_t>(320 * 240 * 2);
  std::vector<int> bands;
  static void sink(void* user, const Band& band) {
    Assembled& a = *static_cast<Assembled*>(user);
    for (int32_t y = band.y_begin; y < band.y_end; ++y)
      std::copy_n(band.color->pixels + size_t(y - band.y_begin) * size_t(band.color->stride), 640,
                  a.pixels.begin() + y * 640);
    a.bands.push_back(band.y_begin / 16);
  }
};

std::vector<uint8_t> one_thread_frame() {
  RawFrame f;
  Assembled a;
  REQUIRE(f.renderer.end_frame(Assembled::sink, &a) == Status::ok);
  return a.pixels;
}

}  // namespace

TEST_CASE("a claim hook chooses a worker's bands, and two workers claiming even and odd bands give the frame") {
  RawFrame f;
  REQUIRE(f.renderer.finish_geometry() == Status::ok);
  Assembled a;
  std::vector<uint8_t> color2(320 * 16 * 2);
  std::vector<uint16_t> depth2(320 * 16);
  std::vector<uint32_t> lists(f.renderer.worker_list_words()), lists2(f.renderer.worker_list_words());
  int parity[2] = {0, 1};
  const auto claim = +[](void* user, int32_t band) { return band % 2 == *static_cast<int*>(user); };
  BandWorker even{f.color.data(), 640, f.depth.data(), lists.data(), 0, 1, Assembled::sink, &a, {}, claim, &parity[0]};
  BandWorker odd{color2.data(), 640, depth2.data(), lists2.data(), 0, 1, Assembled::sink, &a, {}, claim, &parity[1]};
  REQUIRE(f.renderer.render_bands(even) == Status::ok);
  REQUIRE(a.bands == std::vector<int>{0, 2, 4, 6, 8, 10, 12, 14});
  REQUIRE(f.renderer.render_bands(odd) == Status::ok);
  REQUIRE(a.bands.size() == 15);
  REQUIRE(a.pixels == one_thread_frame());
}

TEST_CASE("a pipeline: the pool draws one renderer's bands while the caller draws another renderer's geometry") {
  const std::vector<uint8_t> expected = one_thread_frame();
  platform::BandThreads pool(2);
  for (int round = 0; round < 3; ++round) {  // the pool reused
    RawFrame current;
    REQUIRE(current.renderer.finish_geometry() == Status::ok);
    Assembled a;
    pool.start(current.renderer, current.config, Assembled::sink, &a);
    RawFrame next;  // its begin_frame and draw run while the pool draws `current`
    REQUIRE(next.renderer.finish_geometry() == Status::ok);
    REQUIRE(pool.finish(current.renderer) == Status::ok);
    std::vector<int> bands = a.bands;
    std::sort(bands.begin(), bands.end());
    REQUIRE(bands == std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14});
    REQUIRE(a.pixels == expected);
    REQUIRE(current.renderer.stats().pixels_written > 1000);
  }
}
