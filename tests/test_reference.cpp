// SPDX-License-Identifier: MIT
// Tests of the double-precision reference renderer against values derived by hand or analytically from
// docs/pipeline.md's "exact rules": coverage and the top-left rule, culling, depth order, lighting, near-plane
// clipping, depth code.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <set>
#include <utility>

#include "reference.h"
#include "tool_error.h"

using namespace fixel::host;
using fixel::platform::Culling;
using fixel::platform::Light;
using fixel::platform::LightKind;
using fixel::platform::Scene;
using fixel::platform::Shading;

namespace {

// The analytic depth of a slanted surface at a pixel is the unsnapped triangle's; the reference snaps its corners to
// 1/256 pixel (docs/pipeline.md "Screen"), which on these screens of a few dozen pixels moves w there by up to 5.3e-5
// of itself (measured): Approx's default 1.2e-5 is for the planes facing the camera, which the snap does not tilt.
constexpr double snap_epsilon = 1e-4;

using Vec3 = std::array<double, 3>;
using Rgba = std::array<uint8_t, 4>;
using Pixel = std::pair<int, int>;
using ScreenTriangle = std::array<std::array<double, 2>, 3>;

constexpr double pi = 3.14159265358979323846;

// A mesh from arrays; every vertex gets the same normal.
HostMesh make_mesh(std::vector<Vec3> positions, std::vector<std::array<uint32_t, 3>> triangles, Vec3 normal = {0, 0, 1},
                   std::vector<Rgba> colors = {}) {
  HostMesh mesh;
  mesh.normals.assign(positions.size(), normal);
  mesh.positions = std::move(positions);
  mesh.triangles = std::move(triangles);
  mesh.colors = std::move(colors);
  return mesh;
}

// A quad in the plane z = depth, x in [x0, x1], y in [y0, y1], counter-clockwise seen from +z, in one colour.
void add_quad(HostMesh& mesh, double x0, double x1, double y0, double y1, double depth, Rgba colour) {
  const auto base = static_cast<uint32_t>(mesh.positions.size());
  for (const Vec3& p : {Vec3{x0, y0, depth}, Vec3{x1, y0, depth}, Vec3{x1, y1, depth}, Vec3{x0, y1, depth}}) {
    mesh.positions.push_back(p);
    mesh.normals.push_back({0, 0, 1});
    mesh.colors.push_back(colour);
  }
  mesh.triangles.push_back({base, base + 1, base + 2});
  mesh.triangles.push_back({base, base + 2, base + 3});
}

void append(HostMesh& to, const HostMesh& from) {
  const auto base = static_cast<uint32_t>(to.positions.size());
  to.positions.insert(to.positions.end(), from.positions.begin(), from.positions.end());
  to.normals.insert(to.normals.end(), from.normals.begin(), from.normals.end());
  to.colors.insert(to.colors.end(), from.colors.begin(), from.colors.end());
  for (const auto& t : from.triangles) to.triangles.push_back({base + t[0], base + t[1], base + t[2]});
}

// Camera at the origin looking down -z (so eye space is world space), 90 degree field of view, unlit: one light with
// ambient 1 only and the default material (ambient 1), so a pixel's colour is its vertex colour.
Scene unlit_scene(int width, int height) {
  Scene scene;
  scene.width = width;
  scene.height = height;
  scene.camera.fovy_degrees = 90;
  scene.camera.near = 0.5;
  scene.camera.far = 10;
  scene.pixel_format = "rgb888";
  scene.objects[0].shading = Shading::flat;
  Light light;
  light.ambient = {1, 1, 1};
  light.diffuse = {0, 0, 0};
  scene.lights = {light};
  return scene;
}

// The eye-space ray through a pixel centre, scaled to eye depth w = 1 (docs/pipeline.md screen mapping and
// glm::perspective).
Vec3 ray(const Scene& scene, double xs, double ys) {
  const double tan_half = std::tan(scene.camera.fovy_degrees * pi / 360);
  const double aspect = double(scene.width) / scene.height;
  return {(2 * xs / scene.width - 1) * aspect * tan_half, (1 - 2 * ys / scene.height) * tan_half, -1};
}

// Screen position of an eye-space point (inverse of ray()).
std::array<double, 2> project(const Scene& scene, Vec3 p) {
  const double tan_half = std::tan(scene.camera.fovy_degrees * pi / 360);
  const double aspect = double(scene.width) / scene.height;
  const double w = -p[2];
  return {(p[0] / (w * aspect * tan_half) + 1) * scene.width / 2, (1 - p[1] / (w * tan_half)) * scene.height / 2};
}

size_t at(const ReferenceFrame& frame, int x, int y) { return static_cast<size_t>(y) * static_cast<size_t>(frame.width) + static_cast<size_t>(x); }

std::set<Pixel> pixel_set(const std::vector<CoveredPixel>& pixels) {
  std::set<Pixel> set;
  for (const CoveredPixel& p : pixels) set.insert({p.x, p.y});
  return set;
}

std::set<Pixel> covered_set(const ReferenceFrame& frame) {
  std::set<Pixel> set;
  for (int y = 0; y < frame.height; ++y)
    for (int x = 0; x < frame.width; ++x)
      if (frame.covered[at(frame, x, y)]) set.insert({x, y});
  return set;
}

template <typename Predicate>
std::set<Pixel> pixels_where(int width, int height, Predicate predicate) {
  std::set<Pixel> set;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      if (predicate(x, y)) set.insert({x, y});
  return set;
}

ScreenTriangle reversed(const ScreenTriangle& t) { return {t[0], t[2], t[1]}; }

// Per-pixel count of how many of the triangles cover each pixel centre.
std::vector<int> coverage_count(const std::vector<ScreenTriangle>& triangles, int width, int height) {
  std::vector<int> count(static_cast<size_t>(width * height), 0);
  for (const ScreenTriangle& t : triangles)
    for (const CoveredPixel& p : reference_covered_pixels(t, width, height))
      ++count[static_cast<size_t>(p.y) * static_cast<size_t>(width) + static_cast<size_t>(p.x)];
  return count;
}

int level(double v, int max) { return static_cast<int>(std::round(v * max)); }

double dot(Vec3 a, Vec3 b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

Vec3 normalized(Vec3 v) {
  const double length = std::sqrt(dot(v, v));
  return {v[0] / length, v[1] / length, v[2] / length};
}

}  // namespace

TEST_CASE("a triangle covers the pixel centres inside it, edges by the top-left rule") {
  // 8x8 screen, the square [1.5, 6.5]^2 of pixel centres cut along its diagonal y = x. All vertex coordinates are
  // pixel centres, so rows and columns of centres lie exactly on every edge.
  // Lower-left triangle: left edge x = 1.5 (covered), bottom edge y = 6.5 (not), diagonal with the triangle on its
  // left, a right edge (not): centres with 1 <= i < j <= 5.
  const ScreenTriangle lower{{{1.5, 1.5}, {1.5, 6.5}, {6.5, 6.5}}};
  const auto lower_expected = pixels_where(8, 8, [](int i, int j) { return i >= 1 && j <= 5 && j > i; });
  // Upper-right triangle: top edge y = 1.5 (covered), right edge x = 6.5 (not), diagonal with the triangle on its
  // right, a left edge (covered): centres with 1 <= j <= i <= 5.
  const ScreenTriangle upper{{{1.5, 1.5}, {6.5, 1.5}, {6.5, 6.5}}};
  const auto upper_expected = pixels_where(8, 8, [](int i, int j) { return j >= 1 && i <= 5 && j <= i; });
  REQUIRE(lower_expected.size() == 10);
  REQUIRE(upper_expected.size() == 15);

  for (const auto& [triangle, expected] : {std::pair{lower, lower_expected}, std::pair{upper, upper_expected}}) {
    CHECK(pixel_set(reference_covered_pixels(triangle, 8, 8)) == expected);
    CHECK(pixel_set(reference_covered_pixels(reversed(triangle), 8, 8)) == expected);  // winding does not matter
    // Barycentrics sum to 1 and reproduce the pixel centre.
    for (const CoveredPixel& p : reference_covered_pixels(triangle, 8, 8)) {
      const auto& b = p.barycentric;
      CHECK(b[0] + b[1] + b[2] == Approx(1));
      CHECK(b[0] * triangle[0][0] + b[1] * triangle[1][0] + b[2] * triangle[2][0] == Approx(p.x + 0.5));
      CHECK(b[0] * triangle[0][1] + b[1] * triangle[1][1] + b[2] * triangle[2][1] == Approx(p.y + 0.5));
    }
  }

  // Zero area covers nothing, even with centres on it; a triangle off screen covers nothing and does not crash.
  CHECK(reference_covered_pixels({{{0.5, 0.5}, {3.5, 3.5}, {6.5, 6.5}}}, 8, 8).empty());
  CHECK(reference_covered_pixels({{{1e300, 1}, {2e300, 1}, {1e300, 5}}}, 8, 8).empty());
  CHECK(reference_covered_pixels({{{-20, -20}, {-10, -20}, {-20, -10}}}, 8, 8).empty());
  CHECK(reference_covered_pixels({{{std::nan(""), 1}, {7, 1}, {1, 7}}}, 8, 8).empty());
}

TEST_CASE("vertices are snapped to the nearest 1/256 pixel before coverage is decided") {
  // 20×20, fovy 90°, a quad at w = 1: screen x = 10·x + 10. Its left edge 0.001 pixel right of the centres of
  // column 5 snaps onto them, which the left-edge rule covers; 0.003 pixel right (0.77 of a step) snaps to the next
  // step, right of them.
  const Scene scene = unlit_scene(20, 20);
  for (const auto& [offset, covered] : {std::pair{0.001, true}, std::pair{0.003, false}}) {
    HostMesh quad;
    add_quad(quad, (5.5 + offset - 10) / 10, 0.5, -0.5, 0.5, -1, {255, 255, 255, 255});
    const ReferenceFrame frame = render_reference(scene, quad, 0);
    INFO("edge " << offset << " pixel right of the centres");
    for (int y = 6; y < 14; ++y) CHECK((frame.covered[at(frame, 5, y)] != 0) == covered);
    for (int y = 6; y < 14; ++y) CHECK(frame.covered[at(frame, 6, y)] != 0);
  }
}

TEST_CASE("triangles sharing edges cover each pixel exactly once") {
  SECTION("a quad split along either diagonal") {
    const ScreenTriangle a{{{1.5, 1.5}, {1.5, 6.5}, {6.5, 6.5}}}, b{{{1.5, 1.5}, {6.5, 6.5}, {6.5, 1.5}}};
    const ScreenTriangle c{{{1.5, 1.5}, {1.5, 6.5}, {6.5, 1.5}}}, d{{{6.5, 1.5}, {1.5, 6.5}, {6.5, 6.5}}};
    for (const auto& pair : {std::vector{a, b}, std::vector{c, d}}) {
      const std::vector<int> count = coverage_count(pair, 8, 8);
      for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
          // The quad's left and top edges are covered, its right and bottom edges not.
          const int expected = (x >= 1 && x <= 5 && y >= 1 && y <= 5) ? 1 : 0;
          CHECK(count[static_cast<size_t>(y * 8 + x)] == expected);
        }
    }
  }

  SECTION("a quad split along a diagonal through pixel centres, with inexact endpoints") {
    // The diagonal runs through two pixel centres p and q but ends at decimal points beyond them, so the centres are
    // only within rounding of it: both halves must still agree on them, covering each exactly once.
    for (int px = 0; px < 16; px += 3)
      for (int py = 0; py < 16; py += 5)
        for (const auto& [qx, qy] : {std::pair{11, 13}, std::pair{2, 9}, std::pair{14, 1}, std::pair{7, 3}}) {
          if (px == qx && py == qy) continue;
          const double dx = qx - px, dy = qy - py;
          for (const double t : {0.1, 0.3, 0.7}) {
            const std::array<double, 2> a{px + 0.5 - t * dx, py + 0.5 - t * dy};
            const std::array<double, 2> b{qx + 0.5 + (1 - t) * dx, qy + 0.5 + (1 - t) * dy};
            const double mx = (a[0] + b[0]) / 2, my = (a[1] + b[1]) / 2;
            const ScreenTriangle left{{a, b, {mx - 0.7 * dy, my + 0.7 * dx}}},
                right{{b, a, {mx + 0.6 * dy, my - 0.6 * dx}}};
            const std::vector<int> count = coverage_count({left, right}, 16, 16);
            for (int c : count) CHECK(c <= 1);
            CHECK(count[static_cast<size_t>(py * 16 + px)] == 1);
            CHECK(count[static_cast<size_t>(qy * 16 + qx)] == 1);
          }
        }
  }

  SECTION("a fan around a centre point, on exact coordinates") {
    // Eight triangles around the centre (3.5, 3.5) to the corners and edge midpoints of the square [0.5, 7.5]^2:
    // every fan edge runs through pixel centres, and the centre is a vertex of all eight.
    const std::array<std::array<double, 2>, 8> ring{
        {{0.5, 0.5}, {3.5, 0.5}, {7.5, 0.5}, {7.5, 3.5}, {7.5, 7.5}, {3.5, 7.5}, {0.5, 7.5}, {0.5, 3.5}}};
    std::vector<ScreenTriangle> fan;
    for (size_t i = 0; i < ring.size(); ++i) fan.push_back({{{3.5, 3.5}, ring[i], ring[(i + 1) % ring.size()]}});
    const std::vector<int> count = coverage_count(fan, 8, 8);
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) CHECK(count[static_cast<size_t>(y * 8 + x)] == ((x <= 6 && y <= 6) ? 1 : 0));
  }

  SECTION("a fan on inexact coordinates (a circle)") {
    // Coordinates from cos/sin are not representable exactly: shared edges must still never double-cover.
    const int n = 13;
    const double cx = 20.3, cy = 19.7, r = 15.1;
    std::vector<std::array<double, 2>> ring;
    ring.reserve(n);
    for (int i = 0; i < n; ++i) ring.push_back({cx + r * std::cos(2 * pi * i / n), cy + r * std::sin(2 * pi * i / n)});
    std::vector<ScreenTriangle> fan;
    for (size_t i = 0; i < ring.size(); ++i) fan.push_back({{{cx, cy}, ring[i], ring[(i + 1) % ring.size()]}});
    const std::vector<int> count = coverage_count(fan, 40, 40);
    // Inside the polygon: closer to the centre than the apothem r cos(pi / n), with a margin off the outer edges.
    const double apothem = r * std::cos(pi / n);
    int inside = 0;
    for (int y = 0; y < 40; ++y)
      for (int x = 0; x < 40; ++x) {
        const int c = count[static_cast<size_t>(y) * 40 + static_cast<size_t>(x)];
        CHECK(c <= 1);
        if (std::hypot(x + 0.5 - cx, y + 0.5 - cy) < apothem - 1e-6) {
          CHECK(c == 1);
          ++inside;
        }
      }
    CHECK(inside > 500);
  }
}

TEST_CASE("culling drops back faces, front faces or none") {
  // On an 8x8 screen, a triangle at eye depth 2 with screen vertices (1.2, 1), (1.2, 7), (7.2, 7): no centre near an
  // edge, so covered are the centres right of x = 1.2, above y = 7 and below the line y = x - 0.2: 1 <= i <= j <= 6.
  // The model sits around its origin and is moved to depth 2 by the model transform, so it can spin in place.
  Scene scene = unlit_scene(8, 8);
  scene.objects[0].model.translate = {0, 0, -2};
  std::vector<Vec3> positions;
  for (const auto& [xs, ys] : {std::pair{1.2, 1.0}, std::pair{1.2, 7.0}, std::pair{7.2, 7.0}}) {
    const Vec3 d = ray(scene, xs, ys);
    positions.push_back({2 * d[0], 2 * d[1], 0});
  }
  const auto expected = pixels_where(8, 8, [](int i, int j) { return i >= 1 && j <= 6 && j >= i; });
  REQUIRE(expected.size() == 21);
  // Counter-clockwise on screen as seen: the front face.
  const HostMesh front = make_mesh(positions, {{0, 1, 2}});
  const HostMesh back = make_mesh(positions, {{0, 2, 1}});

  scene.objects[0].culling = Culling::back;
  const ReferenceFrame drawn = render_reference(scene, front, 0);
  CHECK(covered_set(drawn) == expected);
  CHECK(covered_set(render_reference(scene, back, 0)).empty());
  for (const Pixel& p : expected) CHECK(drawn.w[at(drawn, p.first, p.second)] == Approx(2));

  scene.objects[0].culling = Culling::none;
  CHECK(covered_set(render_reference(scene, back, 0)) == expected);
  CHECK(covered_set(render_reference(scene, front, 0)) == expected);

  scene.objects[0].culling = Culling::front;
  CHECK(covered_set(render_reference(scene, front, 0)).empty());
  CHECK(covered_set(render_reference(scene, back, 0)) == expected);

  SECTION("spin: frame_index turns the model about y") {
    scene.objects[0].culling = Culling::back;
    scene.objects[0].spin_y_degrees = 180;  // a half turn shows the back face, mirrored left to right
    CHECK(covered_set(render_reference(scene, front, 1)).empty());
    scene.objects[0].culling = Culling::none;
    const auto mirrored = pixels_where(8, 8, [&](int i, int j) { return expected.count({7 - i, j}) == 1; });
    CHECK(covered_set(render_reference(scene, front, 1)) == mirrored);
    scene.objects[0].culling = Culling::back;
    scene.objects[0].spin_y_degrees = 90;  // two quarter turns do too, four bring the front back
    CHECK(covered_set(render_reference(scene, front, 2)).empty());
    CHECK(covered_set(render_reference(scene, front, 4)) == expected);
  }
}

TEST_CASE("depth: the nearest surface wins whatever the drawing order") {
  const Rgba red{255, 0, 0, 255}, green{0, 255, 0, 255};
  const Scene scene = unlit_scene(16, 16);

  SECTION("two overlapping quads") {
    // Near quad (w = 2) on the left half of the view, far quad (w = 4) over all of it.
    HostMesh near_first, far_first;
    add_quad(near_first, -10, 0, -10, 10, -2, red);
    add_quad(near_first, -10, 10, -10, 10, -4, green);
    add_quad(far_first, -10, 10, -10, 10, -4, green);
    add_quad(far_first, -10, 0, -10, 10, -2, red);
    for (const HostMesh* mesh : {&near_first, &far_first}) {
      const ReferenceFrame frame = render_reference(scene, *mesh, 0);
      const size_t left = at(frame, 4, 8), right = at(frame, 12, 8);
      CHECK(frame.levels[left] == std::array<int, 3>{255, 0, 0});
      CHECK(frame.w[left] == Approx(2));
      CHECK(frame.levels[right] == std::array<int, 3>{0, 255, 0});
      CHECK(frame.w[right] == Approx(4));
      CHECK(frame.depth_code[left] < frame.depth_code[right]);
      CHECK(frame.depth_code[left] == reference_depth_code(frame.w[left], 0.5, 10));
    }
  }

  SECTION("equal depth: the triangle drawn first stays") {
    HostMesh red_first, green_first;
    add_quad(red_first, -10, 10, -10, 10, -3, red);
    add_quad(red_first, -10, 10, -10, 10, -3, green);
    add_quad(green_first, -10, 10, -10, 10, -3, green);
    add_quad(green_first, -10, 10, -10, 10, -3, red);
    const ReferenceFrame red_frame = render_reference(scene, red_first, 0);
    const ReferenceFrame green_frame = render_reference(scene, green_first, 0);
    CHECK(red_frame.levels[at(red_frame, 5, 5)] == std::array<int, 3>{255, 0, 0});
    CHECK(green_frame.levels[at(green_frame, 5, 5)] == std::array<int, 3>{0, 255, 0});
  }

  SECTION("intersecting planes switch at the analytic intersection line") {
    // 40x20 screen (aspect 2). Plane A: z = -2. Plane B: w = 2 + (x - 0.4) / 4, meeting A along x = 0.4, w = 2, which
    // projects to x_ndc = 0.4 / (aspect * w) = 0.1, screen x = 22: B is nearer left of it, A right of it.
    const Scene wide = unlit_scene(40, 20);
    const auto b_depth = [](double x) { return -(2 + (x - 0.4) / 4); };
    const HostMesh plane_b =
        make_mesh({{-3, -5, b_depth(-3)}, {3, -5, b_depth(3)}, {3, 5, b_depth(3)}, {-3, 5, b_depth(-3)}},
                  {{0, 1, 2}, {0, 2, 3}}, {0, 0, 1}, std::vector<Rgba>(4, green));
    HostMesh a_first, b_first = plane_b;
    add_quad(a_first, -5, 5, -5, 5, -2, red);
    append(a_first, plane_b);
    add_quad(b_first, -5, 5, -5, 5, -2, red);

    for (const HostMesh* mesh : {&a_first, &b_first}) {
      const ReferenceFrame frame = render_reference(wide, *mesh, 0);
      for (int y = 0; y < 20; ++y) {
        for (int x = 0; x < 28; ++x) {  // B ends near x = 31 (x = 3, w = 2.65); stay inside it
          const size_t i = at(frame, x, y);
          if (x < 22) {
            CHECK(frame.levels[i] == std::array<int, 3>{0, 255, 0});
            // On B along the pixel's ray: w = 2 + (x_eye - 0.4) / 4 with x_eye = ray_x * w.
            const double rx = ray(wide, x + 0.5, y + 0.5)[0];
            CHECK(frame.w[i] == Approx(1.9 / (1 - rx / 4)).epsilon(snap_epsilon));
          } else {
            CHECK(frame.levels[i] == std::array<int, 3>{255, 0, 0});
            CHECK(frame.w[i] == Approx(2));
          }
        }
      }
    }
  }
}

TEST_CASE("lighting follows the analytic formula") {
  Scene scene = unlit_scene(32, 32);
  scene.camera.far = 20;
  HostMesh quad;
  add_quad(quad, -5, 5, -5, 5, -2, {255, 255, 255, 255});
  Light light;
  scene.objects[0].material.ambient = {0.2, 0.4, 0.6};
  scene.objects[0].material.diffuse = {0.5, 0.3, 0.1};
  scene.objects[0].material.specular = {0, 0, 0};
  light.ambient = {0.4, 0.4, 0.4};
  light.diffuse = {0.8, 0.9, 1.0};
  light.specular = {0, 0, 0};

  SECTION("light along the view axis: ambient + diffuse, with any shading, in 888 and 565") {
    light.vector = {0, 0, 3};  // toward the camera; normalized on use
    scene.lights = {light};
    // N.L = 1: I = Ma La + Md Ld.
    const std::array<double, 3> expected{0.2 * 0.4 + 0.5 * 0.8, 0.4 * 0.4 + 0.3 * 0.9, 0.6 * 0.4 + 0.1 * 1.0};
    for (Shading shading : {Shading::flat, Shading::gouraud, Shading::phong}) {
      scene.objects[0].shading = shading;
      scene.pixel_format = "rgb888";
      ReferenceFrame frame = render_reference(scene, quad, 0);
      for (const size_t i : {at(frame, 16, 16), at(frame, 3, 29)})
        CHECK(frame.levels[i] ==
              std::array<int, 3>{level(expected[0], 255), level(expected[1], 255), level(expected[2], 255)});
      scene.pixel_format = "bgr565";
      frame = render_reference(scene, quad, 0);
      const std::array<int, 3> levels{level(expected[0], 31), level(expected[1], 63), level(expected[2], 31)};
      CHECK(frame.levels[at(frame, 16, 16)] == levels);
      CHECK(frame.rgb[at(frame, 16, 16) * 3 + 1] == level(levels[1] / 63.0, 255));
    }
  }

  SECTION("grazing or back light: ambient only, even with shininess 0") {
    scene.objects[0].material.specular = {1, 1, 1};
    scene.objects[0].material.shininess = 0;  // s would be 1 everywhere if the N.L > 0 condition were missing
    light.specular = {1, 1, 1};
    for (const Vec3& direction : {Vec3{1, 0, 0}, Vec3{0, 0, -1}, Vec3{0.5, 0, -1}}) {
      light.vector = direction;
      scene.lights = {light};
      for (Shading shading : {Shading::flat, Shading::gouraud, Shading::phong}) {
        scene.objects[0].shading = shading;
        const ReferenceFrame frame = render_reference(scene, quad, 0);
        CHECK(frame.levels[at(frame, 16, 16)] ==
              std::array<int, 3>{level(0.2 * 0.4, 255), level(0.4 * 0.4, 255), level(0.6 * 0.4, 255)});
      }
    }
  }

  SECTION("specular peaks at the mirror direction") {
    scene = unlit_scene(64, 64);
    scene.objects[0].shading = Shading::phong;
    scene.objects[0].material = {{0, 0, 0}, {0, 0, 0}, {1, 1, 1}, 50};
    const double lx = 0.3 / std::hypot(0.3, 1.0), lz = 1 / std::hypot(0.3, 1.0);
    light = Light{LightKind::directional, {0.3, 0, 1}, {0, 0, 0}, {0, 0, 0}, {1, 1, 1}};
    scene.lights = {light};
    const ReferenceFrame frame = render_reference(scene, quad, 0);
    // R = 2 (N.L) N - L = (-lx, 0, lz) with N = (0, 0, 1). V = R at the point p on z = -2 with -p parallel to R:
    // p = (2 lx / lz, 0, -2), screen x = (x_ndc + 1) * 32 with x_ndc = p.x / 2 = 0.3: x = 41.6, so column 41.
    const int row = 31;
    int peak = 0;
    for (int x = 0; x < 64; ++x)
      if (frame.levels[at(frame, x, row)][0] > frame.levels[at(frame, peak, row)][0]) peak = x;
    CHECK(peak == 41);
    CHECK(frame.levels[at(frame, 41, row)][0] > frame.levels[at(frame, 36, row)][0]);
    CHECK(frame.levels[at(frame, 41, row)][0] > frame.levels[at(frame, 47, row)][0]);
    // And the analytic value at a few pixels: s = max(R.V, 0)^50, V = normalize(-p).
    for (int x : {30, 38, 41, 45}) {
      const Vec3 d = ray(scene, x + 0.5, row + 0.5);
      const double length = 2 * std::sqrt(d[0] * d[0] + d[1] * d[1] + 1);
      const double rv = (-lx * (-2 * d[0]) + lz * 2) / length;
      CHECK(std::abs(frame.levels[at(frame, x, row)][0] - level(std::pow(rv, 50), 255)) <= 1);
    }
  }

  SECTION("Phong interpolates the eye position perspective-correctly") {
    // A plane tilted in depth, w = 2 + x / 2 (x in [-2, 2]), lit diffusely by a point light close to it: the lit value
    // at a pixel needs the true surface point under that pixel.
    scene = unlit_scene(32, 32);
    scene.objects[0].shading = Shading::phong;
    scene.objects[0].material = {{0, 0, 0}, {1, 1, 1}, {0, 0, 0}, 1};
    const double nx = 0.5 / std::hypot(0.5, 1.0), nz = 1 / std::hypot(0.5, 1.0);  // z = -2 - x / 2, toward the eye
    const Vec3 light_position{-0.5, 0.3, -1.2};
    scene.lights = {Light{LightKind::point, light_position, {0, 0, 0}, {1, 1, 1}, {0, 0, 0}}};
    const HostMesh plane =
        make_mesh({{-2, -3, -1}, {2, -3, -3}, {2, 3, -3}, {-2, 3, -1}}, {{0, 1, 2}, {0, 2, 3}}, {nx, 0, nz});
    const ReferenceFrame frame = render_reference(scene, plane, 0);
    for (const Pixel& p : {Pixel{5, 16}, Pixel{12, 10}, Pixel{18, 20}, Pixel{24, 16}}) {
      const Vec3 d = ray(scene, p.first + 0.5, p.second + 0.5);
      const double w = 2 / (1 - d[0] / 2);  // -z = 2 + x / 2 with (x, z) = w (d.x, -1)
      const Vec3 point{w * d[0], w * d[1], -w};
      const Vec3 to_light{light_position[0] - point[0], light_position[1] - point[1], light_position[2] - point[2]};
      const double nl = (nx * to_light[0] + nz * to_light[2]) /
                        std::sqrt(to_light[0] * to_light[0] + to_light[1] * to_light[1] + to_light[2] * to_light[2]);
      const size_t i = at(frame, p.first, p.second);
      REQUIRE(frame.covered[i] == 1);
      CHECK(frame.w[i] == Approx(w).epsilon(snap_epsilon));
      CHECK(std::abs(frame.levels[i][0] - level(std::max(nl, 0.0), 255)) <= 1);
    }
  }
}

TEST_CASE("normals follow the inverse-transpose of the model transform") {
  // The quad z = -x (normal (1, 0, 1) / sqrt 2), scaled by (1, 1, 2): now z = -2x, normal along (2, 0, 1); then
  // turned 30 degrees about z and moved 4 away. Lit by one directional light, diffuse only: N.L everywhere, the same
  // for flat (face normal from the transformed positions) and for Gouraud and Phong (transformed vertex normals).
  Scene scene = unlit_scene(32, 32);
  scene.objects[0].material = {{0, 0, 0}, {1, 1, 1}, {0, 0, 0}, 1};
  scene.objects[0].model = {{1, 1, 2}, {0, 0, 30}, {0, 0, -4}};
  const Vec3 direction{0.3, 0.4, 1};
  scene.lights = {Light{LightKind::directional, direction, {0, 0, 0}, {1, 1, 1}, {0, 0, 0}}};
  const HostMesh quad =
      make_mesh({{-1, -1, 1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, 1}}, {{0, 1, 2}, {0, 2, 3}}, normalized({1, 0, 1}));
  const double c = std::cos(pi / 6), s = std::sin(pi / 6);
  const double nl = dot(normalized({2 * c, 2 * s, 1}), normalized(direction));
  for (Shading shading : {Shading::flat, Shading::gouraud, Shading::phong}) {
    scene.objects[0].shading = shading;
    const ReferenceFrame frame = render_reference(scene, quad, 0);
    for (const size_t i : {at(frame, 16, 16), at(frame, 13, 18)}) {
      REQUIRE(frame.covered[i] == 1);
      CHECK(frame.levels[i][1] == level(nl, 255));
    }
  }
}

TEST_CASE("flat shading lights the whole triangle once, at its centroid") {
  Scene scene = unlit_scene(32, 32);
  scene.objects[0].material = {{0, 0, 0}, {1, 1, 1}, {0.5, 0.5, 0.5}, 4};
  const Vec3 light_position{1, 3, 0};
  scene.lights = {Light{LightKind::point, light_position, {0, 0, 0}, {1, 1, 1}, {1, 1, 1}}};
  const Vec3 a{-2, -2, -3}, b{2, -2, -3}, c{0, 2, -5};
  const HostMesh triangle = make_mesh({a, b, c}, {{0, 1, 2}}, {0, 0, 1});  // vertex normals unused by flat
  // Face normal: (b - a) x (c - a) = (4, 0, 0) x (2, 4, -2) = (0, 8, 16).
  const Vec3 n = normalized({0, 8, 16});
  const Vec3 centroid{0, -2.0 / 3, -11.0 / 3};
  const Vec3 l =
      normalized({light_position[0] - centroid[0], light_position[1] - centroid[1], light_position[2] - centroid[2]});
  const double nl = dot(n, l);
  const Vec3 r{2 * nl * n[0] - l[0], 2 * nl * n[1] - l[1], 2 * nl * n[2] - l[2]};
  const double specular = std::pow(std::max(dot(r, normalized({-centroid[0], -centroid[1], -centroid[2]})), 0.0), 4);
  REQUIRE(nl > 0);
  const int expected = level(std::min(nl + 0.5 * specular, 1.0), 255);

  scene.objects[0].shading = Shading::flat;
  const ReferenceFrame frame = render_reference(scene, triangle, 0);
  int covered = 0;
  for (size_t i = 0; i < frame.covered.size(); ++i) {
    if (!frame.covered[i]) continue;
    ++covered;
    CHECK(frame.levels[i][0] == expected);
  }
  CHECK(covered > 100);
}

TEST_CASE("lights are given in world space: moving camera, model and lights together changes nothing") {
  // A tilted plane lit by a point light and a directional light, seen from the default camera and again after
  // turning everything by 90 degrees about y and moving it by (3, 1, -2): the frames must match.
  Scene scene = unlit_scene(32, 32);
  scene.objects[0].shading = Shading::phong;
  scene.objects[0].material = {{0.1, 0.1, 0.1}, {0.6, 0.5, 0.4}, {0.5, 0.5, 0.5}, 8};
  const HostMesh plane = make_mesh({{-2, -3, -1}, {2, -3, -3}, {2, 3, -3}, {-2, 3, -1}}, {{0, 1, 2}, {0, 2, 3}},
                                   {0.5 / std::hypot(0.5, 1.0), 0, 1 / std::hypot(0.5, 1.0)});
  const Vec3 light_position{-0.5, 0.3, -1.2}, light_direction{0.2, 0.5, 1};
  scene.lights = {Light{LightKind::point, light_position, {0.2, 0.2, 0.2}, {1, 1, 1}, {1, 1, 1}},
                  Light{LightKind::directional, light_direction, {0, 0, 0}, {0.3, 0.3, 0.3}, {0.5, 0.5, 0.5}}};
  const ReferenceFrame expected = render_reference(scene, plane, 0);

  // Ry(90 degrees) maps (x, y, z) to (z, y, -x).
  const auto turn = [](Vec3 p) { return Vec3{p[2], p[1], -p[0]}; };
  const auto turn_and_move = [&](Vec3 p) {
    const Vec3 q = turn(p);
    return Vec3{q[0] + 3, q[1] + 1, q[2] - 2};
  };
  scene.objects[0].model.rotate_degrees = {0, 90, 0};
  scene.objects[0].model.translate = {3, 1, -2};
  scene.camera.eye = turn_and_move({0, 0, 0});
  scene.camera.target = turn_and_move({0, 0, -1});
  scene.lights[0].vector = turn_and_move(light_position);
  scene.lights[1].vector = turn(light_direction);
  const ReferenceFrame moved = render_reference(scene, plane, 0);

  int lit = 0;
  for (size_t i = 0; i < expected.covered.size(); ++i) {
    REQUIRE(moved.covered[i] == expected.covered[i]);
    if (!expected.covered[i]) continue;
    CHECK(moved.w[i] == Approx(expected.w[i]));
    for (size_t c = 0; c < 3; ++c) CHECK(std::abs(moved.levels[i][c] - expected.levels[i][c]) <= 1);
    lit += expected.levels[i][0] > 40;
  }
  CHECK(lit > 50);
}

TEST_CASE("clipping: a triangle through the near plane shows its visible part, and nothing beyond far is drawn") {
  Scene scene = unlit_scene(64, 64);
  scene.camera.near = 1;
  scene.objects[0].shading = Shading::gouraud;
  // A at the front, C behind the camera (w = -1). The triangle lies in the plane z = 2y - 1.
  const Vec3 a{-1, -1, -3}, b{1, -1, -3}, c{0, 1, 1};
  const HostMesh mesh = make_mesh({a, b, c}, {{0, 1, 2}}, {0, -0.8944271909999159, 0.4472135954999579},
                                  {{255, 0, 0, 255}, {0, 255, 0, 255}, {0, 0, 255, 255}});
  const ReferenceFrame frame = render_reference(scene, mesh, 0);

  // The visible part: the quad A, B, and the points of BC and CA at z = -1 (w = near).
  const auto at_near = [](Vec3 p, Vec3 q) {
    const double t = (-1 - p[2]) / (q[2] - p[2]);
    return Vec3{p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]), -1};
  };
  std::vector<std::array<double, 2>> visible;
  for (const Vec3& p : {a, b, at_near(b, c), at_near(c, a)}) visible.push_back(project(scene, p));
  double area = 0, perimeter = 0;
  for (size_t i = 0; i < visible.size(); ++i) {
    const auto& p = visible[i];
    const auto& q = visible[(i + 1) % visible.size()];
    area += (p[0] * q[1] - q[0] * p[1]) / 2;
    perimeter += std::hypot(q[0] - p[0], q[1] - p[1]);
  }
  area = std::abs(area);
  REQUIRE(area == Approx(5.0 / 18 * 32 * 32));  // the trapezoid worked out by hand in NDC, scaled to pixels

  int covered = 0;
  for (size_t i = 0; i < frame.covered.size(); ++i) {
    if (frame.covered[i]) {
      ++covered;
      CHECK(std::isfinite(frame.w[i]));
      CHECK(frame.w[i] >= 1 - 1e-9);
      CHECK(frame.w[i] <= 10);
    } else {
      CHECK(std::isinf(frame.w[i]));
      CHECK(frame.depth_code[i] == 65535);
    }
    for (int l : frame.levels[i]) CHECK((l >= 0 && l <= 255));
  }
  CHECK(std::abs(covered - area) < perimeter / 2);
  // A pixel well inside the visible part, with its analytic depth: along the ray w (d.x, d.y, -1), z = 2y - 1 gives
  // w = 1 / (1 + 2 d.y).
  const size_t inside = at(frame, 32, 37);
  REQUIRE(frame.covered[inside] == 1);
  CHECK(frame.w[inside] == Approx(1 / (1 + 2 * ray(scene, 32.5, 37.5)[1])).epsilon(snap_epsilon));

  SECTION("beyond far") {
    // A plane with w = 6 + 4 x running from w = 2 to w = 14, far = 10: drawn exactly where w <= 10.
    const HostMesh tilted = make_mesh({{-1, -9, -2}, {2, -9, -14}, {2, 9, -14}, {-1, 9, -2}}, {{0, 1, 2}, {0, 2, 3}});
    const ReferenceFrame far_frame = render_reference(scene, tilted, 0);
    int drawn = 0;
    for (int x = 0; x < 64; ++x) {
      const Vec3 d = ray(scene, x + 0.5, 32.5);
      const double w = 6 / (1 - 4 * d[0]);  // -z = 6 + 4 x with x = w d.x
      const double centre = x + 0.5;
      if (centre < project(scene, {-1, 0, -2})[0] || centre > project(scene, {2, 0, -14})[0]) continue;  // off its ends
      if (std::abs(w - 10) < 0.05) continue;  // too close to call
      CHECK(far_frame.covered[at(far_frame, x, 32)] == (w <= 10 ? 1 : 0));
      drawn += w <= 10;
    }
    CHECK(drawn > 5);
  }
}

TEST_CASE("depth code follows docs/pipeline.md's formula") {
  // M for near 0.1, far 100: S(far) = 2^31 / 1000, log2 = 31 - 9.97 = 21.03, e = 31 - 21 = 10, and the largest M
  // with 2^(16-M) - 1 > 10 is 12 (2^4 - 1 = 15 > 10, 2^3 - 1 = 7 is not).
  CHECK(reference_depth_mantissa_bits(0.1, 100) == 12);
  // Near 1, far 10: S(far) = 2^31 / 10, log2 = 27.68, e = 4; 2^3 - 1 = 7 > 4, 2^2 - 1 = 3 is not: M = 13.
  CHECK(reference_depth_mantissa_bits(1, 10) == 13);

  for (const auto& [near, far] : {std::pair{0.1, 100.0}, std::pair{1.0, 10.0}, std::pair{3.0, 30.0}}) {
    const int m_bits = reference_depth_mantissa_bits(near, far);
    const int one = 1 << m_bits;
    // w = near: S = 2^31, e = 0, m = 0, code = 2^M - 1 (the smallest code in use). w = 2 near: e = 1, m = 0.
    CHECK(reference_depth_code(near, near, far) == one - 1);
    CHECK(reference_depth_code(2 * near, near, far) == 2 * one - 1);
    CHECK(reference_depth_code(far, near, far) < 65535);
    CHECK(reference_depth_code(far * 1.000001, near, far) == 65535);
    CHECK(reference_depth_code(std::numeric_limits<double>::infinity(), near, far) == 65535);
    CHECK(reference_depth_code(std::nan(""), near, far) == 65535);
    // Monotonic in w, with steps of relative size 2^-(M-1) always moving the code.
    uint16_t previous = reference_depth_code(near, near, far);
    for (int i = 1; i <= 4000; ++i) {
      const double w = near * std::pow(far / near, i / 4000.0);
      const uint16_t code = reference_depth_code(w, near, far);
      CHECK(code >= previous);
      previous = code;
      if (i % 100 == 0 && w * (1 + std::ldexp(1, 1 - m_bits)) <= far)
        CHECK(reference_depth_code(w * (1 + std::ldexp(1, 1 - m_bits)), near, far) > code);
    }
  }
  // Inside a binade: near 3, w 4 gives S = 0.75 * 2^31, e = 1, m = floor(1.5 * 2^13) - 2^13 = 2^12, so
  // code = 2^13 + 2^13 - 1 - 2^12 = 12287.
  CHECK(reference_depth_code(4, 3, 30) == 12287);
}

TEST_CASE("colour quantization, with and without dither, and the background is never dithered") {
  Scene scene = unlit_scene(16, 16);
  const HostMesh empty;
  scene.background = {0.25, 0.3, 1.0};
  scene.pixel_format = "rgb565";
  ReferenceFrame frame = render_reference(scene, empty, 0);
  // 0.25 * 31 = 7.75 -> 8, 0.3 * 63 = 18.9 -> 19, 31; widened: 8 * 255 / 31 = 65.8 -> 66, 19 * 255 / 63 = 76.9 -> 77.
  CHECK(frame.levels[at(frame, 3, 7)] == std::array<int, 3>{8, 19, 31});
  CHECK(frame.rgb[at(frame, 3, 7) * 3 + 0] == 66);
  CHECK(frame.rgb[at(frame, 3, 7) * 3 + 1] == 77);
  CHECK(frame.rgb[at(frame, 3, 7) * 3 + 2] == 255);
  CHECK(frame.covered[0] == 0);
  CHECK(frame.depth_code[0] == 65535);

  // Dither: red at 10.25 levels becomes floor(10.25 + d); d = (k + 0.5) / 16 for the 16 thresholds k = 0..15 of each
  // 4x4 block reaches 0.75 for k >= 12 only, so each block has 4 pixels at 11 and 12 at 10. The surface (a quad
  // filling the view, lit by ambient only) is dithered; the background is only rounded.
  scene.dither = true;
  scene.background = {10.25 / 31, 0, 0};
  frame = render_reference(scene, empty, 0);
  for (const auto& levels : frame.levels) CHECK(levels[0] == 10);
  scene.objects[0].material.ambient = scene.objects[0].material.diffuse = {10.25 / 31, 0, 0};
  HostMesh wall;
  add_quad(wall, -4, 4, -4, 4, -2, {255, 255, 255, 255});
  frame = render_reference(scene, wall, 0);
  for (int by = 0; by < 16; by += 4)
    for (int bx = 0; bx < 16; bx += 4) {
      int high = 0;
      for (int y = by; y < by + 4; ++y)
        for (int x = bx; x < bx + 4; ++x) {
          const int l = frame.levels[at(frame, x, y)][0];
          CHECK((l == 10 || l == 11));
          high += l == 11;
        }
      CHECK(high == 4);
    }
  // 888 formats are never dithered.
  scene.pixel_format = "xrgb8888";
  frame = render_reference(scene, empty, 0);
  for (const auto& levels : frame.levels) CHECK(levels[0] == level(10.25 / 31, 255));
}

TEST_CASE("bad input is refused with a ToolError") {
  Scene scene = unlit_scene(8, 8);
  CHECK_THROWS_AS(render_reference(scene, make_mesh({{0, 0, -1}}, {{0, 0, 1}}), 0), ToolError);
  HostMesh missing_normals = make_mesh({{0, 0, -1}, {1, 0, -1}, {0, 1, -1}}, {{0, 1, 2}});
  missing_normals.normals.pop_back();
  CHECK_THROWS_AS(render_reference(scene, missing_normals, 0), ToolError);
  scene.pixel_format = "rgb444";
  CHECK_THROWS_AS(render_reference(scene, HostMesh{}, 0), ToolError);
  scene = unlit_scene(0, 8);
  CHECK_THROWS_AS(render_reference(scene, HostMesh{}, 0), ToolError);
}
