// SPDX-License-Identifier: MIT
// Target: loading and filling pixels in any of the supported formats.
#include "fixel/target.h"

#include <cstddef>

namespace fixel {

namespace {

// The first row pixel by pixel, the others copied from it.
template <PixelFormat F>
void fill_rows(const Target& t, Levels c) {
  for (int32_t x = 0; x < t.width; ++x) store_pixel<F>(t.pixels, x, c.r, c.g, c.b);
  const size_t row_bytes = size_t(t.width) * size_t(bytes_per_pixel(F));
  for (int32_t y = 1; y < t.height; ++y) __builtin_memcpy(t.pixels + y * t.stride, t.pixels, row_bytes);
}

}  // namespace

Levels load_pixel(const Target& t, int32_t x, int32_t y) {
  const uint8_t* p = t.pixels + y * t.stride + x * bytes_per_pixel(t.format);
  const bool big = std::endian::native == std::endian::big;
  switch (t.format) {
    case PixelFormat::rgb565:
    case PixelFormat::rgb565_be:
    case PixelFormat::bgr565: {
      const bool be = t.format == PixelFormat::rgb565_be || big;
      const uint32_t word = be ? (uint32_t{p[0]} << 8) | p[1] : (uint32_t{p[1]} << 8) | p[0];
      const uint32_t hi = word >> 11, mid = (word >> 5) & 63u, lo = word & 31u;
      return t.format == PixelFormat::bgr565 ? Levels{lo, mid, hi} : Levels{hi, mid, lo};
    }
    case PixelFormat::rgb888: return {p[0], p[1], p[2]};
    case PixelFormat::bgr888: return {p[2], p[1], p[0]};
    case PixelFormat::xrgb8888:
    case PixelFormat::xbgr8888: {
      uint32_t word = 0;
      for (int i = 0; i < 4; ++i) word |= uint32_t{p[big ? 3 - i : i]} << (8 * i);
      const uint32_t hi = (word >> 16) & 255u, mid = (word >> 8) & 255u, lo = word & 255u;
      return t.format == PixelFormat::xrgb8888 ? Levels{hi, mid, lo} : Levels{lo, mid, hi};
    }
  }
  return {0, 0, 0};
}

void fill_target(const Target& t, Levels c) {
  switch (t.format) {
    case PixelFormat::rgb565: return fill_rows<PixelFormat::rgb565>(t, c);
    case PixelFormat::rgb565_be: return fill_rows<PixelFormat::rgb565_be>(t, c);
    case PixelFormat::bgr565: return fill_rows<PixelFormat::bgr565>(t, c);
    case PixelFormat::rgb888: return fill_rows<PixelFormat::rgb888>(t, c);
    case PixelFormat::bgr888: return fill_rows<PixelFormat::bgr888>(t, c);
    case PixelFormat::xrgb8888: return fill_rows<PixelFormat::xrgb8888>(t, c);
    case PixelFormat::xbgr8888: return fill_rows<PixelFormat::xbgr8888>(t, c);
  }
}

}  // namespace fixel
