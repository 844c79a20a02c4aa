// SPDX-License-Identifier: MIT
// Integer numerics: reciprocal, square root, reciprocal square root, sine and integer power.
//
// All are pure integer code; the tables are computed at compile time with integer arithmetic (no floating point
// anywhere, not even to build a table). Error bounds are measured against double precision in
// tests/test_core_numeric.cpp, which asserts them:
//
//   reciprocal(q16)    exact: round(2^32 / raw), saturated          (|error| <= 0.5 step)
//   isqrt64(u64)       exact: floor(sqrt(x))
//   rsqrt64(u64)       relative error < 2^-28 (8-bit seed table and two Newton steps)
//   sin / cos(Angle)   |error| < 4e-9 (measured 3.0e-9), a few steps of Q1.30 (512-entry quarter-wave table in Q1.30, then the
//                      angle sum with the rest's Taylor terms: setup precise enough for the 2^-15 pixel of
//                      docs/pipeline.md)
//   pow_q30(x, n)      |error| <= n * 2^-30 for x in [0, 1] (binary exponentiation, each product rounded once)
#pragma once
#include <bit>
#include <cstdint>

#include "fixel/fixed.h"

namespace fixel {

// floor(sqrt(x)), exact, bit by bit (32 iterations).
constexpr uint32_t isqrt64(uint64_t x) {
  uint64_t result = 0;
  uint64_t bit = uint64_t{1} << 62;
  while (bit > x) bit >>= 2;
  while (bit != 0) {
    if (x >= result + bit) {
      x -= result + bit;
      result = (result >> 1) + bit;
    } else {
      result >>= 1;
    }
    bit >>= 2;
  }
  return static_cast<uint32_t>(result);
}

// 1 / x in Q15.16, rounded to nearest; saturates for |x| < 2^-15 (and for x == 0, to +max).
constexpr q16 reciprocal(q16 x) {
  if (x.raw == 0) return q16::from_raw(int32_max);
  return q16::from_raw(saturate32(round_div(int64_t{1} << 32, x.raw)));
}

// 1 / sqrt(s) = mantissa * 2^-exponent, with mantissa in Q1.30 (0.5 .. 1.0]. s must be > 0.
struct Rsqrt {
  uint32_t mantissa;
  int exponent;
};

namespace detail {

struct RsqrtSeeds {
  uint32_t q24[192];  // 1/sqrt(M) in Q1.24 at the middle of each of 192 bins of M in [1, 4)
};
constexpr RsqrtSeeds make_rsqrt_seeds() {
  RsqrtSeeds t{};
  // Bin i covers M in [(64+i)/64, (65+i)/64); its middle is (129 + 2i)/128, and
  // 2^24 / sqrt((129+2i)/128) = sqrt(2^55 / (129 + 2i)).
  for (uint32_t i = 0; i < 192; ++i) t.q24[i] = isqrt64((uint64_t{1} << 55) / (129u + 2u * i));
  return t;
}
inline constexpr RsqrtSeeds rsqrt_seeds = make_rsqrt_seeds();

}  // namespace detail

constexpr Rsqrt rsqrt64(uint64_t s) {
  // Normalize by an even shift so that m = s * 2^k lies in [2^62, 2^64), i.e. M = m / 2^62 in [1, 4).
  const int k = std::countl_zero(s) & ~1;
  const uint64_t m = s << k;
  // Every factor below fits 32 bits, so each product is one 32 × 32 → 64-bit multiply on any core.
  const auto m_q30 = static_cast<uint32_t>(m >> 32);  // M in Q2.30
  uint32_t y = detail::rsqrt_seeds.q24[(m >> 56) - 64] << 6;  // Q1.30 seed, 8 good bits, <= 2^30
  for (int step = 0; step < 2; ++step) {                      // Newton: y <- y (3 - M y^2) / 2
    const auto y2 = static_cast<uint32_t>((uint64_t{y} * y) >> 30);      // Q2.30, <= 2^30 + tiny
    const auto my2 = static_cast<uint32_t>((uint64_t{m_q30} * y2) >> 30);  // ~1.0 in Q2.30
    y = static_cast<uint32_t>((uint64_t{y} * ((3u << 30) - my2)) >> 31);
  }
  // 1/sqrt(s) = 2^(k/2) / sqrt(m) = 2^(k/2) * 2^-31 / sqrt(M) = y * 2^(k/2 - 61).
  return Rsqrt{y, 61 - k / 2};
}

// An angle as a fraction of a full turn: 2^32 = 360 degrees, so angles wrap for free.
struct Angle {
  uint32_t turns = 0;
};

namespace detail {

struct SineTable {
  int32_t q30[513];  // sin(pi/2 * i/512) in Q1.30
};
constexpr SineTable make_sine_table() {
  SineTable t{};
  constexpr int64_t half_pi_q30 = 1686629713;  // round(pi/2 * 2^30)
  for (int64_t i = 0; i <= 512; ++i) {
    const int64_t x = (half_pi_q30 * i) / 512;  // Q2.30
    const int64_t x2 = (x * x) >> 30;
    // Taylor series x - x^3/3! + x^5/5! - ... to x^17: the next term is below 2^-36 on [0, pi/2].
    int64_t term = x;
    int64_t sum = x;
    for (int64_t n = 1; n <= 8; ++n) {
      term = -((term * x2) >> 30) / ((2 * n) * (2 * n + 1));
      sum += term;
    }
    t.q30[i] = static_cast<int32_t>(sum > (int64_t{1} << 30) ? (int64_t{1} << 30) : sum);
  }
  return t;
}
inline constexpr SineTable sine_table = make_sine_table();

// sin of p/2^30 quarter turns, p in [0, 2^30]: the table's nearest point below, a, moved by the rest, d < pi/1024,
// with sin(a + d) = sin a + (cos a · sin d − sin a · (1 − cos d)), sin d = d − d³/6 and 1 − cos d = d²/2 (the
// terms left out are below 2^-36). cos a is the table read backwards. Within 3 steps of Q1.30: the table's and
// the products' roundings.
constexpr int32_t quarter_sine(uint32_t p) {
  constexpr int64_t half_pi_q30 = 1686629713;  // round(pi/2 * 2^30)
  const uint32_t index = p >> 21;
  if (index >= 512) return sine_table.q30[512];
  const int64_t sin_a = sine_table.q30[index];
  const int64_t cos_a = sine_table.q30[512 - index];
  const int64_t d = round_shift(int64_t{p & ((1u << 21) - 1)} * half_pi_q30, 30);  // radians, Q.30, < 2^22
  const int64_t d2 = round_shift(d * d, 30);
  // d³/6 is below 2^6 steps: divided by 6 as a multiply by 2^16/6, which a 32-bit core needs no divide for.
  const int64_t sin_d = d - round_shift(round_shift(d * d2, 30) * 10923, 16);
  return static_cast<int32_t>(sin_a + round_shift(cos_a * sin_d - sin_a * (d2 >> 1), 30));
}

}  // namespace detail

constexpr q30 sin(Angle a) {
  const uint32_t quadrant = a.turns >> 30;
  const uint32_t p = a.turns & ((1u << 30) - 1);
  const int32_t s = (quadrant & 1u) ? detail::quarter_sine((1u << 30) - p) : detail::quarter_sine(p);
  return q30::from_raw(quadrant >= 2 ? -s : s);
}
constexpr q30 cos(Angle a) { return sin(Angle{a.turns + (1u << 30)}); }

// sin and cos of an angle of at most an eighth of a turn, each precise relative to itself: sin = x · S and
// cos = C, with x the angle in radians as a 32-bit mantissa, x = x_mantissa · 2^-x_exponent, and S = sin(x)/x and C
// in Q1.30 from their Taylor series to x^12 (the rest below 2^-36). The table's sine (above) is within 4e-9, which
// is 2^-23 of a 3-degree sine: too coarse for a narrow field of view's focal length (transform.h), which this is
// for, once a frame. Each Horner step multiplies by a reciprocal constant rather than divides: no 64-bit division.
struct SmallAngle {
  uint32_t x_mantissa;  // in [2^31, 2^32), or 0 for a zero angle
  int x_exponent;
  int64_t sin_over_x, cos;  // Q1.30, within 3 steps
};
constexpr SmallAngle small_angle(uint32_t turns) {  // turns <= 2^29
  constexpr uint64_t two_pi_q29 = 3373259426u;     // round(2 pi · 2^29)
  const uint64_t x61 = uint64_t{turns} * two_pi_q29;  // x · 2^61 (x = turns · 2 pi / 2^32), exact
  const int64_t x = static_cast<int64_t>((x61 + (uint64_t{1} << 30)) >> 31);  // Q1.30
  const int64_t x2 = round_shift(x * x, 30);
  // 1 − x²/(k(k+1)) · (...), innermost first: 2^30 / (k(k+1)) rounded, for sin k = 12, 10, .., 2 and cos 11, .., 1.
  constexpr int64_t sin_steps[6] = {6882960, 9761289, 14913081, 25565282, 53687091, 178956971};
  constexpr int64_t cos_steps[6] = {8134408, 11930465, 19173961, 35791394, 89478485, 536870912};
  int64_t s = int64_t{1} << 30, c = int64_t{1} << 30;
  for (int i = 0; i < 6; ++i) {
    s = (int64_t{1} << 30) - round_shift(round_shift(x2 * sin_steps[i], 30) * s, 30);
    c = (int64_t{1} << 30) - round_shift(round_shift(x2 * cos_steps[i], 30) * c, 30);
  }
  const int shift = x61 == 0 ? 0 : (64 - std::countl_zero(x61)) - 32;
  return {static_cast<uint32_t>(x61 >> shift), 61 - shift, s, c};
}

// x^n for x in Q1.30, clamped to [0, 1] first (specular highlights), n >= 0; 0^0 = 1.
constexpr q30 pow_q30(q30 x, uint32_t n) {
  int64_t result = int64_t{1} << 30;
  int64_t base = x.raw < 0 ? 0 : x.raw > (1 << 30) ? (1 << 30) : x.raw;
  while (n != 0) {
    if (n & 1u) result = round_shift(result * base, 30);
    n >>= 1;
    if (n != 0) base = round_shift(base * base, 30);
  }
  return q30::from_raw(saturate32(result));
}

}  // namespace fixel
