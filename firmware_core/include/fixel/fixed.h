// SPDX-License-Identifier: MIT
// Fixed-point numbers: the format is part of the type.
//
// Fixed<F> holds a signed 32-bit integer `raw` standing for raw / 2^F. The formats the pipeline uses:
//
//   q16  = Fixed<16>  Q15.16   range [-32768, 32768), step 2^-16 ≈ 1.5e-5   positions, matrices, distances
//   q30  = Fixed<30>  Q1.30    range [-2, 2),         step 2^-30 ≈ 9.3e-10  unit vectors, colours, sines
//
// Overflow policy (never undefined behaviour): every operator here widens to 64 bits, rounds to nearest (ties
// toward +infinity) and SATURATES to the int32 range. The hot loops in raster.cpp work on raw integers instead,
// with the bounds that make them safe written beside them.
#pragma once
#include <cstdint>

namespace fixel {

inline constexpr int32_t int32_max = 2147483647;
inline constexpr int32_t int32_min = -int32_max - 1;

// In range is the common case: one sign-extension compare, then the clamp only when it fails.
constexpr int32_t saturate32(int64_t v) {
  const int32_t low = static_cast<int32_t>(v);
  if (__builtin_expect(int64_t{low} == v, 1)) return low;
  return v > 0 ? int32_max : int32_min;
}

// v / 2^s rounded to nearest (ties toward +infinity), for 0 <= s <= 62. Arithmetic shift of negative values is
// defined in C++20. Callers keep |v| below 2^62 so adding the half cannot overflow.
constexpr int64_t round_shift(int64_t v, int s) { return s == 0 ? v : (v + (int64_t{1} << (s - 1))) >> s; }

// a / b rounded to nearest (ties away from zero), b != 0. Callers keep |a| + |b|/2 below 2^63.
constexpr int64_t round_div(int64_t a, int64_t b) {
  const int64_t ua = a < 0 ? -a : a, ub = b < 0 ? -b : b;
  const int64_t q = (ua + ub / 2) / ub;
  return (a < 0) != (b < 0) ? -q : q;
}

template <int F>
struct Fixed {
  static_assert(F >= 0 && F <= 30, "Fixed<F> keeps at least one integer bit");
  static constexpr int frac_bits = F;
  static constexpr int32_t one_raw = int32_t{1} << F;

  int32_t raw = 0;

  static constexpr Fixed from_raw(int32_t r) { return Fixed{r}; }
  static constexpr Fixed from_int(int32_t i) { return Fixed{saturate32(int64_t{i} * one_raw)}; }
  // n / d, rounded; d != 0.
  static constexpr Fixed ratio(int32_t n, int32_t d) { return Fixed{saturate32(round_div(int64_t{n} * one_raw, d))}; }
  static constexpr Fixed one() { return Fixed{one_raw}; }

  // Floor to an integer.
  constexpr int32_t to_int() const { return raw >> F; }

  // The same value in another format (rounded, saturated).
  template <int G>
  constexpr Fixed<G> as() const {
    if constexpr (G >= F)
      return Fixed<G>::from_raw(saturate32(int64_t{raw} * (int64_t{1} << (G - F))));
    else
      return Fixed<G>::from_raw(saturate32(round_shift(raw, F - G)));
  }

  friend constexpr Fixed operator+(Fixed a, Fixed b) { return Fixed{saturate32(int64_t{a.raw} + b.raw)}; }
  friend constexpr Fixed operator-(Fixed a, Fixed b) { return Fixed{saturate32(int64_t{a.raw} - b.raw)}; }
  friend constexpr Fixed operator-(Fixed a) { return Fixed{saturate32(-int64_t{a.raw})}; }
  friend constexpr Fixed operator*(Fixed a, Fixed b) {
    return Fixed{saturate32(round_shift(int64_t{a.raw} * b.raw, F))};
  }
  // Fixed times a plain integer (saturated).
  friend constexpr Fixed operator*(Fixed a, int32_t k) { return Fixed{saturate32(int64_t{a.raw} * k)}; }
  Fixed& operator+=(Fixed b) { return *this = *this + b; }
  Fixed& operator-=(Fixed b) { return *this = *this - b; }

  friend constexpr bool operator==(Fixed a, Fixed b) { return a.raw == b.raw; }
  friend constexpr bool operator<(Fixed a, Fixed b) { return a.raw < b.raw; }
  friend constexpr bool operator<=(Fixed a, Fixed b) { return a.raw <= b.raw; }
  friend constexpr bool operator>(Fixed a, Fixed b) { return a.raw > b.raw; }
  friend constexpr bool operator>=(Fixed a, Fixed b) { return a.raw >= b.raw; }
};

using q16 = Fixed<16>;
using q30 = Fixed<30>;

// Product of two formats into a third: a * b with the result in Fixed<R> (rounded, saturated).
template <int R, int A, int B>
constexpr Fixed<R> mul(Fixed<A> a, Fixed<B> b) {
  static_assert(A + B >= R, "mul widens only by shifting right");
  return Fixed<R>::from_raw(saturate32(round_shift(int64_t{a.raw} * b.raw, A + B - R)));
}

}  // namespace fixel
