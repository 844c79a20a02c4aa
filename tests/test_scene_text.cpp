// SPDX-License-Identifier: MIT
// Text over the frame: scene files' [[text]], drawn through the Renderer's overlay into every band (the same bits as
// a full frame), by the float reference alike, and fixel-run's --hud line.
#include <catch2/catch.hpp>

#include <fixel/font.h>

#include <cstring>
#include <string>
#include <vector>

#include "reference.h"
#include "run_loop.h"
#include "scene_file.h"
#include "scene_fixture.h"
#include "scene_renderer.h"
#include "scene_setup.h"

using namespace fixel;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

platform::Scene text_scene() {
  platform::Scene scene = test::standard_scene();
  scene.pixel_format = "xrgb8888";
  platform::SceneText fps;
  fps.text = "FPS 12.5 ms 80";
  fps.position = {4, 3};
  fps.color = {1, 1, 0.25};
  platform::SceneText label;
  label.text = "Fixel ~ {label}";
  label.position = {-5, 150};  // over the sphere, and off the left edge
  label.color = {0.2, 0.9, 1};
  label.scale = 3;
  scene.texts = {fps, label};
  return scene;
}

platform::FrameImage render(const platform::Scene& scene, const MeshView& mesh, int threads = 1) {
  platform::SceneRenderer renderer(scene, mesh, "text", false, threads);
  platform::FrameImage image;
  REQUIRE(renderer.render(0, image) == Status::ok);
  return image;
}

// Whether frame pixel (x, y) is a set pixel of one of the scene's texts.
bool in_glyph(const platform::Scene& scene, int x, int y) {
  for (const platform::SceneText& t : scene.texts) {
    const int gx = x - t.position[0], gy = y - t.position[1];
    if (gx < 0 || gy < 0 || gy >= glyph_height * t.scale) continue;
    const size_t k = size_t(gx / (glyph_width * t.scale));
    if (k >= t.text.size()) continue;
    const int column = gx / t.scale % glyph_width;
    if ((glyph(t.text[k])[gy / t.scale] >> (7 - column)) & 1) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("text entries are read from scene files, and each bad one is named") {
  const std::string mesh = "mesh = \"m.fxm\"\n";
  const platform::Scene s = platform::parse_scene(mesh + R"(
[[text]]
text = "speed 42"
position = [10, -3]
color = [1, 0.5, 0]
scale = 2
[[text]]
text = "b"
)", "t.toml", "");
  REQUIRE(s.texts.size() == 2);
  CHECK(s.texts[0].text == "speed 42");
  CHECK(s.texts[0].position == std::array<int, 2>{10, -3});
  CHECK(s.texts[0].color == platform::Rgb{1, 0.5, 0});
  CHECK(s.texts[0].scale == 2);
  CHECK(s.texts[1].scale == 1);  // defaults: white, at the top left, scale 1
  CHECK(s.texts[1].position == std::array<int, 2>{0, 0});
  CHECK(s.texts[1].color == platform::Rgb{1, 1, 1});
  struct Case {
    std::string text;
    const char* key;
  };
  const Case cases[] = {
      {"[[text]]\nposition = [0, 0]", "text[0].text is missing"},
      {"[[text]]\ntext = 5", "text[0].text"},
      {"[[text]]\ntext = \"a\"\nposition = [1, 2, 3]", "text[0].position"},
      {"[[text]]\ntext = \"a\"\nposition = [1.5, 2]", "text[0].position"},
      {"[[text]]\ntext = \"a\"\nposition = [1, 2000000]", "text[0].position"},
      {"[[text]]\ntext = \"a\"\nscale = 0", "text[0].scale"},
      {"[[text]]\ntext = \"a\"\nscale = 17", "text[0].scale"},
      {"[[text]]\ntext = \"a\"\ncolor = [0, 2, 0]", "text[0].color"},
      {"[[text]]\ntext = \"a\"\ncolour = [0, 0, 0]", "text[0].colour"},
      {"[[text]]\ntext = \"" + std::string(platform::scene_max_text_length + 1, 'x') + "\"", "text[0].text"},
      {"text = \"a\"", "text"},
  };
  for (const Case& c : cases) {
    INFO(c.text);
    std::string message = "(no error)";
    try {
      platform::parse_scene(mesh + c.text, "t.toml", "");
    } catch (const platform::SceneError& e) {
      message = e.what();
    }
    CHECK_THAT(message, StartsWith("t.toml: ") && Contains(c.key));
  }
  std::string most = mesh;
  for (size_t i = 0; i < platform::scene_max_texts; ++i) most += "[[text]]\ntext = \"a\"\n";
  CHECK(platform::parse_scene(most, "t.toml", "").texts.size() == platform::scene_max_texts);
  try {
    platform::parse_scene(most + "[[text]]\ntext = \"a\"\n", "t.toml", "");
    FAIL("more than scene_max_texts texts were accepted");
  } catch (const platform::SceneError& e) {
    CHECK_THAT(e.what(), Contains(std::to_string(platform::scene_max_texts + 1) + " texts given, at most " +
                                  std::to_string(platform::scene_max_texts)));
  }
}

TEST_CASE("texts are drawn over the frame, the same in every band height, streamed and with threads") {
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(3, 1.0));
  platform::Scene scene = text_scene();
  const platform::FrameImage full = render(scene, sphere.view());
  platform::Scene plain = scene;
  plain.texts.clear();
  const platform::FrameImage without = render(plain, sphere.view());
  // Where a glyph pixel is, the text's colour; elsewhere the 3D frame; the depth is the 3D frame's everywhere.
  CHECK(full.depth == without.depth);
  size_t glyph_pixels = 0;
  for (int y = 0; y < full.height; ++y)
    for (int x = 0; x < full.width; ++x) {
      const size_t at = (size_t(y) * size_t(full.width) + size_t(x)) * 4;
      if (!in_glyph(scene, x, y)) {
        REQUIRE(std::memcmp(&full.pixels[at], &without.pixels[at], 4) == 0);
        continue;
      }
      ++glyph_pixels;
      uint32_t word;
      std::memcpy(&word, &full.pixels[at], 4);
      const bool fps_row = y < 3 + glyph_height;  // the first text's rows; the second starts at 150
      REQUIRE(word == (fps_row ? 0xFFFFFF40u : 0xFF33E6FFu));  // xrgb8888 of round(colour · 255)
    }
  CHECK(glyph_pixels > 500);
  for (const int band : {1, 5, 16}) {
    for (const int scratch : {0, 16384}) {
      for (const int threads : {1, 2}) {
        INFO("band height " << band << ", scratch " << scratch << ", threads " << threads);
        scene.band_height = band;
        scene.scratch = scratch;
        const platform::FrameImage banded = render(scene, sphere.view(), threads);
        CHECK(banded.pixels == full.pixels);
        CHECK(banded.depth == full.depth);
      }
    }
  }
}

TEST_CASE("the reference draws the texts with the same pixels and levels") {
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(3, 1.0));
  platform::Scene scene = text_scene();
  scene.pixel_format = "rgb565";
  scene.texts[0].color = {0.5, 0.5, 0.5};  // 15.5 and 31.5 levels: the tie rounds up in both
  const host::HostMesh exact = host::dequantize(sphere.view());
  const host::ReferenceFrame with = host::render_reference(scene, exact, 0);
  platform::Scene plain = scene;
  plain.texts.clear();
  const host::ReferenceFrame without = host::render_reference(plain, exact, 0);
  size_t glyph_pixels = 0;
  for (int y = 0; y < scene.height; ++y)
    for (int x = 0; x < scene.width; ++x) {
      const size_t i = size_t(y) * size_t(scene.width) + size_t(x);
      INFO(x << ", " << y);
      REQUIRE(with.depth_code[i] == without.depth_code[i]);
      if (!in_glyph(scene, x, y)) {
        REQUIRE(with.levels[i] == without.levels[i]);
        continue;
      }
      ++glyph_pixels;
      const bool fps_row = y < 3 + glyph_height;
      REQUIRE(with.levels[i] == (fps_row ? std::array<int, 3>{16, 32, 16} : std::array<int, 3>{6, 57, 31}));
    }
  CHECK(glyph_pixels > 500);
  // firmware_core's glyph pixels hold the same levels.
  const platform::FrameImage firmware = render(scene, sphere.view());
  for (int y = 0; y < scene.height; ++y)
    for (int x = 0; x < scene.width; ++x) {
      if (!in_glyph(scene, x, y)) continue;
      const size_t i = size_t(y) * size_t(scene.width) + size_t(x);
      uint16_t word;
      std::memcpy(&word, &firmware.pixels[2 * i], 2);
      const std::array<int, 3> levels{word >> 11, (word >> 5) & 63, word & 31};
      REQUIRE(levels == with.levels[i]);
    }
}

TEST_CASE("the HUD line: fps and frame time, drawn white on black at the top left") {
  CHECK(platform::hud_line(0, 0, 0) == "-- fps");
  CHECK(platform::hud_line(47, 2.0, 0.5) == "23.5 fps 10.6 ms");
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(2, 1.0));
  platform::Scene scene = test::standard_scene();
  scene.pixel_format = "xrgb8888";
  platform::SceneRenderer renderer(scene, sphere.view(), "hud");
  platform::FrameImage before, after;
  REQUIRE(renderer.render(0, before) == Status::ok);
  const std::string line = "23.5 fps 10.6 ms";
  renderer.set_hud(line);
  REQUIRE(renderer.render(0, after) == Status::ok);
  const int box_width = int(line.size()) * glyph_width + 4, box_height = glyph_height + 4;
  platform::Scene hud = scene;  // where in_glyph() finds the line's set pixels
  hud.texts = {platform::SceneText{line, {2, 2}, {1, 1, 1}, 1}};
  for (int y = 0; y < after.height; ++y)
    for (int x = 0; x < after.width; ++x) {
      const size_t at = (size_t(y) * size_t(after.width) + size_t(x)) * 4;
      uint32_t word;
      std::memcpy(&word, &after.pixels[at], 4);
      INFO(x << ", " << y);
      if (x >= box_width || y >= box_height)
        REQUIRE(std::memcmp(&after.pixels[at], &before.pixels[at], 4) == 0);
      else
        REQUIRE(word == (in_glyph(hud, x, y) ? 0xFFFFFFFFu : 0xFF000000u));
    }
  renderer.set_hud("");
  platform::FrameImage cleared;
  REQUIRE(renderer.render(0, cleared) == Status::ok);
  CHECK(cleared.pixels == before.pixels);
}
