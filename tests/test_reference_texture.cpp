// SPDX-License-Identifier: MIT
// Tests of the reference renderer's texturing against docs/pipeline.md's "Texturing" rules, on textures written by
// hand from texture.h's layout: which texel a pixel shows, bilinear weights, wrap modes, the mipmap level, 565
// widening, and how each shading mode takes the texel.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "fixel/raster.h"
#include "reference.h"
#include "texture_fixture.h"
#include "tool_error.h"

using namespace fixel::host;
using fixel::test::make_texture;
using fixel::test::TestTexture;
using fixel::TexelFormat;
using fixel::TextureFilter;
using fixel::TextureWrap;
using fixel::platform::Light;
using fixel::platform::Scene;
using fixel::platform::Shading;

namespace {

using Levels = std::array<int, 3>;
using Vec3 = std::array<double, 3>;

// One level of `count` texels of one colour.
std::vector<uint32_t> uniform(size_t count, uint32_t texel) { return std::vector<uint32_t>(count, texel); }

Levels levels_of(uint32_t rgb) { return {int(rgb >> 16), int((rgb >> 8) & 255), int(rgb & 255)}; }

constexpr int side = 16;

// Camera at the origin looking down −z with a 90° field of view on a square rgb888 frame, lit by ambient 1 alone,
// so that a flat-shaded pixel is its texel (times its vertex colour). The object names a texture file, as a textured
// object must.
Scene textured_scene(int width = side, int height = side) {
  Scene scene;
  scene.width = width;
  scene.height = height;
  scene.camera.fovy_degrees = 90;
  scene.camera.near = 0.5;
  scene.camera.far = 100;
  scene.pixel_format = "rgb888";
  scene.objects[0].shading = Shading::flat;
  scene.objects[0].texture.file = "test.fxt";
  Light light;
  light.ambient = {1, 1, 1};
  light.diffuse = {0, 0, 0};
  scene.lights = {light};
  return scene;
}

// The square x, y in [−1, 1] at z = −1, which fills the frame exactly, its (s, t) spanning [s0, s1] × [t0, t1] from
// the frame's top left: pixel centre (px + 0.5, py + 0.5) is at s = s0 + (s1 − s0)(px + 0.5)/side, likewise t.
HostMesh facing_quad(double s0, double s1, double t0, double t1) {
  HostMesh mesh;
  mesh.positions = {{-1, 1, -1}, {-1, -1, -1}, {1, -1, -1}, {1, 1, -1}};
  mesh.normals.assign(4, {0, 0, 1});
  mesh.uvs = {{s0, t0}, {s0, t1}, {s1, t1}, {s1, t0}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  return mesh;
}

Levels pixel(const ReferenceFrame& frame, int x, int y) { return frame.levels[size_t(y) * size_t(frame.width) + size_t(x)]; }

// A 4×4 texture whose texel (i, j) is (40i + 10, 40j + 10, 77), and a uniform second level that a quad facing the
// camera at 4 pixels a texel must never show.
TestTexture grid_texture() {
  std::vector<uint32_t> level0;
  for (uint32_t j = 0; j < 4; ++j)
    for (uint32_t i = 0; i < 4; ++i) level0.push_back((40 * i + 10) << 16 | (40 * j + 10) << 8 | 77);
  return make_texture(2, 2, TexelFormat::rgb888, {level0, uniform(4, 0xFFFFFF)});
}

}  // namespace

TEST_CASE("nearest sampling shows each texel where the texture maps it, t down from the top") {
  const TestTexture texture = grid_texture();
  Scene scene = textured_scene();
  scene.objects[0].texture.filter = TextureFilter::nearest;
  const ReferenceFrame frame = render_reference(scene, facing_quad(0, 1, 0, 1), 0, &texture.view);
  // s = (px + 0.5) / 16: texel i = floor(4 s) = px / 4, and likewise j from the row.
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      INFO("pixel " << x << ", " << y);
      CHECK(pixel(frame, x, y) == Levels{40 * (x / 4) + 10, 40 * (y / 4) + 10, 77});
    }
}

TEST_CASE("bilinear sampling weighs the two texel centres around the point by its distance from them") {
  // Two columns, 200 and 100 in red, each the same down the rows; s = px/16, so that pixel 4 sits on the first
  // texel's centre (s = 1/4), pixel 12 on the second's and pixel 8 half-way between them.
  const TestTexture texture = make_texture(1, 1, TexelFormat::rgb888, {{0xC80000, 0x640000, 0xC80000, 0x640000}});
  Scene scene = textured_scene();
  const HostMesh quad = facing_quad(-1.0 / 32, 1 - 1.0 / 32, -1.0 / 32, 1 - 1.0 / 32);
  const ReferenceFrame repeat = render_reference(scene, quad, 0, &texture.view);
  CHECK(pixel(repeat, 4, 5)[0] == 200);
  CHECK(pixel(repeat, 12, 5)[0] == 100);
  CHECK(pixel(repeat, 8, 5)[0] == 150);  // the mean
  CHECK(pixel(repeat, 6, 5)[0] == 175);  // a quarter of the way: 0.75 · 200 + 0.25 · 100
  // At s = 0 the point is half-way between the first texel's centre and the last one's, to its left: repeat blends
  // them; clamp holds the point to the first centre.
  CHECK(pixel(repeat, 0, 5)[0] == 150);
  scene.objects[0].texture.wrap = TextureWrap::clamp;
  const ReferenceFrame clamp = render_reference(scene, quad, 0, &texture.view);
  CHECK(pixel(clamp, 0, 5)[0] == 200);
  CHECK(pixel(clamp, 8, 5)[0] == 150);
}

TEST_CASE("repeat takes s modulo 1 and clamp holds it to the edge texels") {
  // Two columns, black and white; s runs 0..2 across the frame, 16 pixels a whole image.
  const TestTexture texture = make_texture(1, 0, TexelFormat::rgb888, {{0x000000, 0xFFFFFF}});
  Scene scene = textured_scene();
  scene.objects[0].texture.filter = TextureFilter::nearest;
  const HostMesh quad = facing_quad(0, 2, 0, 1);
  const ReferenceFrame repeat = render_reference(scene, quad, 0, &texture.view);
  scene.objects[0].texture.wrap = TextureWrap::clamp;
  const ReferenceFrame clamp = render_reference(scene, quad, 0, &texture.view);
  for (int x = 0; x < side; ++x) {
    INFO("pixel column " << x);
    const double s = 2 * (x + 0.5) / side;
    const bool white_repeat = int(std::floor(2 * s)) % 2 == 1;
    const bool white_clamp = s >= 0.5;  // texel floor(2 s) clamped to 0..1
    CHECK(pixel(repeat, x, 3)[0] == (white_repeat ? 255 : 0));
    CHECK(pixel(clamp, x, 3)[0] == (white_clamp ? 255 : 0));
  }
  CHECK(pixel(repeat, 9, 3) != pixel(clamp, 9, 3));  // s = 1.1875: they differ, as s in [1, 1.5) must
}

TEST_CASE("a 565 texel's channels are their numbers over 31, 63 and 31") {
  // r5 = 16, g6 = 48, b5 = 5: round(255·16/31) = 132, round(255·48/63) = 194 (bit replication would give 195),
  // round(255·5/31) = 41.
  const uint32_t word = 16u << 11 | 48u << 5 | 5u;
  const TestTexture texture = make_texture(0, 0, TexelFormat::rgb565, {{word}});
  const ReferenceFrame frame = render_reference(textured_scene(), facing_quad(0, 1, 0, 1), 0, &texture.view);
  CHECK(pixel(frame, 3, 7) == Levels{132, 194, 41});
  CHECK(pixel(frame, 15, 0) == Levels{132, 194, 41});
}

namespace {

// A plane receding from z = z0 to z = −60, 40 wide, with (s, t) = (its across coordinate, z): one image a world unit.
// The ground y = −1 recedes up the frame to the horizon at its middle row; the wall x = −1 (the ground turned a
// quarter about the view axis) recedes to the right, to the middle column, so that it is minified across the
// screen rather than down it.
HostMesh receding(bool wall, double z0 = -1) {
  HostMesh mesh;
  for (const auto& [a, z] : {std::pair{-20.0, z0}, {20.0, z0}, {20.0, -60.0}, {-20.0, -60.0}}) {
    mesh.positions.push_back(wall ? Vec3{-1, a, z} : Vec3{a, -1, z});
    mesh.normals.push_back(wall ? Vec3{1, 0, 0} : Vec3{0, 1, 0});
    mesh.uvs.push_back({a, z});
  }
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  return mesh;
}

constexpr int receding_side = 64;

// (s, t) where the ray through screen point (xs, ys) meets the plane: the eye-space ray at depth 1 is
// (dx, dy, −1) = ((2xs/W − 1)·tan 45°, (1 − 2ys/H)·tan 45°, −1), scaled to reach y = −1 (or x = −1).
std::array<double, 2> receding_st(bool wall, double xs, double ys) {
  const double dx = 2 * xs / receding_side - 1, dy = 1 - 2 * ys / receding_side;
  const double w = -1 / (wall ? dx : dy);
  return {w * (wall ? dy : dx), -w};
}

// docs/pipeline.md's λ from the derivatives of receding_st, taken here by central differences, for an 8×8 level 0.
double receding_lambda(bool wall, int x, int y) {
  const double xs = x + 0.5, ys = y + 0.5;
  constexpr double h = 1e-4;
  auto rho = [](std::array<double, 2> a, std::array<double, 2> b) {  // the max-of-components bound (texture.h)
    return std::max(std::abs(b[0] - a[0]), std::abs(b[1] - a[1])) / (2 * h) * 8;
  };
  return std::log2(std::max(rho(receding_st(wall, xs - h, ys), receding_st(wall, xs + h, ys)),
                            rho(receding_st(wall, xs, ys - h), receding_st(wall, xs, ys + h))));
}

}  // namespace

TEST_CASE("(s, t) is interpolated perspective-correctly, and in clip space where the near plane cuts a triangle") {
  // A 2×2 checker on the ground, which starts behind the camera (z = 1) so that near clipping makes its corners.
  const TestTexture texture = make_texture(1, 1, TexelFormat::rgb888, {{0x000000, 0xFFFFFF, 0xFFFFFF, 0x000000}});
  Scene scene = textured_scene(receding_side, receding_side);
  scene.objects[0].culling = fixel::platform::Culling::none;
  scene.objects[0].texture.filter = TextureFilter::nearest;
  const ReferenceFrame frame = render_reference(scene, receding(false, 1), 0, &texture.view);
  int checked = 0;
  // The rows up to w = 4, where the snap of the corners moves (s, t) by far less than the margin below.
  for (int y = 40; y < receding_side; ++y) {
    for (int x = 0; x < receding_side; ++x) {
      const std::array<double, 2> st = receding_st(false, x + 0.5, y + 0.5);
      const double i = std::floor(2 * st[0]), j = std::floor(2 * st[1]);
      if (2 * st[0] - i < 0.02 || 2 * st[0] - i > 0.98 || 2 * st[1] - j < 0.02 || 2 * st[1] - j > 0.98) continue;
      INFO("pixel " << x << ", " << y << ": s " << st[0] << ", t " << st[1]);
      const bool white = (int(i) + int(j)) % 2 != 0;
      CHECK(pixel(frame, x, y) == levels_of(white ? 0xFFFFFF : 0));
      ++checked;
    }
  }
  CHECK(checked > 1000);
}

TEST_CASE("mipmapping picks the level of the texel steps per pixel: higher levels farther away") {
  // The test's λ is the exact one at the pixel; the reference's is its span segment's (raster.h), which the test
  // checks only where the levels of the pixels a segment away agree.
  // Each level one colour, so that a pixel's colour says which level it shows.
  const uint32_t colour[4] = {0xFF0000, 0x00FF00, 0x0000FF, 0xFFFFFF};
  const TestTexture texture = make_texture(
      3, 3, TexelFormat::rgb888, {uniform(64, colour[0]), uniform(16, colour[1]), uniform(4, colour[2]), {colour[3]}});
  Scene scene = textured_scene(receding_side, receding_side);
  scene.objects[0].culling = fixel::platform::Culling::none;
  scene.objects[0].texture.filter = TextureFilter::nearest;
  for (const bool wall : {false, true}) {
    INFO((wall ? "wall" : "ground"));
    scene.objects[0].texture.mipmaps = true;
    const ReferenceFrame frame = render_reference(scene, receding(wall), 0, &texture.view);
    int checked = 0;
    for (int y = 0; y < receding_side; ++y) {
      for (int x = 0; x < receding_side; ++x) {
        if (!frame.covered[size_t(y) * receding_side + size_t(x)]) continue;
        const double lambda = receding_lambda(wall, x, y);
        // The reference snaps the plane's corners to 1/256 pixel, which moves λ a little: skip the rounding's ties.
        if (std::abs(lambda - std::floor(lambda) - 0.5) < 0.02) continue;
        const int level = int(std::clamp(std::floor(lambda + 0.5), 0.0, 3.0));
        // The level is a span segment's, from up to texture_segment_pixels away: only where those agree.
        auto level_at = [&](int at) { return int(std::clamp(std::floor(receding_lambda(wall, at, y) + 0.5), 0.0, 3.0)); };
        if (level_at(x - fixel::texture_segment_pixels) != level || level_at(x + fixel::texture_segment_pixels) != level)
          continue;
        INFO("pixel " << x << ", " << y << ": lambda " << lambda);
        CHECK(pixel(frame, x, y) == levels_of(colour[level]));
        ++checked;
      }
    }
    CHECK(checked > 600);  // of 4096: 704 on the wall, where levels change fastest across a row
    // Near: w ≈ 1.03, ρ ≈ 0.27. Far: w ≈ 12.8, ρ ≈ 41, past the last level.
    const std::array<int, 2> near = wall ? std::array{1, 32} : std::array{32, 62};
    const std::array<int, 2> far = wall ? std::array{29, 32} : std::array{32, 34};
    CHECK(pixel(frame, near[0], near[1]) == levels_of(colour[0]));
    CHECK(pixel(frame, far[0], far[1]) == levels_of(colour[3]));
    scene.objects[0].texture.mipmaps = false;
    const ReferenceFrame level0 = render_reference(scene, receding(wall), 0, &texture.view);
    CHECK(pixel(level0, far[0], far[1]) == levels_of(colour[0]));
  }
}

TEST_CASE("texels modulate the lit colour: Gouraud and flat multiply it, Phong takes them for the vertex colour") {
  // Columns white, black, grey 128 and white again.
  const TestTexture texture =
      make_texture(2, 0, TexelFormat::rgb888, {{0xFFFFFF, 0x000000, 0x808080, 0xFFFFFF}});
  Scene scene = textured_scene();
  scene.lights[0].ambient = {0.6, 0.6, 0.6};
  scene.objects[0].texture.filter = TextureFilter::nearest;
  HostMesh quad = facing_quad(0, 1, 0, 1);
  quad.colors.assign(4, {255, 200, 100, 255});
  for (const Shading shading : {Shading::flat, Shading::gouraud}) {
    INFO("shading " << int(shading));
    scene.objects[0].shading = shading;
    const ReferenceFrame frame = render_reference(scene, quad, 0, &texture.view);
    const Levels lit{int(std::round(0.6 * 255)), int(std::round(0.6 * 200)), int(std::round(0.6 * 100))};
    CHECK(pixel(frame, 1, 8) == lit);                   // white: the lit colour unchanged
    CHECK(pixel(frame, 5, 8) == Levels{0, 0, 0});       // black
    CHECK(pixel(frame, 9, 8) == Levels{int(std::round(0.6 * 255 * 128 / 255)), int(std::round(0.6 * 200 * 128 / 255)),
                                       int(std::round(0.6 * 100 * 128 / 255))});
    CHECK(pixel(frame, 13, 8) == lit);
  }

  // A textured Phong object ignores its vertex colours: under a white texel it is lit as an object without colours.
  scene.objects[0].shading = Shading::phong;
  const ReferenceFrame phong = render_reference(scene, quad, 0, &texture.view);
  HostMesh plain = quad;
  plain.colors.clear();
  plain.uvs.clear();
  Scene untextured = scene;
  untextured.objects[0].texture = {};
  const ReferenceFrame expected = render_reference(untextured, plain, 0);
  CHECK(pixel(phong, 1, 8) == pixel(expected, 1, 8));
  CHECK(pixel(phong, 1, 8) == Levels{153, 153, 153});
  CHECK(pixel(phong, 5, 8) == Levels{0, 0, 0});
}

TEST_CASE("a textured object needs texture coordinates, and its texture given") {
  const TestTexture texture = grid_texture();
  const Scene scene = textured_scene();
  HostMesh no_uvs = facing_quad(0, 1, 0, 1);
  no_uvs.uvs.clear();
  CHECK_THROWS_WITH(render_reference(scene, no_uvs, 0, &texture.view),
                    Catch::Matchers::Contains("has no texture coordinates"));
  CHECK_THROWS_WITH(render_reference(scene, facing_quad(0, 1, 0, 1), 0), Catch::Matchers::Contains("not given"));
  Scene untextured = scene;
  untextured.objects[0].texture = {};
  CHECK_THROWS_AS(render_reference(untextured, facing_quad(0, 1, 0, 1), 0, &texture.view), ToolError);
  const HostMesh quad = facing_quad(0, 1, 0, 1);
  CHECK_THROWS_WITH(render_reference(scene, {&quad}, 0, {&texture.view, nullptr}),
                    Catch::Matchers::Contains("2 textures for 1 objects"));
}
