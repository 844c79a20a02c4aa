// Transform: camera, frustum, normal matrix, quantized model-view, perspective divide and viewport.
#include "fixel/transform.h"

#include <bit>

namespace fixel {

namespace {

// Row `row` of the rotation applied to a vector v of Q15.16 raw values, |v| < 2^32 (a difference of two Q15.16
// points): exactly, in Q.46 (each row a unit vector: below sqrt(3) · 2^62), and with the row rounded to Q15.16, in
// Q.32 (below 3 · 2^48).
int64_t rotate_exact(const View& view, int row, const int64_t v[3]) {
  const unit3 r = view.rows[row];
  return int64_t{r.x.raw} * v[0] + int64_t{r.y.raw} * v[1] + int64_t{r.z.raw} * v[2];
}
int64_t rotate_q16(const View& view, int row, const int64_t v[3]) {
  const unit3 r = view.rows[row];
  return int64_t{r.x.as<16>().raw} * v[0] + int64_t{r.y.as<16>().raw} * v[1] + int64_t{r.z.as<16>().raw} * v[2];
}

// The model's origin (its translation column), in world and in eye space (raw Q15.16).
struct Origin {
  int64_t world[3];
  int32_t eye[3];
};
Origin model_origin(const View& view, const mat4& model) {
  Origin o;
  for (int k = 0; k < 3; ++k) o.world[k] = model.m[k][3].raw;
  const int64_t moved[3] = {o.world[0] - view.eye.x.raw, o.world[1] - view.eye.y.raw, o.world[2] - view.eye.z.raw};
  for (int i = 0; i < 3; ++i) o.eye[i] = saturate32(round_shift(rotate_exact(view, i, moved), 30));
  return o;
}

}  // namespace

View make_view(vec3 eye, vec3 target, vec3 up) {
  const unit3 f = normalize(target - eye);
  const unit3 s = normalize(cross(f, normalize(up)));
  const unit3 u = cross(s, f);
  return {{s, u, -f}, eye};
}

mat4 model_view(const View& view, const mat4& model) {
  mat4 r = model;  // row 3 (0, 0, 0, 1 for an affine model) passes through
  const Origin origin = model_origin(view, model);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const int64_t column[3] = {model.m[0][j].raw, model.m[1][j].raw, model.m[2][j].raw};
      r.m[i][j] = q16::from_raw(saturate32(round_shift(rotate_q16(view, i, column), 16)));
    }
    r.m[i][3] = q16::from_raw(origin.eye[i]);
  }
  return r;
}

vec3 to_eye_space(const View& view, const mat4& model, vec3 p) {
  const Origin origin = model_origin(view, model);
  const int64_t offset[3] = {p.x.raw - origin.world[0], p.y.raw - origin.world[1], p.z.raw - origin.world[2]};
  int32_t out[3];
  for (int i = 0; i < 3; ++i) out[i] = saturate32(origin.eye[i] + round_shift(rotate_q16(view, i, offset), 16));
  return make_vec3(out[0], out[1], out[2]);
}

unit3 to_eye_direction(const View& view, vec3 d) {
  const int64_t v[3] = {d.x.raw, d.y.raw, d.z.raw};
  return normalize64(rotate_q16(view, 0, v), rotate_q16(view, 1, v), rotate_q16(view, 2, v));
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

MeshTransform mesh_transform(const mat4& mv, const MeshHeader& mesh) {
  MeshTransform t{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) t.linear[i][j] = mv.m[i][j].raw;
    // Each product rounded to Q15.16 first, so the sum stays far from the int64 range whatever the inputs.
    int64_t s = mv.m[i][3].raw;
    for (int j = 0; j < 3; ++j) s += round_shift(int64_t{mv.m[i][j].raw} * mesh.center[j], 16);
    t.base[i] = s;
  }
  const int e = mesh.position_exponent;  // -30..15 (validated)
  t.scale = e >= 0 ? int32_t{1} << e : 1;
  t.half = e < 0 ? int64_t{1} << (-e - 1) : 0;
  t.shift = e < 0 ? -e : 0;
  return t;
}

}  // namespace fixel
