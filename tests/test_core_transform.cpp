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
}  // namespace

TEST_CASE("rotate, scale, translate and their products match GLM") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-720, 720), s(0.1, 4), t(-50, 50);
  for (int i = 0; i < 2000; ++i) {
    const double ax = angle(rng), ay = angle(rng), az = angle(rng);
    const glm::dvec3 sc(s(rng), s(rng), s(rng)), tr(t(rng), t(rng), t(rng));
    const mat4 m = translate(v3(tr.x, tr.y, tr.z)) * rotate_z(degrees(az)) * rotate_y(degrees(ay)) *
                   rotate_x(degrees(ax)) * scale(v3(sc.x, sc.y, sc.z));
    glm::dmat4 g = glm::translate(glm::dmat4(1), tr);
    g = glm::rotate(g, glm::radians(az), glm::dvec3(0, 0, 1));
    g = glm::rotate(g, glm::radians(ay), glm::dvec3(0, 1, 0));
    g = glm::rotate(g, glm::radians(ax), glm::dvec3(1, 0, 0));
    g = glm::scale(g, sc);
    // Each rotation entry is within 1.5e-6 + 2^-17; the products add up a few such errors times the scale.
    const double entry_bound = 4 * 4 * (1.5e-6 + 1.0 / 131072);
    const double measured = difference(m, g);
    REQUIRE(measured < entry_bound);
    const glm::dvec4 p(t(rng), t(rng), t(rng), 1);
    const vec3 fp = transform_point(m, v3(p.x, p.y, p.z));
    const glm::dvec4 gp = g * p;
    // Entry errors times the coordinates, the input's rounding through the matrix, and the output's rounding.
    const double bound = measured * (std::abs(p.x) + std::abs(p.y) + std::abs(p.z) + 1) + 14 * 0.5 / 65536;
    REQUIRE(std::abs(value(fp.x) - gp.x) < bound);
    REQUIRE(std::abs(value(fp.y) - gp.y) < bound);
    REQUIRE(std::abs(value(fp.z) - gp.z) < bound);
    const vec3 fv = transform_vector(m, v3(p.x, p.y, p.z));
    const glm::dvec4 gv = g * glm::dvec4(p.x, p.y, p.z, 0);
    REQUIRE(std::abs(value(fv.x) - gv.x) < bound);
    REQUIRE(std::abs(value(fv.y) - gv.y) < bound);
  }
}

TEST_CASE("the view (model_view of the identity) and perspective match glm::lookAt and glm::perspective") {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> pos(-20, 20), fov(5, 170), nearv(0.05, 2);
  for (int i = 0; i < 2000; ++i) {
    const glm::dvec3 eye(pos(rng), pos(rng), pos(rng)), target(pos(rng), pos(rng), pos(rng));
    if (glm::length(target - eye) < 0.5) continue;
    const glm::dvec3 up(0, 1, 0);
    if (std::abs(glm::dot(glm::normalize(target - eye), up)) > 0.99) continue;
    const glm::dmat4 g = glm::lookAt(eye, target, up);
    const View view = make_view(v3(eye.x, eye.y, eye.z), v3(target.x, target.y, target.z), v3(0, 1, 0));
    const mat4 m = model_view(view, identity());
    // Rotation rows are unit vectors rounded from Q1.30 to Q15.16; the translation is their dot with −eye.
    REQUIRE(difference(m, g) < 1e-4 * (1 + glm::length(eye)));

    const double fovy = fov(rng), n = nearv(rng), f = n * (2 + 100 * (i % 7));
    const int w = 64 + i % 500, h = 48 + i % 300;
    const glm::dmat4 gp = glm::perspective(glm::radians(fovy), double(w) / h, n, f);
    const mat4 p = perspective(degrees(fovy), w, h, q(n), q(f));
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) REQUIRE(std::abs(value(p.m[r][c]) - gp[c][r]) < 2e-4 * (1 + std::abs(gp[c][r])));
  }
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
    const mat4 model = translate(fo) * rotate_y(degrees(ay)) * scale(v3(sc, sc, sc));
    const mat4 mv = model_view(make_view(fe, ft, v3(0, 1, 0)), model);
    glm::dmat4 g = glm::lookAt(qe, qt, glm::dvec3(0, 1, 0)) * glm::translate(glm::dmat4(1), qo);
    g = glm::rotate(g, glm::radians(ay), glm::dvec3(0, 1, 0));
    g = glm::scale(g, glm::dvec3(sc));
    for (int r = 0; r < 3; ++r) REQUIRE(std::abs(value(mv.m[r][3]) - g[3][r]) < 1e-4);  // glm's lookAt: ~0.1 off
    REQUIRE(difference(mv, g) < 1e-4 * 4);
  }
}

TEST_CASE("a point light lands where a mesh vertex at the same world point lands") {
  // Lights and vertices carry the same rounding, so the vector from a surface to a light nearby keeps its direction.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> far(-20000, 20000), near(-3, 3), angle(-180, 180);
  for (int i = 0; i < 2000; ++i) {
    const glm::dvec3 eye(far(rng), far(rng), far(rng));
    const vec3 fe = v3(eye.x, eye.y, eye.z);
    const View view = make_view(fe, v3(eye.x + near(rng), eye.y - 4, eye.z + near(rng)), v3(0, 1, 0));
    const vec3 origin = v3(eye.x + near(rng), eye.y + near(rng), eye.z + near(rng));
    const mat4 model = translate(origin) * rotate_y(degrees(angle(rng)));
    const vec3 vertex = v3(near(rng), near(rng), near(rng));  // model space
    const vec3 world = transform_point(model, vertex);
    const vec3 by_mesh = transform_point(model_view(view, model), vertex);
    const vec3 by_light = to_eye_space(view, model, world);
    // model·vertex and model_view·vertex each round once more than the light's path: measured at most 3 steps.
    REQUIRE(std::abs(by_mesh.x.raw - by_light.x.raw) <= 4);
    REQUIRE(std::abs(by_mesh.y.raw - by_light.y.raw) <= 4);
    REQUIRE(std::abs(by_mesh.z.raw - by_light.z.raw) <= 4);
  }
}

TEST_CASE("normal matrix is the inverse-transpose under non-uniform scale, up to a positive factor") {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> angle(-180, 180), s(0.05, 20), any(-1, 1);
  for (int i = 0; i < 2000; ++i) {
    const double ax = angle(rng), ay = angle(rng);
    glm::dvec3 sc(s(rng), s(rng), s(rng));
    if (i % 5 == 0) sc.x = -sc.x;  // a mirror flips the determinant: normals must still point outward
    const mat4 m = rotate_y(degrees(ay)) * rotate_x(degrees(ax)) * scale(v3(sc.x, sc.y, sc.z));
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
  const mat4 mv = translate(v3(0.25, 0, -3)) * rotate_y(degrees(30));
  const MeshTransform t = mesh_transform(mv, h);
  const glm::dmat4 g = glm::rotate(glm::translate(glm::dmat4(1), glm::dvec3(0.25, 0, -3)), glm::radians(30.0),
                                   glm::dvec3(0, 1, 0));
  const int16_t qs[3][3] = {{16384, -16384, 77}, {-32767, 0, 32767}, {1, 2, 3}};
  for (const auto& qv : qs) {
    const vec3 e = transform_quantized(t, qv);
    const glm::dvec4 model(2 + qv[0] / 16384.0, -0.5 + qv[1] / 16384.0, qv[2] / 16384.0, 1);
    const glm::dvec4 ge = g * model;
    REQUIRE(std::abs(value(e.x) - ge.x) < 1e-4);
    REQUIRE(std::abs(value(e.y) - ge.y) < 1e-4);
    REQUIRE(std::abs(value(e.z) - ge.z) < 1e-4);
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
