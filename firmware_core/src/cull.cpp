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

bool sphere_outside_frustum(const Projection& p, vec3 center, q16 radius) {
  const int64_t w = -int64_t{center.z.raw};
  if (w + radius.raw < p.near.raw || w - radius.raw > p.far.raw) return true;
  // Side planes through the eye: x_clip >= -w is (p00·x + w) >= 0, with unit normal (p00, 0, 1) / sqrt(p00² + 1)
  // in (x, w); the sphere is outside when its centre is further than the radius behind the plane.
  auto outside = [&](q16 pk, int64_t coord) {
    const int64_t k = pk.raw;
    const uint64_t norm_sq = uint64_t(k * k) + (uint64_t{1} << 32);  // Q32: p00² + 1
    const int64_t norm = isqrt64(norm_sq);                            // Q16
    const int64_t r = int64_t{radius.raw} * norm;                     // Q32
    const int64_t lo = (k * coord) + (w << 16);                       // Q32: plane x >= -w
    const int64_t hi = -(k * coord) + (w << 16);                      // Q32: plane x <= w
    return lo < -r || hi < -r;
  };
  return outside(p.p00, center.x.raw) || outside(p.p11, center.y.raw);
}

}  // namespace fixel
