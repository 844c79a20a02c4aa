// Cull and clip: the bounding-sphere test never drops what could be seen, outcodes say the truth, and clipping keeps
// exactly the part in front of the near plane and inside the guard band, with attributes still linear.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "fixel/clip.h"
#include "fixel/cull.h"

using namespace fixel;

namespace {
q16 q(double v) { return q16::from_raw(int32_t(std::lround(v * 65536))); }
double value(q16 v) { return v.raw / 65536.0; }
Angle degrees(double d) { return Angle{uint32_t(uint64_t(std::llround(d / 360.0 * 4294967296.0)) & 0xFFFFFFFFu)}; }
}  // namespace

TEST_CASE("the bounding-sphere test rejects only spheres wholly outside the frustum, and those clearly outside") {
  const Projection p = make_projection(degrees(60), 320, 240, q(1), q(10));
  const double tx = 1 / value(p.p00), ty = 1 / value(p.p11);  // half-width and half-height of the view at w = 1
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> c(-15, 15), r(0.01, 3);
  int rejected = 0;
  for (int i = 0; i < 100000; ++i) {
    const double x = c(rng), y = c(rng), z = -std::abs(c(rng)) * 1.2 + 3, radius = r(rng);
    // Signed distances to the six planes (positive inside), in double.
    const double w = -z;
    const double d[6] = {w - 1, 10 - w, (x + tx * w) / std::hypot(1, tx), (tx * w - x) / std::hypot(1, tx),
                         (y + ty * w) / std::hypot(1, ty), (ty * w - y) / std::hypot(1, ty)};
    double worst = d[0];
    for (double v : d) worst = std::min(worst, v);
    const bool outside = sphere_outside_frustum(p, {q(x), q(y), q(z)}, q(radius));
    if (outside) {
      ++rejected;
      REQUIRE(worst < -radius + 1e-3);  // truly outside one plane (up to the fixed-point step)
    }
    if (worst < -radius - 1e-3) REQUIRE(outside);
  }
  REQUIRE(rejected > 10000);
}

TEST_CASE("outcodes match the clip-space inequalities") {
  const Projection p = make_projection(degrees(70), 200, 100, q(0.5), q(50));
  const GuardBand g = make_guard_band(200, 100);
  std::mt19937 rng(32);
  std::uniform_real_distribution<double> u(-200, 200), wd(-5, 80);
  for (int i = 0; i < 100000; ++i) {
    const ClipPos c{q(u(rng)), q(u(rng)), q(wd(rng))};
    const double x = value(c.x), y = value(c.y), w = value(c.w);
    const uint16_t code = outcode(p, g, c);
    REQUIRE(bool(code & outside_near) == (w < 0.5));
    REQUIRE(bool(code & outside_far) == (w > 50));
    REQUIRE(bool(code & outside_left) == (x < -w));
    REQUIRE(bool(code & outside_right) == (x > w));
    REQUIRE(bool(code & outside_bottom) == (y < -w));
    REQUIRE(bool(code & outside_top) == (y > w));
    const double kx = value(g.kx), ky = value(g.ky);
    REQUIRE(bool(code & outside_guard) == (std::abs(x) > kx * w || std::abs(y) > ky * w));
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
      // An attribute that is a linear function of the clip position: clipping must keep it so.
      v.attr[0] = saturate32(int64_t{v.clip.x.raw} + 2 * int64_t{v.clip.y.raw} - v.clip.w.raw);
    }
    ClipVertex out[max_clip_vertices];
    const int n = clip_triangle(in, out, outside_near | outside_guard, p, g, 1);
    REQUIRE(n <= max_clip_vertices);
    REQUIRE((n == 0 || n >= 3));
    if (n != 3) ++clipped;
    for (int k = 0; k < n; ++k) {
      const double x = value(out[k].clip.x), y = value(out[k].clip.y), w = value(out[k].clip.w);
      REQUIRE(w >= 1.0);
      REQUIRE(std::abs(x) <= value(g.kx) * w + 1e-3);
      REQUIRE(std::abs(y) <= value(g.ky) * w + 1e-3);
      REQUIRE(std::abs(out[k].attr[0] / 65536.0 - (x + 2 * y - w)) < 1e-3);
    }
    bool all_inside = true;
    for (const auto& v : in)
      all_inside = all_inside && (outcode(p, g, v.clip) & (outside_near | outside_guard)) == 0;
    if (all_inside) {
      REQUIRE(n == 3);
      for (int k = 0; k < 3; ++k) REQUIRE(out[k].clip.w == in[k].clip.w);
    }
  }
  REQUIRE(clipped > 1000);
}
