// SPDX-License-Identifier: MIT
// Transform: model space → world space (model matrix) → eye space (camera) → clip space (frustum) → screen.
//
// Conventions are OpenGL's (glm::lookAt, glm::perspective): eye space is right-handed and the camera looks down −Z;
// clip space is −w..w; w = −z_eye; row 0 of the image is at the top.
//
// Formats: world and eye-space positions are Q15.16, so scenes live within ±32768 units of the camera with a step
// of 2^-16. A vertex on its way to the screen is kept finer: the model-view is an Affine (linalg.h: 30-bit
// mantissas), the vertex's eye position Q31.32 (EyePoint) and the projection's focal length a 32-bit mantissa of its
// reciprocal, so that its screen position is within 2^-15 pixel of exact before it is rounded to raster.h's
// 1/256-pixel grid.
#pragma once
#include <bit>
#include <cstdint>

#include "fixel/divide.h"
#include "fixel/fixed.h"
#include "fixel/linalg.h"
#include "fixel/mesh.h"

namespace fixel {

// The camera: its rotation (rows right, up, backward, unit vectors in Q1.30) and its position.
//
// Where a mesh is, the model-view's translation, is R · (t − eye), t the model's origin: the difference exact in 64
// bits and R at full precision, so a mesh beside a camera far from the origin is placed as precisely as one beside a
// camera at the origin. (glm::lookAt's R · t − R · eye cancels two large products, 17,000 units each for a camera at
// 10,000 on each axis.) Point lights are placed the same way, so a light 5 cm above a floor stays 5 cm above it.
struct View {
  unit3 rows[3];
  vec3 eye;
};
// eye != target and up not parallel to the view direction (else an identity rotation).
View make_view(vec3 eye, vec3 target, vec3 up);
// view · model (model_view(view, translate({})) is glm::lookAt's matrix): the 3×3 a product of mantissas rounded
// once, the translation R · (t − eye) within a step of Q31.32.
Affine model_view(const View& view, const Affine& model);
vec3 to_eye_space(const View& view, vec3 world_point);      // R · (p − eye), rounded once
unit3 to_eye_direction(const View& view, vec3 world_direction);  // normalized

// glm::perspective(fovy, width / height, near, far); 0 < fovy < 180 degrees, 0 < near < far.
mat4 perspective(Angle fovy, int32_t width, int32_t height, q16 near, q16 far);

// The transform for normals: the inverse-transpose of the upper 3×3 of a matrix, up to a positive scale (normals are
// renormalized after it), kept in Q1.30 with its largest entry in [0.5, 1) so that no precision is lost to scale.
struct NormalMatrix {
  q30 m[3][3];
};
NormalMatrix normal_matrix(const mat4& model_view);

// An eye-space point in Q31.32: where a mesh vertex is before it is projected (to_screen), and rounded to Q15.16
// (to_vec3) for everything else (clipping, lighting).
struct EyePoint {
  int64_t x, y, z;
};
// Held within Q15.16's range, as fixed.h saturates (a vertex beyond ±32768 units is drawn at its saturated
// position), so that the point and its Q15.16 rounding, which the clip stage tests, agree to 2^-17 units.
inline EyePoint held(EyePoint e) {
  // Within ±2^46 (16,384 units) the top 18 bits are all equal: one test of the high words for the common case.
  auto near_enough = [](int64_t v) { return uint64_t((v >> 46) + 1) <= 1; };
  if (near_enough(e.x) && near_enough(e.y) && near_enough(e.z)) [[likely]]
    return e;
  constexpr int64_t lo = -(int64_t{1} << 47), hi = (int64_t{1} << 47) - (int64_t{1} << 15) - 1;  // rounds to int32
  auto hold = [](int64_t v) { return v < lo ? lo : v > hi ? hi : v; };
  return {hold(e.x), hold(e.y), hold(e.z)};
}
inline vec3 to_vec3(EyePoint held_point) {
  auto q = [](int64_t v) { return static_cast<int32_t>(round_shift(v, 16)); };
  return make_vec3(q(held_point.x), q(held_point.y), q(held_point.z));
}

// Model-view transform of a baked mesh's quantized positions, dequantization folded in:
// eye = base + (linear · q) · 2^-shift, the products exact in 64 bits and rounded once per coordinate.
// linear holds the model-view's mantissas m (L = m · 2^e / 2^30) and q is in steps of 2^p model units, so the sum is
// eye space in 2^-(32 + shift) units with shift = −(e + p + 2). It is negative for a large mesh (steps of a few
// units, e + p > −2): the sum is then multiplied, by at most 2^15; past that, and past a right shift of 31, the
// mantissas take the rest (mesh_transform).
struct MeshTransform {
  int32_t linear[3][3];
  int64_t base[3];  // the eye position of q = 0 (the mesh's centre), Q31.32
  int64_t half;     // 2^(shift − 1) when shift > 0, else 0
  int shift;        // right shift, 0..31, or 0 when left > 0
  int left;         // left shift, 0..15
  int position_exponent;  // the mesh's p, for the clusters' radii (cull.h)
};
MeshTransform mesh_transform(const Affine& model_view, const MeshHeader& mesh);

[[gnu::always_inline]] inline EyePoint transform_quantized(const MeshTransform& t, const int16_t* q) {
  const int64_t q0 = q[0], q1 = q[1], q2 = q[2];
  auto row = [&](int i) {
    // |linear| < 2^30 and |q| < 2^15: each product is below 2^45, the sum below 2^47, shifted left below 2^62.
    const int64_t s = t.linear[i][0] * q0 + t.linear[i][1] * q1 + t.linear[i][2] * q2;
    // One of the two shifts is none; the branch is the same for every vertex of the mesh, and cheaper on a 32-bit
    // core than two variable 64-bit shifts.
    if (t.shift > 31 || t.left > 15) __builtin_unreachable();  // mesh_transform's ranges: cheaper 64-bit shifts
    return t.base[i] + (t.left == 0 ? (s + t.half) >> t.shift : s * (int64_t{1} << t.left));
  };
  return {row(0), row(1), row(2)};
}

// The perspective projection as the pipeline uses it: clip x = p00·x_eye, clip y = p11·y_eye, w = −z_eye (clip z is
// not needed: depth comes from w, see depth.h), then the perspective divide and the viewport.
struct Projection {
  q16 p00, p11;
  q16 near, far;
  int32_t width, height;
  // The focal length F = 128 · height · cot(fovy/2): subpixels (1/256 pixel) from the centre per unit of x/w or
  // y/w (square pixels make the two the same). Kept as its reciprocal, 1 / F = inverse_focal · 2^-(32 + focal_shift)
  // with inverse_focal in [2^31, 2^32): from the 30-bit sine and cosine, within 2^-28 of exact. See to_screen.
  uint32_t inverse_focal;
  int focal_shift;
};
Projection make_projection(Angle fovy, int32_t width, int32_t height, q16 near, q16 far);

// Whether every point of the frustum, near to far, lies within ±bound in eye space (bound in Q15.16 raw, at most
// 2^30): far itself, and far's x and y at the frustum's edges, far / p00 and far / p11.
inline bool frustum_within(const Projection& p, int64_t bound) {
  const int64_t far = p.far.raw;
  return far < bound && far * 65536 < bound * p.p00.raw && far * 65536 < bound * p.p11.raw;
}

// A vertex of clip space kept in eye units: x and y are eye-space x and y, w = −z_eye, all Q15.16. Clip x and y
// proper (p00·x, p11·y) are formed in 64 bits by clip_x / clip_y where a test or the divide needs them: with a
// narrow field of view p00 = cot(fovy/2) is large (3.73 at 30°), and clip coordinates of off-screen vertices in big
// scenes (3.73 · 17,000 units) would leave Q15.16 and saturate, moving the vertex, though eye space holds them.
// Clipping interpolates eye x and y as it would clip x and y: along an edge both are linear in the same parameter.
struct ClipPos {
  q16 x, y, w;
};
inline ClipPos to_clip(vec3 eye) { return {eye.x, eye.y, -eye.z}; }

// Clip x and y in Q.16 as int64: p00·x rounded once, as q16 multiplication would round it but not saturated.
// |p00|, |x| < 2^31, so the product is below 2^62.
inline int64_t clip_x(const Projection& p, ClipPos c) { return round_shift(int64_t{p.p00.raw} * c.x.raw, 16); }
inline int64_t clip_y(const Projection& p, ClipPos c) { return round_shift(int64_t{p.p11.raw} * c.y.raw, 16); }

// Screen position in 1/256 pixel, plus s = near / w in Q1.31 (unsigned: 2^31 = 1.0 at the near plane).
struct ScreenPos {
  int32_t x, y;
  uint32_t s;
};
// For w >= near and clip |x|, |y| <= w · (guard band factor, at most 17): the clip stage guarantees both before it
// calls this (a vertex it passes may be a rounding step of Q15.16 beyond either). x_s = width·128 + F · x/w and
// y_s = height·128 − F · y/w in 1/256 pixel, each rounded to nearest (ties toward +x and +y:
// docs/pipeline.md, "Screen"), and s rounded to nearest.
//
// Why it is within 2^-15 pixel of exact. x_s − width·128 = F · x/w = x / (w / F), and w / F is one 32 × 32-bit
// multiply once w is brought to the scale where it is in [2^31, 2^32): W = floor(w · 2^-n), then
// D = floor(W · inverse_focal / 2^32), in [2^30, 2^32), is W / F · 2^-focal_shift within 2^-30 of itself.
// The quotient of x · 2^-(n − focal_shift) by D is then F · x/w in subpixels: off by W's and D's truncations
// (2^-31 and 2^-30 of the quotient, which the guard band holds within (size/2 + 4096) · 256 < 2^20.6 subpixels:
// below 2^-9.4 subpixel, 2^-17.4 pixel) and the numerator's rounding (half a unit: 2^-31 subpixel). The numerator
// is below 2^(20.6 + 32) and the quotient below 2^20.6, as the divide needs (divide.h: one divisor for x, y and s).
[[gnu::always_inline]] inline ScreenPos to_screen(const Projection& p, EyePoint e) {
  const int64_t w = -e.z;  // >= near - 2^-17 > 0, and below 2^47 (held)
  const int n = (64 - std::countl_zero(uint64_t(w))) - 32;  // w · 2^-n in [2^31, 2^32): -16 <= n <= 15
  // v · 2^-n, floored: |n| < 32 lets a 32-bit core shift the 64-bit value in a few instructions.
  auto floored = [n](int64_t v) {
    if (n < -31 || n > 31) __builtin_unreachable();
    return n >= 0 ? v >> n : v * (int64_t{1} << -n);
  };
  // v · 2^-k, rounded to nearest (k > 0) or exact.
  auto rounded = [](int64_t v, int k) { return k > 0 ? (v + (int64_t{1} << (k - 1))) >> k : v * (int64_t{1} << -k); };
  const auto scaled_w = static_cast<uint32_t>(floored(w));
  const auto w_over_focal = static_cast<uint32_t>((uint64_t{scaled_w} * p.inverse_focal) >> 32);
  const Divisor d = Divisor::of(w_over_focal);
  // The guard band keeps vertices within raster.h's bound, |x|, |y| < 2^21 (8192 pixels); one the clip stage puts
  // on a guard plane may pass it by a rounding step: it is held at the bound.
  constexpr int64_t limit = (int64_t{1} << 21) - 1;
  const int k = n - p.focal_shift;  // the subpixel quotient's numerator: x · 2^-k
  auto subpixels = [&](int64_t v) {
    const int64_t q = round_divide(rounded(v, k), d);
    return q < -limit ? -limit : q > limit ? limit : q;
  };
  ScreenPos s;
  s.x = static_cast<int32_t>(int64_t{p.width} * 128 + subpixels(e.x));
  s.y = static_cast<int32_t>(int64_t{p.height} * 128 + subpixels(-e.y));  // rounded toward +y, as x toward +x
  // s = near / w = (near · 2^-n) · inverse_focal / 2^32 / D: near <= w, so the numerator is below 2^63.
  const auto scaled_near = static_cast<uint64_t>(floored(int64_t{p.near.raw} << 16));
  const int64_t ratio = round_divide(static_cast<int64_t>((scaled_near * p.inverse_focal) >> 1), d);
  s.s = ratio >= (int64_t{1} << 31) ? (1u << 31) : static_cast<uint32_t>(ratio);
  return s;
}
// A vertex the clip stage made, from its Q15.16 clip position.
inline ScreenPos to_screen(const Projection& p, ClipPos c) {
  return to_screen(p, EyePoint{int64_t{c.x.raw} << 16, int64_t{c.y.raw} << 16, -(int64_t{c.w.raw} << 16)});
}

}  // namespace fixel
