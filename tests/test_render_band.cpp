// SPDX-License-Identifier: MIT
// Band rendering is bit-identical to full-frame rendering, for every shading mode, several formats and band heights.
#include <catch2/catch.hpp>

#include "scene_fixture.h"
#include "scene_renderer.h"

using namespace fixel;

TEST_CASE("every band height gives the full frame's pixels and depth bit for bit") {
  const test::BandMeshes meshes;
  for (const test::BandVariant& v : test::band_variants) {
    platform::Scene scene = test::close_scene(v);
    scene.band_height = 0;
    const platform::BakedMeshFile* mesh = &meshes.of(v);
    platform::SceneRenderer full(scene, mesh->view(), "full");
    platform::FrameImage expected;
    REQUIRE(full.render(3, expected) == Status::ok);
    REQUIRE(full.stats().pixels_written > 10000);
    for (int band : {1, 2, 7, 16, 100, 239}) {
      scene.band_height = band;
      platform::SceneRenderer banded(scene, mesh->view(), "banded");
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
