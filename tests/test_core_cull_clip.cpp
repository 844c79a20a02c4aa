// SPDX-License-Identifier: MIT
// Cull and clip: the bounding-sphere test never drops what could be seen, outcodes say the truth, and clipping keeps
// exactly the part in front of the near plane and inside the guard band, with attributes still linear.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <glm/glm.hpp>

#include "fixel/clip.h"
#include "fixel/cull.h"

using namespace fixel;

namespace {
q16 q(double v) { return q16::from_raw(int32_t(std::lround(v * 65536))); }
double value(q16 v) { return v.raw / 65536.0; }
Angle degrees(double d) { return Angle{uint32_t(uint64_t(std::llround(d / 360.0 * 4294967296.0)) & 0xFFFFFFFFu)}; }
}  // namespace

TEST_CASE("the bounding-sphere test: outside and inside only when true, and always when clearly so") {
  const Projection p = make_projection(degrees(60), 320, 240, q(1), q(10));
  const double tx = 1 / value(p.p00), ty = 1 / value(p.p11);  // half-width and half-height of the view at w = 1
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> c(-15, 15), r(0.01, 3);
  int rejected = 0, inside = 0;
  for (int i = 0; i < 100000; ++i) {
    const double x = c(rng), y = c(rng), z = -std::abs(c(rng)) * 1.2 + 3, radius = r(rng);
    // Signed distances to the six planes (positive inside), in double.
    const double w = -z;
    const double d[6] = {w - 1, 10 - w, (x + tx * w) / std::hypot(1, tx), (tx * w - x) / std::hypot(1, tx),
                         (y + ty * w) / std::hypot(1, ty), (ty * w - y) / std::hypot(1, ty)};
    double worst = d[0];
    for (double v : d) worst = std::min(worst, v);
    const SphereSide side = classify_sphere(p, {q(x), q(y), q(z)}, q(radius));
    REQUIRE((side == SphereSide::outside) == sphere_outside_frustum(p, {q(x), q(y), q(z)}, q(radius)));
    if (side == SphereSide::outside) {
      ++rejected;
      REQUIRE(worst < -radius + 1e-3);  // truly outside one plane (up to the fixed-point step)
    }
    if (side == SphereSide::inside) {
      ++inside;
      REQUIRE(worst > radius - 1e-3);  // truly inside every plane
    }
    if (worst < -radius - 1e-3) REQUIRE(side == SphereSide::outside);
    if (worst > radius + 1e-3) REQUIRE(side == SphereSide::inside);
  }
  REQUIRE(rejected > 10000);
  REQUIRE(inside > 1000);
}

TEST_CASE("stretch_bound bounds the spectral norm, tightly for rotations and scales") {
  std::mt19937 rng(37);
  std::uniform_real_distribution<double> u(-1, 1), turn(0, 360), size(0.01, 100);
  for (int i = 0; i < 20000; ++i) {
    const bool shear = i % 2 == 1;
    const double s = size(rng);
    mat4 m = to_mat4(rotate_y(degrees(turn(rng))) * rotate_x(degrees(turn(rng))) * scale({q(s), q(s), q(s)}));
    if (shear)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m.m[r][c] = q(u(rng) * s);
    // Spectral norm in double: the square root of MᵀM's largest eigenvalue, by power iteration.
    glm::dmat3 a;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) a[c][r] = value(m.m[r][c]);
    const glm::dmat3 g = glm::transpose(a) * a;
    glm::dvec3 v(1, 0.5, 0.25);
    for (int k = 0; k < 200; ++k) v = glm::normalize(g * v);
    const double norm = std::sqrt(glm::length(g * v));
    const double bound = value(stretch_bound(m));
    INFO("scale " << s << (shear ? " sheared" : ""));
    REQUIRE(bound >= norm * (1 - 1e-9));
    if (!shear) REQUIRE(bound <= norm * (1 + 1e-4) + 1e-3);
  }
}

TEST_CASE("outcodes match the clip-space inequalities, also where clip coordinates leave Q15.16") {
  // ClipPos holds eye units; clip x = p00·x rounded once to Q.16 (as round_shift rounds: half up), not saturated. At
  // fovy 10° p00 is 11.4: eye x of ±30,000 is clip x of ±343,000, past Q15.16, inside the guard band for w > 20,200.
  struct Case {
    double fovy, coordinate, w_low, w_high;
  };
  for (const Case k : {Case{70, 200, -5, 80}, Case{10, 30000, -5, 32000}}) {
    const Projection p = make_projection(degrees(k.fovy), 200, 100, q(0.5), q(k.w_high * 0.6));
    const GuardBand g = make_guard_band(200, 100);
    std::mt19937 rng(32);
    std::uniform_real_distribution<double> u(-k.coordinate, k.coordinate), wd(k.w_low, k.w_high);
    int beyond_q16 = 0;
    for (int i = 0; i < 100000; ++i) {
      const ClipPos c{q(u(rng)), q(u(rng)), q(wd(rng))};
      const auto clip = [](q16 factor, q16 v) { return std::floor(double(factor.raw) * v.raw / 65536.0 + 0.5) / 65536; };
      const double x = clip(p.p00, c.x), y = clip(p.p11, c.y), w = value(c.w);
      beyond_q16 += std::abs(x) >= 32768;
      const uint16_t code = outcode(p, g, c);
      REQUIRE(bool(code & outside_near) == (w < 0.5));
      REQUIRE(bool(code & outside_far) == (w > value(p.far)));
      REQUIRE(bool(code & outside_left) == (x < -w));
      REQUIRE(bool(code & outside_right) == (x > w));
      REQUIRE(bool(code & outside_bottom) == (y < -w));
      REQUIRE(bool(code & outside_top) == (y > w));
      const double kx = value(g.kx), ky = value(g.ky);
      REQUIRE(bool(code & outside_guard) == (std::abs(x) > kx * w || std::abs(y) > ky * w));
    }
    REQUIRE((k.coordinate < 1000 || beyond_q16 > 50000));
  }
}

TEST_CASE("clipping keeps the part in front of the near plane and inside the guard band, attributes linear") {
  const Projection p = make_projection(degrees(60), 320, 240, q(1), q(100));
  const GuardBand g = make_guard_band(320, 240);
  std::mt19937 rng(33);
  std::uniform_real_distribution<double> u(-80, 80), wd(-20, 60);
  int clipped = 0;
  for (int i = 0; i < 50000; ++i) {
    ClipVertex in[3];
    for (auto& v : in) {
      v.clip = {q(u(rng)), q(u(rng)), q(wd(rng))};
      // An attribute that is a linear function of the clip position (eye units): clipping must keep it so.
      v.attr[0] = saturate32(int64_t{v.clip.x.raw} + 2 * int64_t{v.clip.y.raw} - v.clip.w.raw);
    }
    ClippedVertex out[max_clip_vertices];
    const int n = clip_triangle(in, out, outside_near | outside_guard, p, g, 1);
    REQUIRE(n <= max_clip_vertices);
    REQUIRE((n == 0 || n >= 3));
    if (n != 3) ++clipped;
    for (int k = 0; k < n; ++k) {
      const ClipVertex& v = out[k].vertex;
      const double x = value(v.clip.x), y = value(v.clip.y), w = value(v.clip.w);  // eye units
      REQUIRE(w >= 1.0);
      REQUIRE(std::abs(x * value(p.p00)) <= value(g.kx) * w + 1e-3);
      REQUIRE(std::abs(y * value(p.p11)) <= value(g.ky) * w + 1e-3);
      REQUIRE(std::abs(v.attr[0] / 65536.0 - (x + 2 * y - w)) < 1e-3);
      // A corner is one of the triangle's own, unchanged; a new vertex is not.
      if (out[k].corner >= 0) REQUIRE(v.clip.w == in[out[k].corner].clip.w);
      if (out[k].corner >= 0) REQUIRE(v.clip.x == in[out[k].corner].clip.x);
    }
    bool all_inside = true;
    for (const auto& v : in)
      all_inside = all_inside && (outcode(p, g, v.clip) & (outside_near | outside_guard)) == 0;
    if (all_inside) {
      REQUIRE(n == 3);
      for (int k = 0; k < 3; ++k) REQUIRE(out[k].corner == k);
    }
  }
  REQUIRE(clipped > 1000);
}
