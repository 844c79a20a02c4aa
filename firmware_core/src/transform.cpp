// SPDX-License-Identifier: MIT
// Transform: camera, frustum, normal matrix, quantized model-view, perspective divide and viewport.
#include "fixel/transform.h"

#include <bit>

namespace fixel {

namespace {

// Row `row` of the rotation applied to a vector v of Q15.16 raw values, |v| < 2^32 (a difference of two Q15.16
// points): exactly, in Q.46 (each row a unit vector: below sqrt(3) · 2^62).
int64_t rotate_exact(const View& view, int row, const int64_t v[3]) {
  const unit3 r = view.rows[row];
  return int64_t{r.x.raw} * v[0] + int64_t{r.y.raw} * v[1] + int64_t{r.z.raw} * v[2];
}

}  // namespace

View make_view(vec3 eye, vec3 target, vec3 up) {
  const unit3 f = normalize(target - eye);
  const unit3 s = normalize(cross(f, normalize(up)));
  const unit3 u = cross(s, f);
  return {{s, u, -f}, eye};
}

Affine model_view(const View& view, const Affine& model) {
  int64_t l[3][3];  // R (Q1.30) times the model's mantissas (below 2^30): each sum below 3 · 2^60
  int64_t t[3];
  const int64_t eye[3] = {int64_t{view.eye.x.raw} << 16, int64_t{view.eye.y.raw} << 16, int64_t{view.eye.z.raw} << 16};
  for (int i = 0; i < 3; ++i) {
    const q30 r[3] = {view.rows[i].x, view.rows[i].y, view.rows[i].z};
    for (int j = 0; j < 3; ++j)
      l[i][j] = int64_t{r[0].raw} * model.m[0][j] + int64_t{r[1].raw} * model.m[1][j] + int64_t{r[2].raw} * model.m[2][j];
    t[i] = 0;
    for (int k = 0; k < 3; ++k) t[i] += mul_shift(model.t[k] - eye[k], r[k].raw, 30);  // differences below 2^48
  }
  return normalized_affine(l, model.exponent - 30, t);
}

vec3 to_eye_space(const View& view, vec3 p) {
  const int64_t moved[3] = {int64_t{p.x.raw} - view.eye.x.raw, int64_t{p.y.raw} - view.eye.y.raw,
                            int64_t{p.z.raw} - view.eye.z.raw};
  int32_t out[3];
  for (int i = 0; i < 3; ++i) out[i] = saturate32(round_shift(rotate_exact(view, i, moved), 30));
  return make_vec3(out[0], out[1], out[2]);
}

unit3 to_eye_direction(const View& view, vec3 d) {
  const int64_t v[3] = {d.x.raw, d.y.raw, d.z.raw};
  return normalize64(rotate_exact(view, 0, v), rotate_exact(view, 1, v), rotate_exact(view, 2, v));
}

mat4 perspective(Angle fovy, int32_t width, int32_t height, q16 near, q16 far) {
  const Projection p = make_projection(fovy, width, height, near, far);
  const int64_t depth = int64_t{near.raw} - far.raw;  // < 0
  mat4 r{};
  r.m[0][0] = p.p00;
  r.m[1][1] = p.p11;
  r.m[2][2] = q16::from_raw(saturate32(round_div((int64_t{far.raw} + near.raw) << 16, depth)));
  r.m[2][3] = q16::from_raw(saturate32(round_div(2 * int64_t{far.raw} * near.raw, depth)));
  r.m[3][2] = -q16::one();
  return r;
}

Projection make_projection(Angle fovy, int32_t width, int32_t height, q16 near, q16 far) {
  const Angle half{fovy.turns / 2};
  const int64_t c = cos(half).raw;
  const int64_t s = sin(half).raw > 0 ? sin(half).raw : 1;  // fovy > 0 is the caller's contract; never divide by 0
  Projection p{};
  // cot(fovy/2) and cot(fovy/2) / aspect, rounded once from the Q1.30 sine and cosine.
  p.p11 = q16::from_raw(saturate32(round_div(c << 16, s)));
  p.p00 = q16::from_raw(saturate32(round_div((c << 16) * height, s * width)));
  // 1 / (256 F) = tan(fovy/2) / (height · 2^15), the tangent from small_angle's relatively precise sine and cosine
  // of the half angle or of its complement (an angle over an eighth of a turn).
  // 0 < fovy < 180 degrees is the caller's contract; outside it the half angle is held within (0, 90) degrees.
  const uint32_t half_turns = fovy.turns / 2 == 0 ? 1 : fovy.turns / 2 >= (1u << 30) ? (1u << 30) - 1 : fovy.turns / 2;
  const bool steep = half_turns > (1u << 29);
  const SmallAngle a = small_angle(steep ? (1u << 30) - half_turns : half_turns);
  // tan / height = x · S / (C · height), or C / (x · S · height) for the complement; x · S is below 2^62 and at
  // least 2^60, so beside the height it drops 16 bits (2^-44 of it).
  const uint64_t sine = uint64_t{a.x_mantissa} * uint64_t(a.sin_over_x);  // sin · 2^(x_exponent + 30)
  const uint64_t num = steep ? uint64_t(a.cos) : sine;
  const uint64_t den = steep ? (sine >> 16) * uint64_t(height) : uint64_t(a.cos) * uint64_t(height);
  // The 32-bit mantissa of num / den: num brought to [2^63, 2^64), den to [2^31, 2^32) (truncated there: 2^-31).
  const int den_shift = (64 - std::countl_zero(den)) - 32;
  const uint64_t den32 = den_shift >= 0 ? den >> den_shift : den << -den_shift;
  const int num_shift = std::countl_zero(num);
  uint64_t quotient = (num << num_shift) / den32;  // in (2^31, 2^33)
  int exponent = num_shift + den_shift + 15;       // 1 / (256 F) = quotient · 2^-exponent, for this height
  exponent += steep ? 16 - a.x_exponent : a.x_exponent;  // the angle's scale, in the numerator or the denominator
  if (quotient >= (uint64_t{1} << 32)) {
    quotient >>= 1;
    --exponent;
  }
  p.inverse_focal = static_cast<uint32_t>(quotient);
  p.focal_shift = exponent - 40;  // the numerator's scale: 2^-focal_shift, in subpixels (256 F of a 2^-8 subpixel)
  p.near = near;
  p.far = far;
  p.width = width;
  p.height = height;
  return p;
}

NormalMatrix normal_matrix(const mat4& mv) {
  // Cofactor matrix of the 3×3 = det · inverse-transpose: the right direction for normals up to the sign of det.
  int64_t c[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      c[i][j] = int64_t{mv.m[i1][j1].raw} * mv.m[i2][j2].raw - int64_t{mv.m[i1][j2].raw} * mv.m[i2][j1].raw;  // Q32
    }
  uint64_t largest = 0;
  for (auto& row : c)
    for (int64_t v : row) {
      const uint64_t a = v < 0 ? uint64_t(-v) : uint64_t(v);
      if (a > largest) largest = a;
    }
  NormalMatrix n{};
  if (largest == 0) return n;
  // Shift so the largest entry lands in [2^29, 2^30): Q1.30 with headroom, whatever the model's scale.
  const int shift = (64 - std::countl_zero(largest)) - 30;
  // Only det's sign is used: with the cofactors brought below 2^30, as for n, each product is below 2^61 and the sum
  // below 2^63 whatever the matrix.
  const int down = shift > 0 ? shift : 0;
  const int64_t det = int64_t{mv.m[0][0].raw} * (c[0][0] >> down) + int64_t{mv.m[0][1].raw} * (c[0][1] >> down) +
                      int64_t{mv.m[0][2].raw} * (c[0][2] >> down);
  const bool flip = det < 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      // Rounded as round_shift does, without adding the half to a cofactor that may be within 2^32 of 2^63.
      const int64_t v = shift > 0 ? ((c[i][j] >> (shift - 1)) + 1) >> 1 : c[i][j] * (int64_t{1} << -shift);
      n.m[i][j] = q30::from_raw(saturate32(flip ? -v : v));
    }
  return n;
}

MeshTransform mesh_transform(const Affine& mv, const MeshHeader& mesh) {
  MeshTransform t{};
  const int p = mesh.position_exponent;  // -30..15 (validated)
  const int shift = -(mv.exponent + p + 2);
  // Past the shifts' ranges the mantissas take the rest: divided for a mesh within 2^-17 units (a step of Q15.16),
  // multiplied (and saturated) for one whose quantization step is 2^13 units or more, beyond eye space's range.
  const int rest = shift > 31 ? -(shift - 31) : shift < -15 ? -shift - 15 : 0;
  t.shift = shift < 0 ? 0 : shift > 31 ? 31 : shift;
  t.left = shift < 0 ? (shift < -15 ? 15 : -shift) : 0;
  t.half = t.shift > 0 ? int64_t{1} << (t.shift - 1) : 0;
  t.position_exponent = p;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) t.linear[i][j] = saturate32(shift_by(mv.m[i][j], rest));
    t.base[i] = held_translation(transform_row(mv, i, mesh.center));  // the centre (Q16.16 model units), moved
  }
  return t;
}

}  // namespace fixel
