// SPDX-License-Identifier: MIT
// Streamed geometry (RendererConfig::geometry, renderer.h): every frame renders bit for bit as the stored frame does,
// with the same triangle counts, at any band height and through any cache size, from 32 KB down to the smallest the
// renderer takes, where most vertices evict each other.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "frame_checks.h"
#include "scene_command.h"
#include "scene_fixture.h"
#include "scene_renderer.h"

using namespace fixel;

namespace {

constexpr int smallest_scratch = int(min_streamed_scratch_bytes);

struct Streaming {
  int band_height;
  int scratch;
  int threads;
};
// 24 KB in 16-row bands is the Cortex-M4 firmware's (firmware_core/boards/cortex_m4/frame.h).
constexpr Streaming streamings[] = {
    {0, 32768, 1}, {16, 32768, 1}, {16, 24576, 1}, {16, smallest_scratch, 1}, {7, 32768, 2},
};

// Frame `frame` stored in one band, then streamed each way: pixels, depth and the triangle and pixel counts equal.
void compare(platform::Scene scene, const std::vector<MeshView>& meshes, const std::vector<const TextureView*>& textures,
             int frame, const std::string& name) {
  scene.band_height = 0;
  scene.scratch = 0;
  platform::SceneRenderer stored(scene, meshes, textures, name);
  platform::FrameImage expected;
  REQUIRE(stored.render(frame, expected) == Status::ok);
  const FrameStats a = stored.stats();
  for (const Streaming& s : streamings) {
    scene.band_height = s.band_height;
    scene.scratch = s.scratch;
    platform::SceneRenderer streamed(scene, meshes, textures, name, false, s.threads);
    platform::FrameImage got;
    REQUIRE(streamed.render(frame, got) == Status::ok);
    INFO(name << " frame " << frame << ": band height " << s.band_height << ", scratch " << s.scratch << ", "
              << s.threads << " threads");
    const FrameStats& b = streamed.stats();
    test::require_same_frame(got, b, expected, a);
    CHECK(b.rows == a.rows);
    CHECK(b.triangles_submitted == a.triangles_submitted);
    CHECK(b.clipped == a.clipped);
    CHECK(b.rejected_backface == a.rejected_backface);
    CHECK(b.rejected_frustum == a.rejected_frustum);
    CHECK(b.rejected_degenerate == a.rejected_degenerate);
    CHECK(b.vertices_transformed >= a.vertices_transformed);
    if (s.threads == 1) {  // whatever the mesh: the band buffers, the scratch and a draw record per object
      const int32_t rows = s.band_height > 0 ? s.band_height : scene.height;
      const size_t bands = band_bytes(scene.width, rows, streamed.setup().format);
      const size_t draws = scene.objects.size() * sizeof(DrawRecord);
      CHECK(streamed.memory_bytes() == bands + size_t(s.scratch) / 8 * 8 + draws);
    }
  }
}

}  // namespace

TEST_CASE("every precision scene renders streamed as stored, bit for bit") {
  int scenes = 0, clipped = 0;
  for (const auto& entry : std::filesystem::directory_iterator(FIXEL_SOURCE_DIR "/tests/precision")) {
    if (entry.path().extension() != ".toml") continue;
    const platform::Scene scene = platform::load_scene(entry.path().string());
    const std::vector<host::SceneMesh> meshes = host::load_scene_meshes(scene);
    const std::vector<MeshView> views = host::baked_views(meshes);
    const std::vector<host::SceneTexture> textures = host::load_scene_textures(scene, meshes, "precision");
    compare(scene, views, platform::texture_views(textures), 0, entry.path().filename().string());
    ++scenes;
    platform::SceneRenderer probe(scene, views, platform::texture_views(textures), "probe");
    platform::FrameImage image;
    REQUIRE(probe.render(0, image) == Status::ok);
    if (probe.stats().clipped > 0) ++clipped;
  }
  REQUIRE(scenes >= 40);
  REQUIRE(clipped >= 3);  // the clipping paths run too
}

TEST_CASE("the standard scene's frames and the band tests' close-ups render streamed as stored") {
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(4, 1.0));
  const std::vector<const TextureView*> none{nullptr};
  for (int f = 0; f < 30; f += 7) compare(test::standard_scene(), {sphere.view()}, none, f, "standard");
  const test::BandMeshes meshes;
  for (const test::BandVariant& v : test::band_variants)
    compare(test::close_scene(v), {meshes.of(v).view()}, none, 3, "close");
}

TEST_CASE("a streamed renderer needs a cache of min_cache_entries, and takes the largest its scratch holds") {
  std::vector<uint64_t> scratch(4096);
  std::vector<uint8_t> color(320 * 16 * 2);
  std::vector<uint16_t> depth(320 * 16);
  RendererConfig cfg;
  cfg.width = 320;
  cfg.height = 240;
  cfg.band_height = 16;
  cfg.color = color.data();
  cfg.color_stride = 640;
  cfg.depth = depth.data();
  cfg.scratch = scratch.data();
  cfg.geometry = Geometry::streamed;
  FrameSetup setup;
  setup.camera = {{}, {q16{}, q16{}, q16::from_int(-1)}, {q16{}, q16::from_int(1), q16{}}, Angle{1u << 29},
                  q16::from_int(1), q16::from_int(10)};
  Renderer r;
  cfg.scratch_bytes = min_streamed_scratch_bytes - 1;
  CHECK(r.init(cfg) == Status::bad_config);
  cfg.scratch_bytes = min_streamed_scratch_bytes;
  REQUIRE(r.init(cfg) == Status::ok);
  REQUIRE(r.begin_frame(setup) == Status::ok);
  REQUIRE(r.finish_geometry() == Status::ok);
  CHECK(r.worker_list_words() * sizeof(uint32_t) == streamed_scratch_bytes(min_cache_entries));
  cfg.scratch_bytes = 32768;
  REQUIRE(r.init(cfg) == Status::ok);
  REQUIRE(r.begin_frame(setup) == Status::ok);
  REQUIRE(r.finish_geometry() == Status::ok);
  // 32 KB less the table's 720 bytes (2 lines of 24 bytes for each of 15 bands): 569 entries of 56 bytes and 3
  // spare FrameVertex of 52 (32,020 bytes); 570 would need 32,076.
  CHECK(r.worker_list_words() * sizeof(uint32_t) == streamed_scratch_bytes(569));
}
