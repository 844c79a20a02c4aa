// Cull: reject what cannot be seen before it costs anything.
//   - a whole mesh, by its bounding sphere against the six frustum planes (eye space);
//   - a triangle, when all three vertices are outside the same clip plane (outcodes, clip space);
//   - a triangle facing away (or toward) the camera, by the sign of its screen-space area.
#pragma once
#include <cstdint>

#include "fixel/fixed.h"
#include "fixel/linalg.h"
#include "fixel/transform.h"

namespace fixel {

enum class Culling : uint8_t { back, front, none };  // which faces are dropped; counter-clockwise is front

// Outcode bits of a clip-space vertex.
enum Outcode : uint16_t {
  outside_near = 1u << 0,    // w < near
  outside_far = 1u << 1,     // w > far
  outside_left = 1u << 2,    // x < -w
  outside_right = 1u << 3,   // x > w
  outside_bottom = 1u << 4,  // y < -w
  outside_top = 1u << 5,     // y > w
  outside_guard = 1u << 6,   // beyond the guard band in x or y (clip.h)
};
inline constexpr uint16_t outcodes_frustum = outside_near | outside_far | outside_left | outside_right |
                                             outside_bottom | outside_top;
inline constexpr uint16_t outcodes_clip = outside_near | outside_guard;  // what forces geometric clipping

// The guard band: screen x in [-g, width + g] and y in [-g, height + g] pixels with g = min(8·size, 4096), so that
// screen coordinates stay within ±8192 pixels (2^21 in 1/256 pixel) for targets up to 4096 pixels: raster.cpp's
// products are bounded by it. In clip space: |x| <= kx·w, |y| <= ky·w, kx = 1 + 2g/width, ky likewise (Q15.16).
struct GuardBand {
  q16 kx, ky;
};
GuardBand make_guard_band(int32_t width, int32_t height);

inline uint16_t outcode(const Projection& p, const GuardBand& g, ClipPos c) {
  const int64_t x = clip_x(p, c), y = clip_y(p, c), w = c.w.raw;  // |x|, |y| < 2^46
  uint16_t code = 0;
  if (w < p.near.raw) code |= outside_near;
  if (w > p.far.raw) code |= outside_far;
  if (x < -w) code |= outside_left;
  if (x > w) code |= outside_right;
  if (y < -w) code |= outside_bottom;
  if (y > w) code |= outside_top;
  // |coordinate| > k·w, compared in Q32: below 2^62.
  const int64_t ax = x < 0 ? -x : x, ay = y < 0 ? -y : y;
  if ((ax << 16) > int64_t{g.kx.raw} * w || (ay << 16) > int64_t{g.ky.raw} * w) code |= outside_guard;
  return code;
}

// Where a sphere (eye-space centre, radius) lies: entirely outside the frustum, entirely inside it (between the
// near and far planes and inside the four side planes: then no point of it needs an outcode, and no triangle of a
// mesh it bounds is clipped), or crossing a plane.
enum class SphereSide : uint8_t { outside, inside, crossing };
SphereSide classify_sphere(const Projection& p, vec3 center, q16 radius);
inline bool sphere_outside_frustum(const Projection& p, vec3 center, q16 radius) {
  return classify_sphere(p, center, radius) == SphereSide::outside;
}

// An upper bound of the factor by which the upper 3×3 of `m` can lengthen a vector (its spectral norm), rounded up
// to Q15.16: the square root of Gershgorin's bound on the largest eigenvalue of MᵀM. Exact, up to a few steps, for
// rotations and scales (MᵀM is then diagonal); still a bound for shears, where the longest column is not.
q16 stretch_bound(const mat4& m);

// Twice the signed area of a screen triangle (1/256 pixel units): negative for counter-clockwise in NDC (front).
inline int64_t screen_area2(int32_t x0, int32_t y0, int32_t x1, int32_t y1, int32_t x2, int32_t y2) {
  return (int64_t{x1} - x0) * (int64_t{y2} - y0) - (int64_t{x2} - x0) * (int64_t{y1} - y0);
}

inline bool culled(Culling mode, int64_t area2) {
  return (mode == Culling::back && area2 > 0) || (mode == Culling::front && area2 < 0);
}

}  // namespace fixel
