// Integer numerics: reciprocal, square root, reciprocal square root, sine and integer power.
//
// All are pure integer code; the tables are computed at compile time with integer arithmetic (no floating point
// anywhere, not even to build a table). Error bounds are measured against double precision in
// tests/test_core_numeric.cpp, which asserts them:
//
//   reciprocal(q16)    exact: round(2^32 / raw), saturated          (|error| <= 0.5 step)
//   isqrt64(u64)       exact: floor(sqrt(x))
//   rsqrt64(u64)       relative error < 2^-28 (8-bit seed table and two Newton steps)
//   sin / cos(Angle)   |error| < 1.5e-6 (512-entry quarter-wave table in Q1.30, linear interpolation;
//                      the interpolation bound is h^2/8 with h = pi/1024)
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

// sin of p/2^30 quarter turns, p in [0, 2^30].
constexpr int32_t quarter_sine(uint32_t p) {
  const uint32_t index = p >> 21;
  if (index >= 512) return sine_table.q30[512];
  const int64_t frac = p & ((1u << 21) - 1);
  const int64_t a = sine_table.q30[index];
  const int64_t b = sine_table.q30[index + 1];
  return static_cast<int32_t>(a + round_shift((b - a) * frac, 21));
}

}  // namespace detail

constexpr q30 sin(Angle a) {
  const uint32_t quadrant = a.turns >> 30;
  const uint32_t p = a.turns & ((1u << 30) - 1);
  const int32_t s = (quadrant & 1u) ? detail::quarter_sine((1u << 30) - p) : detail::quarter_sine(p);
  return q30::from_raw(quadrant >= 2 ? -s : s);
}
constexpr q30 cos(Angle a) { return sin(Angle{a.turns + (1u << 30)}); }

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
