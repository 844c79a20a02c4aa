// SPDX-License-Identifier: MIT
// Clusters (fixel/mesh.h, cull.h) drop only what the per-triangle tests would drop: every scene renders bit for bit
// as the same mesh without its cluster table does, while the clusters skip vertices where they can.
#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "scene_command.h"
#include "scene_fixture.h"
#include "scene_renderer.h"

using namespace fixel;

namespace {

// The same blob without its cluster table (cluster_count 0, which version 1 requires and later versions allow); the
// texture coordinates after the table move up with the header's size. The triangles keep the clusters' order, so
// only the culling differs.
std::vector<uint8_t> without_clusters(const MeshView& mesh) {
  const MeshHeader& h = *mesh.header;
  REQUIRE(mesh.clusters != nullptr);
  const auto* bytes = reinterpret_cast<const uint8_t*>(mesh.header);
  const auto* table = reinterpret_cast<const uint8_t*>(mesh.clusters);
  std::vector<uint8_t> blob(bytes, table);
  blob.insert(blob.end(), table + h.cluster_count * sizeof(MeshCluster), bytes + h.total_bytes);
  MeshHeader plain = h;
  plain.cluster_count = 0;
  plain.total_bytes = static_cast<uint32_t>(blob.size());
  std::memcpy(blob.data(), &plain, sizeof plain);
  return blob;
}

struct Comparison {
  uint32_t vertices_clustered = 0, vertices_plain = 0;
};

// Frames 0..frames-1 of the scene with its objects' meshes and with them unclustered: pixels, depth and pixel counts
// equal.
Comparison compare(const platform::Scene& scene, const std::vector<MeshView>& meshes,
                   const std::vector<const TextureView*>& textures, int frames, const std::string& name) {
  std::vector<platform::BakedMeshFile> plain;
  for (const MeshView& mesh : meshes) {
    REQUIRE(mesh.clusters != nullptr);
    const std::vector<uint8_t> plain_blob = without_clusters(mesh);
    plain.emplace_back(plain_blob.data(), plain_blob.size(), name + " without clusters");
    REQUIRE(plain.back().view().clusters == nullptr);
  }
  Comparison c;
  for (int f = 0; f < frames; ++f) {
    platform::SceneRenderer clustered_renderer(scene, meshes, textures, name);
    platform::SceneRenderer plain_renderer(scene, platform::views(plain), textures, name);
    platform::FrameImage clustered, expected;
    REQUIRE(clustered_renderer.render(f, clustered) == Status::ok);
    REQUIRE(plain_renderer.render(f, expected) == Status::ok);
    INFO(name << " frame " << f);
    REQUIRE(clustered.pixels == expected.pixels);
    REQUIRE(clustered.depth == expected.depth);
    const FrameStats& a = clustered_renderer.stats();
    const FrameStats& b = plain_renderer.stats();
    REQUIRE(a.pixels_written == b.pixels_written);
    REQUIRE(a.rasterized == b.rasterized);
    REQUIRE(a.rejected_backface + a.rejected_frustum == b.rejected_backface + b.rejected_frustum);
    REQUIRE(a.vertices_transformed <= b.vertices_transformed);
    c.vertices_clustered += a.vertices_transformed;
    c.vertices_plain += b.vertices_transformed;
  }
  return c;
}

}  // namespace

TEST_CASE("every precision scene renders as its mesh without clusters does") {
  uint32_t skipped_scenes = 0, scenes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(FIXEL_SOURCE_DIR "/tests/precision")) {
    if (entry.path().extension() != ".toml") continue;
    const platform::Scene scene = platform::load_scene(entry.path().string());
    const std::vector<host::SceneMesh> meshes = host::load_scene_meshes(scene);
    const std::vector<host::SceneTexture> textures = host::load_scene_textures(scene, meshes, "precision");
    const Comparison c =
        compare(scene, host::baked_views(meshes), platform::texture_views(textures), 1, entry.path().filename().string());
    ++scenes;
    if (c.vertices_clustered < c.vertices_plain) ++skipped_scenes;
  }
  WARN("clusters skipped vertices in " << skipped_scenes << " of " << scenes << " scenes");
  REQUIRE(scenes >= 40);
  // Measured: clusters skip vertices in 34 of the 42 scenes (the others see their meshes from inside, or have
  // culling off, or meshes of a few large faces).
  CHECK(skipped_scenes >= 30);
}

TEST_CASE("the standard scene's 30 frames, and the band tests' close-ups, render as without clusters") {
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(4, 1.0));
  const Comparison standard = compare(test::standard_scene(), {sphere.view()}, {nullptr}, 30, "standard");
  WARN("standard: " << standard.vertices_clustered / 30 << " of " << standard.vertices_plain / 30
                    << " vertices a frame");
  // Measured: 1,382 of 2,562 vertices a frame.
  CHECK(standard.vertices_clustered < standard.vertices_plain * 6 / 10);
  const test::BandMeshes meshes;
  for (const test::BandVariant& v : test::band_variants)
    compare(test::close_scene(v), {meshes.of(v).view()}, {nullptr}, 4, "close");
}

TEST_CASE("mirrored, front-culled, unculled and non-uniformly scaled models render as without clusters") {
  const platform::BakedMeshFile torus = test::baked(host::make_torus(1.0, 0.35, 40, 20));
  platform::Scene scene = test::standard_scene();
  scene.objects[0].mesh = "torus";
  scene.objects[0].model.rotate_degrees = {30, 20, 0};
  struct Variant {
    platform::Vec3d scale;
    platform::Culling culling;
    bool cones_skip;  // whether the cone test may run
  };
  const Variant variants[] = {
      {{-1, 1, 1}, platform::Culling::back, true},   {{1, 1, 1}, platform::Culling::front, true},
      {{-1, 1, 1}, platform::Culling::front, true},  {{1, 1, 1}, platform::Culling::none, false},
      {{2, 1, 1}, platform::Culling::back, false},   {{0.5, 0.5, 0.5}, platform::Culling::back, true},
  };
  for (const Variant& v : variants) {
    scene.objects[0].model.scale = v.scale;
    scene.objects[0].culling = v.culling;
    const Comparison c = compare(scene, {torus.view()}, {nullptr}, 8, "torus");
    INFO("scale " << v.scale[0] << " culling " << int(v.culling));
    // Where the cone test is off, only the clusters' spheres could skip vertices: here every cluster is in view.
    CHECK((c.vertices_clustered < c.vertices_plain) == v.cones_skip);
  }
}
