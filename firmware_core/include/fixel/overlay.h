// SPDX-License-Identifier: MIT
// Overlay: text and filled rectangles queued per frame and drawn over the finished 3D pass, band by band.
//
// The queue lives in the caller's memory (no allocation ever); clear() it each frame, queue items, and draw() it
// into each band after the band's triangles. Every item is clipped to the band and to its width, and a pixel gets
// the same bits whatever the band heights: a banded frame equals the full frame. The depth buffer is not touched.
#pragma once
#include <cstdint>

#include "fixel/shade.h"
#include "fixel/target.h"

namespace fixel {

inline constexpr int32_t max_overlay_scale = 16;           // text: each font pixel at most 16 x 16 frame pixels
inline constexpr int32_t max_overlay_text_width = 1 << 24;  // text pixels across: far wider than any frame, and
                                                            // small enough that all offsets stay within int32

// One queued item: text or a filled rectangle. The text is NOT copied: the caller's characters must live until the
// frame is finished (its last band drawn).
struct OverlayItem {
  const char* text;       // nullptr: a filled rectangle
  uint32_t length;        // characters of text
  int32_t x, y;           // top-left corner, frame pixels (may be negative or off the frame: clipped)
  int32_t width, height;  // rectangle size in pixels (text: length * glyph_width * scale by glyph_height * scale)
  Rgb color;              // linear 0..1; levels computed when drawn, rounded as the renderer rounds, clamped
  int32_t scale;          // text: 1..max_overlay_scale (each font pixel becomes scale x scale); rectangles: 1
};

class Overlay {
 public:
  Overlay() = default;  // capacity 0: queues nothing, draws nothing
  Overlay(OverlayItem* items, uint32_t capacity);  // the caller's memory, used until the Overlay is gone

  void clear();  // per frame, before queueing the frame's items

  // Queue text; false, and nothing queued, when full or the arguments are invalid: nullptr text, scale outside
  // 1..max_overlay_scale, or text wider than max_overlay_text_width pixels. The characters are not copied: they
  // must live until the frame is finished. Characters outside 32..126 are drawn as the font's box (font.h).
  bool text(int32_t x, int32_t y, const char* text, uint32_t length, Rgb color, int32_t scale = 1);
  bool text(int32_t x, int32_t y, const char* nul_terminated, Rgb color, int32_t scale = 1);
  // Queue a filled rectangle; false when full or width or height is negative (zero draws nothing).
  bool rect(int32_t x, int32_t y, int32_t width, int32_t height, Rgb color);

  uint32_t size() const { return size_; }
  uint32_t capacity() const { return capacity_; }
  const OverlayItem* items() const { return items_; }

  // Draws every item, in queue order (later over earlier), into `band`: rows y_begin..y_begin + band.height of the
  // frame, band.pixels pointing at frame row y_begin. Text writes only its glyphs' set pixels (no background);
  // rectangles fill. A pixel format not compiled in (FIXEL_PIXEL_FORMATS, target.h) draws nothing.
  void draw(const Target& band, int32_t y_begin) const;

 private:
  bool push(const OverlayItem& item);

  OverlayItem* items_ = nullptr;
  uint32_t capacity_ = 0;
  uint32_t size_ = 0;
};

}  // namespace fixel
