// SPDX-License-Identifier: MIT
// Shade: the lighting equation in fixed point against the same equation in double precision.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <glm/glm.hpp>

#include "fixel/shade.h"

using namespace fixel;

namespace {
q16 q(double v) { return q16::from_raw(int32_t(std::lround(v * 65536))); }
q30 c30(double v) { return q30::from_raw(int32_t(std::lround(v * 1073741824.0))); }
double value(q30 v) { return v.raw / 1073741824.0; }
unit3 unit(glm::dvec3 v) { return {c30(v.x), c30(v.y), c30(v.z)}; }
// A camera at the origin looking down −Z: world space is eye space, lights stay where they are given.
View camera_at_origin() { return make_view(vec3{}, make_vec3(0, 0, -65536), make_vec3(0, 65536, 0)); }

struct LightD {
  bool point;
  glm::dvec3 vector, ambient, diffuse, specular;
};

// docs/pipeline.md's lighting rule, in double.
glm::dvec3 expected(const std::vector<LightD>& lights, glm::dvec3 ma, glm::dvec3 md, glm::dvec3 ms, int n,
                    glm::dvec3 normal, glm::dvec3 p) {
  glm::dvec3 sum(0);
  const glm::dvec3 v = glm::normalize(-p);
  for (const LightD& l : lights) {
    const glm::dvec3 to = l.point ? glm::normalize(l.vector - p) : glm::normalize(l.vector);
    sum += ma * l.ambient;
    const double ndl = glm::dot(normal, to);
    if (ndl <= 0) continue;
    sum += md * l.diffuse * ndl;
    const glm::dvec3 r = 2 * ndl * normal - to;
    const double rdv = glm::dot(r, v);
    sum += ms * l.specular * std::pow(std::max(rdv, 0.0), n);  // std::pow(0, 0) = 1, as docs/pipeline.md says
  }
  return glm::clamp(sum, 0.0, 1.0);
}
}  // namespace

TEST_CASE("shade matches the lighting equation within 1e-7 of full scale (measured 3.7e-8)") {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0, 1), s(-1, 1), pos(-5, 5);
  double worst = 0;
  for (int i = 0; i < 20000; ++i) {
    std::vector<LightD> lights;
    Light fl[max_lights];
    const int count = 1 + i % max_lights;
    for (int k = 0; k < count; ++k) {
      LightD l{(i + k) % 2 == 1, {pos(rng), pos(rng), pos(rng) + 6}, {u(rng) * 0.2, u(rng) * 0.2, u(rng) * 0.2},
               {u(rng) * 0.5, u(rng) * 0.5, u(rng) * 0.5}, {u(rng) * 0.5, u(rng) * 0.5, u(rng) * 0.5}};
      lights.push_back(l);
      fl[k].kind = l.point ? LightKind::point : LightKind::directional;
      fl[k].vector = {q(l.vector.x), q(l.vector.y), q(l.vector.z)};
      fl[k].ambient = {c30(l.ambient.x), c30(l.ambient.y), c30(l.ambient.z)};
      fl[k].diffuse = {c30(l.diffuse.x), c30(l.diffuse.y), c30(l.diffuse.z)};
      fl[k].specular = {c30(l.specular.x), c30(l.specular.y), c30(l.specular.z)};
    }
    const glm::dvec3 ma(u(rng), u(rng), u(rng)), md(u(rng), u(rng), u(rng)), ms(u(rng), u(rng), u(rng));
    const int n = int(rng() % 64);
    Material m;
    m.ambient = {c30(ma.x), c30(ma.y), c30(ma.z)};
    m.diffuse = {c30(md.x), c30(md.y), c30(md.z)};
    m.specular = {c30(ms.x), c30(ms.y), c30(ms.z)};
    m.shininess = uint16_t(n);
    // Quantize the inputs first, so the comparison measures shade() itself.
    const glm::dvec3 normal = glm::normalize(glm::dvec3(s(rng), s(rng), s(rng)));
    const unit3 fn = unit(normal);
    const glm::dvec3 nq(value(fn.x), value(fn.y), value(fn.z));
    const glm::dvec3 p(std::round(pos(rng) * 65536) / 65536, std::round(pos(rng) * 65536) / 65536,
                       std::round((pos(rng) - 8) * 65536) / 65536);
    for (LightD& l : lights)
      l.vector = glm::round(l.vector * 65536.0) / 65536.0, l.ambient = glm::round(l.ambient * 1073741824.0) / 1073741824.0;
    const ShadeContext ctx = make_shade_context(fl, count, camera_at_origin(), m, q(0.5));
    const SurfacePoint sp{{int64_t(std::llround(p.x * 65536)), int64_t(std::llround(p.y * 65536)),
                           int64_t(std::llround(p.z * 65536))},
                          0};
    const Rgb got = shade(ctx, fn, sp, nullptr);
    const glm::dvec3 want = expected(lights, ma, md, ms, n, glm::normalize(nq), p);
    worst = std::max({worst, std::abs(value(got.r) - want.x), std::abs(value(got.g) - want.y),
                      std::abs(value(got.b) - want.z)});
  }
  WARN("shade worst error " << worst << " of full scale");
  REQUIRE(worst < 1e-7);
}

TEST_CASE("vertex colours multiply ambient and diffuse, not specular") {
  Light l;
  l.kind = LightKind::directional;
  l.vector = {q(0), q(0), q(1)};
  l.ambient = {c30(0.2), c30(0.2), c30(0.2)};
  l.diffuse = {c30(0.5), c30(0.5), c30(0.5)};
  l.specular = {c30(0.25), c30(0.25), c30(0.25)};
  Material m;
  m.ambient = m.diffuse = {c30(1), c30(1), c30(1)};
  m.specular = {c30(1), c30(1), c30(1)};
  m.shininess = 8;
  const ShadeContext ctx = make_shade_context(&l, 1, camera_at_origin(), m, q(1));
  const uint8_t rgba[4] = {255, 0, 51, 255};
  const uint8_t* const corners[1] = {rgba};
  const Rgb red = vertex_color_mean(corners, 1);
  const SurfacePoint p{{0, 0, -5 * 65536}, 0};  // straight ahead: N = L = V, so R·V = 1
  const Rgb c = shade(ctx, unit({0, 0, 1}), p, &red);
  REQUIRE(value(c.r) == Approx(0.2 + 0.5 + 0.25).margin(1e-6));
  REQUIRE(value(c.g) == Approx(0.25).margin(1e-6));
  REQUIRE(value(c.b) == Approx(0.2 * 0.7 + 0.25).margin(1e-6));
  // A light behind the surface leaves ambient only, specular included.
  const Rgb back = shade(ctx, unit({0, 0, -1}), p, nullptr);
  REQUIRE(value(back.r) == Approx(0.2).margin(1e-6));
}
