// SPDX-License-Identifier: MIT
// Scenes of several objects: each object drawn with its own mesh, model, material, shading and culling into one
// frame with one depth rule, by firmware_core (SceneRenderer) and by the float reference alike.
#include <catch2/catch.hpp>

#include <cstring>
#include <vector>

#include "reference.h"
#include "scene_fixture.h"
#include "scene_renderer.h"
#include "texture_fixture.h"

using namespace fixel;

namespace {

// The standard scene with the sphere on the left and the torus on the right: apart on screen, so that each pixel
// is one object's or the background's.
platform::Scene side_by_side() {
  platform::Scene scene = test::standard_scene();
  platform::SceneObject sphere = scene.objects[0];
  sphere.model.translate = {-1.2, 0, -4};
  sphere.shading = platform::Shading::phong;
  sphere.material.specular = {0.5, 0.5, 0.5};
  platform::SceneObject torus = scene.objects[0];
  torus.model.translate = {1.3, 0.2, -4};
  torus.model.rotate_degrees = {60, 10, 0};
  torus.shading = platform::Shading::flat;
  torus.material.ambient = torus.material.diffuse = {0.3, 0.8, 0.5};
  scene.objects = {sphere, torus};
  return scene;
}

platform::Scene only(const platform::Scene& scene, size_t object) {
  platform::Scene one = scene;
  one.objects = {scene.objects[object]};
  return one;
}

platform::FrameImage firmware_frame(const platform::Scene& scene, const std::vector<MeshView>& meshes, int frame) {
  platform::SceneRenderer renderer(scene, meshes, "objects");
  platform::FrameImage image;
  REQUIRE(renderer.render(frame, image) == Status::ok);
  return image;
}

size_t bytes_per(const platform::FrameImage& f) { return size_t(bytes_per_pixel(f.format)); }

bool same_pixel(const platform::FrameImage& a, const platform::FrameImage& b, size_t i) {
  return std::memcmp(&a.pixels[i * bytes_per(a)], &b.pixels[i * bytes_per(b)], bytes_per(a)) == 0 &&
         a.depth[i] == b.depth[i];
}

}  // namespace

TEST_CASE("objects apart on screen: each pixel is what its object alone draws there") {
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(3, 1.0));
  const platform::BakedMeshFile torus = test::baked(host::make_torus(0.8, 0.3, 32, 16));
  const platform::Scene scene = side_by_side();
  const platform::FrameImage both = firmware_frame(scene, {sphere.view(), torus.view()}, 2);
  const platform::FrameImage left = firmware_frame(only(scene, 0), {sphere.view()}, 2);
  const platform::FrameImage right = firmware_frame(only(scene, 1), {torus.view()}, 2);
  size_t from_left = 0, from_right = 0;
  for (size_t i = 0; i < both.depth.size(); ++i) {
    const bool in_left = left.depth[i] != 0xFFFF, in_right = right.depth[i] != 0xFFFF;
    REQUIRE_FALSE((in_left && in_right));  // the scene keeps them apart
    INFO("pixel " << i);
    REQUIRE(same_pixel(both, in_right ? right : left, i));  // background where neither: both frames have it
    from_left += in_left;
    from_right += in_right;
  }
  CHECK(from_left > 3000);
  CHECK(from_right > 3000);

  // The reference the same way, level for level.
  const host::HostMesh exact_sphere = host::dequantize(sphere.view()), exact_torus = host::dequantize(torus.view());
  const host::ReferenceFrame ref_both = host::render_reference(scene, {&exact_sphere, &exact_torus}, 2);
  const host::ReferenceFrame ref_left = host::render_reference(only(scene, 0), exact_sphere, 2);
  const host::ReferenceFrame ref_right = host::render_reference(only(scene, 1), exact_torus, 2);
  for (size_t i = 0; i < ref_both.levels.size(); ++i) {
    const host::ReferenceFrame& own = ref_right.covered[i] ? ref_right : ref_left;
    INFO("reference pixel " << i);
    REQUIRE(ref_both.levels[i] == own.levels[i]);
    REQUIRE(ref_both.covered[i] == (ref_left.covered[i] | ref_right.covered[i]));
  }
}

TEST_CASE("a tie in depth between objects keeps the one drawn first, in firmware_core and in the reference") {
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(3, 1.0));
  platform::Scene scene = test::standard_scene();
  platform::SceneObject second = scene.objects[0];  // the same surface, another colour
  second.material.ambient = second.material.diffuse = {0.2, 0.4, 1.0};
  scene.objects.push_back(second);
  const platform::FrameImage both = firmware_frame(scene, {sphere.view(), sphere.view()}, 0);
  const platform::FrameImage first = firmware_frame(only(scene, 0), {sphere.view()}, 0);
  const platform::FrameImage second_alone = firmware_frame(only(scene, 1), {sphere.view()}, 0);
  CHECK(both.pixels == first.pixels);
  CHECK(both.depth == first.depth);
  CHECK(both.pixels != second_alone.pixels);  // the test can tell the two objects apart

  const host::HostMesh exact = host::dequantize(sphere.view());
  const host::ReferenceFrame ref_both = host::render_reference(scene, {&exact, &exact}, 0);
  const host::ReferenceFrame ref_first = host::render_reference(only(scene, 0), exact, 0);
  CHECK(ref_both.levels == ref_first.levels);
  CHECK(ref_both.levels != host::render_reference(only(scene, 1), exact, 0).levels);
}

TEST_CASE("a scene of several objects is the same in bands, streamed and with threads") {
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(3, 1.0));
  const platform::BakedMeshFile torus = test::baked(host::make_torus(0.8, 0.3, 32, 16));
  platform::Scene scene = side_by_side();
  scene.objects[1].model.translate = {0.2, 0.1, -3.5};  // overlapping the sphere now
  const std::vector<MeshView> meshes{sphere.view(), torus.view()};
  const platform::FrameImage full = firmware_frame(scene, meshes, 1);
  struct Way {
    int band_height, scratch, threads;
  };
  for (const Way w : {Way{16, 0, 1}, Way{7, 0, 2}, Way{16, 32768, 1}, Way{1, 8192, 2}}) {
    INFO("band height " << w.band_height << ", scratch " << w.scratch << ", threads " << w.threads);
    platform::Scene s = scene;
    s.band_height = w.band_height;
    s.scratch = w.scratch;
    platform::SceneRenderer renderer(s, meshes, "objects", false, w.threads);
    platform::FrameImage got;
    REQUIRE(renderer.render(1, got) == Status::ok);
    CHECK(got.pixels == full.pixels);
    CHECK(got.depth == full.depth);
  }
}

TEST_CASE("a renderer is given one mesh per object") {
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(2, 1.0));
  const platform::Scene scene = side_by_side();
  CHECK_THROWS_WITH(platform::SceneRenderer(scene, sphere.view(), "objects.toml"),
                    "objects.toml: 1 meshes for 2 objects");
  const host::HostMesh exact = host::dequantize(sphere.view());
  CHECK_THROWS_WITH(host::render_reference(scene, exact, 0), Catch::Matchers::Contains("1 meshes for 2 objects"));
}

TEST_CASE("a renderer takes a texture for each textured object, whose mesh has texture coordinates") {
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(2, 1.0));
  const test::TestTexture texture = test::make_texture(0, 0, TexelFormat::rgb888, {{0xFF8000}});
  platform::Scene scene = side_by_side();
  scene.objects[1].texture = {"bricks.fxt", TextureFilter::nearest, TextureWrap::clamp, false};
  const std::vector<MeshView> meshes{sphere.view(), sphere.view()};
  using Textures = std::vector<const TextureView*>;
  CHECK_THROWS_WITH(platform::SceneRenderer(scene, meshes, Textures{nullptr, &texture.view}, "objects.toml"),
                    "objects.toml: object[1].texture.file bricks.fxt needs texture coordinates, and the mesh "
                    "icosphere-4 has none (bake it from a mesh file that has them)");
  CHECK_THROWS_WITH(platform::SceneRenderer(scene, meshes, "objects.toml"),
                    "objects.toml: object[1].texture.file bricks.fxt was not loaded");
  CHECK_THROWS_WITH(platform::SceneRenderer(scene, meshes, Textures{&texture.view, &texture.view}, "objects.toml"),
                    Catch::Matchers::Contains("object[0].texture.file is not given"));
  CHECK_THROWS_WITH(platform::SceneRenderer(scene, meshes, Textures{nullptr}, "objects.toml"),
                    "objects.toml: 1 textures for 2 objects");

  // With coordinates, the object's material samples the texture as the scene says.
  const std::vector<int32_t> uvs(2 * size_t(sphere.view().vertex_count()));
  std::vector<MeshView> with_uvs = meshes;
  with_uvs[1].uvs = uvs.data();
  const platform::SceneRenderer renderer(scene, with_uvs, Textures{nullptr, &texture.view}, "objects.toml");
  CHECK(renderer.setup().objects[0].material.texture.texture == nullptr);
  const Texturing& t = renderer.setup().objects[1].material.texture;
  CHECK(t.texture == &texture.view);
  CHECK(t.filter == TextureFilter::nearest);
  CHECK(t.wrap == TextureWrap::clamp);
  CHECK_FALSE(t.mipmaps);
}
