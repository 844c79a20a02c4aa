// Cull: guard band, outcodes and the bounding-sphere test.
#include "fixel/cull.h"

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

}  // namespace fixel
