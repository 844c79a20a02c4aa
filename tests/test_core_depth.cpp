// SPDX-License-Identifier: MIT
// Depth code: monotonic, in range, with the mantissa width and relative resolution depth.h documents.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>

#include "fixel/depth.h"

using namespace fixel;

namespace {
q16 q(double v) { return q16::from_raw(int32_t(std::lround(v * 65536))); }
}  // namespace

TEST_CASE("the mantissa width follows the near/far ratio") {
  REQUIRE(make_depth_params(q(0.1), q(100)).mantissa_bits == 12);
  REQUIRE(make_depth_params(q(1), q(10)).mantissa_bits == 13);
  REQUIRE(make_depth_params(q(1), q(1.5)).mantissa_bits == 14);  // e(far) = 1: s just below 2^31 has one leading zero
  REQUIRE(make_depth_params(q(0.01), q(10000)).mantissa_bits == 11);
}

TEST_CASE("depth codes grow with distance and stay below the clear value") {
  for (const auto& [n, f] : {std::pair{0.1, 100.0}, std::pair{1.0, 10.0}, std::pair{0.5, 3.0}}) {
    const DepthParams d = make_depth_params(q(n), q(f));
    REQUIRE(depth_code(d, 1u << 31) == (1u << d.mantissa_bits) - 1);  // e = 0, mantissa 0
    uint32_t previous = 0;
    for (uint32_t s = 1u << 31; s >= d.s_far; s -= 1 + s / 4096) {
      const uint32_t code = depth_code(d, s);
      REQUIRE(code >= previous);
      REQUIRE(code < depth_clear);
      previous = code;
    }
  }
}

