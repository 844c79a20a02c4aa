// SPDX-License-Identifier: MIT
// Targets: every pixel format's exact memory layout, load/store round trips, fills and ordered dithering.
#include <catch2/catch.hpp>

#include <array>
#include <vector>

#include "fixel/raster.h"
#include "fixel/target.h"

using namespace fixel;

namespace {
template <PixelFormat F>
std::vector<uint8_t> stored(uint32_t r, uint32_t g, uint32_t b) {
  std::vector<uint8_t> row(size_t(bytes_per_pixel(F)) * 2, 0x11);
  store_pixel<F>(row.data(), 1, r, g, b);  // the second pixel: the first must stay untouched
  for (int i = 0; i < bytes_per_pixel(F); ++i) REQUIRE(row[size_t(i)] == 0x11);
  return {row.begin() + bytes_per_pixel(F), row.end()};
}
}  // namespace

TEST_CASE("each format lays its bytes out as its name says (little-endian host)") {
  // r = 0b10101 (21), g = 0b110011 (51), b = 0b01110 (14): rgb565 word = 10101 110011 01110 = 0xAE6E.
  REQUIRE(stored<PixelFormat::rgb565>(21, 51, 14) == std::vector<uint8_t>{0x6E, 0xAE});
  REQUIRE(stored<PixelFormat::rgb565_be>(21, 51, 14) == std::vector<uint8_t>{0xAE, 0x6E});
  // bgr565: blue in the top bits: 01110 110011 10101 = 0x7675.
  REQUIRE(stored<PixelFormat::bgr565>(21, 51, 14) == std::vector<uint8_t>{0x75, 0x76});
  REQUIRE(stored<PixelFormat::rgb888>(1, 2, 3) == std::vector<uint8_t>{1, 2, 3});
  REQUIRE(stored<PixelFormat::bgr888>(1, 2, 3) == std::vector<uint8_t>{3, 2, 1});
  REQUIRE(stored<PixelFormat::xrgb8888>(1, 2, 3) == std::vector<uint8_t>{3, 2, 1, 0xFF});
  REQUIRE(stored<PixelFormat::xbgr8888>(1, 2, 3) == std::vector<uint8_t>{1, 2, 3, 0xFF});
}

TEST_CASE("fill and load round-trip every level of every format, with a stride wider than the row") {
  for (int f = 0; f < pixel_format_count; ++f) {
    const auto format = PixelFormat(f);
    const ChannelMax m = channel_max(format);
    const int bpp = bytes_per_pixel(format);
    std::vector<uint8_t> memory(size_t(7 * bpp + 5) * 3, 0x5A);
    const Target t{memory.data(), 7, 3, 7 * bpp + 5, format};
    for (uint32_t level = 0; level <= 255; ++level) {
      const Levels in{level % uint32_t(m.r + 1), (level * 7) % uint32_t(m.g + 1), (level * 13) % uint32_t(m.b + 1)};
      fill_target(t, in);
      for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 7; ++x) {
          const Levels out = load_pixel(t, x, y);
          REQUIRE(out.r == in.r);
          REQUIRE(out.g == in.g);
          REQUIRE(out.b == in.b);
        }
      for (int y = 0; y < 3; ++y)  // the padding at the end of each row is not written
        for (int i = 7 * bpp; i < 7 * bpp + 5; ++i) REQUIRE(memory[size_t(y * (7 * bpp + 5) + i)] == 0x5A);
    }
  }
}

TEST_CASE("ordered dithering: 4x4 thresholds (k + 0.5)/16 keep the mean of a level's fraction") {
  int sum = 0;
  std::array<int, 16> seen{};
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      const int32_t d = dither_offset(x, y) + (1 << (color_fraction_bits - 1));  // threshold in Q.20 levels
      REQUIRE((d - (1 << (color_fraction_bits - 5))) % (1 << (color_fraction_bits - 4)) == 0);
      const int k = (d - (1 << (color_fraction_bits - 5))) >> (color_fraction_bits - 4);
      REQUIRE(k >= 0);
      REQUIRE(k < 16);
      ++seen[size_t(k)];
      sum += k;
    }
  for (int n : seen) REQUIRE(n == 1);  // each threshold once per 4x4 block
  REQUIRE(sum == 120);
  REQUIRE(dither_offset(4, 4) == dither_offset(0, 0));
}
