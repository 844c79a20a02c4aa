// Transform: model space → world space (model matrix) → eye space (camera) → clip space (frustum) → screen.
//
// Conventions are OpenGL's (glm::lookAt, glm::perspective): eye space is right-handed and the camera looks down −Z;
// clip space is −w..w; w = −z_eye; row 0 of the image is at the top.
//
// Formats: matrices and eye-space positions are Q15.16, so scenes live within ±32768 units of the camera with a step
// of 2^-16. Screen positions are in 1/256 pixel (raster.h's subpixel grid).
#pragma once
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
// 10,000 on each axis, the first rounded with R in Q15.16: a tenth of a unit off.) Offsets from the mesh's origin,
// its vertices and the point lights, turn with R rounded to Q15.16, the precision of the model-view's 3×3: meshes
// and lights carry the same rounding, so a light 5 cm above a floor stays 5 cm above it.
struct View {
  unit3 rows[3];
  vec3 eye;
};
// eye != target and up not parallel to the view direction (else an identity rotation).
View make_view(vec3 eye, vec3 target, vec3 up);
// view · model for an affine model matrix (model_view(view, identity()) is glm::lookAt's matrix), each entry rounded
// once to Q15.16 and saturated (a mesh origin beyond ±32768 eye-space units saturates).
mat4 model_view(const View& view, const mat4& model);
// A world point in eye space as a vertex of a mesh drawn with `model` would be: the model-view's translation plus
// the turned offset from the model's origin.
vec3 to_eye_space(const View& view, const mat4& model, vec3 world_point);
unit3 to_eye_direction(const View& view, vec3 world_direction);  // normalized

// glm::perspective(fovy, width / height, near, far); 0 < fovy < 180 degrees, 0 < near < far.
mat4 perspective(Angle fovy, int32_t width, int32_t height, q16 near, q16 far);

// The transform for normals: the inverse-transpose of the upper 3×3 of a matrix, up to a positive scale (normals are
// renormalized after it), kept in Q1.30 with its largest entry in [0.5, 1) so that no precision is lost to scale.
struct NormalMatrix {
  q30 m[3][3];
};
NormalMatrix normal_matrix(const mat4& model_view);

// Model-view transform of a baked mesh's quantized positions, dequantization folded in:
// eye = base + (linear · q) · 2^position_exponent, computed in 64 bits and rounded once per coordinate. The power of
// two is a multiply when the exponent is >= 0, else a rounding half and a shift.
struct MeshTransform {
  int32_t linear[3][3];  // the model-view matrix's upper 3×3, Q15.16
  int64_t base[3];       // model-view applied to the mesh's centre: eye position of q = 0, Q15.16
  int32_t scale;         // 2^position_exponent when it is >= 0, else 1
  int64_t half;          // 2^(−position_exponent − 1) when it is < 0, else 0
  int shift;             // −position_exponent when it is < 0, else 0
};
MeshTransform mesh_transform(const mat4& model_view, const MeshHeader& mesh);

inline vec3 transform_quantized(const MeshTransform& t, const int16_t* q) {
  const int64_t q0 = q[0], q1 = q[1], q2 = q[2];
  auto row = [&](int i) {
    // |linear| < 2^31 and |q| < 2^15: each product < 2^46, the sum < 2^48, times at most 2^15 below 2^63.
    const int64_t s = t.linear[i][0] * q0 + t.linear[i][1] * q1 + t.linear[i][2] * q2;
    // One of the two sides is the identity; the branch is the same for every vertex of the mesh, and cheaper on a
    // 32-bit core than a 64-bit multiply and a variable 64-bit shift both.
    return saturate32(t.base[i] + (t.shift == 0 ? s * t.scale : (s + t.half) >> t.shift));
  };
  return make_vec3(row(0), row(1), row(2));
}

// The perspective projection as the pipeline uses it: clip x = p00·x_eye, clip y = p11·y_eye, w = −z_eye (clip z is
// not needed: depth comes from w, see depth.h), then the perspective divide and the viewport.
struct Projection {
  q16 p00, p11;
  q16 near, far;
  int32_t width, height;
};
Projection make_projection(Angle fovy, int32_t width, int32_t height, q16 near, q16 far);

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
// calls this. x_s = (x/w + 1) · width/2 and y_s = (1 − y/w) · height/2, in 1/256 pixel, each rounded to nearest
// (ties away from zero): the numerators are below 17 · 2^31 · 2^19 < 2^55 for targets up to 4096 pixels and the
// quotients below 2^31; the three divide by the one w (divide.h).
inline ScreenPos to_screen(const Projection& p, ClipPos c) {
  const Divisor w = Divisor::of(static_cast<uint32_t>(c.w.raw));
  auto divide = [&](int64_t a) { return round_divide(a, w); };
  const int64_t half_w = int64_t{p.width} * 128;
  const int64_t half_h = int64_t{p.height} * 128;
  // The guard band keeps vertices within raster.h's bound, |x|, |y| < 2^21 (8192 pixels); one the clip stage puts
  // on a guard plane may pass it by a rounding step of eye x (times p00 / w): it is held at the bound.
  constexpr int64_t limit = (int64_t{1} << 21) - 1;
  auto held = [&](int64_t v) { return static_cast<int32_t>(v < -limit ? -limit : v > limit ? limit : v); };
  ScreenPos s;
  s.x = held(half_w + divide(clip_x(p, c) * half_w));
  s.y = held(half_h - divide(clip_y(p, c) * half_h));
  const int64_t ratio = divide(int64_t{p.near.raw} << 31);
  s.s = ratio >= (int64_t{1} << 31) ? (1u << 31) : static_cast<uint32_t>(ratio);
  return s;
}

}  // namespace fixel
