// SPDX-License-Identifier: MIT
// Extreme geometry: a camera inside a mesh, meshes through the near plane, triangles of 10^6 pixels, coordinates at
// the formats' limits, near = far·10^-4, and targets of 0 and 1 pixel width or height. Every case renders through the
// real Renderer (the sanitizer build runs this file too, so undefined behaviour fails it) and, where the
// double-precision reference is defined, is compared with it as the precision suite compares: compare_images in
// 8-bit levels, held to the limits derive_limits sets from a measurement recorded beside each case.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <vector>

#include "compare.h"
#include "frame_image.h"
#include "precision.h"
#include "reference.h"
#include "scene_fixture.h"
#include "scene_renderer.h"

using namespace fixel;

namespace {

using Vec3d = platform::Vec3d;

// An rgb888 scene seen from the origin down −Z, lit by one directional light with some ambient and specular, so
// that no covered pixel takes the black background's colour.
platform::Scene scene_of(int width, int height) {
  platform::Scene s = test::standard_scene();
  s.width = width;
  s.height = height;
  s.pixel_format = "rgb888";
  s.objects[0].model.translate = {0, 0, 0};
  s.objects[0].material.specular = {0.6, 0.6, 0.6};
  s.objects[0].material.shininess = 24;
  s.lights[0].vector = {-1, 0.6, 0.8};
  s.lights[0].ambient = {0.2, 0.2, 0.2};
  s.lights[0].specular = {0.5, 0.5, 0.5};
  return s;
}

// A mesh of separate triangles, a normal per vertex.
host::HostMesh triangles_of(const std::vector<Vec3d>& positions, const std::vector<Vec3d>& normals) {
  host::HostMesh m;
  m.positions = positions;
  m.normals = normals;
  for (uint32_t i = 0; i + 2 < uint32_t(positions.size()); i += 3) m.triangles.push_back({i, i + 1, i + 2});
  return m;
}

struct Rendered {
  platform::FrameImage frame;
  FrameStats stats;
  host::ReferenceFrame reference;
  host::CompareResult compare;
  long firmware_covered = 0, reference_covered = 0;
};

// firmware_core's frame (through the SceneRenderer every tool draws with) and the reference's, from the same baked
// mesh, compared as evaluate_precision_scene does: colours widened to RGB8, coverage told by the background as
// firmware_core quantizes it, depth codes compared for order.
Rendered render_both(const platform::Scene& scene, const platform::BakedMeshFile& mesh) {
  Rendered r;
  platform::SceneRenderer renderer(scene, mesh.view(), "extreme");
  REQUIRE(renderer.render(0, r.frame) == Status::ok);
  r.stats = renderer.stats();
  r.reference = host::render_reference(scene, host::dequantize(mesh.view()), 0);
  const host::Image firmware = host::to_image(r.frame);
  const host::Image reference{r.reference.width, r.reference.height, r.reference.rgb};
  const std::array<uint8_t, 3> background = host::firmware_background(renderer.setup(), "extreme");
  // Coverage told by colour is sound when no covered pixel has the background's colour. Uncovered pixels always
  // have it, so equal counts (by colour; by depth or the reference's own record) mean equal sets.
  long firmware_by_colour = 0, reference_by_colour = 0;
  for (size_t i = 0; i < r.frame.depth.size(); ++i) {
    r.firmware_covered += r.frame.depth[i] != depth_clear;
    r.reference_covered += r.reference.covered[i];
    firmware_by_colour += std::memcmp(&firmware.rgb[3 * i], background.data(), 3) != 0;
    reference_by_colour += std::memcmp(&reference.rgb[3 * i], background.data(), 3) != 0;
  }
  REQUIRE(firmware_by_colour == r.firmware_covered);
  REQUIRE(reference_by_colour == r.reference_covered);
  const host::DepthImage reference_depth{r.reference.width, r.reference.height, r.reference.depth_code};
  const host::DepthImage firmware_depth{r.frame.width, r.frame.height, r.frame.depth};
  r.compare = host::compare_images(reference, firmware, background, &reference_depth, &firmware_depth, nullptr);
  return r;
}

// A comparison as it was measured when its case was written (PSNR 999: identical colours); the colour figures are
// those over the pixels covered in both images, as the precision suite's thresholds hold them.
struct Measured {
  double psnr;
  int max_error;
  double share_over_1, share_over_4;
  long coverage_mismatch, depth_disagreements;
};

// The comparison meets the limits derive_limits sets from `m`, the precision suite's slack: PSNR − 0.3 dB (at most
// 90), max error + 1, each share × 1.1 + 2 pixels' worth, coverage mismatch and depth disagreements + 2.
void require_within(const host::CompareResult& c, const Measured& m) {
  host::CompareResult recorded = c;  // the sizes and the covered pixels of this run: the "2 pixels' worth"
  recorded.in_both.psnr = m.psnr;
  recorded.in_both.max_error = m.max_error;
  recorded.in_both.share_over_1 = m.share_over_1;
  recorded.in_both.share_over_4 = m.share_over_4;
  recorded.coverage_mismatch = m.coverage_mismatch;
  recorded.depth_disagreements = m.depth_disagreements;
  const host::PrecisionLimits l = host::derive_limits(recorded);
  const host::ColourStats& b = c.in_both;
  INFO("measured: PSNR " << b.psnr << " dB, max error " << b.max_error << ", > 1 level " << b.share_over_1
                         << ", > 4 levels " << b.share_over_4 << ", coverage mismatch " << c.coverage_mismatch
                         << ", depth disagreements " << c.depth_disagreements << ", covered " << b.pixels);
  CHECK(b.psnr >= l.min_psnr_in_both);
  CHECK(b.max_error <= l.max_error_in_both);
  CHECK(b.share_over_1 <= l.max_share_over_1_in_both);
  CHECK(b.share_over_4 <= l.max_share_over_4_in_both);
  CHECK(c.coverage_mismatch <= l.max_coverage_mismatch);
  CHECK(c.depth_disagreements <= l.max_depth_disagreements);
}

// The screen positions firmware_core gives the mesh's vertices, by the steps Renderer::draw takes (make_view, the
// model-view, mesh_transform, to_clip, to_screen); for vertices inside the guard band, which are not clipped.
std::vector<ScreenPos> firmware_screen(const platform::Scene& scene, const MeshView& mesh) {
  const platform::SceneSetup setup = platform::make_scene_setup(scene, "screen");
  const Camera& c = setup.frame.camera;
  const Projection p = make_projection(c.fovy, scene.width, scene.height, c.near, c.far);
  const MeshTransform t =
      mesh_transform(model_view(make_view(c.eye, c.target, c.up), platform::model_matrix(scene.objects[0], 0)),
                     *mesh.header);
  std::vector<ScreenPos> out;
  for (uint32_t i = 0; i < mesh.vertex_count(); ++i)
    out.push_back(to_screen(p, transform_quantized(t, mesh.positions + 3 * size_t{i})));
  return out;
}

// firmware_core's coverage is exactly the edge rule of docs/pipeline.md (the reference's reference_covered_pixels)
// applied to the screen triangles firmware_core snapped its vertices to: the rasterizer's fill rule, pixel for pixel.
void require_exact_edge_rule(const Rendered& r, const platform::Scene& scene, const MeshView& mesh) {
  const std::vector<ScreenPos> screen = firmware_screen(scene, mesh);
  std::vector<uint8_t> expected(size_t(scene.width) * size_t(scene.height), 0);
  for (uint32_t t = 0; t < mesh.triangle_count(); ++t) {
    std::array<std::array<double, 2>, 3> triangle{};
    for (uint32_t k = 0; k < 3; ++k) {
      const ScreenPos& s = screen[mesh.index(3 * t + k)];
      triangle[k] = {s.x / 256.0, s.y / 256.0};  // exact: 1/256 pixel is a binary fraction
    }
    for (const host::CoveredPixel& p : host::reference_covered_pixels(triangle, scene.width, scene.height))
      expected[size_t(p.y) * size_t(scene.width) + size_t(p.x)] = 1;
  }
  long mismatches = 0;
  size_t first = 0;
  for (size_t i = 0; i < expected.size(); ++i)
    if (expected[i] != (r.frame.depth[i] != depth_clear) && mismatches++ == 0) first = i;
  INFO("first mismatch at pixel " << first % size_t(scene.width) << "," << first / size_t(scene.width));
  REQUIRE(mismatches == 0);
}

// A triangle of some 10^10 pixel² on a 1280×1024 target (10^9 on 320×256): corners far beyond the guard band on both
// sides and one behind the camera, so it is clipped at the near plane and at the guard band.
host::HostMesh guard_band_triangle() {
  return triangles_of({{-3000, -20, -30}, {2500, -35, -60}, {40, 4000, 5}}, {{0.1, 0.3, 1}, {-0.2, 0.4, 1}, {0, 0.1, 1}});
}

platform::Scene guard_band_scene(platform::Shading shading, int width = 1280, int height = 1024) {
  platform::Scene scene = scene_of(width, height);
  scene.camera.near = 0.5;
  scene.camera.far = 1000;
  scene.objects[0].culling = platform::Culling::none;
  scene.objects[0].shading = shading;
  return scene;
}

// A strip 6000 units wide and 6 high, 2 units ahead and turned a little, its normals fanning out: on a target one
// pixel wide or high it reaches far beyond the guard band along the pixels.
host::HostMesh wide_strip() {
  std::vector<Vec3d> positions, normals;
  for (const auto& [x, y] : {std::pair{-3000.0, -3.0}, {3000.0, -3.0}, {3000.0, 3.0}, {-3000.0, -3.0}, {3000.0, 3.0},
                             {-3000.0, 3.0}}) {
    positions.push_back({x, y, -2 - 0.0004 * x});
    normals.push_back({x / 6000, y / 10, 1});
  }
  return triangles_of(positions, normals);
}

// A scene of width × height drawn one row a band.
platform::Scene thin_scene(int width, int height, platform::Shading shading) {
  platform::Scene scene = scene_of(width, height);
  scene.band_height = 1;
  scene.camera.near = 0.1;
  scene.camera.far = 100;
  scene.objects[0].shading = shading;
  return scene;
}

// A square wall of side `side` centred on (c, c), facing a camera at (c, c, 0): w is `depth` at the corner
// (c − side/2, c − side/2) and grows linearly to depth + tilt at the opposite corner; normals fanning out.
host::HostMesh wall(double c, double side, double depth, double tilt) {
  const double lo = c - side / 2, hi = c + side / 2;
  std::vector<Vec3d> positions, normals;
  for (const auto& [x, y] : {std::pair{lo, lo}, {hi, lo}, {hi, hi}, {lo, lo}, {hi, hi}, {lo, hi}}) {
    positions.push_back({x, y, -depth - tilt * ((x - lo) + (y - lo)) / (2 * side)});
    normals.push_back({(x - c) / side, (c - y) / side, 1});
  }
  return triangles_of(positions, normals);
}

platform::Scene wall_scene(double c, double fovy_degrees) {
  platform::Scene scene = scene_of(256, 256);
  scene.camera.eye = {c, c, 0};
  scene.camera.target = {c, c, -1};
  scene.camera.fovy_degrees = fovy_degrees;
  scene.camera.near = 1;
  scene.camera.far = 32767;
  scene.objects[0].culling = platform::Culling::none;
  return scene;
}

// A unit sphere 4 units ahead of a camera at `eye` looking along `direction`.
platform::Scene far_camera_scene(const Vec3d& eye, const Vec3d& direction) {
  platform::Scene scene = scene_of(160, 120);
  scene.camera.eye = eye;
  scene.camera.target = {eye[0] + direction[0], eye[1] + direction[1], eye[2] + direction[2]};
  scene.objects[0].model.translate = {eye[0] + 4 * direction[0] + 0.3, eye[1] + 4 * direction[1] - 0.2,
                                      eye[2] + 4 * direction[2]};
  scene.objects[0].shading = platform::Shading::phong;
  return scene;
}

}  // namespace

TEST_CASE("a camera inside a closed mesh sees its inner faces fill the frame, or nothing when back faces are culled") {
  // A sphere of radius 2 around the eye, off its centre, looking sideways: every view ray meets an inner face, and
  // every face seen from inside winds clockwise (a back face).
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(3, 2.0));
  platform::Scene scene = scene_of(160, 120);
  scene.objects[0].model.translate = {0.5, -0.3, 0.4};
  scene.objects[0].model.rotate_degrees = {10, 20, 0};
  scene.camera.target = {0.4, 0.2, -1};
  scene.camera.near = 0.1;
  const std::pair<platform::Shading, Measured> modes[] = {
      {platform::Shading::flat, {999, 0, 0, 0, 0, 0}},         // measured: identical
      {platform::Shading::gouraud, {89.71, 1, 0, 0, 0, 0}},    // measured: 89.71 dB, max 1 (3 pixels off by 1)
      {platform::Shading::phong, {89.71, 1, 0, 0, 0, 0}},      // measured: 89.71 dB, max 1
  };
  for (const auto& [shading, measured] : modes) {
    scene.objects[0].shading = shading;
    for (const auto culling : {platform::Culling::none, platform::Culling::front, platform::Culling::back}) {
      scene.objects[0].culling = culling;
      INFO("shading " << int(shading) << " culling " << int(culling));
      const Rendered r = render_both(scene, sphere);
      if (culling == platform::Culling::back) {
        REQUIRE(r.reference_covered == 0);
        REQUIRE(r.firmware_covered == 0);
        REQUIRE(r.stats.rejected_backface > 0);
        continue;
      }
      REQUIRE(r.reference_covered == 160 * 120);
      REQUIRE(r.firmware_covered == 160 * 120);
      require_within(r.compare, measured);  // the same for culling none and front: the same frame
    }
  }
}

TEST_CASE("a mesh straddling the near plane renders its part beyond it, at every depth and scale") {
  // A sphere of radius near/2 (the cut, a circle up to that radius at w = near, is in view), its centre 0.6 radii
  // in front of the near plane, on it, or 0.6 radii beyond it; the inside shows through the cut (culling none).
  // At near 0.01 the radius is 0.005 and the eye-space Q15.16 step 0.3% of it, which the figures show; where the cut
  // rim shows the inside next to the outside, a pixel or two may show the other one (max error 71 to 76). Measured
  // with vertices projected from Q31.32 and the reference snapping them (docs/pipeline.md, "Screen"): 7 of the 9
  // cases closer than with Q15.16 eye space, near 1 at offsets 0 and 0.6 a rim pixel and a few 1-level colours further.
  struct Case {
    double near, offset;
    Measured measured;
  };
  const Case cases[] = {
      {0.01, -0.6, {67.52, 1, 0, 0, 27, 0}},
      {0.01, 0.0, {60.04, 1, 0, 0, 20, 0}},
      {0.01, 0.6, {43.34, 76, 0.00996285, 0.00185748, 14, 21}},
      {1.0, -0.6, {85.45, 1, 0, 0, 1, 0}},
      {1.0, 0.0, {76.95, 1, 0, 0, 0, 0}},
      {1.0, 0.6, {51.12, 71, 0.000506329, 0.000168776, 1, 2}},
      {30.0, -0.6, {999, 0, 0, 0, 0, 0}},
      {30.0, 0.0, {87.36, 1, 0, 0, 0, 0}},
      {30.0, 0.6, {77.01, 3, 0.000337553, 0, 0, 0}},
  };
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(3, 1.0));
  for (const Case& c : cases) {
    platform::Scene scene = scene_of(160, 120);
    scene.objects[0].shading = platform::Shading::phong;
    scene.objects[0].culling = platform::Culling::none;
    scene.camera.near = c.near;
    scene.camera.far = c.near * 100;
    const double radius = 0.5 * c.near;
    scene.objects[0].model.scale = {radius, radius, radius};
    scene.objects[0].model.translate = {0.3 * radius, -0.2 * radius, -(c.near + c.offset * radius)};
    INFO("near " << c.near << " offset " << c.offset);
    const Rendered r = render_both(scene, sphere);
    REQUIRE(r.stats.clipped > 0);
    REQUIRE(r.reference_covered > 5000);
    require_within(r.compare, c.measured);
  }
}

TEST_CASE("a triangle of 10^6 pixels covers exactly what the edge rule says, in every shading mode") {
  // 1280×1024, fovy 90°: screen x = (0.8·x/w + 1)·640, y = (1 − y/w)·512. The corners, in pixels, lie off the
  // screen inside the guard band (not clipped) and all three edges cross the screen: 1.32·10^6 pixel², of which
  // 1,030,897 pixel centres are on screen. The corners are at w = 1, 2 and 1.5.
  const double corners[3][3] = {{-310.3, -120.7, 1.0}, {1510.6, 90.2, 2.0}, {180.9, 1390.4, 1.5}};
  std::vector<Vec3d> positions;
  for (const auto& c : corners) positions.push_back({(c[0] / 640 - 1) * c[2] / 0.8, (1 - c[1] / 512) * c[2], -c[2]});
  const platform::BakedMeshFile mesh =
      test::baked(triangles_of(positions, {{-0.3, 0.2, 1}, {0.4, 0.1, 1}, {0.1, -0.5, 1}}));
  platform::Scene scene = scene_of(1280, 1024);
  scene.camera.fovy_degrees = 90;
  scene.camera.near = 0.5;
  scene.objects[0].culling = platform::Culling::none;
  platform::Light point;  // close to the surface: a highlight for Phong
  point.kind = platform::LightKind::point;
  point.vector = {0.2, 0.1, -0.9};
  point.diffuse = {0.6, 0.6, 0.6};
  point.specular = {0.8, 0.8, 0.8};
  scene.lights.push_back(point);
  // Against the whole reference render the only coverage differences are 2 pixels of the vertices' 1/256-pixel snap.
  const std::pair<platform::Shading, Measured> modes[] = {
      {platform::Shading::flat, {999, 0, 0, 0, 2, 0}},       // measured: identical colours
      {platform::Shading::gouraud, {85.58, 1, 0, 0, 2, 0}},  // measured: 85.58 dB, max 1
      {platform::Shading::phong, {81.31, 1, 0, 0, 2, 0}},    // measured: 81.31 dB, max 1
  };
  for (const auto& [shading, measured] : modes) {
    scene.objects[0].shading = shading;
    INFO("shading " << int(shading));
    const Rendered r = render_both(scene, mesh);
    REQUIRE(r.stats.clipped == 0);
    REQUIRE(r.firmware_covered > 1000000);
    require_exact_edge_rule(r, scene, mesh.view());
    require_within(r.compare, measured);
  }
}

TEST_CASE("a triangle of 10^10 pixel² reaching behind the camera is clipped and drawn where the reference draws it") {
  const platform::BakedMeshFile mesh = test::baked(guard_band_triangle());
  const std::pair<platform::Shading, Measured> modes[] = {
      {platform::Shading::flat, {999, 0, 0, 0, 0, 0}},      // measured: identical
      {platform::Shading::phong, {71.76, 1, 0, 0, 0, 0}},   // measured: 71.76 dB, max 1
  };
  for (const auto& [shading, measured] : modes) {
    INFO("shading " << int(shading));
    const Rendered r = render_both(guard_band_scene(shading), mesh);
    REQUIRE(r.stats.clipped == 1);
    REQUIRE(r.firmware_covered == 1280 * 1024);
    require_within(r.compare, measured);
  }
}

// Colours interpolated in screen space (Gouraud's, Phong's vertex colours) must stay so where the guard band cuts a
// triangle: the guard band is firmware_core's own, not a rule of docs/pipeline.md, and the reference interpolates them
// over the whole (near-clipped) triangle. clip.cpp interpolates every attribute linearly in clip space at the guard
// planes, right for the perspective-correct ones only. Targets one pixel wide or high clip almost every triangle there.
// The limits are the figures measured with the guard-band intersection taking the screen-space parameter
// t·w_b / w(t) for those attributes (a prototype of the fix); measured now, in the order below: 33.5 dB max 8,
// 23.1 dB max 23, 22.7 dB max 27, 21.1 dB max 32, 40.7 dB max 4, every pixel off by more than 1 level.
TEST_CASE("screen-space colours of triangles clipped at the guard band are the reference's") {
  host::HostMesh coloured = guard_band_triangle();
  coloured.colors = {{255, 60, 40, 255}, {40, 255, 60, 255}, {60, 40, 255, 255}};
  const platform::BakedMeshFile plain = test::baked(guard_band_triangle()), with_colours = test::baked(coloured);
  SECTION("Gouraud") {
    const Rendered r = render_both(guard_band_scene(platform::Shading::gouraud, 320, 256), plain);
    REQUIRE(r.stats.clipped == 1);
    require_within(r.compare, {68.44, 1, 0, 0, 0, 0});
  }
  SECTION("Gouraud with vertex colours") {
    require_within(render_both(guard_band_scene(platform::Shading::gouraud, 320, 256), with_colours).compare,
                   {63.76, 1, 0, 0, 0, 0});
  }
  SECTION("Phong with vertex colours") {
    require_within(render_both(guard_band_scene(platform::Shading::phong, 320, 256), with_colours).compare,
                   {63.46, 1, 0, 0, 0, 0});
  }
  SECTION("Gouraud on targets one pixel wide and one pixel high") {
    const platform::BakedMeshFile strip = test::baked(wide_strip());
    const Rendered narrow = render_both(thin_scene(1, 240, platform::Shading::gouraud), strip);
    REQUIRE(narrow.stats.clipped == 2);
    require_within(narrow.compare, {999, 0, 0, 0, 0, 0});
    const Rendered low = render_both(thin_scene(320, 1, platform::Shading::gouraud), strip);
    REQUIRE(low.stats.clipped == 2);
    require_within(low.compare, {66.19, 1, 0, 0, 0, 0});
  }
}

// bake_mesh takes coordinates below 32768 in magnitude and a bounding radius (around the bounding box's centre) below
// 32768 model units, the Q16.16 range of MeshHeader's fields; these meshes reach both, with eye-space and clip-space
// positions inside Q15.16.
TEST_CASE("meshes whose coordinates reach the baked format's limits render as the reference does") {
  SECTION("a wall reaching 32,767.9 in x and y, 21,500 to 22,000 units deep, filling a 90° view") {
    // Side 46,000: the bounding radius is 32,531. fovy 90° at aspect 1 makes clip x, y = eye x, y (within ±23,000).
    const double c = 32767.9 - 23000;
    const platform::BakedMeshFile mesh = test::baked(wall(c, 46000, 21500, 500));
    platform::Scene scene = wall_scene(c, 90);
    // s = near/w keeps 17 significant bits this far away: where the depth code steps (M = 11: every 5 to 11 units of
    // w) the codes of two neighbouring pixels may order the other way: 8 of 130,560 pairs.
    const std::pair<platform::Shading, Measured> modes[] = {
        {platform::Shading::flat, {999, 0, 0, 0, 0, 8}},         // measured: identical colours
        {platform::Shading::gouraud, {83.29, 1, 0, 0, 0, 8}},    // measured: 83.29 dB, max 1
        {platform::Shading::phong, {62.43, 1, 0, 0, 0, 8}},      // measured: 62.43 dB, max 1
    };
    for (const auto& [shading, measured] : modes) {
      scene.objects[0].shading = shading;
      INFO("shading " << int(shading));
      const Rendered r = render_both(scene, mesh);
      REQUIRE(r.stats.clipped == 0);
      REQUIRE(r.reference_covered == 256 * 256);
      require_within(r.compare, measured);
    }
  }
  SECTION("a floor from 32,700 units behind the camera to 32,700 ahead, beyond the far plane") {
    std::vector<Vec3d> positions;
    for (const auto& [x, z] : {std::pair{-2000.0, -32700.0}, {-2000.0, 32700.0}, {2000.0, 32700.0},
                               {-2000.0, -32700.0}, {2000.0, 32700.0}, {2000.0, -32700.0}})
      positions.push_back({x, -1, z});
    const platform::BakedMeshFile mesh = test::baked(triangles_of(positions, std::vector<Vec3d>(6, {0, 1, 0})));
    platform::Scene scene = scene_of(256, 256);
    scene.camera.target = {0.02, -0.01, -1};
    scene.camera.near = 0.05;
    scene.camera.far = 32767;
    for (const auto shading : {platform::Shading::flat, platform::Shading::phong}) {
      scene.objects[0].shading = shading;
      INFO("shading " << int(shading));
      const Rendered r = render_both(scene, mesh);
      REQUIRE(r.stats.clipped == 2);
      REQUIRE(r.reference_covered > 30000);
      require_within(r.compare, {999, 0, 0, 0, 0, 0});  // measured: identical, in both modes
    }
  }
  SECTION("a sphere of radius 32,767 around the camera") {
    const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(3, 32767));
    platform::Scene scene = scene_of(160, 120);
    scene.camera.target = {0.3, 0.4, -1};
    scene.camera.near = 1;
    scene.camera.far = 32767;
    scene.objects[0].culling = platform::Culling::front;
    scene.objects[0].shading = platform::Shading::phong;
    const Rendered r = render_both(scene, sphere);
    REQUIRE(r.reference_covered == 160 * 120);
    require_within(r.compare, {85.32, 1, 0, 0, 0, 0});  // measured: 85.32 dB, max 1
  }
}

// The wall of the test above with fovy 30° (p00 = p11 = 3.73), side 32,767.9 and 20,000 to 32,700 units deep: every
// eye-space coordinate is inside Q15.16, but the off-screen corners' clip x, y = 3.73 · eye x, y reach ±61,147,
// inside the guard band (|x| <= 17·w, so nothing clips them). When ClipPos held clip x, y in Q15.16 they saturated
// and the corners moved, the colours and depths across the visible wall with them: Gouraud 26.7 dB max 36, Phong
// 23.9 dB max 60. ClipPos holds eye units now (transform.h). The limits are the figures of the same scene at half its
// size, where no clip coordinate ever left Q15.16 (flat identical, Gouraud 87.84 dB, Phong 65.31 dB, max 1);
// measured now: the same.
TEST_CASE("off-screen vertices whose clip coordinates leave Q15.16 are placed where the reference places them") {
  const double c = 32767.9 / 2;
  const platform::BakedMeshFile mesh = test::baked(wall(c, 32767.9, 20000, 12700));
  platform::Scene scene = wall_scene(c, 30);
  const std::pair<platform::Shading, Measured> modes[] = {
      {platform::Shading::flat, {999, 0, 0, 0, 0, 0}},
      {platform::Shading::gouraud, {87.84, 1, 0, 0, 0, 0}},
      {platform::Shading::phong, {65.31, 1, 0, 0, 0, 0}},
  };
  for (const auto& [shading, measured] : modes) {
    scene.objects[0].shading = shading;
    INFO("shading " << int(shading));
    const Rendered r = render_both(scene, mesh);
    REQUIRE(r.reference_covered == 256 * 256);
    require_within(r.compare, measured);
  }
}

// normal_matrix's determinant, whose sign is all it uses, is m·(c >> 16) summed, m a Q15.16 entry and c a Q32 2×2
// cofactor: about s³·2^32 for a scale s, past int64 from s ≈ 1,300 on. The sanitizer build stops at transform.cpp's
// det line (signed integer overflow); elsewhere the wrapped sign may turn every normal inside out. Measured (its sign
// came out right here): 88.75 dB, max 1, one depth disagreement.
TEST_CASE("a unit mesh scaled by 32,000 and turned, around the camera, renders as the reference does without "
          "overflow") {
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(3, 1.0));
  platform::Scene scene = scene_of(160, 120);
  scene.objects[0].model.scale = {32000, 32000, 32000};
  scene.objects[0].model.rotate_degrees = {10, 20, 30};
  scene.camera.near = 1;
  scene.camera.far = 32767;
  scene.objects[0].culling = platform::Culling::none;
  scene.objects[0].shading = platform::Shading::phong;
  const Rendered r = render_both(scene, sphere);
  REQUIRE(r.reference_covered == 160 * 120);
  require_within(r.compare, {88.75, 1, 0, 0, 0, 1});
}

TEST_CASE("a sphere of radius 32,767 scaled by 2^-15 renders as the reference does") {
  // Not turned: at this scale a rotation's matrix entries would keep two significant bits of Q15.16.
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(3, 32767));
  platform::Scene scene = scene_of(160, 120);
  scene.objects[0].model.scale = {std::ldexp(1.0, -15), std::ldexp(1.0, -15), std::ldexp(1.0, -15)};
  scene.objects[0].model.translate = {0.1, -0.2, -3};
  scene.objects[0].shading = platform::Shading::phong;
  const Rendered r = render_both(scene, sphere);
  REQUIRE(r.reference_covered > 2000);
  require_within(r.compare, {73.85, 1, 0, 0, 0, 0});  // measured: 73.85 dB, max 1
}

TEST_CASE("a camera 32,000 units from the origin on every axis sees a mesh beside it as the reference does") {
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(3, 1.0));
  const Rendered r = render_both(far_camera_scene({32000, -32000, 32000}, {0, 0, -1}), sphere);
  REQUIRE(r.reference_covered > 2000);
  require_within(r.compare, {72.64, 1, 0, 0, 0, 0});  // measured: 72.64 dB, max 1, the same as from the origin
}

// The same unit sphere 4 units ahead, the camera looking along the diagonal from farther and farther along it, up
// to 51,962 units from the origin (30,000 on each axis). The limits are the figures measured with the camera at the
// origin (74.02 dB, max 1); measured: 74.27 dB, max 1, from each distance. Before View placed meshes by
// R · (t − eye), view · model's translation R·t_model + (−R·eye) cancelled two terms of 17,000 units, the first with
// R rounded to Q15.16: from 17,321 units 44.4 dB, max 11, 123 pixels of coverage mismatch; from 51,962 nothing drawn.
TEST_CASE("a camera far from the origin on a diagonal sees a mesh beside it as from the origin") {
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(3, 1.0));
  const double d = -1 / std::sqrt(3.0);
  for (const double k : {10000.0, 18000.0, 30000.0}) {
    INFO("eye at " << k << " on each axis");
    const platform::Scene scene = far_camera_scene({k, k, k}, {d, d, d});
    const Rendered r = render_both(scene, sphere);
    REQUIRE(r.reference_covered > 2000);
    require_within(r.compare, {74.02, 1, 0, 0, 0, 0});
  }
}

TEST_CASE("beyond the eye-space range coordinates saturate without undefined behaviour, as fixed.h says") {
  SECTION("a mesh 65,000 units from the camera is beyond the far plane once saturated, as it is in the reference") {
    const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(2, 100));
    platform::Scene scene = scene_of(160, 120);
    scene.camera.eye = {-32767, 0, 0};
    scene.camera.target = {0, 0, 0};
    scene.camera.near = 1;
    scene.camera.far = 32767;
    scene.objects[0].model.translate = {32600, 0, 0};
    const Rendered r = render_both(scene, sphere);
    REQUIRE(r.reference_covered == 0);
    REQUIRE(r.firmware_covered == 0);
  }
  SECTION("a vertex beyond the range is drawn where its saturated position is") {
    // Scaled by 2, the far corner is at z = −40,000 in eye space (the camera is the identity): it saturates to
    // −32,768, and firmware_core draws the reference's triangle with that corner there, which differs from the
    // exact one (its corner at y/w = −0.5 instead of −0.61) in hundreds of pixels. fovy 90° keeps its clip y in range.
    const std::vector<Vec3d> normals(3, {0, 0.2, 1});
    const platform::BakedMeshFile beyond =
        test::baked(triangles_of({{-2, 1, -2.5}, {2, 1, -2.5}, {0, -10000, -20000}}, normals));
    platform::Scene scene = scene_of(160, 120);
    scene.objects[0].model.scale = {2, 2, 2};
    scene.camera.fovy_degrees = 90;
    scene.camera.far = 100;
    scene.objects[0].culling = platform::Culling::none;
    platform::SceneRenderer renderer(scene, beyond.view(), "beyond");
    platform::FrameImage frame;
    REQUIRE(renderer.render(0, frame) == Status::ok);
    // The reference draws the baked (dequantized) triangle scaled by 2, its far corner put at far_z.
    platform::Scene unscaled = scene;
    unscaled.objects[0].model.scale = {1, 1, 1};
    host::HostMesh eye_space = host::dequantize(beyond.view());
    for (auto& p : eye_space.positions)
      for (double& x : p) x *= 2;
    auto mismatch = [&](double far_z) {
      eye_space.positions[2][2] = far_z;
      const host::ReferenceFrame reference = host::render_reference(unscaled, eye_space, 0);
      long count = 0;
      for (size_t i = 0; i < frame.depth.size(); ++i)
        count += (frame.depth[i] != depth_clear) != (reference.covered[i] != 0);
      return count;
    };
    REQUIRE(renderer.stats().pixels_written > 2000);
    const long saturated = mismatch(-32768), exact = mismatch(-40000);
    CAPTURE(saturated, exact);
    REQUIRE(saturated <= 2);  // measured: 0
    REQUIRE(exact > 200);     // measured: 356
  }
}

// near = far·10^-4 gives depth.h's mantissa M = 12: a code step of 2^-12 to 2^-13 of the distance. Two parallel
// planes, red and blue, are placed three coarse steps apart plus two steps of the eye-space Q15.16 grid (each plane's
// vertices are rounded to it, which is what limits the resolution right at the near plane). Wherever the reference,
// drawing each plane alone, puts them more than two coarse steps plus two grid steps apart, firmware_core must show
// the nearer one; every pixel where both are in view is such a pixel.
TEST_CASE("with near = far·10^-4 close surfaces are ordered as the reference orders them, from near to far") {
  const double near = 0.01, far = 100;
  const int m = host::reference_depth_mantissa_bits(near, far);
  REQUIRE(m == 12);
  const double grid = std::ldexp(1.0, -16);
  platform::Scene scene = scene_of(160, 120);
  scene.camera.near = near;
  scene.camera.far = far;
  scene.objects[0].shading = platform::Shading::flat;
  scene.objects[0].culling = platform::Culling::none;
  scene.objects[0].material.ambient = {1, 1, 1};  // unlit: each plane shows its vertex colour
  scene.objects[0].material.diffuse = scene.objects[0].material.specular = {0, 0, 0};
  scene.lights[0].ambient = {1, 1, 1};
  for (const double w : {0.012, 0.05, 0.5, 5.0, 50.0, 97.0}) {
    const double gap = 3 * std::ldexp(w, -m) + 2 * grid;
    for (const bool red_first : {true, false}) {
      host::HostMesh planes;
      for (int k = 0; k < 2; ++k) {
        const bool red = (k == 0) == red_first;
        const double z0 = -(red ? w : w + gap), half = 2 * w;
        const std::array<uint8_t, 4> colour{uint8_t(red ? 255 : 0), 0, uint8_t(red ? 0 : 255), 255};
        const auto base = uint32_t(planes.positions.size());
        for (const auto& [x, y] : {std::pair{-half, -half}, {half, -half}, {half, half}, {-half, half}}) {
          planes.positions.push_back({x, y, z0 + 0.05 * x + 0.02 * y});
          planes.normals.push_back({0, 0, 1});
          planes.colors.push_back(colour);
        }
        planes.triangles.push_back({base, base + 1, base + 2});
        planes.triangles.push_back({base, base + 2, base + 3});
      }
      const platform::BakedMeshFile mesh = test::baked(planes);
      INFO("w " << w << " gap " << gap << " red drawn first " << red_first);
      Rendered r = render_both(scene, mesh);
      // Near the far plane the planes reach beyond it: 12 pixels there go either way (15 depth pairs); elsewhere the
      // frames are identical.
      require_within(r.compare, w > 90 ? Measured{999, 0, 0, 0, 12, 15} : Measured{999, 0, 0, 0, 0, 0});
      const host::HostMesh exact = host::dequantize(mesh.view());
      std::vector<host::ReferenceFrame> alone;
      for (size_t k = 0; k < 2; ++k) {  // each plane alone in the reference, from the same baked positions
        host::HostMesh one;
        one.positions.assign(exact.positions.begin() + std::ptrdiff_t(4 * k), exact.positions.begin() + std::ptrdiff_t(4 * k + 4));
        one.normals.assign(4, {0, 0, 1});
        one.triangles = {{0, 1, 2}, {0, 2, 3}};
        alone.push_back(host::render_reference(scene, one, 0));
      }
      long both = 0, decided = 0;
      for (int j = 0; j < scene.height; ++j)
        for (int i = 0; i < scene.width; ++i) {
          const size_t k = size_t(j) * size_t(scene.width) + size_t(i);
          if (!alone[0].covered[k] || !alone[1].covered[k]) continue;
          ++both;
          const double wa = alone[0].w[k], wb = alone[1].w[k];
          if (std::abs(wa - wb) <= 2 * std::ldexp(std::max(wa, wb), -m) + 2 * grid) continue;
          const bool red_nearer = (wa < wb) == red_first;
          const Levels l = load_pixel(r.frame.target(), i, j);
          INFO("pixel " << i << "," << j << " w " << wa << " and " << wb);
          REQUIRE(l.r == (red_nearer ? 255u : 0u));
          REQUIRE(l.b == (red_nearer ? 0u : 255u));
          ++decided;
        }
      REQUIRE(both > 15000);
      REQUIRE(decided == both);
    }
  }
}

TEST_CASE("a zero-size viewport is refused with bad_config and nothing is written") {
  constexpr uint8_t fill = 0xA5;
  std::vector<uint8_t> color(16 * 16 * 3, fill);
  std::vector<uint16_t> depth(16 * 16, 0xA5A5);
  std::vector<uint64_t> scratch(scratch_bytes(0, 0, 0, 16) / 8 + 1, 0xA5A5A5A5A5A5A5A5u);
  const platform::SceneSetup setup = platform::make_scene_setup(scene_of(16, 16), "zero");
  for (const auto& [width, height] : {std::pair{0, 0}, {0, 16}, {16, 0}}) {
    INFO(width << "x" << height);
    RendererConfig working;
    working.width = working.height = working.band_height = 16;
    working.format = PixelFormat::rgb888;
    working.color = color.data();
    working.color_stride = 16 * 3;
    working.depth = depth.data();
    working.scratch = scratch.data();
    working.scratch_bytes = scratch.size() * 8;
    RendererConfig empty = working;
    empty.width = width;
    empty.height = height;
    empty.band_height = height > 0 ? height : 1;
    Renderer r;
    REQUIRE(r.init(working) == Status::ok);
    REQUIRE(r.init(empty) == Status::bad_config);  // and the renderer that was ready is not any more
    REQUIRE(r.begin_frame(setup.frame) == Status::not_in_frame);
    int bands = 0;
    REQUIRE(r.end_frame([](void* user, const Band&) { ++*static_cast<int*>(user); }, &bands) == Status::not_in_frame);
    REQUIRE(bands == 0);
  }
  for (const uint8_t byte : color) REQUIRE(byte == fill);
  for (const uint16_t code : depth) REQUIRE(code == 0xA5A5);
  for (const uint64_t word : scratch) REQUIRE(word == 0xA5A5A5A5A5A5A5A5u);
}

TEST_CASE("a 1×1 target covers its pixel by the edge rule at its centre") {
  // Edges along x = 0 or y = 0 in eye space pass exactly through the pixel's centre (0.5, 0.5) in both renderers.
  struct Case {
    const char* name;
    std::vector<Vec3d> corners;
    bool covered;
  };
  const Case cases[] = {
      {"vertical edge, triangle to its right: a left edge", {{0, -1, -2}, {1, 0, -2}, {0, 1, -2}}, true},
      {"vertical edge, triangle to its left: a right edge", {{0, -1, -2}, {0, 1, -2}, {-1, 0, -2}}, false},
      {"horizontal edge, triangle below it: a top edge", {{-1, 0, -2}, {1, 0, -2}, {0, -1, -2}}, true},
      {"horizontal edge, triangle above it: a bottom edge", {{-1, 0, -2}, {1, 0, -2}, {0, 1, -2}}, false},
      {"both halves of a square split through the centre",
       {{0, -1, -2}, {1, 0, -2}, {0, 1, -2}, {0, -1, -2}, {0, 1, -2}, {-1, 0, -2}}, true},
      {"most of the pixel but not its centre", {{-0.2, -0.3, -2}, {0.05, -0.3, -2}, {-0.2, 0.3, -2}}, false},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    const platform::BakedMeshFile mesh =
        test::baked(triangles_of(c.corners, std::vector<Vec3d>(c.corners.size(), {0, 0, 1})));
    platform::Scene scene = thin_scene(1, 1, platform::Shading::flat);
    scene.objects[0].culling = platform::Culling::none;
    const Rendered r = render_both(scene, mesh);
    REQUIRE(r.reference_covered == (c.covered ? 1 : 0));
    REQUIRE(r.firmware_covered == r.reference_covered);
    require_exact_edge_rule(r, scene, mesh.view());
    require_within(r.compare, {999, 0, 0, 0, 0, 0});  // measured: identical
  }
}

// On a target 4096 pixels wide and one high, p00 = cot(30°)/4096 = 4.23e-4 is 27.7 steps of Q15.16: rounded, the
// projection's x scale is 1.1% off, which moves the strip's ends by 4 to 5 pixels (9 pixels of coverage mismatch) and
// a highlight with them (max error 7); at 320 × 1 it is 0.08%, one pixel at the strip's far parts (max error 6).
TEST_CASE("1×1, 1×N and N×1 targets drawn a row a band render as the reference does") {
  const platform::BakedMeshFile strip = test::baked(wide_strip());
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(3, 1.0));
  struct Case {
    int width, height;
    const platform::BakedMeshFile* mesh;
    platform::Shading shading;
    Measured measured;
  };
  const Case cases[] = {
      {1, 1, &sphere, platform::Shading::gouraud, {999, 0, 0, 0, 0, 0}},
      {1, 1, &strip, platform::Shading::phong, {999, 0, 0, 0, 0, 0}},
      {1, 240, &strip, platform::Shading::flat, {999, 0, 0, 0, 0, 0}},
      {1, 240, &strip, platform::Shading::phong, {999, 0, 0, 0, 0, 0}},
      {1, 4096, &strip, platform::Shading::phong, {999, 0, 0, 0, 0, 0}},
      {1, 4096, &sphere, platform::Shading::gouraud, {60.57, 1, 0, 0, 0, 0}},
      {320, 1, &strip, platform::Shading::flat, {999, 0, 0, 0, 0, 0}},
      {320, 1, &strip, platform::Shading::phong, {56.49, 6, 0.009375, 0.003125, 0, 0}},
      {4096, 1, &strip, platform::Shading::gouraud, {55.33, 1, 0, 0, 9, 0}},
      {4096, 1, &strip, platform::Shading::phong, {54.63, 7, 0.00561995, 0.000702494, 9, 0}},
  };
  for (const Case& c : cases) {
    INFO(c.width << "x" << c.height << " shading " << int(c.shading) << (c.mesh == &strip ? " strip" : " sphere"));
    platform::Scene scene = thin_scene(c.width, c.height, c.shading);
    if (c.mesh == &sphere) scene.objects[0].model.translate = {0.2, 0.1, -3};
    const Rendered r = render_both(scene, *c.mesh);
    REQUIRE(r.stats.bands == uint32_t(c.height));
    REQUIRE(r.reference_covered > 0);
    require_within(r.compare, c.measured);
  }
}

