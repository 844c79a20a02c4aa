// SPDX-License-Identifier: MIT
// Fuzz target (e): PanelDisplay (platform/panel.h) driving the MIPI-DBI panel emulator (tests/panel_emulator.h)
// over its recording SPI bus and lines: any panel type, rotation, options, wiring and bus transfer limit, then
// frames whose content changes in fuzzer-chosen rectangles (solid, every other pixel, stripes, noise), delivered in
// bands of fuzzer-chosen heights and row strides, sometimes stopping before the last band (a frame cut short).
//
// Checked after every frame: the emulator saw no protocol or timing error and no bad transfer; what its glass shows
// is exactly the rows delivered so far (through the colour order and inversion the options select); the display
// counts the bytes the bus carried; a whole frame is one window of exactly full_frame_bytes(); with partial updates
// a frame that changes nothing sends nothing; the backlight comes on with the first complete frame. Each band's rows
// are in memory of exactly their size, so AddressSanitizer sees any read past them.
//
// Input: panel type, rotation, options and wiring, transfer limit, initial content, then frames.
#pragma once
#include <algorithm>
#include <cstring>
#include <vector>

#include "../panel_emulator.h"
#include "fuzz_common.h"
#include "panel.h"

namespace fixel::fuzz {

namespace detail {

// A frame in rgb565_be, as the renderer hands it to the panel.
struct PanelFrame {
  int32_t width, height;
  std::vector<uint8_t> bytes;

  uint16_t word(size_t i) const { return uint16_t(bytes[2 * i] << 8 | bytes[2 * i + 1]); }
  void set(int32_t x, int32_t y, uint16_t w) {
    const size_t i = 2 * (size_t(y) * size_t(width) + size_t(x));
    bytes[i] = uint8_t(w >> 8);
    bytes[i + 1] = uint8_t(w & 0xFF);
  }
};

inline uint32_t next_noise(uint32_t& state) {
  state = state * 1664525u + 1013904223u;
  return state >> 16;
}

// One change of the content: a rectangle filled solid, every other pixel, in stripes, or with noise.
inline void change(Bytes& in, PanelFrame& f) {
  const int32_t x0 = in.range(0, f.width - 1), y0 = in.range(0, f.height - 1);
  const int32_t x1 = x0 + in.range(1, f.width - x0), y1 = y0 + in.range(1, f.height - y0);
  const uint8_t kind = in.u8() % 4;
  const uint16_t colour = in.u16();
  const int32_t gap = in.range(1, 12);
  uint32_t noise = in.u32();
  for (int32_t y = y0; y < y1; ++y)
    for (int32_t x = x0; x < x1; ++x) {
      if (kind == 1 && (x + y) % 2 != 0) continue;
      if (kind == 2 && (x - x0) % (gap + 1) != 0) continue;
      f.set(x, y, kind == 3 ? uint16_t(next_noise(noise)) : colour);
    }
}

// What the viewer sees of a word the driver sent: red and blue swapped when the controller's BGR bit does not match
// the glass, inverted when INVON does not match it (panel_emulator.h).
inline uint16_t seen(uint16_t w, bool swap, bool invert) {
  if (swap) w = uint16_t((w & 0x07E0) | (w >> 11) | ((w & 0x1F) << 11));
  return invert ? uint16_t(~w) : w;
}

}  // namespace detail

inline int panel(const uint8_t* data, size_t size) {
  using platform::PanelDisplay;
  Bytes in(data, size);
  const auto types = platform::panel_types();
  const platform::PanelType& type = types[size_t(in.range(0, int32_t(types.size()) - 1))];
  const test::PanelModule& module = test::panel_module(type.name);
  platform::PanelOptions options;
  options.rotation = 90 * in.range(0, 3);
  const uint8_t o = in.u8();
  options.partial = (o & 1) == 0;
  if (o & 2) options.bgr = (o & 4) != 0;
  if (o & 8) options.invert = (o & 16) != 0;
  options.blank_on_exit = (o & 32) != 0;
  const uint8_t wiring = in.u8();
  const bool with_reset = (wiring & 1) == 0, with_backlight = (wiring & 2) == 0;
  size_t max_transfer = 4096;
  switch (wiring >> 2 & 3) {
    case 0: max_transfer = size_t(in.range(1, 64)); break;
    case 1: max_transfer = size_t(in.range(65, 8192)); break;
    case 2: max_transfer = 65536; break;
    default: break;
  }
  const bool swap = options.bgr.value_or(type.bgr) != module.bgr_glass;
  const bool invert = options.invert.value_or(type.invert) != module.ips;

  test::PanelBench bench(module, max_transfer);
  {
    PanelDisplay display(type, options, bench.bus(), bench.lines(with_reset, with_backlight), bench.sleeper());
    FIXEL_FUZZ_CHECK(bench.emulator.errors().empty() && bench.bad_transfers == 0);
    const int32_t w = display.width(), h = display.height();
    const bool quarter = options.rotation % 180 != 0;
    FIXEL_FUZZ_CHECK(w == (quarter ? type.height : type.width) && h == (quarter ? type.width : type.height));

    detail::PanelFrame frame{w, h, std::vector<uint8_t>(2 * size_t(w) * size_t(h))};
    uint32_t noise = in.u32();
    const bool plain = in.flag();
    for (int32_t y = 0; y < h; ++y)
      for (int32_t x = 0; x < w; ++x) frame.set(x, y, plain ? uint16_t(noise) : uint16_t(detail::next_noise(noise)));
    detail::PanelFrame shown = frame;  // what the panel should hold, row by row, once `known` says so
    std::vector<bool> known(size_t(h), false);
    bool had_complete = false;

    const int frames = in.range(1, 4);
    for (int n = 0; n < frames; ++n) {
      if (n > 0)
        for (int k = in.range(0, 8); k > 0; --k) detail::change(in, frame);
      const bool uniform = in.flag();
      const int32_t band_height = in.range(1, h);
      const int32_t stride = 2 * w + in.range(0, 5);
      const int32_t stop = in.u8() == 0xFF ? in.range(0, h - 1) : h;  // rows from `stop` on are not delivered

      const bool whole = !options.partial || !had_complete;  // the first complete frame and all without partial
      bool changes = false;
      int32_t delivered = 0;
      const uint64_t before = bench.bytes;
      display.begin_frame();
      for (int32_t y0 = 0; y0 < h && y0 < stop;) {
        const int32_t rows = std::min(uniform ? band_height : in.range(1, h), h - y0);
        std::vector<uint8_t> rows_memory(size_t(stride) * size_t(rows - 1) + 2 * size_t(w));  // no slack after
        std::fill(rows_memory.begin(), rows_memory.end(), uint8_t(0xA5));
        for (int32_t y = 0; y < rows; ++y) {
          const size_t from = 2 * size_t(y0 + y) * size_t(w);
          std::memcpy(rows_memory.data() + size_t(y) * size_t(stride), frame.bytes.data() + from, 2 * size_t(w));
          changes = changes || !known[size_t(y0) + size_t(y)] ||
                    std::memcmp(shown.bytes.data() + from, frame.bytes.data() + from, 2 * size_t(w)) != 0;
          std::memcpy(shown.bytes.data() + from, frame.bytes.data() + from, 2 * size_t(w));
          known[size_t(y0) + size_t(y)] = true;
        }
        const Target target{rows_memory.data(), w, rows, stride, PixelFormat::rgb565_be};
        display.band(Band{&target, nullptr, y0, y0 + rows});
        y0 += rows;
        delivered = y0;
      }
      display.end_frame();
      const bool complete = delivered == h;

      FIXEL_FUZZ_CHECK(bench.emulator.errors().empty() && bench.bad_transfers == 0);
      FIXEL_FUZZ_CHECK(display.last_frame().bytes == bench.bytes - before);
      if (whole && delivered > 0) {
        FIXEL_FUZZ_CHECK(display.last_frame().windows == 1);
        FIXEL_FUZZ_CHECK(display.last_frame().bytes ==
                         uint64_t(PanelDisplay::window_bytes) + 2 * uint64_t(w) * uint64_t(delivered));
      }
      if (!whole && !changes) FIXEL_FUZZ_CHECK(display.last_frame().bytes == 0 && display.last_frame().windows == 0);
      had_complete = had_complete || complete;
      FIXEL_FUZZ_CHECK(bench.emulator.backlight() == (with_backlight && had_complete));

      const std::vector<uint16_t> glass = bench.emulator.glass(options.rotation);
      FIXEL_FUZZ_CHECK(glass.size() == size_t(w) * size_t(h));
      for (int32_t y = 0; y < h; ++y) {
        if (!known[size_t(y)]) continue;
        for (int32_t x = 0; x < w; ++x) {
          const size_t i = size_t(y) * size_t(w) + size_t(x);
          FIXEL_FUZZ_CHECK(glass[i] == detail::seen(shown.word(i), swap, invert));
        }
      }
    }
  }
  FIXEL_FUZZ_CHECK(bench.emulator.errors().empty());
  if (options.blank_on_exit) FIXEL_FUZZ_CHECK(!bench.emulator.display_on() && !bench.emulator.backlight());
  return 0;
}

}  // namespace fixel::fuzz
