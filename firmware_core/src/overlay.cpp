// SPDX-License-Identifier: MIT
// Overlay: the queue, and drawing it into a band in any compiled-in pixel format.
#include "fixel/overlay.h"

#include <bit>
#include <cstddef>

#include "fixel/fixed.h"
#include "fixel/font.h"

namespace fixel {

namespace {

// round(v · max) as the renderer rounds colours (renderer.cpp, to_level), clamped to 0..max: a q30 may hold
// -2..2, and |raw · max| < 2^31 · 255 leaves round_shift its headroom.
uint32_t level(q30 v, int32_t max) {
  const int64_t l = round_shift(int64_t{v.raw} * max, 30);
  return uint32_t(l < 0 ? 0 : l > max ? max : l);
}

constexpr int64_t min64(int64_t a, int64_t b) { return a < b ? a : b; }
constexpr int64_t max64(int64_t a, int64_t b) { return a > b ? a : b; }

// The first row pixel by pixel, the others copied from it (as target.cpp fills).
template <PixelFormat F>
void fill_rows(uint8_t* row, int32_t stride, int32_t x0, int32_t x1, int32_t rows, Levels c) {
  for (int32_t x = x0; x < x1; ++x) store_pixel<F>(row, x, c.r, c.g, c.b);
  const ptrdiff_t offset = ptrdiff_t{x0} * bytes_per_pixel(F);
  const size_t bytes = size_t(x1 - x0) * size_t(bytes_per_pixel(F));
  for (int32_t y = 1; y < rows; ++y) __builtin_memcpy(row + ptrdiff_t{y} * stride + offset, row + offset, bytes);
}

// One frame row of a text item: glyph row `glyph_row`, frame columns x0..x1 (already clipped to the item and the
// band). Offsets u from the text's left edge lie in 0..item.width <= max_overlay_text_width, so int32 holds them.
template <PixelFormat F>
void text_row(const OverlayItem& item, uint8_t* row, int32_t glyph_row, int32_t x0, int32_t x1, Levels c) {
  const int32_t scale = item.scale, cell = glyph_width * scale;
  const int32_t u0 = int32_t(int64_t{x0} - item.x), u1 = int32_t(int64_t{x1} - item.x);
  const int32_t first = u0 / cell, last = (u1 - 1) / cell;
  for (int32_t i = first; i <= last; ++i) {
    // Set bits from the left: bit 7 is the cell's column 0.
    for (uint32_t bits = glyph(item.text[i])[glyph_row]; bits != 0;) {
      const int column = std::countl_zero(uint8_t(bits));
      bits &= ~(0x80u >> column);
      const int32_t left = i * cell + column * scale;
      const int32_t begin = left > u0 ? left : u0, end = left + scale < u1 ? left + scale : u1;
      for (int32_t u = begin; u < end; ++u) store_pixel<F>(row, x0 + (u - u0), c.r, c.g, c.b);
    }
  }
}

template <PixelFormat F>
void draw_items(const OverlayItem* items, uint32_t count, const Target& band, int32_t y_begin) {
  if constexpr (pixel_format_compiled(F)) {
    const ChannelMax m = channel_max(F);
    // Frame rows and columns in int64: y + height, x + width and y_begin + band.height may pass int32's range
    // (each term is an int32, so every sum below stays within ±2^33).
    const int64_t band_top = y_begin, band_bottom = int64_t{y_begin} + band.height;
    for (uint32_t n = 0; n < count; ++n) {
      const OverlayItem& item = items[n];
      const int64_t top = max64(item.y, band_top), bottom = min64(int64_t{item.y} + item.height, band_bottom);
      const int64_t left = max64(item.x, 0), right = min64(int64_t{item.x} + item.width, band.width);
      if (top >= bottom || left >= right) continue;
      const Levels c{level(item.color.r, m.r), level(item.color.g, m.g), level(item.color.b, m.b)};
      // From here every row and column is inside the band, so int32 holds it.
      uint8_t* row = band.pixels + ptrdiff_t(top - band_top) * band.stride;
      const int32_t x0 = int32_t(left), x1 = int32_t(right), rows = int32_t(bottom - top);
      if (item.text == nullptr) {
        fill_rows<F>(row, band.stride, x0, x1, rows, c);
        continue;
      }
      const int32_t item_row = int32_t(top - item.y);  // 0 .. item.height - 1
      for (int32_t y = 0; y < rows; ++y, row += band.stride)
        text_row<F>(item, row, (item_row + y) / item.scale, x0, x1, c);
    }
  }
}

}  // namespace

Overlay::Overlay(OverlayItem* items, uint32_t capacity) : items_(items), capacity_(items ? capacity : 0) {}

void Overlay::clear() { size_ = 0; }

bool Overlay::push(const OverlayItem& item) {
  if (size_ >= capacity_) return false;
  items_[size_++] = item;
  return true;
}

bool Overlay::text(int32_t x, int32_t y, const char* text, uint32_t length, Rgb color, int32_t scale) {
  if (text == nullptr || scale < 1 || scale > max_overlay_scale) return false;
  const int64_t width = int64_t{length} * glyph_width * scale;  // < 2^32 · 2^7: no overflow
  if (width > max_overlay_text_width) return false;
  return push({text, length, x, y, int32_t(width), glyph_height * scale, color, scale});
}

bool Overlay::text(int32_t x, int32_t y, const char* nul_terminated, Rgb color, int32_t scale) {
  if (nul_terminated == nullptr || scale < 1 || scale > max_overlay_scale) return false;
  // Counted only up to one character past the widest text, so an unterminated run is refused, not walked.
  const uint32_t limit = uint32_t(max_overlay_text_width / (glyph_width * scale)) + 1;
  uint32_t length = 0;
  while (length < limit && nul_terminated[length] != '\0') ++length;
  return text(x, y, nul_terminated, length, color, scale);
}

bool Overlay::rect(int32_t x, int32_t y, int32_t width, int32_t height, Rgb color) {
  if (width < 0 || height < 0) return false;
  return push({nullptr, 0, x, y, width, height, color, 1});
}

void Overlay::draw(const Target& band, int32_t y_begin) const {
  if (band.pixels == nullptr || band.width <= 0 || band.height <= 0) return;
  switch (band.format) {
    case PixelFormat::rgb565: return draw_items<PixelFormat::rgb565>(items_, size_, band, y_begin);
    case PixelFormat::rgb565_be: return draw_items<PixelFormat::rgb565_be>(items_, size_, band, y_begin);
    case PixelFormat::bgr565: return draw_items<PixelFormat::bgr565>(items_, size_, band, y_begin);
    case PixelFormat::rgb888: return draw_items<PixelFormat::rgb888>(items_, size_, band, y_begin);
    case PixelFormat::bgr888: return draw_items<PixelFormat::bgr888>(items_, size_, band, y_begin);
    case PixelFormat::xrgb8888: return draw_items<PixelFormat::xrgb8888>(items_, size_, band, y_begin);
    case PixelFormat::xbgr8888: return draw_items<PixelFormat::xbgr8888>(items_, size_, band, y_begin);
  }
}

}  // namespace fixel
