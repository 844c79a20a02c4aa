// Small vectors and matrices, GLM-style: value types and free functions.
//
// vec3 / vec4 / mat4 are in Q15.16 (q16); unit3 is a unit vector in Q1.30 (q30), for normals and light directions.
// Points carry w = 1 and vectors w = 0 (vec4, transform_point, transform_vector). Matrices are row-major,
// m[row][col], and multiply column vectors on their right, as in OpenGL: p' = M p.
//
// Overflow: products accumulate in 64 bits and are rounded once, then saturated to int32 (see fixed.h).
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

constexpr mat4 translate(vec3 t) {
  mat4 r = identity();
  r.m[0][3] = t.x;
  r.m[1][3] = t.y;
  r.m[2][3] = t.z;
  return r;
}

constexpr mat4 scale(vec3 s) {
  mat4 r{};
  r.m[0][0] = s.x;
  r.m[1][1] = s.y;
  r.m[2][2] = s.z;
  r.m[3][3] = q16::one();
  return r;
}

// Rotations about the axes, counter-clockwise looking from the positive axis toward the origin (glm::rotate).
// Rotation about `axis` (0 = x, 1 = y, 2 = z).
constexpr mat4 rotate(int axis, Angle a) {
  const q16 c = cos(a).as<16>();
  const q16 s = sin(a).as<16>();
  const int i = (axis + 1) % 3;  // the plane of rotation: (i, j) = (y, z), (z, x) or (x, y)
  const int j = (axis + 2) % 3;
  mat4 r = identity();
  r.m[i][i] = c;
  r.m[i][j] = -s;
  r.m[j][i] = s;
  r.m[j][j] = c;
  return r;
}
constexpr mat4 rotate_x(Angle a) { return rotate(0, a); }
constexpr mat4 rotate_y(Angle a) { return rotate(1, a); }
constexpr mat4 rotate_z(Angle a) { return rotate(2, a); }

}  // namespace fixel
