// SPDX-License-Identifier: MIT
// Overlay and font: the glyphs' shapes, the queue's limits, and every drawn pixel checked against a model of the
// items built here from the glyph bits; bands against the full frame, clipping at int32's ends, colour rounding.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "fixel/font.h"
#include "fixel/overlay.h"
#include "fixel/renderer.h"
#include "fixel/target.h"

using namespace fixel;

namespace {

bool glyph_bit(char c, int column, int row) { return (glyph(c)[row] >> (7 - column) & 1) != 0; }

bool same_glyph(const uint8_t* a, const uint8_t* b) {
  for (int row = 0; row < glyph_height; ++row)
    if (a[row] != b[row]) return false;
  return true;
}

Rgb gray(int32_t percent) { return {q30::ratio(percent, 100), q30::ratio(percent, 100), q30::ratio(percent, 100)}; }

// The nearest level to raw / 2^30 · max, ties up, clamped: worked out as (2 · raw · max + 2^30) / 2^31, floored.
uint32_t expected_level(int32_t raw, int32_t max) {
  if (raw <= 0) return 0;
  const int64_t l = (2 * int64_t{raw} * max + (int64_t{1} << 30)) >> 31;
  return uint32_t(l > max ? max : l);
}

Levels expected_levels(Rgb c, PixelFormat f) {
  const ChannelMax m = channel_max(f);
  return {expected_level(c.r.raw, m.r), expected_level(c.g.raw, m.g), expected_level(c.b.raw, m.b)};
}

// The model: what frame pixel (x, y) shows after the items, over `below`, later items over earlier ones.
struct Pixel {
  bool drawn;
  Levels levels;
};
Pixel model_pixel(const Overlay& o, int64_t x, int64_t y, PixelFormat f) {
  Pixel p{false, {}};
  for (uint32_t n = 0; n < o.size(); ++n) {
    const OverlayItem& item = o.items()[n];
    const int64_t dx = x - item.x, dy = y - item.y;
    if (dx < 0 || dy < 0 || dx >= item.width || dy >= item.height) continue;
    const bool set = item.text == nullptr ||
                     glyph_bit(item.text[dx / (glyph_width * item.scale)], int(dx / item.scale % glyph_width),
                               int(dy / item.scale));
    if (set) p = {true, expected_levels(item.color, f)};
  }
  return p;
}

constexpr int guard = 64;          // bytes before and after every buffer, which must stay untouched
constexpr uint8_t guard_byte = 0xA5;
constexpr int padding = 5;         // bytes past each row's pixels (stride > width · bytes per pixel)

// A frame (or a band buffer) with guard bytes around it; the pixels start with a pattern that differs pixel by
// pixel, so text's unset pixels are seen to be left alone.
struct Frame {
  std::vector<uint8_t> memory;
  Target target;
  Frame(int32_t width, int32_t height, PixelFormat f)
      : memory(size_t(2 * guard + height * (width * bytes_per_pixel(f) + padding)), guard_byte),
        target{memory.data() + guard, width, height, width * bytes_per_pixel(f) + padding, f} {
    for (int32_t y = 0; y < height; ++y)
      for (int32_t x = 0; x < width; ++x) store(x, y, background(x, y));
  }
  Levels background(int64_t x, int64_t y) const {
    const ChannelMax m = channel_max(target.format);
    return {uint32_t((x * 7 + y) % (m.r + 1)), uint32_t((x + y * 5) % (m.g + 1)),
            uint32_t((x * 3 + y * 11) % (m.b + 1))};
  }
  void store(int32_t x, int32_t y, Levels c) {
    Target one = target;
    one.pixels += ptrdiff_t{y} * target.stride + x * bytes_per_pixel(target.format);
    one.width = one.height = 1;
    fill_target(one, c);
  }
  bool guards_intact() const {
    for (int i = 0; i < guard; ++i)
      if (memory[size_t(i)] != guard_byte || memory[memory.size() - 1 - size_t(i)] != guard_byte) return false;
    for (int32_t y = 0; y < target.height; ++y)
      for (int i = target.width * bytes_per_pixel(target.format); i < target.stride; ++i)
        if (target.pixels[ptrdiff_t{y} * target.stride + i] != guard_byte) return false;
    return true;
  }
};

// Every pixel of a target holding frame rows y_begin.. against the model; returns the pixels the items drew.
int check_against_model(const Overlay& o, const Frame& frame, int64_t y_begin) {
  int drawn = 0;
  for (int32_t y = 0; y < frame.target.height; ++y)
    for (int32_t x = 0; x < frame.target.width; ++x) {
      const Pixel want = model_pixel(o, x, y_begin + y, frame.target.format);
      const Levels expected = want.drawn ? want.levels : frame.background(x, y);
      const Levels got = load_pixel(frame.target, x, y);
      INFO("pixel " << x << ", " << y_begin + y << " format " << int(frame.target.format));
      REQUIRE(got.r == expected.r);
      REQUIRE(got.g == expected.g);
      REQUIRE(got.b == expected.b);
      drawn += want.drawn;
    }
  REQUIRE(frame.guards_intact());
  return drawn;
}

std::vector<uint8_t> pixels_of(const Target& t) {
  std::vector<uint8_t> bytes;
  for (int32_t y = 0; y < t.height; ++y)
    bytes.insert(bytes.end(), t.pixels + ptrdiff_t{y} * t.stride,
                 t.pixels + ptrdiff_t{y} * t.stride + t.width * bytes_per_pixel(t.format));
  return bytes;
}

}  // namespace

TEST_CASE("font: every printable glyph but the space has ink, all 95 differ, others are the box") {
  for (int c = first_glyph + 1; c <= last_glyph; ++c) {
    INFO("character " << c);
    bool ink = false;
    for (int row = 0; row < glyph_height; ++row) ink = ink || glyph(char(c))[row] != 0;
    REQUIRE(ink);
  }
  for (int row = 0; row < glyph_height; ++row) REQUIRE(glyph(' ')[row] == 0);
  for (int a = first_glyph; a <= last_glyph; ++a)
    for (int b = a + 1; b <= last_glyph; ++b) {
      INFO("characters " << a << " and " << b);
      REQUIRE_FALSE(same_glyph(glyph(char(a)), glyph(char(b))));
    }
  REQUIRE_FALSE(same_glyph(glyph('O'), glyph('0')));
  REQUIRE_FALSE(same_glyph(glyph('l'), glyph('1')));
  REQUIRE_FALSE(same_glyph(glyph('l'), glyph('I')));
  REQUIRE_FALSE(same_glyph(glyph('1'), glyph('I')));

  const uint8_t* box = glyph('\0');
  for (const char c : {'\x01', '\n', '\x1f', '\x7f', '\x80', '\xc3', '\xff'}) REQUIRE(glyph(c) == box);
  for (int c = first_glyph; c <= last_glyph; ++c) REQUIRE_FALSE(same_glyph(glyph(char(c)), box));
  REQUIRE(box[0] != 0);
}

TEST_CASE("font: bit 7 is the left column, and the cell is as font.h describes it") {
  // 'L': the left stroke in column 1 (bit 6), the foot along row 6; 'T': the bar along row 0, the stem in column 3.
  for (int row = 0; row < 6; ++row) REQUIRE(glyph('L')[row] == 0x40);
  REQUIRE(glyph('L')[6] == 0x7C);
  REQUIRE(glyph('T')[0] == 0x7C);
  for (int row = 1; row < 7; ++row) REQUIRE(glyph('T')[row] == 0x10);
  const std::string descenders = "gjpqy,;_";
  for (int c = first_glyph; c <= last_glyph; ++c) {
    INFO("character " << c);
    for (int row = 0; row < glyph_height; ++row) {
      REQUIRE_FALSE(glyph_bit(char(c), 0, row));  // columns 0, 6, 7: the space between letters
      REQUIRE_FALSE(glyph_bit(char(c), 6, row));
      REQUIRE_FALSE(glyph_bit(char(c), 7, row));
    }
    const bool descends = descenders.find(char(c)) != std::string::npos;
    REQUIRE((glyph(char(c))[7] != 0) == descends);
  }
}

TEST_CASE("overlay: a rectangle and text in a full frame set exactly the model's pixels, in every format") {
  for (int f = 0; f < pixel_format_count; ++f) {
    Frame frame(40, 30, PixelFormat(f));
    OverlayItem memory[4];
    Overlay o(memory, 4);
    REQUIRE(o.rect(3, 4, 10, 6, gray(100)));
    REQUIRE(o.text(5, 7, "Hi!", Rgb{q30::one(), q30{}, q30::ratio(1, 2)}, 2));  // over the rectangle's corner
    REQUIRE(o.text(1, 22, "gjp", gray(50)));
    o.draw(frame.target, 0);
    // The rectangle and the glyphs' set pixels, each font pixel scale x scale times.
    int ink = 0;
    for (const char c : std::string("gjp"))
      for (int row = 0; row < glyph_height; ++row)
        for (int column = 0; column < glyph_width; ++column) ink += glyph_bit(c, column, row);
    const int drawn = check_against_model(o, frame, 0);
    REQUIRE(drawn > 10 * 6 + ink);  // "Hi!" adds pixels beyond the rectangle: it reaches x = 53 and y = 23
  }
}

TEST_CASE("overlay: band by band (1, 3, 7, 16 rows and the whole frame) gives the full frame's bytes") {
  const int32_t width = 45, height = 37;
  const std::string hello = "Hello, World! \x01\xff";
  for (int f = 0; f < pixel_format_count; ++f) {
    const auto format = PixelFormat(f);
    OverlayItem memory[16];
    Overlay o(memory, 16);
    REQUIRE(o.rect(-10, -10, 15, 12, gray(30)));                   // off the top-left corner
    REQUIRE(o.text(-5, -3, hello.data(), uint32_t(hello.size()), gray(100)));  // past the left, top and right
    REQUIRE(o.text(30, 20, "g|q_y~", gray(70), 2));                // past the right
    REQUIRE(o.text(-20, 25, "Fixel 0.3", Rgb{q30::ratio(1, 3), q30::ratio(2, 3), q30::one()}, 3));  // the bottom
    REQUIRE(o.rect(40, 30, 100, 100, gray(55)));                   // past the right and the bottom
    REQUIRE(o.rect(10, 5, 20, 8, gray(0)));                        // over the first text
    REQUIRE(o.text(12, 6, "over", gray(90)));                      // and text over that
    REQUIRE(o.rect(20, 20, 0, 5, gray(100)));                      // zero-size: nothing
    REQUIRE(o.rect(20, 20, 5, 0, gray(100)));
    REQUIRE(o.text(2, 14, "", gray(100), 3));
    Frame full(width, height, format);
    o.draw(full.target, 0);
    REQUIRE(check_against_model(o, full, 0) > 0);
    const std::vector<uint8_t> want = pixels_of(full.target);
    for (const int32_t band_height : {1, 3, 7, 16, height}) {
      INFO("format " << f << ", bands of " << band_height << " rows");
      Frame banded(width, height, format);
      Frame band(width, band_height, format);  // a band buffer of its own, as the renderer's
      for (int32_t y_begin = 0; y_begin < height; y_begin += band_height) {
        const int32_t rows = height - y_begin < band_height ? height - y_begin : band_height;
        Target t = band.target;
        t.height = rows;
        for (int32_t y = 0; y < rows; ++y)
          __builtin_memcpy(t.pixels + ptrdiff_t{y} * t.stride,
                           banded.target.pixels + ptrdiff_t{y_begin + y} * banded.target.stride,
                           size_t(width) * size_t(bytes_per_pixel(format)));
        o.draw(t, y_begin);
        for (int32_t y = 0; y < rows; ++y)
          __builtin_memcpy(banded.target.pixels + ptrdiff_t{y_begin + y} * banded.target.stride,
                           t.pixels + ptrdiff_t{y} * t.stride, size_t(width) * size_t(bytes_per_pixel(format)));
      }
      REQUIRE(band.guards_intact());
      REQUIRE(pixels_of(banded.target) == want);
    }
  }
}

TEST_CASE("overlay: coordinates at int32's ends, huge and empty items write nothing outside the target") {
  const std::string long_text(size_t(max_overlay_text_width / glyph_width), 'W');  // as wide as text may be
  for (int f = 0; f < pixel_format_count; ++f) {
    const auto format = PixelFormat(f);
    OverlayItem memory[16];
    Overlay o(memory, 16);
    SECTION("nothing reaches the frame") {
      REQUIRE(o.rect(int32_min, int32_min, int32_max, int32_max, gray(100)));  // ends at -1, -1
      REQUIRE(o.rect(int32_max, 0, int32_max, 20, gray(100)));
      REQUIRE(o.rect(0, int32_max, 20, int32_max, gray(100)));
      REQUIRE(o.rect(16, 0, int32_max, 12, gray(100)));                       // starts just past the right
      REQUIRE(o.rect(0, 0, 0, int32_max, gray(100)));
      REQUIRE(o.rect(0, 0, int32_max, 0, gray(100)));
      REQUIRE(o.text(int32_min, 0, long_text.data(), uint32_t(long_text.size()), gray(100)));  // ends left of 0
      REQUIRE(o.text(int32_max, 0, long_text.data(), uint32_t(long_text.size()), gray(100), 1));
      REQUIRE(o.text(0, int32_max, "Wide", gray(100), 16));
      REQUIRE(o.text(0, int32_min, "Wide", gray(100), 16));
      REQUIRE(o.text(0, -8 * 16, "Wide", gray(100), 16));                    // ends just above row 0
      Frame frame(16, 12, format);
      o.draw(frame.target, 0);
      REQUIRE(check_against_model(o, frame, 0) == 0);
    }
    SECTION("huge items cover the frame exactly") {
      REQUIRE(o.rect(int32_min, int32_min, int32_max, int32_max, gray(100)));
      REQUIRE(o.rect(-(1 << 30), -(1 << 30), int32_max, int32_max, gray(40)));  // covers every pixel
      // The text's last three columns, and its last cell's rows, at the frame's left edge.
      REQUIRE(o.text(3 - int32_t(max_overlay_text_width), 2, long_text.data(), uint32_t(long_text.size()), gray(0)));
      REQUIRE(o.text(-100, -100, "WWWWWWWWWWWWWWWWWWWWW", gray(80), 16));  // rows 100..127 of 16-pixel cells
      Frame frame(16, 12, format);
      o.draw(frame.target, 0);
      REQUIRE(check_against_model(o, frame, 0) == 16 * 12);
    }
    SECTION("bands near int32_max and int32_min") {
      for (const int32_t y_begin : {int32_max - 7, int32_min + 3}) {  // the last rows; rows from int32_min
        o.clear();
        REQUIRE(o.rect(-3, y_begin + 2, 8, int32_max, gray(60)));  // y + height passes int32 near the top end
        REQUIRE(o.text(5, y_begin + 1, "Ay!", gray(100)));
        REQUIRE(o.text(-9, y_begin - 3, "jg", gray(20), 2));        // from above the band
        Frame band(16, 8, format);
        o.draw(band.target, y_begin);
        REQUIRE(check_against_model(o, band, y_begin) > 0);
      }
    }
  }
}

TEST_CASE("overlay: the queue holds capacity items and refuses invalid ones") {
  OverlayItem memory[3];
  Overlay o(memory, 3);
  REQUIRE(o.capacity() == 3);
  REQUIRE(o.items() == memory);
  REQUIRE_FALSE(o.text(0, 0, "x", gray(100), 0));
  REQUIRE_FALSE(o.text(0, 0, "x", gray(100), max_overlay_scale + 1));
  REQUIRE_FALSE(o.text(0, 0, "x", gray(100), -1));
  REQUIRE_FALSE(o.text(0, 0, nullptr, gray(100)));
  REQUIRE_FALSE(o.text(0, 0, nullptr, 0, gray(100)));
  REQUIRE_FALSE(o.rect(0, 0, -1, 5, gray(100)));
  REQUIRE_FALSE(o.rect(0, 0, 5, -1, gray(100)));
  REQUIRE_FALSE(o.rect(0, 0, int32_min, int32_min, gray(100)));
  // Widths up to max_overlay_text_width pass, one character more does not (also where length · 8 · 16 > 2^32).
  const uint32_t widest = uint32_t(max_overlay_text_width / (glyph_width * max_overlay_scale));
  const std::string text(widest + 1, 'a');
  REQUIRE_FALSE(o.text(0, 0, text.data(), widest + 1, gray(100), max_overlay_scale));
  REQUIRE_FALSE(o.text(0, 0, text.data(), ~uint32_t{0}, gray(100), max_overlay_scale));
  REQUIRE_FALSE(o.text(0, 0, text.c_str(), gray(100), max_overlay_scale));  // nul-terminated, one too many
  REQUIRE(o.size() == 0);

  REQUIRE(o.text(1, 2, text.data(), widest, gray(100), max_overlay_scale));
  REQUIRE(o.size() == 1);
  CHECK(o.items()[0].width == max_overlay_text_width);
  CHECK(o.items()[0].height == glyph_height * max_overlay_scale);
  REQUIRE(o.text(3, 4, "abc", gray(50)));
  CHECK(o.items()[1].length == 3);
  CHECK(o.items()[1].width == 3 * glyph_width);
  REQUIRE(o.rect(5, 6, 7, 8, gray(25)));
  REQUIRE(o.size() == 3);
  const OverlayItem third = o.items()[2];
  REQUIRE_FALSE(o.rect(9, 9, 9, 9, gray(100)));  // the fourth: full
  REQUIRE_FALSE(o.text(9, 9, "full", gray(100)));
  REQUIRE(o.size() == 3);
  CHECK(o.items()[2].x == third.x);
  CHECK(o.items()[2].text == nullptr);
  CHECK(o.items()[2].width == 7);
  o.clear();
  REQUIRE(o.size() == 0);
  REQUIRE(o.rect(9, 9, 9, 9, gray(100)));

  SECTION("an Overlay without memory queues and draws nothing") {
    Overlay none;
    Overlay null_memory(nullptr, 5);
    for (Overlay* empty : {&none, &null_memory}) {
      REQUIRE(empty->capacity() == 0);
      REQUIRE_FALSE(empty->rect(0, 0, 4, 4, gray(100)));
      REQUIRE_FALSE(empty->text(0, 0, "x", gray(100)));
      REQUIRE(empty->size() == 0);
      Frame frame(8, 8, PixelFormat::rgb888);
      const std::vector<uint8_t> before = pixels_of(frame.target);
      empty->draw(frame.target, 0);
      REQUIRE(pixels_of(frame.target) == before);
      REQUIRE(frame.guards_intact());
    }
  }
}

TEST_CASE("overlay: colours round to the nearest level as the renderer's background does, clamped") {
  for (int f = 0; f < pixel_format_count; ++f) {
    const auto format = PixelFormat(f);
    const ChannelMax m = channel_max(format);
    const auto drawn = [&](Rgb c) {
      OverlayItem memory[1];
      Overlay o(memory, 1);
      REQUIRE(o.rect(0, 0, 1, 1, c));
      Frame frame(1, 1, format);
      o.draw(frame.target, 0);
      return load_pixel(frame.target, 0, 0);
    };
    const Levels ends = drawn({q30::one(), q30{}, q30::ratio(1, 2)});
    REQUIRE(ends.r == uint32_t(m.r));
    REQUIRE(ends.g == 0);
    REQUIRE(ends.b == uint32_t(m.b + 1) / 2);  // 15.5, 127.5: the tie rounds up
    const Levels clamped = drawn({q30::from_raw(int32_max), q30::from_raw(int32_min), q30::ratio(-1, 1000)});
    REQUIRE(clamped.r == uint32_t(m.r));
    REQUIRE(clamped.g == 0);
    REQUIRE(clamped.b == 0);

    // The renderer's background, a 1x1 frame without draws, against the overlay, at every tie and either side.
    uint8_t color[4];
    uint16_t depth[1];
    alignas(8) static uint8_t scratch[scratch_bytes(0, 0, 0, 1)];
    RendererConfig config;
    config.width = config.height = config.band_height = 1;
    config.format = format;
    config.color = color;
    config.color_stride = bytes_per_pixel(format);
    config.depth = depth;
    config.scratch = scratch;
    config.scratch_bytes = sizeof scratch;
    Renderer r;
    REQUIRE(r.init(config) == Status::ok);
    FrameSetup setup;
    const q16 one = q16::one();
    setup.camera = {{}, {q16{}, q16{}, -one}, {q16{}, one, q16{}}, Angle{0x2AAAAAAB}, one, q16::from_int(10)};
    for (int32_t level = 0; level < m.g; ++level) {
      const int32_t tie = int32_t(((2 * int64_t{level} + 1) << 30) / (2 * m.g));  // level + 1/2, floored
      for (const int32_t raw : {tie - 1, tie, tie + 1}) {
        setup.background = {q30::from_raw(raw), q30::from_raw(raw), q30::from_raw(raw)};
        REQUIRE(r.begin_frame(setup) == Status::ok);
        Levels rendered{};
        REQUIRE(r.end_frame([](void* user, const Band& b) { *static_cast<Levels*>(user) = load_pixel(*b.color, 0, 0); },
                            &rendered) == Status::ok);
        const Levels overlay = drawn(setup.background);
        INFO("format " << f << ", raw " << raw);
        REQUIRE(overlay.r == rendered.r);
        REQUIRE(overlay.g == rendered.g);
        REQUIRE(overlay.b == rendered.b);
        REQUIRE(overlay.g == expected_level(raw, m.g));
      }
    }
  }
}
