// SPDX-License-Identifier: MIT
// Raster: triangle setup, the exact edge walk, and one span loop per set of interpolated attributes.
//
// Why no clamp in the pack: the colour at a pixel centre inside the triangle is a convex combination of the vertex
// colours (each in 0..max levels), plus the error of the setup (each gradient rounded to 2^-20 of a level, times at
// most 2^14 pixels of distance from the anchor vertex: below 2^-6 of a level). The rounding offset of half a level
// (or the dither offset, at least 1/32 of a level from either end) keeps the truncated level within 0..max.
#include "fixel/raster.h"

#include <bit>
#include <cstddef>
#include <type_traits>

namespace fixel {

namespace {

// Inlined: a call per gradient costs as much as the gradient (GCC leaves it out of line in the large rasterizers).
#if defined(__GNUC__)
#define FIXEL_INLINE inline __attribute__((always_inline))
#else
#define FIXEL_INLINE inline
#endif
// GCC's vectorizer turns the per-span 64-bit products into SSE2 emulations (no 64-bit lane multiply) and shuffles;
// the rasterizers are kept scalar, and their loops over attributes unrolled (-O2 does not unroll them, and the
// values then stay in registers).
#if defined(__GNUC__) && !defined(__clang__)
#define FIXEL_SCALAR __attribute__((optimize("no-tree-vectorize")))
#else
#define FIXEL_SCALAR
#endif
#define FIXEL_UNROLL _Pragma("GCC unroll 9")

// Operands known to fit 32 bits, typed for the core's multiplier: on 32-bit cores int32, so that a product into 64
// bits is one widening multiply (int64 × int64 takes three, measured 85 k instructions a frame on armhf, 190 k on the
// Cortex-M4); on 64-bit cores int64, which multiply either way in one instruction and would spend a sign extension on
// each int32 (66 k on x86-64).
#if UINTPTR_MAX > 0xFFFFFFFFu
using narrow_int = int64_t;
using narrow_uint = uint64_t;
#else
using narrow_int = int32_t;
using narrow_uint = uint32_t;
#endif

// Gradients per pixel with 8 extra fraction bits (g8 = 2^16·num / area2, "value units · 256 per pixel"): row and
// span starts use g8 exactly, so their error does not grow with the distance from the anchor vertex (which, in the
// guard band, can be thousands of pixels); only the per-pixel step along a span is rounded to whole units.
// One inverse of the area per triangle makes each gradient two multiplies instead of a 64-bit division: with b the
// bit length of |area2|, inverse = 2^(b+30) / |area2| lies in (2^30, 2^31], and
//   2^16·num / area2 = num · inverse / 2^(b+14),
// taken in two halves, num = high·2^24 + low, so that no product passes 2^62 (|num| < 2^55, raster.h). The result
// is within 2 steps of 2^-8 plus 2^-29 relative of the exact gradient. Triangles under 16 pixel² / 256 (|area2| <
// 2^12) take the exact division instead, which keeps every shift non-negative.
struct InverseArea {
  int64_t area2;
  uint32_t inverse;  // in (2^30, 2^31]; 0: tiny, divide exactly
  int64_t sign;     // −1 when area2 < 0, else 0
  int shift;        // bits − 10
};

// |g8| beyond 2^39 (2^31 units a pixel, the int32 step's range) saturates: with offsets below 2^22 each product
// stays below 2^61.
constexpr int64_t g8_limit = int64_t{1} << 39;

FIXEL_INLINE InverseArea inverse_area(int64_t area2) {
  const uint64_t a = uint64_t(area2 < 0 ? -area2 : area2);
  const int bits = 64 - std::countl_zero(a);
  const int64_t sign = area2 < 0 ? -1 : 0;
  if (a < 4096) return {area2, 0, sign, bits - 10};
  // 2^(bits+30) / a from the top 32 bits of a at most, so the dividend stays below 2^63 for any area.
  const int drop = bits > 32 ? bits - 32 : 0;
  const Divisor divisor = Divisor::of(static_cast<uint32_t>(a >> drop));
  return {area2, divisor.floor(uint64_t{1} << (bits - drop + 30)), sign, bits - 10};
}

// Out of range is rare: one compare on the way, and `clamped` set when it happens (at ±g8_limit itself too).
FIXEL_INLINE int64_t clamp_g8(int64_t g, bool& clamped) {
  if (uint64_t(g + g8_limit - 1) < uint64_t(2 * g8_limit - 1)) return g;
  clamped = true;
  return g > 0 ? g8_limit : -g8_limit;
}

// The tiny triangles' gradient: 2^16·num / area2 as C's truncating division would give it, by the magnitudes (d
// divides by |area2|, below 2^12), the quotient clamped where the result saturates anyway.
FIXEL_INLINE int64_t gradient8_exact(int64_t num, const Divisor& d, bool negative_area, bool& clamped) {
  const uint64_t m = num < 0 ? uint64_t(-num) : uint64_t(num);
  const bool negative = (num < 0) != negative_area;
  if (m >= (uint64_t{d.d} << 23)) {  // the quotient's 2^23 · 2^16 alone reaches g8_limit
    clamped = true;
    return negative ? -g8_limit : g8_limit;
  }
  const uint32_t q = d.floor(m);
  const uint32_t fraction = d.floor((m - uint64_t{q} * d.d) << 16);
  const int64_t g = int64_t{q} * 65536 + fraction;  // below 2^39
  return negative ? -g : g;
}

// (high · inverse) / 2^(bits−10) + (low · inverse) / 2^(bits+14), each floored; the second as two shifts, 24 and
// then bits − 10, which is the same floor (and defined for any bits: low · inverse < 2^55, so past 62 bits it is 0
// either way). area2 >= 4096, so bits − 10 >= 3.
FIXEL_INLINE int64_t gradient8(int64_t num, const InverseArea& ia, bool& clamped) {
  const auto high = static_cast<narrow_int>(num >> 24);  // |num| < 2^55: both halves fit 32 bits
  const auto low = static_cast<narrow_uint>(num & ((int64_t{1} << 24) - 1));
  const int64_t g = ((int64_t{high} * ia.inverse) >> ia.shift) + int64_t(((uint64_t{low} * ia.inverse) >> 24) >> ia.shift);
  return clamp_g8((g ^ ia.sign) - ia.sign, clamped);
}

// A row's span, [x0, x1) clipped to the band's width (empty when x0 >= x1); the edge walk fills span_chunk at a time.
struct SpanExtent {
  int32_t x0, x1;
};
constexpr int span_chunk = 32;

// Edges walked from 32-bit quotients: on 32-bit ARM cores with the divide extension (Cortex-M3/M4/M7, armv7ve),
// where a 64-bit one takes the reciprocal (divide.h). Debian's armhf baseline (armv7-a) has no divide instruction
// (a 32-bit quotient is a libgcc call), and the 64-bit cores divide 64-bit numbers in one instruction (there the
// short form measured +4% a frame on x86-64).
#if UINTPTR_MAX == 0xFFFFFFFFu && defined(__ARM_FEATURE_IDIV)
constexpr bool divides32 = true;
#else
constexpr bool divides32 = false;
#endif

struct EdgeWalk {
  int32_t x, error, den, step_q, step_r;

  // Edges under 2^15 in y and x (128 pixels: nearly all of a mesh's) take start_short where divides32; the results
  // are the same exact quotients and remainders either way.
  static constexpr narrow_int short_edge = narrow_int{1} << 15;
  void start(const ScreenPos& p, const ScreenPos& q, int32_t row) {
    const narrow_int d = narrow_int{q.y} - p.y;  // > 0: rows are only walked between distinct y; below 2^22
    const narrow_int dx = narrow_int{q.x} - p.x;
    den = static_cast<int32_t>(256 * d);  // below 2^30
    if (divides32 && d < short_edge && dx > -short_edge && dx < short_edge)
      start_short(p, static_cast<int32_t>(d), static_cast<int32_t>(dx), row);
    else
      start_long(p, d, dx, row);
  }

  // The first pixel is ceil(num / den) with num = (p.x − 128)·d + off·dx, off the row centre's offset below p
  // (in [0, d): the row lies within the edge). With p.x − 128 = 256·whole + part, that is whole plus
  // ceil((part·d + off·dx) / den), whose numerator is below 2^23 + 2^30; the remainder is the same.
  void start_short(const ScreenPos& p, int32_t d, int32_t dx, int32_t row) {
    const int32_t from = p.x - 128;
    const int32_t whole = from >> 8, part = from & 255;
    const int32_t num = part * d + (row * 256 + 128 - p.y) * dx;
    int32_t quotient = num / den, remainder = num % den;  // truncated: the ceiling when num < 0
    if (remainder > 0) {
      ++quotient;
      remainder -= den;
    }
    x = whole + quotient;
    error = -remainder;
    const int32_t step = 256 * dx;  // below 2^23
    step_q = step / den;
    step_r = step % den;
    if (step_r < 0) {
      --step_q;
      step_r += den;
    }
  }

  // The remainders lie in [0, den) with den < 2^30, so they are taken modulo 2^32: a 32-bit multiply each.
  void start_long(const ScreenPos& p, narrow_int d, narrow_int dx, int32_t row) {
    const Divisor divisor = Divisor::of(static_cast<uint32_t>(den));  // quotients are pixels
    const int64_t num = int64_t{narrow_int{p.x} - 128} * d + int64_t{narrow_int{row} * 256 + 128 - p.y} * dx;
    x = static_cast<int32_t>(ceil_divide(num, divisor));
    error = static_cast<int32_t>(uint32_t(x) * uint32_t(den) - uint32_t(uint64_t(num)));
    const auto step = static_cast<int32_t>(256 * dx);  // below 2^30
    step_q = static_cast<int32_t>(floor_divide(step, divisor));
    step_r = static_cast<int32_t>(uint32_t(step) - uint32_t(step_q) * uint32_t(den));
  }
  void next_row() {
    x += step_q;
    error -= step_r;
    if (error < 0) {
      error += den;
      ++x;
    }
  }
};

constexpr int32_t bayer4[4][4] = {{0, 8, 2, 10}, {12, 4, 14, 6}, {3, 11, 1, 9}, {15, 7, 13, 5}};
constexpr int32_t half_level = 1 << (color_fraction_bits - 1);

// Offset added to a Q.20 level before truncation: the rounding half (folded into the span's start values), or the
// dither threshold per pixel.
template <bool Dither>
struct Rounding {
  static constexpr uint32_t at_start = Dither ? 0 : half_level;
  static uint32_t at_pixel(int32_t x, int32_t y) { return Dither ? uint32_t(dither_offset(x, y)) + half_level : 0; }
};

// A triangle's pixels in one band: at most 4096 × 4096, so 32 bits hold them.
struct TriangleCounts {
  uint32_t tested = 0, rejected = 0;
};

struct LevelAddress;

// What a span loop reads besides its start values. The depth parameters stay behind a pointer (their table is
// 160 bytes): the loops read s_far and the table through it, one memory operand each, with no copy per triangle.
struct SpanConstants {
  const DepthParams* depth;
  const int32_t* flat;
  const ShadeContext* shade;
  const TextureSampler* texture;
  const int32_t* row_gradient;  // textured spans: each value's change per row, in whole units (walk_rows)
  const LevelAddress* level;    // a textured triangle drawn affine: its mipmap level; nullptr: in segments
};

// The span loops. Each interpolates exactly what its mode needs (TinyGL's one-loop-per-attribute-set), with the
// depth test in front: s below s_far is beyond the far plane, otherwise code < stored wins. Value 0 of `start` and
// `step` is s; the attributes follow. Each counts its span's pixels as tested and the rejected ones, in the triangle's
// 32-bit counts (the frame's 64-bit counters take them once per triangle). Each is inlined into both forms of the row
// walk: GCC leaves the Phong loop out of line once it has two callers, a call per row (measured +0.7 M a frame on x86-64).
// Flat and Gouraud share one loop: Gouraud steps the colour along the span; flat holds the triangle's colour, its
// steps the constant 0, which the compiler folds away, so each is its own loop with nothing of the other in it.
template <PixelFormat F, bool Dither, bool Interpolated>
struct ColorSpan {
  static constexpr int attribute_count = Interpolated ? 3 : 0;
  static constexpr bool phong_layout = false;
  static constexpr bool textured = false;
  static constexpr uint32_t start_bias(int i) { return i == 0 ? 0 : Rounding<Dither>::at_start; }
  FIXEL_INLINE static void fill(uint8_t* crow, uint16_t* zrow, int32_t x0, int32_t x1, int32_t row,
                                const uint32_t* start, const uint32_t* step, const SpanConstants& k,
                                TriangleCounts& counts) {
    const DepthParams& depth = *k.depth;
    uint32_t s = start[0], r, g, b, dr = 0, dg = 0, db = 0;
    const uint32_t ds = step[0];
    if constexpr (Interpolated) {
      r = start[1], g = start[2], b = start[3];
      dr = step[1], dg = step[2], db = step[3];
    } else {
      r = uint32_t(k.flat[0]) + Rounding<Dither>::at_start;
      g = uint32_t(k.flat[1]) + Rounding<Dither>::at_start;
      b = uint32_t(k.flat[2]) + Rounding<Dither>::at_start;
    }
    counts.tested += uint32_t(x1 - x0);
    // x runs as a negative offset from the span's end: one increment and test per pixel, one index for both rows.
    uint8_t* const cend = crow + x1 * bytes_per_pixel(F);
    uint16_t* const zend = zrow + x1;
    for (ptrdiff_t i = x0 - x1; i != 0; ++i, s += ds, r += dr, g += dg, b += db) {  // flat: d* are 0, folded away
      if (s < depth.s_far) {
        ++counts.rejected;
        continue;
      }
      const uint32_t code = depth_code(depth, s);
      if (code >= zend[i]) {
        ++counts.rejected;
        continue;
      }
      zend[i] = static_cast<uint16_t>(code);
      const uint32_t o = Rounding<Dither>::at_pixel(x1 + int32_t(i), row);
      store_pixel<F>(cend + i * bytes_per_pixel(F), 0, (r + o) >> color_fraction_bits, (g + o) >> color_fraction_bits,
                     (b + o) >> color_fraction_bits);
    }
  }
};

// Phong's colour at a pixel from its interpolated N·s (a[0..2]) and p/w (a[3..4]), with a tint (vertex colour or
// texel) multiplying ambient and diffuse, or none.
FIXEL_INLINE Rgb phong_lit(const ShadeContext& context, const uint32_t* a, uint32_t s, const Rgb* tint) {
  const unit3 n = normalize_raw(int32_t(a[0]), int32_t(a[1]), int32_t(a[2]));
  const SurfacePoint point{{int32_t(a[3]), int32_t(a[4]), -(int64_t{1} << phong_position_bits)}, s};
  return shade(context, n, point, tint);
}

template <PixelFormat F, bool Dither>
FIXEL_INLINE void store_lit(uint8_t* crow, int32_t x, int32_t row, const Rgb& lit) {
  constexpr ChannelMax max = channel_max(F);
  const uint32_t o = Rounding<Dither>::at_start + Rounding<Dither>::at_pixel(x, row);
  auto level = [&](q30 v, int32_t m) {
    return (uint32_t(round_shift(int64_t{v.raw} * m, 30 - color_fraction_bits)) + o) >> color_fraction_bits;
  };
  store_pixel<F>(crow, x, level(lit.r, max.r), level(lit.g, max.g), level(lit.b, max.b));
}

template <PixelFormat F, bool Dither, bool Colors>
struct PhongSpan {
  // N·s (3), p/w in x and y (2; kept in the vertex's clip x and y), and with vertex colours their levels (3; kept at
  // attributes 3..5).
  static constexpr int attribute_count = Colors ? 8 : 5;
  static constexpr bool phong_layout = true;
  static constexpr bool textured = false;
  static constexpr uint32_t start_bias(int) { return 0; }
  FIXEL_INLINE static void fill(uint8_t* crow, uint16_t* zrow, int32_t x0, int32_t x1, int32_t row,
                                const uint32_t* start, const uint32_t* step, const SpanConstants& k,
                                TriangleCounts& counts) {
    const DepthParams& depth = *k.depth;
    uint32_t s = start[0];
    const uint32_t ds = step[0];
    uint32_t a[attribute_count], da[attribute_count];
    FIXEL_UNROLL
    for (int i = 0; i < attribute_count; ++i) {
      a[i] = start[1 + i];
      da[i] = step[1 + i];
    }
    counts.tested += uint32_t(x1 - x0);
    for (int32_t x = x0; x < x1; ++x, s += ds) {
      if (s >= depth.s_far) {
        const uint32_t code = depth_code(depth, s);
        if (code < zrow[x]) {
          zrow[x] = static_cast<uint16_t>(code);
          if constexpr (Colors) {
            const Rgb tint{q30::from_raw(int32_t(a[5])), q30::from_raw(int32_t(a[6])), q30::from_raw(int32_t(a[7]))};
            store_lit<F, Dither>(crow, x, row, phong_lit(*k.shade, a, s, &tint));
          } else {
            store_lit<F, Dither>(crow, x, row, phong_lit(*k.shade, a, s, nullptr));
          }
        } else {
          ++counts.rejected;
        }
      } else {
        ++counts.rejected;
      }
      FIXEL_UNROLL
      for (int i = 0; i < attribute_count; ++i) a[i] += da[i];
    }
  }
};

// Texturing (texture.h's rules; docs/pipeline.md, "Texturing"). A textured span interpolates u·near/w and
// v·near/w, linear in screen space, and divides them by near/w (the span's s) only at sample points: its first
// pixel, every texture_segment_pixels after it and its last pixel (Quake's segments). Between two points the texel
// coordinates are stepped linearly, so the divide is a reciprocal per segment, not per pixel.
constexpr int segment_pixels = texture_segment_pixels;

// 2^24 / d rounded, for d in 1..segment_pixels (0 for 0): a step over a segment is a multiply.
struct SegmentInverses {
  uint32_t q24[segment_pixels + 1];
};
constexpr SegmentInverses make_segment_inverses() {
  SegmentInverses t{};
  for (uint32_t d = 1; d <= segment_pixels; ++d) t.q24[d] = ((uint32_t{1} << 25) / d + 1) / 2;
  return t;
}
inline constexpr SegmentInverses segment_inverses = make_segment_inverses();

// x · 2^31 / s = (x · value) >> shift for s >= 1: value = 2^(30 + b) / s in (2^30, 2^31) with b the bit length of s,
// shift = b − 1. A reciprocal from a divide instruction on the 64-bit cores, Newton's on the 32-bit ones (divide.h:
// within 2^-28, so a texture coordinate keeps 28 bits).
struct SpanReciprocal {
  int32_t value;
  int shift;
};
FIXEL_INLINE SpanReciprocal reciprocal_of_s(uint32_t s) {
  s += s == 0;  // inside a triangle s >= 1; a point is never 0, but its reciprocal must not divide by it
#if UINTPTR_MAX > 0xFFFFFFFFu
  const int b = 32 - std::countl_zero(s);
  const uint64_t r = (uint64_t{1} << 62) / (uint64_t{s} << (32 - b));  // in (2^30, 2^31]
  return {r > uint64_t{int32_max} ? int32_max : int32_t(r), b - 1};
#else
  const ReciprocalDivisor d = ReciprocalDivisor::of(s);  // 2^63 / (s · 2^(32 − b)), at most 2^32 − 1
  return {int32_t(d.reciprocal >> 1), d.bits - 1};
#endif
}

FIXEL_INLINE int32_t divide_by_s(int32_t x, const SpanReciprocal& r) {
  return saturate32((int64_t{x} * r.value) >> r.shift);
}

// A sample point: its texture coordinates scaled by 2^uv_shift (Q16.16 units, within ±2^30 inside a triangle), the
// same in Q16.16 texels of level 0, and its reciprocal (for the level's derivatives).
struct SamplePoint {
  int32_t scaled_u, scaled_v;
  int32_t u, v;
  SpanReciprocal r;
};

// Scaled units to Q16.16 texels of a side of 2^bits: times 2^(bits − uv_shift). Repeat keeps the result modulo
// 2^32 (2^16 texels, which every side divides, so the texel it names is exact); clamp saturates it just inside
// ±2^30 texel units, beyond any texture's edge, so that the difference of two fits int32.
FIXEL_INLINE int64_t unwrapped_texels(int32_t scaled, int side_bits, const TextureSampler& t) {
  const int up = side_bits - t.uv_shift;
  return up >= 0 ? int64_t{scaled} * (int64_t{1} << up) : int64_t{scaled} >> -up;  // below 2^41
}
FIXEL_INLINE int32_t to_texels(int32_t scaled, int side_bits, const TextureSampler& t) {
  const int64_t v = unwrapped_texels(scaled, side_bits, t);
  if (t.clamp) {
    constexpr int64_t edge = (int64_t{1} << 30) - 1;
    return int32_t(v > edge ? edge : v < -edge ? -edge : v);
  }
  return int32_t(uint32_t(uint64_t(v)));
}

FIXEL_INLINE SamplePoint sample_point(const TextureSampler& t, uint32_t s, uint32_t a, uint32_t b) {
  const SpanReciprocal r = reciprocal_of_s(s);
  const int32_t su = divide_by_s(int32_t(a), r), sv = divide_by_s(int32_t(b), r);
  return {su, sv, to_texels(su, t.view->width_bits(0), t), to_texels(sv, t.view->height_bits(0), t), r};
}

// Where a level's texels are, and its last index across and down.
struct LevelAddress {
  const uint8_t* texels;
  int level, width_bits;
  int32_t u_max, v_max;
};
FIXEL_INLINE LevelAddress level_address(const TextureSampler& t, int level) {
  const int wb = t.view->width_bits(level), hb = t.view->height_bits(level);
  return {t.view->levels[level], level, wb, (int32_t{1} << wb) - 1, (int32_t{1} << hb) - 1};
}
// Repeat keeps an index's low bits (a side is a power of two), clamp bounds it to the edge texels: one loop for
// each (TexturedSpan::fill): a wrap test per index cost a bilinear pixel 34 instructions (x86-64, fixel-bench textured).
template <bool Clamp>
FIXEL_INLINE int32_t address(int32_t i, int32_t max) {
  if constexpr (Clamp) return i < 0 ? 0 : i > max ? max : i;
  return i & max;
}

// The level for a segment: ρ, the largest step in level-0 texels per pixel, across the screen from the segment's
// chord (du, dv) and down from the exact derivative at its first point, ∂u/∂y = (∂A/∂y − u·∂s/∂y) / s (A = u·s,
// scaled), is the max-of-components bound OpenGL allows for its ρ; the level is log2 ρ rounded to nearest:
// floor(log2(ρ·√2)).
FIXEL_INLINE int segment_level(const TextureSampler& t, const SamplePoint& p, int32_t du, int32_t dv,
                               const int32_t* row_gradient) {
  const int32_t ds_over_s = divide_by_s(row_gradient[0], p.r);  // (∂s/∂y) / s in Q.31, saturated
  auto down = [&](int32_t dA, int32_t scaled, int side_bits) {
    const int64_t d = int64_t{divide_by_s(dA, p.r)} - ((int64_t{scaled} * ds_over_s) >> 31);  // below 2^32
    const int up = side_bits - t.uv_shift;
    const int64_t texels = up >= 0 ? d * (int64_t{1} << up) : d >> -up;  // below 2^43
    return texels < 0 ? uint64_t(-texels) : uint64_t(texels);
  };
  uint64_t rho = down(row_gradient[1], p.scaled_u, t.view->width_bits(0));
  const uint64_t dvy = down(row_gradient[2], p.scaled_v, t.view->height_bits(0));
  const uint64_t dux = du < 0 ? uint64_t(-int64_t{du}) : uint64_t(du), dvx = dv < 0 ? uint64_t(-int64_t{dv}) : uint64_t(dv);
  rho = rho > dvy ? rho : dvy;
  rho = rho > dux ? rho : dux;
  rho = rho > dvx ? rho : dvx;
  const int bits = 64 - std::countl_zero((rho * 46341u) >> 15);  // ρ·√2 (46341 / 2^15), in Q16.16 texels
  const int level = bits - 17;
  return level < 0 ? 0 : level >= t.level_count ? t.level_count - 1 : level;
}

// A texel's channels as stored (565: 5, 6 and 5 bits; 888: 8 bits each), or a blend of four with 16 fraction bits;
// either way a channel's value is its number over the format's largest (texture.h).
struct TexelValue {
  uint32_t r, g, b;
};
FIXEL_INLINE const uint8_t* texel_at(const LevelAddress& a, uint32_t bytes, int32_t i, int32_t j) {
  return a.texels + bytes * ((uint32_t(j) << a.width_bits) | uint32_t(i));
}
FIXEL_INLINE TexelValue fetch(const LevelAddress& a, bool rgb565, int32_t i, int32_t j) {
  if (rgb565) {
    const uint8_t* p = texel_at(a, 2, i, j);
    const uint32_t w = uint32_t{p[0]} | uint32_t{p[1]} << 8;
    return {w >> 11, (w >> 5) & 63, w & 31};
  }
  const uint8_t* p = texel_at(a, 3, i, j);
  return {p[0], p[1], p[2]};
}

#if UINTPTR_MAX > 0xFFFFFFFFu
// A 565 texel spread over a 64-bit word, blue in bits 0..20, green in 21..42, red in 43..63: each field holds its
// channel times the bilinear weights' sum 2^16 (31 · 2^16 < 2^21, 63 · 2^16 < 2^22), so one multiply weighs all
// three channels. Spread by copying the texel to bits 0, 16 and 32 (one multiply) and keeping a channel of each
// copy. The 32-bit cores blend channel by channel, where a 64-bit multiply costs more than it saves.
FIXEL_INLINE uint64_t spread_565(const uint8_t* p) {
  const uint64_t w = uint64_t{p[0]} | uint64_t{p[1]} << 8;
  constexpr uint64_t copies = 1 | uint64_t{1} << 16 | uint64_t{1} << 32;
  constexpr uint64_t fields = 0x1Fu | uint64_t{0x7E0} << 16 | uint64_t{0xF800} << 32;
  return w * copies & fields;
}
#endif

// Where sample() takes a point: in Q16.16 texels of its level, less half a texel for bilinear, whose four texels are
// then those from the point's whole part on.
template <Texel Filter>
constexpr uint32_t sample_origin = Filter == Texel::bilinear ? 32768u : 0u;

// The texel value at a point (x, y) from sample_origin, channels with 16 fraction bits (below 2^24).
template <Texel Filter, bool Clamp>
FIXEL_INLINE TexelValue sample(const LevelAddress& a, bool rgb565, int32_t x, int32_t y) {
  if constexpr (Filter == Texel::nearest) {
    const TexelValue t = fetch(a, rgb565, address<Clamp>(x >> 16, a.u_max), address<Clamp>(y >> 16, a.v_max));
    return {t.r << 16, t.g << 16, t.b << 16};
  } else {  // the four texels around the point, weights summing to 2^16
    const uint32_t fx = uint32_t(x >> 8) & 255, fy = uint32_t(y >> 8) & 255;
    const int32_t i0 = address<Clamp>(x >> 16, a.u_max), i1 = address<Clamp>((x >> 16) + 1, a.u_max);
    const int32_t j0 = address<Clamp>(y >> 16, a.v_max), j1 = address<Clamp>((y >> 16) + 1, a.v_max);
#if UINTPTR_MAX > 0xFFFFFFFFu
    if (rgb565) {  // the same sums as below: (256 − fx)(256 − fy) is w00
      auto across = [&](int32_t j) {
        const uint8_t* row = texel_at(a, 2, 0, j);
        return spread_565(row + 2 * i0) * (256 - fx) + spread_565(row + 2 * i1) * fx;
      };
      const uint64_t c = across(j0) * (256 - fy) + across(j1) * fy;
      return {uint32_t(c >> 43), uint32_t(c >> 21) & 0x3FFFFFu, uint32_t(c) & 0x1FFFFFu};
    }
#endif
    const TexelValue t00 = fetch(a, rgb565, i0, j0), t10 = fetch(a, rgb565, i1, j0);
    const TexelValue t01 = fetch(a, rgb565, i0, j1), t11 = fetch(a, rgb565, i1, j1);
    const uint32_t w10 = fx * (256 - fy), w01 = (256 - fx) * fy, w11 = fx * fy, w00 = 65536 - w10 - w01 - w11;
    auto blend = [&](uint32_t c00, uint32_t c10, uint32_t c01, uint32_t c11) {
      return c00 * w00 + c10 * w10 + c01 * w01 + c11 * w11;
    };
    return {blend(t00.r, t10.r, t01.r, t11.r), blend(t00.g, t10.g, t01.g, t11.g), blend(t00.b, t10.b, t01.b, t11.b)};
  }
}

// A sampled channel (16 fraction bits) as a fraction of one in Q0.32: times unit = 2^32 / the channel's largest
// (TextureSampler), within 2^-24 below the exact fraction.
FIXEL_INLINE uint32_t texel_fraction(uint32_t channel, uint32_t unit) {
  return uint32_t((uint64_t{channel} * unit) >> 16);
}
// A Gouraud colour beside a vertex of level 0 may be a hair below 0 (the set-up's error, this file's first comment),
// which as unsigned wraps to near 2^32: the untextured loops' rounding offset brings it back, a product with the
// texel would not (fuzz regression textured-gouraud-colour-below-zero). Levels stay below 2^28, so the sign is
// the wrap.
FIXEL_INLINE uint32_t texel_colour(uint32_t level) { return int32_t(level) < 0 ? 0 : level; }
// c · texel for a Q.20 level c: one 32 × 32 → 64-bit multiply.
FIXEL_INLINE uint32_t modulate(uint32_t level, uint32_t fraction) {
  return uint32_t((uint64_t{level} * fraction) >> 32);
}

// One span loop per shading mode and filter, as the untextured ones: flat holds the triangle's colour, Gouraud steps
// its colour, Phong lights each pixel with the texel as its tint; each multiplies by the texel. Values after s: the
// colours (Gouraud: 3; Phong: N·s and p/w, 5), then the texture coordinates: u·near/w and v·near/w in perspective,
// or, for a triangle drawn affine (k.level set), the texel coordinates themselves in its level from sample_origin
// (affine_texels()). One span type serves both forms, so that each textured rasterizer walks its rows in one copy
// of the row loop: a span type per form doubled the textured code (docs/pipeline.md, "Textures": the Cortex-M4 bench
// firmware's text 690,476 bytes with two, 569,900 with one).
template <PixelFormat F, bool Dither, Shading Mode, Texel Filter>
struct TexturedSpan {
  static constexpr int color_count = Mode == Shading::gouraud ? 3 : Mode == Shading::phong ? 5 : 0;
  static constexpr int attribute_count = color_count + 2;
  static constexpr bool phong_layout = Mode == Shading::phong;
  static constexpr bool textured = true;  // row gradients for its segments' levels; its triangles may be affine
  static constexpr Texel filter = Filter;
  static constexpr uint32_t start_bias(int) { return 0; }

  FIXEL_INLINE static void fill(uint8_t* crow, uint16_t* zrow, int32_t x0, int32_t x1, int32_t row,
                                const uint32_t* start, const uint32_t* step, const SpanConstants& k,
                                TriangleCounts& counts) {
    if (k.texture->clamp)
      fill_wrapped<true>(crow, zrow, x0, x1, row, start, step, k, counts);
    else
      fill_wrapped<false>(crow, zrow, x0, x1, row, start, step, k, counts);
  }

  // The span state both forms step per pixel: s, the colours, and the texel coordinates.
  struct Values {
    uint32_t s, a[color_count + 1], u, v;
  };
  FIXEL_INLINE static Values values(const uint32_t* v) {
    Values out{v[0], {}, v[1 + color_count], v[2 + color_count]};
    FIXEL_UNROLL
    for (int i = 0; i < color_count; ++i) out.a[i] = v[1 + i];
    return out;
  }

  template <bool Clamp>
  FIXEL_INLINE static void fill_wrapped(uint8_t* crow, uint16_t* zrow, int32_t x0, int32_t x1, int32_t row,
                                        const uint32_t* start, const uint32_t* step, const SpanConstants& k,
                                        TriangleCounts& counts) {
    counts.tested += uint32_t(x1 - x0);
    Values at = values(start);
    const Values d = values(step);
    if (k.level != nullptr) {
      const LevelAddress level = *k.level;  // a copy: the colour stores may alias what a pointer reaches
      const bool rgb565 = level_is_rgb565(k);
      for (int32_t x = x0; x < x1; ++x) pixel<Clamp, false>(crow, zrow, x, row, at, d, level, rgb565, k, counts);
    } else {
      fill_segments<Clamp>(crow, zrow, x0, x1, row, at, d, k, counts);
    }
  }
  FIXEL_INLINE static bool level_is_rgb565(const SpanConstants& k) {
    return k.texture->view->format() == TexelFormat::rgb565;
  }

  // Perspective: the texel coordinates at sample points (level 0), stepped linearly between them, each segment's
  // level from its first point and chord.
  template <bool Clamp>
  FIXEL_INLINE static void fill_segments(uint8_t* crow, uint16_t* zrow, int32_t x0, int32_t x1, int32_t row,
                                         Values at, Values d, const SpanConstants& k, TriangleCounts& counts) {
    const TextureSampler& tex = *k.texture;
    const bool rgb565 = level_is_rgb565(k);
    uint32_t ua = at.u, va = at.v;
    SamplePoint point = sample_point(tex, at.s, ua, va);
    for (int32_t x = x0; x < x1;) {
      // The next point: segment_pixels on, or the span's last pixel, which then ends this segment.
      const bool last = x1 - 1 - x <= segment_pixels;
      const int32_t n = last ? x1 - 1 - x : segment_pixels;
      ua += uint32_t(n) * d.u;
      va += uint32_t(n) * d.v;
      const SamplePoint next = n > 0 ? sample_point(tex, at.s + uint32_t(n) * d.s, ua, va) : point;
      // Differences and steps modulo 2^32 (unsigned, so that wrapping is defined): repeat keeps the coordinates so
      // (to_texels); clamped ones, within ±2^30, never wrap.
      Values segment = d;
      segment.u = uint32_t(step_over(int32_t(uint32_t(next.u) - uint32_t(point.u)), n));
      segment.v = uint32_t(step_over(int32_t(uint32_t(next.v) - uint32_t(point.v)), n));
      const int level = tex.level_count > 1 ? segment_level(tex, point, int32_t(segment.u), int32_t(segment.v),
                                                            k.row_gradient)
                                            : 0;
      const LevelAddress address_of = level_address(tex, level);
      at.u = uint32_t(point.u);
      at.v = uint32_t(point.v);
      for (const int32_t end = last ? x1 : x + n; x < end; ++x)
        pixel<Clamp, true>(crow, zrow, x, row, at, segment, address_of, rgb565, k, counts);
      point = next;
    }
  }

  // (next − at) / n per pixel, from a reciprocal of n in Q.24 (exact for powers of two, within 2^-25 of a step
  // otherwise); the difference modulo 2^32, as repeat keeps the coordinates.
  FIXEL_INLINE static int32_t step_over(int32_t difference, int32_t n) {
    return int32_t((int64_t{difference} * segment_inverses.q24[n]) >> 24);
  }

  // One pixel: the depth test, the texel and the colour, then every value a step on. In perspective the texel
  // coordinates are level 0's, taken to the segment's level here (FromLevel0).
  template <bool Clamp, bool FromLevel0>
  FIXEL_INLINE static void pixel(uint8_t* crow, uint16_t* zrow, int32_t x, int32_t row, Values& at, const Values& d,
                                 const LevelAddress& level, bool rgb565, const SpanConstants& k,
                                 TriangleCounts& counts) {
    const DepthParams& depth = *k.depth;
    if (at.s >= depth.s_far) {
      const uint32_t code = depth_code(depth, at.s);
      if (code < zrow[x]) {
        zrow[x] = static_cast<uint16_t>(code);
        int32_t tu = int32_t(at.u), tv = int32_t(at.v);
        if constexpr (FromLevel0) {
          tu = int32_t(uint32_t(tu >> level.level) - sample_origin<Filter>);
          tv = int32_t(uint32_t(tv >> level.level) - sample_origin<Filter>);
        }
        put(crow, x, row, at.a, k, sample<Filter, Clamp>(level, rgb565, tu, tv), at.s);
      } else {
        ++counts.rejected;
      }
    } else {
      ++counts.rejected;
    }
    at.s += d.s;
    at.u += d.u;
    at.v += d.v;
    FIXEL_UNROLL
    for (int i = 0; i < color_count; ++i) at.a[i] += d.a[i];
  }

  FIXEL_INLINE static void put(uint8_t* crow, int32_t x, int32_t row, const uint32_t* a, const SpanConstants& k,
                               const TexelValue& t, uint32_t s) {
    const uint32_t* unit = k.texture->unit;
    const uint32_t fraction[3] = {texel_fraction(t.r, unit[0]), texel_fraction(t.g, unit[1]),
                                  texel_fraction(t.b, unit[2])};
    if constexpr (Mode == Shading::phong) {  // Q0.32 to Q1.30
      const Rgb tint{q30::from_raw(int32_t(fraction[0] >> 2)), q30::from_raw(int32_t(fraction[1] >> 2)),
                     q30::from_raw(int32_t(fraction[2] >> 2))};
      store_lit<F, Dither>(crow, x, row, phong_lit(*k.shade, a, s, &tint));
    } else {
      const uint32_t o = Rounding<Dither>::at_pixel(x, row) + half_level * !Dither;
      uint32_t c[3];
      FIXEL_UNROLL
      for (int i = 0; i < 3; ++i) c[i] = (modulate(texel_colour(Mode == Shading::gouraud ? a[i] : uint32_t(k.flat[i])), fraction[i]) + o) >> color_fraction_bits;
      store_pixel<F>(crow, x, c[0], c[1], c[2]);
    }
  }
};

// A triangle sorted by y (a on top), with what both forms of its planes and the row walk need.
struct SortedTriangle {
  const FrameVertex *va, *vb, *vc;
  ScreenPos a, b, c;
  int64_t area2;
  narrow_int e1x, e1y, e2x, e2y;  // b − a and c − a: below 2^22 within the guard band
  const int64_t (*texels)[2];     // a textured triangle drawn affine: each vertex's texel coordinates, else nullptr
};

// Value i of vertex k (0, 1, 2: a, b, c) for the span loop: s, then the attributes the span interpolates. Phong's
// p/w sit in the vertex's clip x and y, its colours after its N·s (raster.h's FrameVertex); a textured triangle drawn
// affine has its texel coordinates in place of the texture coordinates.
template <class Span>
FIXEL_INLINE int64_t vertex_value(const SortedTriangle& t, int k, int i) {
  const FrameVertex* v = k == 0 ? t.va : k == 1 ? t.vb : t.vc;
  if (i == 0) return v->screen.s;
  if constexpr (Span::textured)
    if (t.texels != nullptr && i > Span::color_count) return t.texels[k][i - 1 - Span::color_count];
  if constexpr (Span::phong_layout) {
    if (i == 4) return v->v.clip.x.raw;
    if (i == 5) return v->v.clip.y.raw;
    if (i > 5) return v->v.attr[i - 3];
  }
  return v->v.attr[i - 1];
}

// The largest of three values less the smallest.
FIXEL_INLINE int64_t range_of(int64_t a, int64_t b, int64_t c) {
  const int64_t low = a < b ? (a < c ? a : c) : (b < c ? b : c);
  const int64_t high = a > b ? (a > c ? a : c) : (b > c ? b : c);
  return high - low;
}

// The constant an attribute takes when its gradient is beyond range (either form of the planes): the mean of its
// vertex values.
template <class Span>
FIXEL_INLINE int64_t vertex_mean(const SortedTriangle& t, int i) {
  return (vertex_value<Span>(t, 0, i) + vertex_value<Span>(t, 1, i) + vertex_value<Span>(t, 2, i)) / 3;
}

// The attribute planes in today's exact form, for any triangle in the guard band: gradients per pixel with 8 extra
// fraction bits from one inverse of the area, and each row's start at column 0 exact in 64 bits (raster.h).
template <class Span>
struct WidePlanes {
  static constexpr int n = 1 + Span::attribute_count;  // s, then the attributes
  uint64_t column[n], row_step[n], pixel_step[n];
  uint32_t step[n];  // per pixel along a span: g8 rounded to whole units

  void set_up(const SortedTriangle& t, int32_t row_begin);
  FIXEL_INLINE void span_start(int32_t x0, uint32_t* start) const {
    FIXEL_UNROLL
    for (int i = 0; i < n; ++i) start[i] = uint32_t((column[i] + narrow_uint(x0) * pixel_step[i]) >> 8);  // x0 >= 0
  }
  FIXEL_INLINE void next_row() {
    FIXEL_UNROLL
    for (int i = 0; i < n; ++i) column[i] += row_step[i];
  }
  int32_t row_gradient(int i) const { return saturate32(round_shift(int64_t(row_step[i]), 8)); }
};

template <class Span>
FIXEL_INLINE void WidePlanes<Span>::set_up(const SortedTriangle& t, int32_t row_begin) {
  int64_t value_a[n], dx8[n], dy8[n];
  bool clamped = false;
  {
    int64_t db[n], dc[n];
    FIXEL_UNROLL
    for (int i = 0; i < n; ++i) {
      value_a[i] = vertex_value<Span>(t, 0, i);
      db[i] = vertex_value<Span>(t, 1, i) - value_a[i];
      dc[i] = vertex_value<Span>(t, 2, i) - value_a[i];
    }
    const InverseArea inverse = inverse_area(t.area2);
    if (inverse.inverse != 0) {
      FIXEL_UNROLL
      for (int i = 0; i < n; ++i) {
        dx8[i] = gradient8(db[i] * t.e2y - dc[i] * t.e1y, inverse, clamped);
        dy8[i] = gradient8(dc[i] * t.e1x - db[i] * t.e2x, inverse, clamped);
      }
    } else {
      const Divisor tiny = Divisor::of(static_cast<uint32_t>(t.area2 < 0 ? -t.area2 : t.area2));
      for (int i = 0; i < n; ++i) {
        dx8[i] = gradient8_exact(db[i] * t.e2y - dc[i] * t.e1y, tiny, t.area2 < 0, clamped);
        dy8[i] = gradient8_exact(dc[i] * t.e1x - db[i] * t.e2x, tiny, t.area2 < 0, clamped);
      }
    }
  }
  // A gradient beyond g8_limit (an attribute changing by more than 2^31 units a pixel: a sliver far thinner than a
  // pixel whose vertices differ) was clamped, and its plane would run far outside the vertices' values across the
  // triangle; the attribute is then taken as constant, the mean of its vertex values.
  if (clamped)
    for (int i = 0; i < n; ++i)
      if (dx8[i] == g8_limit || dx8[i] == -g8_limit || dy8[i] == g8_limit || dy8[i] == -g8_limit) {
        value_a[i] = vertex_mean<Span>(t, i);
        dx8[i] = dy8[i] = 0;
      }
  // Each attribute's start: column[i] = 256·value + 128 at the centre of pixel (0, row), exact in int64 and stepped
  // by dy8 per row; a span's start at x0 adds x0·dx8 and drops the 8 bits (raster.h). The offsets are in 1/256
  // pixel and the gradients per pixel with 8 fraction bits, hence the one division by 256 here.
  const narrow_int ox = 128 - narrow_int{t.a.x}, oy = narrow_int{row_begin} * 256 + 128 - t.a.y;  // below 2^23
  FIXEL_UNROLL
  for (int i = 0; i < n; ++i) {
    step[i] = uint32_t(saturate32(round_shift(dx8[i], 8)));
    column[i] = uint64_t(value_a[i] * 256 + round_shift(ox * dx8[i] + oy * dy8[i], 8) + 128) +
                uint64_t{Span::start_bias(i)} * 256;
    row_step[i] = uint64_t(dy8[i]);
    pixel_step[i] = uint64_t(dx8[i]);
  }
}

// The attribute planes of a small triangle, in 32 bits: its gradients per pixel rounded to whole units, and the value
// at a pixel centre the plane through vertex a with those gradients, rounded: a's value plus (X·gx + Y·gy) / 256
// rounded, X and Y the centre's offsets from a in 1/256 pixel. It is taken at pixel (0, row_begin) and stepped from
// there by whole gradients, modulo 2^32, which is the same rounding anywhere (256·g / 256 is whole), so a band
// starting anywhere gets the same bits. Its error: half a unit, plus half a unit per pixel of distance from vertex a
// (below 32 pixels inside the triangle: 2^-16 of a colour level, and 16 · 2^-31 of s, where a depth code is at least
// 2^-16 of s unless far/near passes 2^16, depth.h). WidePlanes' error grows along a span the same way, and the
// limit of 16 pixels keeps the two alike: with 64, close-sphere's frame changed 565 level at 3 pixels (the same 3
// that change when only the vertex colours get 3 more fraction bits: values on a rounding boundary) and its PSNR
// fell below the floor (docs/performance.md, "The rounds so far").
// Small: every edge spans less than 2^12 in x and y, so |area2| < 2^25, and every attribute difference fits int32
// (s is in [1, 2^31], colours below 2^28 levels, N·s below 2^30 in magnitude; Phong's p/w are checked), so the
// numerators (below 2^44) are two widening 32 × 32-bit multiplies on a 32-bit core, and one division by |area2|
// serves every gradient.
template <class Span>
struct SmallPlanes {
  static constexpr int n = 1 + Span::attribute_count;
  uint32_t value[n];  // at pixel (x, row) of the walk
  uint32_t step[n], row_step[n];
  int32_t x = 0;

  static constexpr int32_t edge_limit = 1 << 12;  // 16 pixels in 1/256 pixel
  static bool fits(const SortedTriangle& t);
  void set_up(const SortedTriangle& t, int32_t row_begin);
  FIXEL_INLINE void span_start(int32_t x0, uint32_t* start) {
    const uint32_t moved = uint32_t(x0 - x);
    x = x0;
    FIXEL_UNROLL
    for (int i = 0; i < n; ++i) start[i] = value[i] += moved * step[i];
  }
  FIXEL_INLINE void next_row() {
    FIXEL_UNROLL
    for (int i = 0; i < n; ++i) value[i] += row_step[i];
  }
  int32_t row_gradient(int i) const { return int32_t(row_step[i]); }
};

template <class Span>
FIXEL_INLINE bool SmallPlanes<Span>::fits(const SortedTriangle& t) {
  auto small = [](narrow_int e) { return e > -edge_limit && e < edge_limit; };
  if (!small(t.e1x) || !small(t.e2x) || !small(t.e2y) || !small(narrow_int{t.c.x} - t.b.x)) return false;
  if constexpr (Span::phong_layout)  // Phong: p/w (attributes 4 and 5 here) may differ by 2^32
    for (int i = 4; i <= 5; ++i) {
      if (range_of(vertex_value<Span>(t, 0, i), vertex_value<Span>(t, 1, i), vertex_value<Span>(t, 2, i)) >
          int64_t{int32_max})
        return false;
    }
  return true;
}

// A small triangle's gradient, 256·num / area2 per pixel, rounded to whole units (ties away from zero), exact:
// area2's divisor serves every attribute (divide.h: one reciprocal per triangle on a 32-bit core). False when the
// result reaches 2^31 units a pixel (the attribute is then constant, as WidePlanes does at g8_limit).
struct AreaDivisor {
  Divisor divisor;  // |area2|, below 2^25
  uint64_t limit;   // |area2| · 2^23: from |num| there on, the result reaches 2^31 (and the reciprocal's bound);
                    // held, not derived per gradient (derived: +12 k instructions a frame on x86-64, measured)
  bool negative;
};

FIXEL_INLINE AreaDivisor area_divisor(int64_t area2) {
  const auto a = static_cast<uint32_t>(area2 < 0 ? -area2 : area2);
  return {Divisor::of(a), uint64_t{a} << 23, area2 < 0};
}

FIXEL_INLINE bool gradient32(int64_t num, const AreaDivisor& area, uint32_t& g) {
  if constexpr (std::is_same_v<Divisor, NativeDivisor>) {  // one signed division
    const int64_t q = round_divide(num * 256, area.divisor);  // |num| < 2^44
    if (uint64_t(q + int32_max) > 2 * uint64_t{int32_max}) return false;
    g = uint32_t(area.negative ? -q : q);
  } else {  // the reciprocal divides magnitudes, its quotient below 2^32: the same rounding, in 32-bit compares
    const uint64_t m = num < 0 ? uint64_t(-num) : uint64_t(num);
    if (m >= area.limit) return false;
    const uint32_t q = area.divisor.floor(m * 256 + area.divisor.d / 2);  // at most 2^31
    if (q > uint32_t{int32_max}) return false;
    g = ((num < 0) != area.negative) ? 0u - q : q;
  }
  return true;
}

template <class Span>
FIXEL_INLINE void SmallPlanes<Span>::set_up(const SortedTriangle& t, int32_t row_begin) {
  const AreaDivisor area = area_divisor(t.area2);
  // The centre of pixel (0, row_begin) from vertex a, in 1/256 pixel: below 2^22, so each product below 2^53.
  const narrow_int ox = 128 - narrow_int{t.a.x}, oy = narrow_int{row_begin} * 256 + 128 - t.a.y;
  FIXEL_UNROLL
  for (int i = 0; i < n; ++i) {
    const int64_t va = vertex_value<Span>(t, 0, i);  // s reaches 2^31
    const auto db = static_cast<narrow_int>(vertex_value<Span>(t, 1, i) - va);
    const auto dc = static_cast<narrow_int>(vertex_value<Span>(t, 2, i) - va);
    uint32_t gx, gy;
    int64_t at_origin;
    if (gradient32(int64_t{db} * t.e2y - int64_t{dc} * t.e1y, area, gx) &&
        gradient32(int64_t{dc} * t.e1x - int64_t{db} * t.e2x, area, gy)) {
      at_origin = va + ((int64_t{ox} * int32_t(gx) + int64_t{oy} * int32_t(gy) + 128) >> 8);
    } else {  // beyond 2^31 units a pixel: constant, the mean of the vertex values (as WidePlanes)
      at_origin = vertex_mean<Span>(t, i);
      gx = gy = 0;
    }
    step[i] = gx;
    row_step[i] = gy;
    value[i] = uint32_t(at_origin) + Span::start_bias(i);
  }
}

// A walk between bands: the planes and both edges after a band's last row (WalkState holds it).
template <class Planes>
struct Walk {
  Planes planes;
  EdgeWalk left, right;
};

// The rows of one triangle in one band, with either form of the planes: set up at the band's first row, or gone on
// from the walk `from` saved there. Two passes over chunks of rows: the edge walk into a small array of spans, then
// the spans. Each pass keeps its own few values in registers; the colour stores are bytes, which may alias
// anything behind a pointer, so everything the span pass reads is a local. Returns whether it saved the walk in
// `to` (the triangle goes on below the band).
template <class Span, class Planes>
FIXEL_INLINE void walk_rows(const SortedTriangle& t, int32_t row_begin, int32_t row_end,
                            const SpanConstants& constants, const BandBuffers& band, TriangleCounts& counts,
                            const WalkState* from, WalkState* to) {
  static_assert(sizeof(Walk<Planes>) <= walk_state_bytes, "raster.h's walk_state_bytes holds every walk");
  constexpr int n = Planes::n;
  const int32_t mid_row = row_at_or_below(t.b.y);
  // area2 > 0: the middle vertex is right of the long edge a→c, which is then the left edge.
  const bool long_edge_left = t.area2 > 0;
  // The walk goes through copies: the row loop keeps them in registers, which a walk whose address is taken for
  // the copy in or out could not be.
  Planes planes;
  EdgeWalk left, right;
  if (walks_kept && from != nullptr && from->next_row == row_begin) {
    Walk<Planes> w;
    __builtin_memcpy(&w, from->walk, sizeof w);
    planes = w.planes;
    left = w.left;
    right = w.right;
    if (row_begin == mid_row) (long_edge_left ? right : left).start(t.b, t.c, mid_row);
  } else {
    planes.set_up(t, row_begin);
    (long_edge_left ? left : right).start(t.a, t.c, row_begin);
    (long_edge_left ? right : left).start(row_begin < mid_row ? t.a : t.b, row_begin < mid_row ? t.b : t.c, row_begin);
  }
  // A textured span's level needs s and the texture coordinates' change per row (the last two values).
  int32_t row_gradient[3] = {};
  SpanConstants span_constants = constants;
  if constexpr (Span::textured) {
    row_gradient[0] = planes.row_gradient(0);
    row_gradient[1] = planes.row_gradient(n - 2);
    row_gradient[2] = planes.row_gradient(n - 1);
    span_constants.row_gradient = row_gradient;
  }
  const int32_t width = band.color.width;
  const int32_t stride = band.color.stride;
  uint8_t* crow = band.color.pixels + (row_begin - band.y_begin) * stride;
  uint16_t* zrow = band.depth + (row_begin - band.y_begin) * width;
  for (int32_t row = row_begin; row < row_end;) {
    const int count = row_end - row > span_chunk ? span_chunk : row_end - row;
    SpanExtent extent[span_chunk];
    for (int k = 0; k < count; ++k) {
      if (row + k == mid_row && row + k != row_begin) {
        if (long_edge_left)
          right.start(t.b, t.c, mid_row);
        else
          left.start(t.b, t.c, mid_row);
      }
      extent[k] = {left.x > 0 ? left.x : 0, right.x < width ? right.x : width};
      left.next_row();
      right.next_row();
    }
    for (int k = 0; k < count; ++k, ++row) {
      const int32_t x0 = extent[k].x0, x1 = extent[k].x1;
      if (x0 < x1) {
        uint32_t start[n];
        planes.span_start(x0, start);
        Span::fill(crow, zrow, x0, x1, row, start, planes.step, span_constants, counts);
      }
      planes.next_row();
      crow += stride;
      zrow += width;
    }
  }
  if (walks_kept && to != nullptr) {
    const Walk<Planes> w{planes, left, right};
    __builtin_memcpy(to->walk, &w, sizeof w);
    to->next_row = row_end;
  }
}

// Affine texturing. Inside a triangle the texel coordinate is u = Σ bᵢ sᵢ uᵢ / Σ bᵢ sᵢ (b the screen barycentrics, s
// = near/w, linear on the screen); the affine Σ bᵢ uᵢ differs from it by Σ bᵢ (uᵢ − ū)(sᵢ − s) / s for any ū, so by
// at most U/2 · (s_max − s_min) / s_min, U the vertices' range of u. Where that is within texture_affine_error of a
// texel of the triangle's level for both coordinates, the triangle is drawn affine: each vertex's texel coordinates
// (one reciprocal of s each, as a sample point's) become two more planes, and the level is chosen once, by a
// segment's rule, from those planes' gradients. Most triangles of a mesh seen whole pass (the textured benchmark's
// icosphere: about 1,400 of its 1,700); a floor to the horizon or a close-up does not, and keeps its segments.
struct AffineTexture {
  int64_t texels[3][2];  // Q16.16 texels of the level from sample_origin; repeat: modulo 2^32
  LevelAddress level;
};

// ρ·√2 ≥ 2^(16 + L) for ρ = 256·X / area (Q16.16 texels a pixel, X the largest gradient numerator, below 2^54):
// the largest such L, at least 0 and at most the last level.
FIXEL_INLINE int affine_level(uint64_t x, uint64_t area, int level_count) {
  const uint64_t y = (x >> 15) * 46341u + (((x & 32767u) * 46341u) >> 15);  // x·√2, below 2^54
  int level = (64 - std::countl_zero(y)) - (64 - std::countl_zero(area)) - 8;
  if (level > 0 && (y >> (8 + level)) < area) --level;
  return level < 0 ? 0 : level >= level_count ? level_count - 1 : level;
}

template <class Span>
FIXEL_INLINE bool affine_texels(const SortedTriangle& t, const TextureSampler& tex, AffineTexture& out) {
  constexpr int n = 1 + Span::attribute_count;
  constexpr int64_t limit = int64_t{1} << 30;  // 16,384 texels: differences fit int32, clamp stays unsaturated
  int64_t u[3], v[3];
  uint32_t s_min = ~0u, s_max = 0;
  for (int k = 0; k < 3; ++k) {
    const auto s = uint32_t(vertex_value<Span>(t, k, 0));
    const SpanReciprocal r = reciprocal_of_s(s);
    u[k] = unwrapped_texels(divide_by_s(int32_t(vertex_value<Span>(t, k, n - 2)), r), tex.view->width_bits(0), tex);
    v[k] = unwrapped_texels(divide_by_s(int32_t(vertex_value<Span>(t, k, n - 1)), r), tex.view->height_bits(0), tex);
    s_min = s < s_min ? s : s_min;
    s_max = s > s_max ? s : s_max;
  }
  const int64_t range_u = range_of(u[0], u[1], u[2]), range_v = range_of(v[0], v[1], v[2]);
  if (range_u >= limit || range_v >= limit) return false;
  if (tex.clamp) {
    for (int k = 0; k < 3; ++k)
      if (u[k] <= -limit || u[k] >= limit || v[k] <= -limit || v[k] >= limit) return false;
  }
  // The gradients' numerators (raster.h's plane rule: 256·num / area2 a pixel), below 2^53.
  const auto ub = narrow_int(u[1] - u[0]), uc = narrow_int(u[2] - u[0]);
  const auto vb = narrow_int(v[1] - v[0]), vc = narrow_int(v[2] - v[0]);
  auto magnitude = [](int64_t g) { return g < 0 ? uint64_t(-g) : uint64_t(g); };
  uint64_t x = magnitude(int64_t{ub} * t.e2y - int64_t{uc} * t.e1y);
  const uint64_t gradients[3] = {magnitude(int64_t{uc} * t.e1x - int64_t{ub} * t.e2x),
                                 magnitude(int64_t{vb} * t.e2y - int64_t{vc} * t.e1y),
                                 magnitude(int64_t{vc} * t.e1x - int64_t{vb} * t.e2x)};
  for (const uint64_t g : gradients) x = g > x ? g : x;
  const int level = tex.level_count > 1 ? affine_level(x, uint64_t(t.area2 < 0 ? -t.area2 : t.area2), tex.level_count) : 0;
  // U/2 · (s_max − s_min) / s_min ≤ texture_affine_error · 2^level, in integers (below 2^61 and 2^53).
  const auto widest = uint32_t(range_u > range_v ? range_u : range_v);
  if (uint64_t{widest} * (s_max - s_min) > (uint64_t{s_min} * texture_affine_error << (level + 1))) return false;
  // Repeat: whole multiples of 2^32 (2^16 texels of level 0, which every level's side divides) dropped.
  const int64_t base_u = tex.clamp ? 0 : u[0] - int32_t(uint32_t(uint64_t(u[0])));
  const int64_t base_v = tex.clamp ? 0 : v[0] - int32_t(uint32_t(uint64_t(v[0])));
  for (int k = 0; k < 3; ++k) {
    out.texels[k][0] = ((u[k] - base_u) >> level) - int64_t{sample_origin<Span::filter>};
    out.texels[k][1] = ((v[k] - base_v) >> level) - int64_t{sample_origin<Span::filter>};
  }
  out.level = level_address(tex, level);
  return true;
}

// One triangle into one band: the planes (32-bit for a small triangle, else exact in 64 bits), then the rows.
template <class Span>
FIXEL_SCALAR bool rasterize(const FrameVertex* const in[3], const int32_t flat[3], const RasterState& st,
                            const BandBuffers& band, RasterCounters& counters, const WalkState* from, WalkState* to) {
  const FrameVertex* va = in[0];
  const FrameVertex* vb = in[1];
  const FrameVertex* vc = in[2];
  auto swap = [](const FrameVertex*& p, const FrameVertex*& q) {
    const FrameVertex* t = p;
    p = q;
    q = t;
  };
  if (vb->screen.y < va->screen.y) swap(va, vb);
  if (vc->screen.y < va->screen.y) swap(va, vc);
  if (vc->screen.y < vb->screen.y) swap(vb, vc);
  SortedTriangle t{va, vb, vc, va->screen, vb->screen, vc->screen, 0, 0, 0, 0, 0, nullptr};
  t.area2 = screen_area2(t.a.x, t.a.y, t.b.x, t.b.y, t.c.x, t.c.y);
  if (t.area2 == 0) return false;

  const int32_t first_row = row_at_or_below(t.a.y), end_row = row_at_or_below(t.c.y);
  const int32_t row_begin = first_row > band.y_begin ? first_row : band.y_begin;
  const int32_t row_end = end_row < band.y_end ? end_row : band.y_end;
  if (row_begin >= row_end) return false;
  t.e1x = narrow_int{t.b.x} - t.a.x, t.e1y = narrow_int{t.b.y} - t.a.y;
  t.e2x = narrow_int{t.c.x} - t.a.x, t.e2y = narrow_int{t.c.y} - t.a.y;

  SpanConstants constants{&st.depth, flat, st.shade, &st.texture, nullptr, nullptr};
  TriangleCounts counts;
  // One form of the walk serves both: a form of its own for a walk that is saved cost the Cortex-M4 79 KB of
  // flash for no fewer instructions (measured), and the 64-bit cores keep no walks (raster.h). A textured triangle
  // takes the same form in every band (affine_texels() depends on the triangle only), so a saved walk goes on in it.
  if (row_end >= end_row) to = nullptr;  // the triangle ends in this band
  const bool saved = walks_kept && to != nullptr;
  [[maybe_unused]] AffineTexture affine;  // the planes and spans read it through t and constants
  if constexpr (Span::textured) {  // the triangle may be drawn affine
    if (affine_texels<Span>(t, st.texture, affine)) {
      t.texels = affine.texels;
      constants.level = &affine.level;
    }
  }
  if (SmallPlanes<Span>::fits(t))
    walk_rows<Span, SmallPlanes<Span>>(t, row_begin, row_end, constants, band, counts, from, to);
  else
    walk_rows<Span, WidePlanes<Span>>(t, row_begin, row_end, constants, band, counts, from, to);
  counters.tested += counts.tested;
  counters.written += counts.tested - counts.rejected;
  counters.rows += uint64_t(row_end - row_begin);
  return saved;
}

template <PixelFormat F, bool Dither, Texel Filter>
TriangleRasterizer textured(Shading shading) {
  switch (shading) {
    case Shading::flat: return &rasterize<TexturedSpan<F, Dither, Shading::flat, Filter>>;
    case Shading::gouraud: return &rasterize<TexturedSpan<F, Dither, Shading::gouraud, Filter>>;
    case Shading::phong: return &rasterize<TexturedSpan<F, Dither, Shading::phong, Filter>>;
  }
  return nullptr;
}

template <PixelFormat F, bool Dither>
TriangleRasterizer for_format(Shading shading, bool vertex_colors, Texel texel) {
  if constexpr (pixel_format_compiled(F)) {
    if (texel == Texel::nearest) return textured<F, Dither, Texel::nearest>(shading);
    if (texel == Texel::bilinear) return textured<F, Dither, Texel::bilinear>(shading);
    switch (shading) {
      case Shading::flat: return &rasterize<ColorSpan<F, Dither, false>>;
      case Shading::gouraud: return &rasterize<ColorSpan<F, Dither, true>>;
      case Shading::phong:
        return vertex_colors ? &rasterize<PhongSpan<F, Dither, true>> : &rasterize<PhongSpan<F, Dither, false>>;
    }
  }
  return nullptr;  // or left out of this build (target.h)
}

template <bool Dither>
TriangleRasterizer for_dither(Shading shading, PixelFormat format, bool vertex_colors, Texel texel) {
  switch (format) {
    case PixelFormat::rgb565: return for_format<PixelFormat::rgb565, Dither>(shading, vertex_colors, texel);
    case PixelFormat::rgb565_be: return for_format<PixelFormat::rgb565_be, Dither>(shading, vertex_colors, texel);
    case PixelFormat::bgr565: return for_format<PixelFormat::bgr565, Dither>(shading, vertex_colors, texel);
    case PixelFormat::rgb888: return for_format<PixelFormat::rgb888, false>(shading, vertex_colors, texel);
    case PixelFormat::bgr888: return for_format<PixelFormat::bgr888, false>(shading, vertex_colors, texel);
    case PixelFormat::xrgb8888: return for_format<PixelFormat::xrgb8888, false>(shading, vertex_colors, texel);
    case PixelFormat::xbgr8888: return for_format<PixelFormat::xbgr8888, false>(shading, vertex_colors, texel);
  }
  return nullptr;
}

}  // namespace

int32_t dither_offset(int32_t x, int32_t y) {
  // (b + 0.5) / 16 of a level, minus the half that the rounding path adds: in −15/32 .. +15/32.
  return ((2 * bayer4[y & 3][x & 3] + 1) << (color_fraction_bits - 5)) - half_level;
}

TextureSampler make_texture_sampler(const Texturing& texturing, int uv_bits) {
  const TextureView& view = *texturing.texture;
  constexpr uint32_t unit5 = uint32_t((uint64_t{1} << 32) / 31), unit6 = uint32_t((uint64_t{1} << 32) / 63);
  constexpr uint32_t unit8 = uint32_t((uint64_t{1} << 32) / 255);
  const bool rgb565 = view.format() == TexelFormat::rgb565;
  // The most that keeps every |s|, |t| · 2^uv_shift below 2^30 (raster.h).
  return {&view, texturing.mipmaps ? view.level_count() : 1, uv_bits > 30 ? 0 : 30 - uv_bits,
          texturing.wrap == TextureWrap::clamp, {rgb565 ? unit5 : unit8, rgb565 ? unit6 : unit8, rgb565 ? unit5 : unit8}};
}

TriangleRasterizer select_rasterizer(Shading shading, PixelFormat format, bool dither, bool vertex_colors,
                                     Texel texel) {
  // Dithering applies only when reducing to 565; 8-bit channels are rounded.
  return dither ? for_dither<true>(shading, format, vertex_colors, texel)
                : for_dither<false>(shading, format, vertex_colors, texel);
}

}  // namespace fixel
