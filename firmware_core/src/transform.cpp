// Transform: camera, frustum, normal matrix, quantized model-view, perspective divide and viewport.
#include "fixel/transform.h"

#include <bit>

namespace fixel {

namespace {

q16 to_q16(q30 v) { return v.as<16>(); }

// a · b for a unit vector and a Q15.16 point: Q15.16.
q16 dot_unit(unit3 a, vec3 b) {
  const int64_t s = int64_t{a.x.raw} * b.x.raw + int64_t{a.y.raw} * b.y.raw + int64_t{a.z.raw} * b.z.raw;
  return q16::from_raw(saturate32(round_shift(s, 30)));
}

}  // namespace

mat4 look_at(vec3 eye, vec3 target, vec3 up) {
  const unit3 f = normalize(target - eye);
  const unit3 s = normalize(cross(f, normalize(up)));
  const unit3 u = cross(s, f);
  mat4 r = identity();
  const unit3 rows[3] = {s, u, -f};
  for (int i = 0; i < 3; ++i) {
    r.m[i][0] = to_q16(rows[i].x);
    r.m[i][1] = to_q16(rows[i].y);
    r.m[i][2] = to_q16(rows[i].z);
    r.m[i][3] = -dot_unit(rows[i], eye);
  }
  return r;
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
  t.scale = e >= 0 ? int64_t{1} << e : 1;
  t.half = e < 0 ? int64_t{1} << (-e - 1) : 0;
  t.shift = e < 0 ? -e : 0;
  return t;
}

}  // namespace fixel
