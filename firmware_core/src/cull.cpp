// SPDX-License-Identifier: MIT
// Cull: guard band, outcodes, the bounding-sphere test and the clusters' cone test.
#include "fixel/cull.h"

#include <bit>

namespace fixel {

namespace {

// Guard band factor k = 1 + 2g/size with g = min(8·size, 4096) pixels.
q16 guard_factor(int32_t size) {
  const int64_t g = size * int64_t{8} < 4096 ? size * int64_t{8} : 4096;
  return q16::from_raw(saturate32(65536 + round_div(2 * g * 65536, size)));
}

}  // namespace

GuardBand make_guard_band(int32_t width, int32_t height) { return {guard_factor(width), guard_factor(height)}; }

SphereSide classify_sphere(const Projection& p, vec3 center, q16 radius) {
  const int64_t w = -int64_t{center.z.raw}, r = radius.raw;
  if (w + r < p.near.raw || w - r > p.far.raw) return SphereSide::outside;
  bool inside = w - r >= p.near.raw && w + r <= p.far.raw;
  // Side planes through the eye: x_clip >= -w is (p00·x + w) >= 0, with unit normal (p00, 0, 1) / sqrt(p00² + 1)
  // in (x, w); the sphere is outside when its centre is further than the radius behind the plane, inside when it
  // is further than the radius in front of both planes of the pair.
  auto side = [&](q16 pk, int64_t coord) {
    const int64_t k = pk.raw;
    const uint64_t norm_sq = uint64_t(k * k) + (uint64_t{1} << 32);  // Q32: p00² + 1
    const int64_t norm = isqrt64(norm_sq) + 1;                        // Q16, rounded up
    const int64_t reach = r * norm;                                   // Q32
    const int64_t lo = (k * coord) + (w << 16);                       // Q32: plane x >= -w
    const int64_t hi = -(k * coord) + (w << 16);                      // Q32: plane x <= w
    if (lo < -reach || hi < -reach) return SphereSide::outside;
    return lo >= reach && hi >= reach ? SphereSide::inside : SphereSide::crossing;
  };
  const SphereSide x = side(p.p00, center.x.raw), y = side(p.p11, center.y.raw);
  if (x == SphereSide::outside || y == SphereSide::outside) return SphereSide::outside;
  inside = inside && x == SphereSide::inside && y == SphereSide::inside;
  return inside ? SphereSide::inside : SphereSide::crossing;
}

q16 stretch_bound(const mat4& m) {
  // G = MᵀM in Q.24: each product of two Q16 entries floored by 8 bits (below 2^54), so each sum is within 3 steps.
  int64_t g[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      int64_t sum = 0;
      for (int k = 0; k < 3; ++k) sum += (int64_t{m.m[k][i].raw} * m.m[k][j].raw) >> 8;
      g[i][j] = sum;
    }
  uint64_t largest = 0;  // max over rows of Σ |G_ij|, each raised by the 3 steps the floors may have lost: < 2^58
  for (const auto& row : g) {
    uint64_t sum = 0;
    for (const int64_t v : row) sum += uint64_t(v < 0 ? -v : v) + 3;
    largest = sum > largest ? sum : largest;
  }
  // The square root in Q16 is sqrt(largest · 2^8); past 2^56 the last 4 bits are dropped (a bound still).
  const uint64_t root = largest < (uint64_t{1} << 56) ? isqrt64(largest << 8) : uint64_t{isqrt64(largest) + 1} << 4;
  return q16::from_raw(saturate32(int64_t(root) + 1));
}

EyeSphere cluster_sphere(const MeshTransform& t, q16 stretch, const MeshCluster& c) {
  const vec3 center = to_vec3(held(transform_quantized(t, c.center)));
  // The radius in Q16.16 is radius · stretch · 2^position_exponent: radius <= 2^17 and stretch < 2^31, so the
  // product is below 2^48; rounded up by the shift, saturated by the multiply.
  const int64_t product = int64_t{c.radius} * stretch.raw;
  const int e = t.position_exponent;
  const int64_t limit = int64_t{1} << 40;
  const int64_t raw = e < 0 ? (product + (int64_t{1} << -e) - 1) >> -e
                            : (product > (limit >> e) ? limit : product * (int64_t{1} << e));
  return {center, q16::from_raw(saturate32(raw + 4))};
}

namespace {

int64_t magnitude(int64_t v) { return v < 0 ? -v : v; }

// The upper 3×3 of m, each entry shifted right by the same amount so that the largest is below 2^bits.
struct Reduced3x3 {
  int64_t a[3][3];
};
Reduced3x3 reduced(const mat4& m, int bits) {
  int64_t largest = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) largest |= magnitude(m.m[i][j].raw);
  const int length = 64 - std::countl_zero(uint64_t(largest));
  const int shift = length > bits ? length - bits : 0;
  Reduced3x3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.a[i][j] = m.m[i][j].raw >> shift;
  return r;
}

// Whether the upper 3×3 of m is s·R, R orthogonal, up to 2^-10: its columns' Gram matrix s²·I within s²·2^-10
// entry by entry, the entries taken below 2^24 first (their products below 2^48).
bool is_similarity(const mat4& m) {
  const Reduced3x3 r = reduced(m, 24);
  int64_t g[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) g[i][j] = r.a[0][i] * r.a[0][j] + r.a[1][i] * r.a[1][j] + r.a[2][i] * r.a[2][j];
  const int64_t tolerance = g[0][0] >> 10;
  return g[0][0] > 0 && magnitude(g[1][1] - g[0][0]) <= tolerance && magnitude(g[2][2] - g[0][0]) <= tolerance &&
         magnitude(g[0][1]) <= tolerance && magnitude(g[0][2]) <= tolerance && magnitude(g[1][2]) <= tolerance;
}

// The sign of det(m's upper 3×3), its entries taken below 2^19 (each of the six products below 2^57).
int32_t determinant_sign(const mat4& m) {
  const Reduced3x3 r = reduced(m, 19);
  const auto& a = r.a;
  const int64_t det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                      a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                      a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  return det > 0 ? 1 : det < 0 ? -1 : 0;
}

}  // namespace

ConeTest make_cone_test(const mat4& model_view, Culling culling) {
  ConeTest test;
  const int32_t sign = determinant_sign(model_view);
  if (culling == Culling::none || sign == 0 || !is_similarity(model_view)) return test;
  test.enabled = true;
  const int32_t toward = culling == Culling::back ? sign : -sign;
  for (int j = 0; j < 3; ++j) {  // R's columns: A's, normalized (A is s·R within 2^-10), the sign folded in
    const unit3 column = normalize_raw(model_view.m[0][j].raw, model_view.m[1][j].raw, model_view.m[2][j].raw);
    test.rotation[0][j] = toward * column.x.raw;
    test.rotation[1][j] = toward * column.y.raw;
    test.rotation[2][j] = toward * column.z.raw;
  }
  return test;
}

bool cone_culled(const ConeTest& test, const MeshCluster& c, const EyeSphere& sphere) {
  const int64_t sine = int64_t{c.cone_sine} + cone_margin_sine;  // Q1.14
  if (!test.enabled || sine >= mesh_cone_one) return false;      // widened to a half-space: never all away
  // The axis turned by R, Q1.30 · Q1.14 → Q1.30, of length 1 within 2^-9 (R's columns within 2^-10 of unit, the
  // axis's Q1.14 within 2^-13), and within 2^-10 of A's direction: the margin's rounding allows for both.
  int64_t axis[3];
  for (int i = 0; i < 3; ++i)
    axis[i] = (int64_t{test.rotation[i][0]} * c.axis[0] + int64_t{test.rotation[i][1]} * c.axis[1] +
               int64_t{test.rotation[i][2]} * c.axis[2]) >> 14;
  const vec3 p = sphere.center;
  // axis·c in Q16, floored (each product below 2^62); the axis's length, up to 1 + 2^-9, moves it by under 2^-8 of
  // the largest coordinate of c.
  const int64_t largest = magnitude(p.x.raw) | magnitude(p.y.raw) | magnitude(p.z.raw);
  const int64_t along = (axis[0] * p.x.raw + axis[1] * p.y.raw + axis[2] * p.z.raw) >> 30;
  // What is left of axis·c once r·(1 + sine) is taken off must pass sine·|c|: compared squared, both sides taken
  // to 16 bits first (the left rounded down, c's coordinates up), so that each square and product fits 64 bits.
  const int64_t left = along - ((int64_t{sphere.radius.raw} * (mesh_cone_one + sine) + mesh_cone_one - 1) >> 14) -
                       (largest >> 8) - 1;
  if (left <= 0) return false;
  const int bits = 64 - std::countl_zero(uint64_t(left | largest));
  const int shift = bits > 16 ? bits - 16 : 0;
  const auto l = uint64_t(left >> shift);  // below 2^16
  auto up = [shift](q16 v) { return uint64_t((magnitude(v.raw) >> shift) + 1); };  // at most 2^16
  const uint64_t cx = up(p.x), cy = up(p.y), cz = up(p.z);
  return (l * l) << 28 > (cx * cx + cy * cy + cz * cz) * uint64_t(sine * sine);  // below 2^60 and 2^62
}

}  // namespace fixel
