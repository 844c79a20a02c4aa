// SPDX-License-Identifier: MIT
// Small vectors and matrices, GLM-style: value types and free functions.
//
// vec3 / vec4 / mat4 are in Q15.16 (q16); unit3 is a unit vector in Q1.30 (q30), for normals and light directions.
// Points carry w = 1 and vectors w = 0 (vec4, transform_point, transform_vector). Matrices are row-major,
// m[row][col], and multiply column vectors on their right, as in OpenGL: p' = M p.
//
// Overflow: products accumulate in 64 bits and are rounded once, then saturated to int32 (see fixed.h).
//
// Models are placed with Affine (below), not mat4: block floating point, for the 2^-15 pixel docs/pipeline.md promises.
#pragma once
#include <bit>
#include <cstdint>

#include "fixel/fixed.h"
#include "fixel/numeric.h"

namespace fixel {

template <class T>
struct Vec3 {
  T x, y, z;
  friend constexpr Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
  friend constexpr Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
  friend constexpr Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
  friend constexpr bool operator==(Vec3 a, Vec3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; }
};
using vec3 = Vec3<q16>;
using unit3 = Vec3<q30>;

struct vec4 {
  q16 x, y, z, w;
};

struct mat4 {
  q16 m[4][4];
};

constexpr vec3 make_vec3(int32_t x_raw, int32_t y_raw, int32_t z_raw) {
  return {q16::from_raw(x_raw), q16::from_raw(y_raw), q16::from_raw(z_raw)};
}

// a . b with the result in the vectors' own format (one rounding, saturated).
template <int F>
constexpr Fixed<F> dot(Vec3<Fixed<F>> a, Vec3<Fixed<F>> b) {
  const int64_t s = int64_t{a.x.raw} * b.x.raw + int64_t{a.y.raw} * b.y.raw + int64_t{a.z.raw} * b.z.raw;
  return Fixed<F>::from_raw(saturate32(round_shift(s, F)));
}

template <int F>
constexpr Vec3<Fixed<F>> cross(Vec3<Fixed<F>> a, Vec3<Fixed<F>> b) {
  auto c = [](Fixed<F> p, Fixed<F> q, Fixed<F> r, Fixed<F> s) {  // p*q - r*s, rounded once
    return Fixed<F>::from_raw(saturate32(round_shift(int64_t{p.raw} * q.raw - int64_t{r.raw} * s.raw, F)));
  };
  return {c(a.y, b.z, a.z, b.y), c(a.z, b.x, a.x, b.z), c(a.x, b.y, a.y, b.x)};
}

template <int F>
constexpr Vec3<Fixed<F>> operator*(Vec3<Fixed<F>> v, Fixed<F> s) {
  return {v.x * s, v.y * s, v.z * s};
}

// The unit vector along (x, y, z), given as raw integers of any one scale; the zero vector gives zero.
// Accurate to a few steps of Q1.30 (rsqrt64's error plus one rounding per component).
constexpr unit3 normalize_raw(int32_t x, int32_t y, int32_t z) {
  const uint64_t s = uint64_t(int64_t{x} * x) + uint64_t(int64_t{y} * y) + uint64_t(int64_t{z} * z);
  if (s == 0) return {};
  const Rsqrt r = rsqrt64(s);
  const int shift = r.exponent - 30;  // |v_i| * mantissa / 2^exponent, in Q1.30; 0 <= shift <= 31
  auto n = [&](int32_t v) { return q30::from_raw(saturate32(round_shift(int64_t{v} * r.mantissa, shift))); };
  return {n(x), n(y), n(z)};
}
template <int F>
constexpr unit3 normalize(Vec3<Fixed<F>> v) {
  return normalize_raw(v.x.raw, v.y.raw, v.z.raw);
}

// Unit vector along a 64-bit vector: shifted down to 30 bits first, so any magnitude works. Inline: it runs per lit
// vertex and, for point lights and specular, per Phong pixel.
constexpr unit3 normalize64(int64_t x, int64_t y, int64_t z) {
  auto magnitude = [](int64_t v) { return v < 0 ? -v : v; };
  const uint64_t largest = uint64_t(magnitude(x) | magnitude(y) | magnitude(z));
  const int bits = 64 - std::countl_zero(largest);
  const int shift = bits > 30 ? bits - 30 : 0;  // keep each component within 30 bits: the squares sum below 2^62
  return normalize_raw(static_cast<int32_t>(x >> shift), static_cast<int32_t>(y >> shift),
                       static_cast<int32_t>(z >> shift));
}

constexpr mat4 identity() {
  mat4 r{};
  for (int i = 0; i < 4; ++i) r.m[i][i] = q16::one();
  return r;
}

// Four Q15.16 products summed and rounded once to Q15.16, saturated. Each product of two int32 is below 2^62, so
// four of them can pass int64: each is split at bit 16 and the halves are summed apart (below 2^48 and 2^18). The
// result is what the exact sum rounds to (round_shift's rule), whatever the inputs.
struct ProductSum {
  int64_t high = 0, low = 0;
  constexpr void add(q16 a, q16 b) {
    const int64_t p = int64_t{a.raw} * b.raw;
    high += p >> 16;
    low += p & 0xFFFF;
  }
  constexpr q16 rounded() const { return q16::from_raw(saturate32(high + ((low + 0x8000) >> 16))); }
};

constexpr mat4 operator*(const mat4& a, const mat4& b) {
  mat4 r{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      ProductSum s;
      for (int k = 0; k < 4; ++k) s.add(a.m[i][k], b.m[k][j]);
      r.m[i][j] = s.rounded();
    }
  return r;
}

constexpr vec4 operator*(const mat4& a, vec4 v) {
  const q16 in[4] = {v.x, v.y, v.z, v.w};
  q16 out[4];
  for (int i = 0; i < 4; ++i) {
    ProductSum s;
    for (int k = 0; k < 4; ++k) s.add(a.m[i][k], in[k]);
    out[i] = s.rounded();
  }
  return {out[0], out[1], out[2], out[3]};
}

constexpr vec3 transform_point(const mat4& a, vec3 p) {
  const vec4 r = a * vec4{p.x, p.y, p.z, q16::one()};
  return {r.x, r.y, r.z};
}
constexpr vec3 transform_vector(const mat4& a, vec3 v) {
  const vec4 r = a * vec4{v.x, v.y, v.z, q16{}};
  return {r.x, r.y, r.z};
}

// A model transform p' = L·p + t, kept precise enough that a vertex lands within 2^-15 pixel of where exact arithmetic
// would put it (docs/pipeline.md, "Fixed-point formats"): in mat4's Q15.16 a unit rotation is off by up to 2^-17, which
// is up to 1/256 pixel a unit of model at 90 pixels a unit.
//
// L is block floating point, so that any scale keeps 30 bits: Q1.30 mantissas sharing a power of two,
// L = m · 2^exponent / 2^30, the largest |m| in [2^29, 2^30) (all zero for a zero L). t is Q31.32 (int64), held
// within ±2^15 units, as eye space is. Composed with *, built with translate, scale and rotate_x/y/z (glm's
// conventions), or taken from a mat4's first three rows with to_affine.
struct Affine {
  int32_t m[3][3];
  int exponent;
  int64_t t[3];
};

inline constexpr int64_t affine_translation_limit = int64_t{1} << 47;  // ±2^15 units in Q.32

// v · 2^e, rounded to nearest for e < 0; for e > 0 saturated to ±2^60, so that a few such terms (mul_shift's two,
// three products of a row and a translation) sum without overflow.
constexpr int64_t shift_by(int64_t v, int e) {
  if (e <= 0) return e < -62 ? 0 : round_shift(v, -e);
  const int64_t limit = (int64_t{1} << 60) >> (e > 60 ? 60 : e);
  return v >= limit ? int64_t{1} << 60 : v <= -limit ? -(int64_t{1} << 60) : v * (int64_t{1} << e);
}

// a · b · 2^-s for |a| < 2^48 and |b| < 2^31, within one step: a split at bit 24 keeps each product below 2^55.
// Below 2^61 in magnitude (shift_by's saturation), so three of them and a translation stay below 2^63.
constexpr int64_t mul_shift(int64_t a, int32_t b, int s) {
  const int64_t high = a >> 24, low = a & 0xFFFFFF;
  return shift_by(high * b, 24 - s) + shift_by(low * b, -s);
}

constexpr int64_t held_translation(int64_t v) {
  return v > affine_translation_limit ? affine_translation_limit
                                      : v < -affine_translation_limit ? -affine_translation_limit : v;
}

// L = a · 2^exponent / 2^30 for any int64 entries, brought to Affine's mantissas (one rounding).
constexpr Affine normalized_affine(const int64_t a[3][3], int exponent, const int64_t t[3]) {
  uint64_t largest = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) largest |= uint64_t(a[i][j] < 0 ? -a[i][j] : a[i][j]);
  const int shift = largest == 0 ? 0 : (64 - std::countl_zero(largest)) - 30;  // the largest lands in [2^29, 2^30)
  Affine r{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r.m[i][j] = static_cast<int32_t>(shift_by(a[i][j], -shift));
    r.t[i] = held_translation(t[i]);
  }
  r.exponent = largest == 0 ? 0 : exponent + shift;
  // Rounding may carry the largest to 2^30: one more bit off keeps it a mantissa.
  bool carried = false;
  for (auto& row : r.m)
    for (int32_t v : row) carried = carried || v >= (1 << 30) || v <= -(1 << 30);
  if (carried) {
    for (auto& row : r.m)
      for (int32_t& v : row) v = static_cast<int32_t>(round_shift(v, 1));
    ++r.exponent;
  }
  return r;
}

constexpr Affine affine_of_entries(const int64_t a[3][3], int exponent, vec3 t) {
  const int64_t tq[3] = {int64_t{t.x.raw} << 16, int64_t{t.y.raw} << 16, int64_t{t.z.raw} << 16};
  return normalized_affine(a, exponent, tq);
}

// A mat4's upper three rows (an affine matrix; row 3 is taken to be 0, 0, 0, 1), exactly.
constexpr Affine to_affine(const mat4& m) {
  int64_t a[3][3]{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a[i][j] = m.m[i][j].raw;
  return affine_of_entries(a, 14, {m.m[0][3], m.m[1][3], m.m[2][3]});  // Q.16 = Q.30 · 2^14
}

// The transform in Q15.16, each entry rounded once and saturated.
constexpr mat4 to_mat4(const Affine& a) {
  mat4 r{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r.m[i][j] = q16::from_raw(saturate32(shift_by(a.m[i][j], a.exponent - 14)));
    r.m[i][3] = q16::from_raw(saturate32(round_shift(a.t[i], 16)));
  }
  r.m[3][3] = q16::one();
  return r;
}

constexpr Affine operator*(const Affine& a, const Affine& b) {
  int64_t l[3][3];  // each sum of three products of mantissas below 2^30: below 2^62
  int64_t t[3];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      l[i][j] = int64_t{a.m[i][0]} * b.m[0][j] + int64_t{a.m[i][1]} * b.m[1][j] + int64_t{a.m[i][2]} * b.m[2][j];
    t[i] = a.t[i];
    for (int k = 0; k < 3; ++k) t[i] += mul_shift(b.t[k], a.m[i][k], 30 - a.exponent);
  }
  return normalized_affine(l, a.exponent + b.exponent - 30, t);
}

// Row i of L·p + t in Q31.32 for a point p of Q15.16 raw values: each product within a step (Q.16 · Q.30 · 2^e
// → Q.32), below 2^61, so the sum stays within int64.
constexpr int64_t transform_row(const Affine& a, int i, const int32_t p[3]) {
  int64_t s = a.t[i];
  for (int j = 0; j < 3; ++j) s += mul_shift(p[j], a.m[i][j], 14 - a.exponent);
  return s;
}

// L·p + t in Q15.16, rounded once more and saturated.
constexpr vec3 transform_point(const Affine& a, vec3 p) {
  const int32_t raw[3] = {p.x.raw, p.y.raw, p.z.raw};
  int32_t out[3];
  for (int i = 0; i < 3; ++i) out[i] = saturate32(round_shift(transform_row(a, i, raw), 16));
  return make_vec3(out[0], out[1], out[2]);
}

constexpr Affine translate(vec3 t) {
  const int64_t one[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  return affine_of_entries(one, 30, t);
}

constexpr Affine scale(vec3 s) {
  const int64_t d[3][3] = {{s.x.raw, 0, 0}, {0, s.y.raw, 0}, {0, 0, s.z.raw}};
  return affine_of_entries(d, 14, {});
}

// Rotations about the axes, counter-clockwise looking from the positive axis toward the origin (glm::rotate).
// Rotation about `axis` (0 = x, 1 = y, 2 = z).
constexpr Affine rotate(int axis, Angle a) {
  const int64_t c = cos(a).raw, s = sin(a).raw;
  const int i = (axis + 1) % 3;  // the plane of rotation: (i, j) = (y, z), (z, x) or (x, y)
  const int j = (axis + 2) % 3;
  int64_t r[3][3]{};
  r[axis][axis] = int64_t{1} << 30;
  r[i][i] = c;
  r[i][j] = -s;
  r[j][i] = s;
  r[j][j] = c;
  return affine_of_entries(r, 0, {});
}
constexpr Affine rotate_x(Angle a) { return rotate(0, a); }
constexpr Affine rotate_y(Angle a) { return rotate(1, a); }
constexpr Affine rotate_z(Angle a) { return rotate(2, a); }

}  // namespace fixel
