// SPDX-License-Identifier: MIT
// Divide: exact integer quotients by a divisor that is used more than once, without a 64-bit divide instruction.
//
// Why. 32-bit cores have no 64-bit divide: armv7-a (Debian armhf) and Cortex-M call libgcc's __aeabi_uldivmod,
// about 184 and 58 instructions a call, and armv7-a has no 32-bit divide either. The pipeline divides by w three
// times per vertex (to_screen) and by an edge's height twice per edge (raster.cpp): a third of an armhf frame.
// So on 32-bit targets a divisor becomes a reciprocal once (a 128-entry seed table and two Newton steps, four
// 32 × 32 → 64-bit multiplies), and each quotient a multiply, a multiply back and a correction of at most a few
// steps: the exact floor, the same bits as the division. 64-bit targets (x86-64, aarch64) divide in one
// instruction, which is fewer instructions than the reciprocal, and keep it (`Divisor`, below, picks per target;
// tests/test_core_numeric.cpp checks both forms against each other on every build).
#pragma once
#include <bit>
#include <cstdint>

namespace fixel {

// Divides by the hardware's 64-bit divide.
struct NativeDivisor {
  uint32_t d = 1;
  static constexpr NativeDivisor of(uint32_t d) { return {d}; }
  // floor(a / d), for a / d < 2^32.
  constexpr uint32_t floor(uint64_t a) const { return static_cast<uint32_t>(a / d); }
};

namespace detail {

struct ReciprocalSeeds {
  uint32_t q31[128];  // 2^31 / D at the middle of each of 128 bins of D in [0.5, 1), Q1.31 (below 2^32)
};
constexpr ReciprocalSeeds make_reciprocal_seeds() {
  ReciprocalSeeds t{};
  // Bin i covers D in [(128 + i)/256, (129 + i)/256); its middle is (257 + 2i)/512, and 2^31 / that = 2^40/(257+2i).
  for (uint32_t i = 0; i < 128; ++i) t.q31[i] = static_cast<uint32_t>((uint64_t{1} << 40) / (257u + 2u * i));
  return t;
}
inline constexpr ReciprocalSeeds reciprocal_seeds = make_reciprocal_seeds();

}  // namespace detail

// How a reciprocal starts (ReciprocalDivisor): from the 128-entry table, then two Newton steps; or, on a core that
// divides 32-bit numbers in one instruction (Cortex-M3/M4/M7: __ARM_FEATURE_IDIV), from one such quotient, good to
// 2^-14, then one step (28 instructions fewer a divisor on the Cortex-M4, measured). Either way the reciprocal is
// below the exact one, which is all floor() needs to be exact.
enum class ReciprocalSeed : uint8_t { table, divide };
#if defined(__ARM_FEATURE_IDIV)
inline constexpr ReciprocalSeed native_seed = ReciprocalSeed::divide;
#else
inline constexpr ReciprocalSeed native_seed = ReciprocalSeed::table;
#endif

// Divides by multiplying with a reciprocal. With L the bit length of d and D = d / 2^L in [0.5, 1), `reciprocal`
// is 2^31 / D, a little below it (seed error 2^-8 from the table or 2^-14 from a quotient, squared by each Newton
// step, plus the truncations: measured below 2^-29 and 2^-28 relative in the test), so that
// a / d = (a / 2^L) · reciprocal / 2^31.
struct ReciprocalDivisor {
  uint32_t d = 1;
  uint32_t reciprocal = 0;
  int bits = 0;  // L

  static constexpr ReciprocalDivisor of(uint32_t d) { return with_seed<native_seed>(d); }  // d >= 1

  template <ReciprocalSeed Seed>
  static constexpr ReciprocalDivisor with_seed(uint32_t d) {
    const int bits = 32 - std::countl_zero(d);
    const uint32_t dn = d << (32 - bits);  // D in Q0.32, top bit set
    uint32_t r;
    if constexpr (Seed == ReciprocalSeed::divide)  // (2^32 − 1) / (D's top 16 bits + 1): below 2^16 / D, within 2^-14
      r = (0xFFFFFFFFu / ((dn >> 16) + 1)) << 15;
    else
      r = detail::reciprocal_seeds.q31[(dn >> 24) & 0x7F];
    constexpr int steps = Seed == ReciprocalSeed::divide ? 1 : 2;
    for (int step = 0; step < steps; ++step) {  // Newton: R ← R · (2 − D·R), each product 32 × 32 bits
      const uint64_t dr = uint64_t{dn} * r;                           // D·R in Q.63, within 2^-7 of 1
      const auto two_minus = static_cast<uint32_t>((0 - dr) >> 32);  // 2 − D·R in Q.31 (2^64 − dr, modulo 2^64)
      const uint64_t next = (uint64_t{r} * two_minus) >> 31;         // Q1.31 · Q.31 → Q.62 → Q1.31
      r = next > 0xFFFFFFFFu ? 0xFFFFFFFFu : static_cast<uint32_t>(next);  // R < 2 stays below 2^32
    }
    return {d, r, bits};
  }

  // floor(a / d), for a / d < 2^32. a / 2^L < 2^32 then, so the estimate is one 32 × 32 multiply. The reciprocal
  // is at most 2^31 / D (Newton's steps approach it from below, the truncations only lower it), so the estimate is
  // never high; it is low by the truncations (below 3) and the reciprocal's error (below 8 at the largest
  // quotients), and the remainder steps it up to the exact floor.
  constexpr uint32_t floor(uint64_t a) const {
    const auto top = static_cast<uint32_t>(a >> bits);
    auto q = static_cast<uint32_t>((uint64_t{top} * reciprocal) >> 31);
    for (uint64_t rem = a - uint64_t{q} * d; rem >= d; rem -= d) ++q;
    return q;
  }
};

#if UINTPTR_MAX > 0xFFFFFFFFu
using Divisor = NativeDivisor;  // 64-bit cores divide 64-bit numbers in one instruction
#else
using Divisor = ReciprocalDivisor;
#endif

// 32-bit remainders: the divide instruction where the core has one (the 64-bit cores, Cortex-M3/M4/M7, armv7ve),
// else the reciprocal (Debian's armhf baseline would call libgcc for each).
struct Modulus {
  uint32_t d = 1;
  Divisor divisor{};
  static constexpr Modulus of(uint32_t d) { return {d, Divisor::of(d)}; }
  constexpr uint32_t of_value(uint32_t a) const {
#if UINTPTR_MAX > 0xFFFFFFFFu || defined(__ARM_FEATURE_IDIV)
    return a % d;
#else
    return a - divisor.floor(a) * d;
#endif
  }
};

// Signed quotients, for |a / d| < 2^32: floor, ceiling, and rounded to nearest with ties away from zero
// (round_div's rule). The native forms are the plain signed division and its remainder, as the compiler fuses them.
constexpr int64_t floor_divide(int64_t a, NativeDivisor d) {
  const int64_t q = a / int64_t{d.d};
  return a % int64_t{d.d} < 0 ? q - 1 : q;
}
constexpr int64_t round_divide(int64_t a, NativeDivisor d) {
  const int64_t half = d.d / 2;
  return (a + (a < 0 ? -half : half)) / int64_t{d.d};
}
constexpr int64_t floor_divide(int64_t a, const ReciprocalDivisor& d) {
  if (a >= 0) return d.floor(uint64_t(a));
  return -int64_t{d.floor(uint64_t(-a) + d.d - 1)};
}
constexpr int64_t round_divide(int64_t a, const ReciprocalDivisor& d) {
  const int64_t q = d.floor((a < 0 ? uint64_t(-a) : uint64_t(a)) + d.d / 2);
  return a < 0 ? -q : q;
}
template <class D>
constexpr int64_t ceil_divide(int64_t a, const D& d) {
  return -floor_divide(-a, d);
}

}  // namespace fixel
