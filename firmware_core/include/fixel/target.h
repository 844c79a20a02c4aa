// SPDX-License-Identifier: MIT
// Targets: caller-owned pixel memory, described by size, stride and pixel format.
#pragma once
#include <bit>
#include <cstdint>

namespace fixel {

// Pixel formats, named by what is in memory.
//   rgb565     16-bit word r5 g6 b5 (red in bits 15..11), stored in the CPU's byte order
//   rgb565_be  the same word stored big-endian (high byte first): what a MIPI-DBI SPI panel wants on the wire
//   bgr565     16-bit word b5 g6 r5 (blue in bits 15..11), CPU byte order
//   rgb888     3 bytes R, G, B in memory order
//   bgr888     3 bytes B, G, R in memory order (Linux fb 24 bpp with red at offset 16)
//   xrgb8888   32-bit word 0xXXRRGGBB in CPU byte order (DRM_FORMAT_XRGB8888); X is written as 0xFF
//   xbgr8888   32-bit word 0xXXBBGGRR in CPU byte order; X is written as 0xFF
enum class PixelFormat : uint8_t { rgb565, rgb565_be, bgr565, rgb888, bgr888, xrgb8888, xbgr8888 };

inline constexpr int pixel_format_count = 7;

// The pixel formats compiled into the rasterizer: bit i stands for PixelFormat i; by default all seven. Each format
// is a set of span loops (every shading mode, with and without dithering), about 32 KB of Cortex-M4 code at -O2, so
// a firmware for one display builds with only its format, e.g. -DFIXEL_PIXEL_FORMATS=0x2 for rgb565_be;
// Renderer::init refuses the formats left out (Status::bad_config).
#ifndef FIXEL_PIXEL_FORMATS
#define FIXEL_PIXEL_FORMATS 0x7F
#endif
static_assert((FIXEL_PIXEL_FORMATS) > 0 && (FIXEL_PIXEL_FORMATS) < (1 << pixel_format_count),
              "FIXEL_PIXEL_FORMATS: a non-empty set of the seven PixelFormat bits");
constexpr bool pixel_format_compiled(PixelFormat f) { return ((FIXEL_PIXEL_FORMATS) >> int(f) & 1) != 0; }

constexpr int bytes_per_pixel(PixelFormat f) {
  switch (f) {
    case PixelFormat::rgb565:
    case PixelFormat::rgb565_be:
    case PixelFormat::bgr565: return 2;
    case PixelFormat::rgb888:
    case PixelFormat::bgr888: return 3;
    case PixelFormat::xrgb8888:
    case PixelFormat::xbgr8888: return 4;
  }
  return 0;
}

// Largest level of each channel: colours are rounded to the nearest level, level = round(value * max).
struct ChannelMax {
  int32_t r, g, b;
};
constexpr ChannelMax channel_max(PixelFormat f) {
  return bytes_per_pixel(f) == 2 ? ChannelMax{31, 63, 31} : ChannelMax{255, 255, 255};
}

// A rectangle of pixels in caller-owned memory. Row y starts at pixels + y * stride.
struct Target {
  uint8_t* pixels = nullptr;
  int32_t width = 0;
  int32_t height = 0;
  int32_t stride = 0;  // bytes per row, >= width * bytes_per_pixel(format)
  PixelFormat format = PixelFormat::rgb565;
};

// Channel levels of one pixel, each in 0..channel_max.
struct Levels {
  uint32_t r, g, b;
};

// Stores a pixel of levels at column x of a row, in format F. The layout in memory is exactly what the format's
// name says, whatever the CPU's byte order; __builtin_memcpy of a word compiles to one (unaligned) store.
template <PixelFormat F>
inline void store_pixel(uint8_t* row, int32_t x, uint32_t r, uint32_t g, uint32_t b) {
  if constexpr (bytes_per_pixel(F) == 2) {
    uint16_t word = static_cast<uint16_t>(F == PixelFormat::bgr565 ? (b << 11) | (g << 5) | r : (r << 11) | (g << 5) | b);
    if constexpr (F == PixelFormat::rgb565_be && std::endian::native == std::endian::little)
      word = __builtin_bswap16(word);
    __builtin_memcpy(row + 2 * x, &word, 2);
  } else if constexpr (bytes_per_pixel(F) == 3) {
    uint8_t* p = row + 3 * x;
    p[0] = static_cast<uint8_t>(F == PixelFormat::rgb888 ? r : b);
    p[1] = static_cast<uint8_t>(g);
    p[2] = static_cast<uint8_t>(F == PixelFormat::rgb888 ? b : r);
  } else {
    const uint32_t word = F == PixelFormat::xrgb8888 ? 0xFF000000u | (r << 16) | (g << 8) | b
                                                     : 0xFF000000u | (b << 16) | (g << 8) | r;
    __builtin_memcpy(row + 4 * x, &word, 4);
  }
}

// The levels of the pixel at column x of a row in format F, whatever the CPU's byte order (store_pixel's inverse).
template <PixelFormat F>
inline Levels load_pixel(const uint8_t* row, int32_t x) {
  constexpr bool big = std::endian::native == std::endian::big;
  if constexpr (bytes_per_pixel(F) == 2) {
    const uint8_t* p = row + 2 * x;
    const uint32_t word = F == PixelFormat::rgb565_be || big ? (uint32_t{p[0]} << 8) | p[1] : (uint32_t{p[1]} << 8) | p[0];
    const uint32_t hi = word >> 11, mid = (word >> 5) & 63u, lo = word & 31u;
    return F == PixelFormat::bgr565 ? Levels{lo, mid, hi} : Levels{hi, mid, lo};
  } else if constexpr (bytes_per_pixel(F) == 3) {
    const uint8_t* p = row + 3 * x;
    return F == PixelFormat::rgb888 ? Levels{p[0], p[1], p[2]} : Levels{p[2], p[1], p[0]};
  } else {
    uint32_t word = 0;
    __builtin_memcpy(&word, row + 4 * x, 4);
    const uint32_t hi = (word >> 16) & 255u, mid = (word >> 8) & 255u, lo = word & 255u;
    return F == PixelFormat::xrgb8888 ? Levels{hi, mid, lo} : Levels{lo, mid, hi};
  }
}

// The levels of the pixel at (x, y): what host tools and display backends convert from.
Levels load_pixel(const Target& t, int32_t x, int32_t y);

// Fills every pixel of the target with one colour.
void fill_target(const Target& t, Levels levels);

}  // namespace fixel
