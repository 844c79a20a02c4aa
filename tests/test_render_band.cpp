// Band rendering is bit-identical to full-frame rendering, for every shading mode, several formats and band heights.
#include <catch2/catch.hpp>

#include "scene_fixture.h"
#include "scene_renderer.h"

using namespace fixel;

TEST_CASE("every band height gives the full frame's pixels and depth bit for bit") {
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(3, 1.0));
  const platform::BakedMeshFile torus = test::baked(host::make_torus(1.0, 0.35, 40, 20));
  struct Variant {
    platform::Shading shading;
    const char* format;
    bool dither;
    const platform::BakedMeshFile* mesh;
  };
  const Variant variants[] = {
      {platform::Shading::gouraud, "rgb565", false, &sphere}, {platform::Shading::phong, "xrgb8888", false, &torus},
      {platform::Shading::flat, "bgr565", true, &torus},      {platform::Shading::phong, "rgb565_be", true, &sphere},
      {platform::Shading::gouraud, "rgb888", false, &torus},
  };
  for (const Variant& v : variants) {
    platform::Scene scene = test::standard_scene();
    scene.shading = v.shading;
    scene.pixel_format = v.format;
    scene.dither = v.dither;
    scene.model.translate = {0.3, -0.2, -2.2};  // larger on screen: triangles cross band boundaries
    scene.model.rotate_degrees = {20, 30, 0};
    scene.material.specular = {0.5, 0.5, 0.5};
    scene.band_height = 0;
    platform::SceneRenderer full(scene, v.mesh->view(), "full");
    platform::FrameImage expected;
    REQUIRE(full.render(3, expected) == Status::ok);
    REQUIRE(full.stats().pixels_written > 10000);
    for (int band : {1, 2, 7, 16, 100, 239}) {
      scene.band_height = band;
      platform::SceneRenderer banded(scene, v.mesh->view(), "banded");
      platform::FrameImage got;
      REQUIRE(banded.render(3, got) == Status::ok);
      INFO("format " << v.format << " shading " << int(v.shading) << " band height " << band);
      REQUIRE(got.pixels == expected.pixels);
      REQUIRE(got.depth == expected.depth);
      REQUIRE(banded.stats().bands == uint32_t((240 + band - 1) / band));
      REQUIRE(banded.stats().pixels_written == full.stats().pixels_written);
    }
  }
}
