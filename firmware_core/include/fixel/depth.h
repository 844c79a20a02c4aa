// SPDX-License-Identifier: MIT
// Depth: the 16-bit z-buffer's code, the test (LESS) and the clear value.
//
// Why this mapping. What is interpolated across a triangle must be linear in screen space, which z/w and
// s = near/w are (z/w is an affine function of 1/w) and linear eye depth is not. The standard z/w code spends its
// 65,536 steps very unevenly: with near = 0.1 and far = 100 one step is 1.5e-6 units at the near plane but 0.38 units
// half-way and 1.5 units at the far plane. Fixel interpolates s = near/w in Q1.31 (32 bits, exact enough) and stores
// it as a 16-bit floating-point number: e leading zeros of s as the exponent and the next M bits as the mantissa,
// inverted so that the code grows with distance:
//
//   code = e·2^M + (2^M − 1 − mantissa) = (e << M) | (~(s << e) >> (31 − M))
//
// (s << e has its top bit set, so its complement is below 2^31 and the shifted complement is 2^M − 1 − mantissa.)
//
// M is chosen per frame as the widest mantissa whose exponent field still holds e(far). The relative depth step is then
// 2^−M to 2^−(M+1) of the distance everywhere: M = 12 for near = 0.1, far = 100 (ratio 1000) gives steps of 1.22e-5
// units at the near plane, 0.0119 in the middle and 0.0105 at the far plane (measured by `fixel-sim depth-resolution`,
// docs/pipeline.md). Pixels beyond the far plane (s < s_far) are discarded, which is the far clip. Cost per pixel
// (depth_code below): a bit scan, two table loads, a shift, a subtraction and the compare.
#pragma once
#include <bit>
#include <cstdint>

#include "fixel/fixed.h"

namespace fixel {

inline constexpr uint16_t depth_clear = 0xFFFF;  // "far": every surface in range has a smaller code

// The same code with b = 31 − e the position of the top bit of s: s << e is s·2^(31−b), so the complement shifted
// down by 31 − M is 2^(M+1) − 1 − (s >> (b − M)), and
//   code = (33 − b)·2^M − 1 − (s >> (b − M)),
// which DepthParams tabulates per b ((33 − b)·2^M − 1 and b − M): a bit scan, two loads, one variable shift and a
// subtraction, where the form above takes three variable shifts. It needs b >= M, i.e. s >= 2^M: with
// far/near <= 2^20, s_far >= 2^11 and M >= 10 already; make_depth_params raises s_far to 2^M beyond that ratio.
struct DepthCodeTable {
  uint32_t base[32] = {};  // (33 − b)·2^M − 1 at index b (b >= M)
  uint8_t shift[32] = {};  // b − M
};
// The table for a mantissa width m in 10..15 (entries below m are unused).
constexpr DepthCodeTable depth_code_table(int m) {
  DepthCodeTable t;
  for (int b = m; b < 32; ++b) {
    t.base[b] = (uint32_t(33 - b) << m) - 1;
    t.shift[b] = static_cast<uint8_t>(b - m);
  }
  return t;
}

struct DepthParams {
  uint32_t s_far = 1u << 12;  // near/far in Q1.31 (at least 2^M): pixels with s below it are beyond the far plane
  int mantissa_bits = 12;
  DepthCodeTable table = depth_code_table(12);
};

// near < far, both > 0, far/near <= 2^20.
constexpr DepthParams make_depth_params(q16 near, q16 far) {
  DepthParams d;
  const int64_t ratio = round_div(int64_t{near.raw} << 31, far.raw);
  d.s_far = ratio < 1 ? 1u : static_cast<uint32_t>(ratio);
  const int e_far = std::countl_zero(d.s_far);
  int m = 15;
  while (m > 1 && (1 << (16 - m)) - 1 <= e_far) --m;  // stops at 10 at the latest: 2^6 − 1 > 31
  d.mantissa_bits = m;
  d.table = depth_code_table(m);
  if (d.s_far < (1u << m)) d.s_far = 1u << m;  // only beyond the ratio allowed: the table's range
  return d;
}

// The code of s (s >= s_far >= 2^M: the top bit b is at least M, and __builtin_clz of a non-zero s is defined).
constexpr uint32_t depth_code(const DepthParams& d, uint32_t s) {
  const uint32_t b = 31u ^ uint32_t(__builtin_clz(s));
  return d.table.base[b] - (s >> d.table.shift[b]);
}

}  // namespace fixel
