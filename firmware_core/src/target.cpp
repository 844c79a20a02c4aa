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
  const uint8_t* row = t.pixels + y * t.stride;
  switch (t.format) {
    case PixelFormat::rgb565: return load_pixel<PixelFormat::rgb565>(row, x);
    case PixelFormat::rgb565_be: return load_pixel<PixelFormat::rgb565_be>(row, x);
    case PixelFormat::bgr565: return load_pixel<PixelFormat::bgr565>(row, x);
    case PixelFormat::rgb888: return load_pixel<PixelFormat::rgb888>(row, x);
    case PixelFormat::bgr888: return load_pixel<PixelFormat::bgr888>(row, x);
    case PixelFormat::xrgb8888: return load_pixel<PixelFormat::xrgb8888>(row, x);
    case PixelFormat::xbgr8888: return load_pixel<PixelFormat::xbgr8888>(row, x);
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
