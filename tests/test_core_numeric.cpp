// SPDX-License-Identifier: MIT
// Fixed-point numbers and integer numerics against double precision, asserting the error bounds numeric.h states.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <random>

#include "fixel/divide.h"
#include "fixel/fixed.h"
#include "fixel/linalg.h"
#include "fixel/numeric.h"

using namespace fixel;

namespace {
double value(q16 v) { return v.raw / 65536.0; }
double value(q30 v) { return v.raw / 1073741824.0; }
constexpr double pi = 3.14159265358979323846;
}  // namespace

TEST_CASE("q16 arithmetic rounds to nearest and saturates instead of overflowing") {
  std::mt19937 rng(1);
  std::uniform_int_distribution<int32_t> any(int32_min, int32_max);
  for (int i = 0; i < 100000; ++i) {
    const q16 a = q16::from_raw(any(rng)), b = q16::from_raw(any(rng));
    const double exact_sum = value(a) + value(b);
    const double exact_product = value(a) * value(b);
    const double top = int32_max / 65536.0, bottom = int32_min / 65536.0;
    REQUIRE(value(a + b) == Approx(std::clamp(exact_sum, bottom, top)).margin(1e-9));
    REQUIRE(value(a - b) == Approx(std::clamp(value(a) - value(b), bottom, top)).margin(1e-9));
    const double clamped = std::clamp(exact_product, bottom, top);
    REQUIRE(std::abs(value(a * b) - clamped) <= 0.5 / 65536.0 + 1e-12);
  }
  REQUIRE((-q16::from_raw(int32_min)).raw == int32_max);
  REQUIRE(q16::from_int(40000).raw == int32_max);
  REQUIRE(q16::from_int(-3).to_int() == -3);
  REQUIRE(q16::ratio(1, 3).raw == 21845);
  REQUIRE(q30::one().as<16>().raw == 65536);
  REQUIRE(q16::from_raw(3).as<30>().raw == 3 << 14);
}

TEST_CASE("reciprocal is exact to half a step") {
  std::mt19937 rng(2);
  std::uniform_int_distribution<int32_t> any(2, int32_max);
  for (int i = 0; i < 100000; ++i) {
    const int32_t raw = (i & 1) ? any(rng) : -any(rng);
    const double exact = 65536.0 / raw * 65536.0;  // 1/x in raw units
    const double clamped = std::clamp(exact, double(int32_min), double(int32_max));
    REQUIRE(std::abs(reciprocal(q16::from_raw(raw)).raw - clamped) <= 0.5 + 1e-9);
  }
}

TEST_CASE("isqrt64 is the exact floor of the square root") {
  std::mt19937_64 rng(3);
  for (int i = 0; i < 100000; ++i) {
    const uint64_t x = rng() >> (rng() % 64);
    const uint64_t r = isqrt64(x);
    REQUIRE(r * r <= x);
    REQUIRE((r + 1) * (r + 1) > x);
  }
  REQUIRE(isqrt64(0) == 0);
  REQUIRE(isqrt64(~uint64_t{0}) == 0xFFFFFFFFu);
}

TEST_CASE("rsqrt64 has relative error below 2^-28 over the whole 64-bit range") {
  std::mt19937_64 rng(4);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const uint64_t s = (rng() >> (rng() % 64)) | 1u;
    const Rsqrt r = rsqrt64(s);
    const double got = std::ldexp(double(r.mantissa), -r.exponent);
    const double exact = 1.0 / std::sqrt(double(s));
    worst = std::max(worst, std::abs(got / exact - 1));
  }
  WARN("rsqrt64 worst relative error " << worst);
  REQUIRE(worst < std::ldexp(1.0, -28));
}

TEST_CASE("normalize gives unit vectors within a few Q1.30 steps") {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int32_t> any(int32_min + 1, int32_max);
  for (int i = 0; i < 50000; ++i) {
    const int shift = i % 31;
    const int32_t x = any(rng) >> shift, y = any(rng) >> shift, z = any(rng) >> shift;
    if (x == 0 && y == 0 && z == 0) continue;
    const unit3 u = normalize_raw(x, y, z);
    const double len = std::sqrt(double(x) * x + double(y) * y + double(z) * z);
    REQUIRE(std::abs(value(u.x) - x / len) < 4e-9);
    REQUIRE(std::abs(value(u.y) - y / len) < 4e-9);
    REQUIRE(std::abs(value(u.z) - z / len) < 4e-9);
  }
  REQUIRE(normalize_raw(0, 0, 0).x.raw == 0);
}

TEST_CASE("sine and cosine are within 4e-9 everywhere (measured 3.0e-9: 3.2 steps of Q1.30)") {
  double worst = 0;
  for (uint64_t t = 0; t < (uint64_t{1} << 32); t += 4001) {  // a prime step visits every table interval, many points in each
    const Angle a{uint32_t(t)};
    const double radians = double(t) / 4294967296.0 * 2 * pi;
    worst = std::max(worst, std::abs(value(sin(a)) - std::sin(radians)));
    worst = std::max(worst, std::abs(value(cos(a)) - std::cos(radians)));
  }
  WARN("sine table worst error " << worst);
  REQUIRE(worst < 4e-9);
  REQUIRE(sin(Angle{1u << 30}).raw == 1 << 30);
  REQUIRE(sin(Angle{0}).raw == 0);
}

TEST_CASE("pow_q30 is within n steps of x^n on [0, 1]") {
  std::mt19937 rng(6);
  std::uniform_int_distribution<int32_t> unit(0, 1 << 30);
  for (uint32_t n : {0u, 1u, 2u, 3u, 7u, 16u, 33u, 128u, 1024u}) {
    for (int i = 0; i < 5000; ++i) {
      const q30 x = q30::from_raw(unit(rng));
      const double exact = std::pow(value(x), double(n));
      REQUIRE(std::abs(value(pow_q30(x, n)) - exact) <= (n + 1) * std::ldexp(1.0, -30));
    }
  }
  REQUIRE(pow_q30(q30::from_raw(0), 0).raw == 1 << 30);
  REQUIRE(pow_q30(q30::from_raw(-5), 3).raw == 0);
  REQUIRE(pow_q30(q30::from_raw(int32_max), 5).raw == 1 << 30);
}

TEST_CASE("both divisors give the exact floor, and the reciprocal is within 2^-29 (table) or 2^-28 (quotient) below 2^31 / D") {
  std::mt19937_64 rng(9);
  double worst_table = 0, worst_divide = 0;
  for (int i = 0; i < 300000; ++i) {
    const uint32_t d = uint32_t(rng() >> (32 + rng() % 32)) | 1u;
    const uint64_t quotient_bound = uint64_t{1} << (1 + rng() % 32);  // small quotients and those near 2^32
    const uint64_t a = (rng() % quotient_bound) * d + rng() % d;
    const uint64_t exact = a / d;
    INFO("a " << a << " d " << d);
    REQUIRE(NativeDivisor::of(d).floor(a) == exact);
    REQUIRE(ReciprocalDivisor::of(d).floor(a) == exact);
    const double ideal = std::ldexp(1.0, 31 + ReciprocalDivisor::of(d).bits) / d;  // 2^31 / D
    for (const ReciprocalDivisor& r : {ReciprocalDivisor::with_seed<ReciprocalSeed::table>(d),
                                       ReciprocalDivisor::with_seed<ReciprocalSeed::divide>(d)}) {
      REQUIRE(r.floor(a) == exact);
      REQUIRE(r.reciprocal <= ideal);
    }
    worst_table =
        std::max(worst_table, 1 - ReciprocalDivisor::with_seed<ReciprocalSeed::table>(d).reciprocal / ideal);
    worst_divide =
        std::max(worst_divide, 1 - ReciprocalDivisor::with_seed<ReciprocalSeed::divide>(d).reciprocal / ideal);
  }
  WARN("reciprocal's worst relative error: table " << worst_table << ", quotient " << worst_divide);
  REQUIRE(worst_table < std::ldexp(1.0, -29));
  REQUIRE(worst_divide < std::ldexp(1.0, -28));
  for (const uint32_t d : {1u, 2u, 3u, 0x80000000u, 0xFFFFFFFFu}) {  // the ends of the range
    for (const ReciprocalDivisor& r : {ReciprocalDivisor::with_seed<ReciprocalSeed::table>(d),
                                       ReciprocalDivisor::with_seed<ReciprocalSeed::divide>(d)}) {
      REQUIRE(r.floor(uint64_t{d} * 0xFFFFFFFFu) == 0xFFFFFFFFu);
      REQUIRE(r.floor(uint64_t{d} - 1) == 0);
    }
  }
}

TEST_CASE("Modulus gives the remainder of any 32-bit value") {
  std::mt19937_64 rng(10);
  for (int i = 0; i < 300000; ++i) {
    const uint32_t d = uint32_t(rng() >> (32 + rng() % 32)) | 1u;
    const auto a = uint32_t(rng());
    INFO("a " << a << " d " << d);
    REQUIRE(Modulus::of(d).of_value(a) == a % d);
  }
  for (const uint32_t d : {1u, 2u, 3u, 569u, 0x80000000u, 0xFFFFFFFFu})
    for (const uint32_t a : {0u, d - 1, d, 0xFFFFFFFFu}) REQUIRE(Modulus::of(d).of_value(a) == a % d);
}

TEST_CASE("signed quotients round as floor, ceiling and round_div do") {
  std::mt19937_64 rng(10);
  for (int i = 0; i < 100000; ++i) {
    const uint32_t d = uint32_t(rng() >> (33 + rng() % 31)) | 1u;
    const int64_t a = int64_t(rng() % (uint64_t{d} << 30)) * ((i & 1) ? 1 : -1);
    const ReciprocalDivisor r = ReciprocalDivisor::of(d);
    const int64_t q = a / int64_t{d}, m = a % int64_t{d};
    REQUIRE(floor_divide(a, r) == (m < 0 ? q - 1 : q));
    REQUIRE(ceil_divide(a, r) == (m > 0 ? q + 1 : q));
    REQUIRE(round_divide(a, r) == round_div(a, int64_t{d}));
    REQUIRE(round_divide(a, NativeDivisor::of(d)) == round_div(a, int64_t{d}));
  }
}
