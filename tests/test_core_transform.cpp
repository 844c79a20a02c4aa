// SPDX-License-Identifier: MIT
// Transforms against GLM in double precision: model matrices, lookAt, perspective, normal matrix, projection.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "fixel/linalg.h"
#include "fixel/transform.h"

using namespace fixel;

namespace {
q16 q(double v) { return q16::from_raw(int32_t(std::lround(v * 65536))); }
vec3 v3(double x, double y, double z) { return {q(x), q(y), q(z)}; }
Angle degrees(double d) { return Angle{uint32_t(uint64_t(std::llround(d / 360.0 * 4294967296.0)) & 0xFFFFFFFFu)}; }
double value(q16 v) { return v.raw / 65536.0; }

// Largest absolute difference between a fixel matrix and a GLM one (GLM is column-major: g[col][row]).
double difference(const mat4& m, const glm::dmat4& g) {
  double worst = 0;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) worst = std::max(worst, std::abs(value(m.m[r][c]) - g[c][r]));
  return worst;
}
// The same for an Affine: its 3×3 (mantissas · 2^exponent / 2^30) and its Q31.32 translation.
double difference(const Affine& a, const glm::dmat4& g) {
  double worst = 0;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(std::ldexp(a.m[r][c], a.exponent - 30) - g[c][r]));
    worst = std::max(worst, std::abs(std::ldexp(double(a.t[r]), -32) - g[3][r]));
  }
  return worst;
}
}  // namespace

TEST_CASE("rotate, scale, translate and their products match GLM to 30 bits") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-720, 720), s(0.1, 4), t(-50, 50);
  double worst_entry = 0, worst_point = 0;
  for (int i = 0; i < 2000; ++i) {
    const double ax = angle(rng), ay = angle(rng), az = angle(rng);
    // The inputs as firmware_core holds them (Q15.16), so that the comparison sees only the arithmetic.
    const vec3 fs = v3(s(rng), s(rng), s(rng)), ft = v3(t(rng), t(rng), t(rng));
    const glm::dvec3 sc(value(fs.x), value(fs.y), value(fs.z)), tr(value(ft.x), value(ft.y), value(ft.z));
    const Affine m = translate(ft) * rotate_z(degrees(az)) * rotate_y(degrees(ay)) * rotate_x(degrees(ax)) * scale(fs);
    glm::dmat4 g = glm::translate(glm::dmat4(1), tr);
    g = glm::rotate(g, glm::radians(az), glm::dvec3(0, 0, 1));
    g = glm::rotate(g, glm::radians(ay), glm::dvec3(0, 1, 0));
    g = glm::rotate(g, glm::radians(ax), glm::dvec3(1, 0, 0));
    g = glm::scale(g, sc);
    // Each sine within 4e-9 and each product's mantissa rounded once to 30 bits: a few 2^-30 times the scale (4).
    const double measured = difference(m, g);
    worst_entry = std::max(worst_entry, measured);
    const vec3 fp = v3(t(rng), t(rng), t(rng));
    const glm::dvec4 p(value(fp.x), value(fp.y), value(fp.z), 1);
    const vec3 out = transform_point(m, fp);
    const glm::dvec4 gp = g * p;
    // The entries' errors times the coordinates, and the output's rounding.
    const double bound = measured * (std::abs(p.x) + std::abs(p.y) + std::abs(p.z) + 1) + 0.5 / 65536;
    worst_point = std::max({worst_point, (std::abs(value(out.x) - gp.x) - bound) * 65536,
                            (std::abs(value(out.y) - gp.y) - bound) * 65536,
                            (std::abs(value(out.z) - gp.z) - bound) * 65536});
  }
  WARN("worst entry " << worst_entry << ", worst point " << worst_point << " steps of Q15.16 beyond its bound");
  REQUIRE(worst_entry < 5e-8);  // measured 2.7e-8
  REQUIRE(worst_point < 1e-3);  // within the bound but for the last products' own roundings
}

TEST_CASE("the view (model_view of the identity) and perspective match glm::lookAt and glm::perspective") {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> pos(-20, 20), fov(5, 170), nearv(0.05, 2);
  double worst_view = 0;
  for (int i = 0; i < 2000; ++i) {
    const glm::dvec3 eye(pos(rng), pos(rng), pos(rng)), target(pos(rng), pos(rng), pos(rng));
    if (glm::length(target - eye) < 0.5) continue;
    const glm::dvec3 up(0, 1, 0);
    if (std::abs(glm::dot(glm::normalize(target - eye), up)) > 0.99) continue;
    const glm::dmat4 g = glm::lookAt(eye, target, up);
    const View view = make_view(v3(eye.x, eye.y, eye.z), v3(target.x, target.y, target.z), v3(0, 1, 0));
    // The inputs as firmware_core holds them, so that the comparison sees only the arithmetic.
    const glm::dmat4 gq = glm::lookAt(glm::dvec3(value(q(eye.x)), value(q(eye.y)), value(q(eye.z))),
                                      glm::dvec3(value(q(target.x)), value(q(target.y)), value(q(target.z))), up);
    // Rotation rows are unit vectors in Q1.30; the translation is their dot with −eye, to a step of Q31.32.
    worst_view = std::max(worst_view, difference(model_view(view, translate({})), gq) / (1 + glm::length(eye)));
    REQUIRE(difference(to_mat4(model_view(view, translate({}))), g) < 1e-4 * (1 + glm::length(eye)));

    const double fovy = fov(rng), n = nearv(rng), f = n * (2 + 100 * (i % 7));
    const int w = 64 + i % 500, h = 48 + i % 300;
    const glm::dmat4 gp = glm::perspective(glm::radians(fovy), double(w) / h, n, f);
    const mat4 p = perspective(degrees(fovy), w, h, q(n), q(f));
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) REQUIRE(std::abs(value(p.m[r][c]) - gp[c][r]) < 2e-4 * (1 + std::abs(gp[c][r])));
  }
  WARN("view: worst difference " << worst_view << " relative to 1 + |eye|");
  REQUIRE(worst_view < 5e-9);  // measured 2.5e-9
}

TEST_CASE("matrix products whose partial sums pass int64 come out as the exact sum rounds and saturates") {
  // Entries at the ends of int32: each product is up to 2^62, so four of them summed in int64 would overflow.
  const q16 lo = q16::from_raw(int32_min), hi = q16::from_raw(int32_max);
  mat4 a{};
  for (int j = 0; j < 4; ++j) a.m[0][j] = lo;  // row 0: four products of 2^62 = 2^64
  a.m[1][0] = a.m[1][1] = lo;  // row 1: 2·2^62 − 2·(2^62 − 2^31) = 2^32
  a.m[1][2] = a.m[1][3] = hi;
  const vec4 v{lo, lo, lo, lo};
  const vec4 r = a * v;
  REQUIRE(r.x.raw == int32_max);  // 2^64 / 2^16 saturated
  REQUIRE(r.y.raw == 65536);      // 2^32 / 2^16, exactly
  mat4 b{};
  for (int k = 0; k < 4; ++k) b.m[k][0] = lo;
  const mat4 p = a * b;
  REQUIRE(p.m[0][0].raw == int32_max);
  REQUIRE(p.m[1][0].raw == 65536);
}

TEST_CASE("model_view places a mesh beside a camera far from the origin as precisely as beside one at the origin") {
  // The camera anywhere within ±32,000 units, the mesh's origin within 5 units of it, turned and scaled: the
  // model-view's translation (where the mesh is) is exact but for one rounding, however far both are from the origin.
  std::mt19937 rng(10);
  std::uniform_real_distribution<double> far(-32000, 32000), near(-5, 5), angle(-180, 180), s(0.2, 3);
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    const glm::dvec3 eye(far(rng), far(rng), far(rng));
    const glm::dvec3 target = eye + glm::dvec3(near(rng), near(rng), near(rng));
    if (glm::length(target - eye) < 0.5 || std::abs(glm::normalize(target - eye).y) > 0.99) continue;
    const glm::dvec3 t = eye + glm::dvec3(near(rng), near(rng), near(rng));
    const double ay = angle(rng), sc = s(rng);
    // The inputs as firmware_core holds them, so that the comparison sees only the arithmetic.
    const vec3 fe = v3(eye.x, eye.y, eye.z), ft = v3(target.x, target.y, target.z), fo = v3(t.x, t.y, t.z);
    const glm::dvec3 qe(value(fe.x), value(fe.y), value(fe.z)), qt(value(ft.x), value(ft.y), value(ft.z)),
        qo(value(fo.x), value(fo.y), value(fo.z));
    const vec3 fs = v3(sc, sc, sc);
    const Affine model = translate(fo) * rotate_y(degrees(ay)) * scale(fs);
    const Affine mv = model_view(make_view(fe, ft, v3(0, 1, 0)), model);
    // glm's lookAt cancels two products of 17,000 units: it is done here as R · (t − eye), as firmware_core does.
    const glm::dmat4 look = glm::lookAt(qe, qt, glm::dvec3(0, 1, 0));
    glm::dmat4 g = glm::translate(glm::dmat4(glm::dmat3(look)), qo - qe);
    g = glm::rotate(g, glm::radians(ay), glm::dvec3(0, 1, 0));
    g = glm::scale(g, glm::dvec3(value(fs.x)));
    worst = std::max(worst, difference(mv, g));
  }
  WARN("worst difference " << worst);
  REQUIRE(worst < 4e-8);  // measured 1.9e-8: the cosines' few steps of Q1.30 times the scale, up to 3
}

TEST_CASE("a point light lands where a mesh vertex at the same world point lands") {
  // Lights and vertices are both placed to within a step, so the vector from a surface to a light nearby keeps its
  // direction.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> far(-20000, 20000), near(-3, 3), angle(-180, 180);
  int32_t worst = 0;
  for (int i = 0; i < 2000; ++i) {
    const glm::dvec3 eye(far(rng), far(rng), far(rng));
    const vec3 fe = v3(eye.x, eye.y, eye.z);
    const View view = make_view(fe, v3(eye.x + near(rng), eye.y - 4, eye.z + near(rng)), v3(0, 1, 0));
    const vec3 origin = v3(eye.x + near(rng), eye.y + near(rng), eye.z + near(rng));
    const Affine model = translate(origin) * rotate_y(degrees(angle(rng)));
    const vec3 vertex = v3(near(rng), near(rng), near(rng));  // model space
    const vec3 world = transform_point(model, vertex);
    const vec3 by_mesh = transform_point(model_view(view, model), vertex);
    const vec3 by_light = to_eye_space(view, world);
    worst = std::max({worst, std::abs(by_mesh.x.raw - by_light.x.raw), std::abs(by_mesh.y.raw - by_light.y.raw),
                      std::abs(by_mesh.z.raw - by_light.z.raw)});
  }
  // The world point's own rounding turned, and each path's output rounding: measured 1 step (it was 3 when the
  // model-view was rounded to Q15.16).
  WARN("worst " << worst << " steps of Q15.16");
  REQUIRE(worst <= 1);
}

TEST_CASE("normal matrix is the inverse-transpose under non-uniform scale, up to a positive factor") {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> angle(-180, 180), s(0.05, 20), any(-1, 1);
  for (int i = 0; i < 2000; ++i) {
    const double ax = angle(rng), ay = angle(rng);
    glm::dvec3 sc(s(rng), s(rng), s(rng));
    if (i % 5 == 0) sc.x = -sc.x;  // a mirror flips the determinant: normals must still point outward
    const mat4 m = to_mat4(rotate_y(degrees(ay)) * rotate_x(degrees(ax)) * scale(v3(sc.x, sc.y, sc.z)));
    glm::dmat4 g = glm::rotate(glm::dmat4(1), glm::radians(ay), glm::dvec3(0, 1, 0));
    g = glm::rotate(g, glm::radians(ax), glm::dvec3(1, 0, 0));
    g = glm::scale(g, sc);
    const glm::dmat3 expected = glm::transpose(glm::inverse(glm::dmat3(g)));
    const NormalMatrix nm = normal_matrix(m);
    const glm::dvec3 n = glm::normalize(glm::dvec3(any(rng), any(rng), any(rng)));
    const glm::dvec3 e = glm::normalize(expected * n);
    glm::dvec3 got(0);
    for (int r = 0; r < 3; ++r)
      got[r] = (nm.m[r][0].raw * n.x + nm.m[r][1].raw * n.y + nm.m[r][2].raw * n.z) / 1073741824.0;
    got = glm::normalize(got);
    REQUIRE(glm::dot(got, e) > 1 - 1e-6);
  }
}

TEST_CASE("mesh_transform dequantizes exactly into eye space") {
  MeshHeader h{};
  h.center[0] = 65536 * 2;
  h.center[1] = -65536 / 2;
  h.center[2] = 0;
  h.position_exponent = -14;
  const Affine mv = translate(v3(0.25, 0, -3)) * rotate_y(degrees(30));
  const MeshTransform t = mesh_transform(mv, h);
  const glm::dmat4 g = glm::rotate(glm::translate(glm::dmat4(1), glm::dvec3(0.25, 0, -3)), glm::radians(30.0),
                                   glm::dvec3(0, 1, 0));
  const int16_t qs[3][3] = {{16384, -16384, 77}, {-32767, 0, 32767}, {1, 2, 3}};
  for (const auto& qv : qs) {
    const EyePoint e = transform_quantized(t, qv);
    const glm::dvec4 model(2 + qv[0] / 16384.0, -0.5 + qv[1] / 16384.0, qv[2] / 16384.0, 1);
    const glm::dvec4 ge = g * model;
    // The sine's few steps of Q1.30 times the coordinates (up to 4 units), and a step of Q31.32.
    REQUIRE(std::abs(std::ldexp(double(e.x), -32) - ge.x) < 2e-8);
    REQUIRE(std::abs(std::ldexp(double(e.y), -32) - ge.y) < 2e-8);
    REQUIRE(std::abs(std::ldexp(double(e.z), -32) - ge.z) < 2e-8);
  }
}

TEST_CASE("to_screen follows the viewport convention with row 0 at the top") {
  const Projection p = make_projection(degrees(60), 320, 240, q(1), q(10));
  // The centre of the view maps to the centre of the screen; up in clip space is up on the screen (smaller y).
  const ScreenPos c = to_screen(p, ClipPos{q(0), q(0), q(2)});
  REQUIRE(c.x == 160 * 256);
  REQUIRE(c.y == 120 * 256);
  // Clip x = y = w: ClipPos holds eye units, clip x = p00·x (exact to 2^-16 here, a tenth of a 1/256 pixel).
  const ScreenPos top_right = to_screen(p, ClipPos{q(2 / value(p.p00)), q(2 / value(p.p11)), q(2)});
  REQUIRE(std::abs(top_right.x - 320 * 256) <= 1);
  REQUIRE(std::abs(top_right.y) <= 1);
  REQUIRE(c.s == (1u << 30));  // s = near / w = 1/2 in Q1.31
  const ScreenPos at_near = to_screen(p, ClipPos{q(0), q(0), q(1)});
  REQUIRE(at_near.s == (1u << 31));
}

TEST_CASE("to_screen from a Q31.32 eye point is within 2^-15 pixel of exact before it rounds") {
  // Random eye points in the frustum of random cameras and targets: each screen coordinate is the exact one
  // rounded, but for those within 2^-15 pixel of a rounding boundary (docs/pipeline.md, "Fixed-point formats").
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> fov(5, 170), unit(-1, 1), depth(0.1, 1000);
  const double tolerance = 256.0 / 32768;  // 2^-15 pixel in 1/256 pixels
  size_t coordinates = 0, exact = 0;
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const int width = 16 + int(rng() % 4081), height = 16 + int(rng() % 4081);
    const double fovy = fov(rng), near = 0.05;
    const Projection p = make_projection(degrees(fovy), width, height, q(near), q(2000));
    const double w = std::max(near, depth(rng)), cot = 1 / std::tan(glm::radians(fovy) / 2);
    const double x = unit(rng) * w / (cot * height / width), y = unit(rng) * w / cot;  // on screen
    const EyePoint e{std::llround(std::ldexp(x, 32)), std::llround(std::ldexp(y, 32)), -std::llround(std::ldexp(w, 32))};
    const double ex = std::ldexp(double(e.x), -32), ey = std::ldexp(double(e.y), -32), ew = -std::ldexp(double(e.z), -32);
    const double sx = (ex / ew * cot * height / width + 1) * width * 128, sy = (1 - ey / ew * cot) * height * 128;
    const ScreenPos s = to_screen(p, e);
    for (const auto& [got, want] : {std::pair{s.x, sx}, std::pair{s.y, sy}}) {
      ++coordinates;
      const double off = std::abs(got - want);
      worst = std::max(worst, off - 0.5);
      if (got == std::floor(want + 0.5)) ++exact;
      INFO("target " << width << "x" << height << ", fovy " << fovy << ", eye " << ex << ", " << ey << ", " << -ew
                     << ": got " << got << ", exact " << want);
      REQUIRE(off <= 0.5 + tolerance);
    }
  }
  WARN(exact << " of " << coordinates << " coordinates rounded exactly; the worst beyond half a step: " << worst
             << " of 1/256 pixel");
  REQUIRE(double(exact) / double(coordinates) > 0.999);
}

TEST_CASE("mesh_transform past its shifts' ranges: a mesh of 8192-unit steps and one within a step of Q15.16") {
  // Quantization step 2^15 units at scale 1/4: the sum needs 2^18, three more than the left shift's 15, which the
  // mantissas take. Step 2^-30 at scale 2^-10: a right shift of 37, six past 31, which the mantissas lose.
  MeshHeader big{}, tiny{};
  big.position_exponent = 15;
  tiny.position_exponent = -30;
  const MeshTransform b = mesh_transform(scale(v3(0.25, 0.25, 0.25)), big);
  const MeshTransform t = mesh_transform(scale(v3(1.0 / 1024, 1.0 / 1024, 1.0 / 1024)), tiny);
  REQUIRE(b.left == 15);
  REQUIRE(t.shift == 31);
  const int16_t qs[3][3] = {{1, -1, 0}, {-1, 3, 1}, {0, 0, -2}};
  for (const auto& q : qs) {
    const EyePoint e = transform_quantized(b, q);
    CHECK(e.x == int64_t{q[0]} * 8192 * (int64_t{1} << 32));  // 2^15 · 1/4 units, exactly
    CHECK(e.y == int64_t{q[1]} * 8192 * (int64_t{1} << 32));
    CHECK(e.z == int64_t{q[2]} * 8192 * (int64_t{1} << 32));
    const int16_t fine[3] = {int16_t(q[0] * 10000), int16_t(q[1] * 10000), int16_t(q[2] * 5000)};
    const EyePoint f = transform_quantized(t, fine);
    // q · 2^-40 units is q · 2^-8 in Q31.32: within a step.
    CHECK(std::abs(double(f.x) - fine[0] / 256.0) <= 1);
    CHECK(std::abs(double(f.y) - fine[1] / 256.0) <= 1);
    CHECK(std::abs(double(f.z) - fine[2] / 256.0) <= 1);
  }
}

TEST_CASE("frustum_within: the frustum's far corners against a bound") {
  // fovy 60° at 320×240: p11 = 1.73, p00 = 1.30; the far corners are at far / p00 and far / p11 sideways.
  const Projection normal = make_projection(degrees(60), 320, 240, q(1), q(10));
  REQUIRE(frustum_within(normal, int64_t{1} << 30));
  REQUIRE_FALSE(frustum_within(make_projection(degrees(60), 320, 240, q(1), q(20000)), int64_t{1} << 30));
  // fovy 170° (p11 = 0.087): a far plane of 1000 units reaches 11,430 units up and 15,240 across (aspect 4/3).
  const Projection wide = make_projection(degrees(170), 320, 240, q(1), q(1000));
  REQUIRE(frustum_within(wide, int64_t{16000} << 16));
  REQUIRE_FALSE(frustum_within(wide, int64_t{15000} << 16));
}
