// SPDX-License-Identifier: MIT
// PNG reading and writing: exact round trips, every PNG colour type, and clean ToolErrors for bad files.
#include <catch2/catch.hpp>
#include <png.h>
#include <sys/stat.h>
#include <zlib.h>

#include <csetjmp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include "image.h"
#include "temp_dir.h"
#include "tool_error.h"

using namespace fixel::host;
namespace fs = std::filesystem;
using fixel::test::TempDir;

namespace {

std::vector<uint8_t> load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void save(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

uint32_t chunk_length(const std::vector<uint8_t>& png, size_t type_at) {
  return uint32_t(png[type_at - 4]) << 24 | uint32_t(png[type_at - 3]) << 16 | uint32_t(png[type_at - 2]) << 8 |
         png[type_at - 1];
}

// Offset of the type field of the first chunk called `type` in a PNG file.
size_t find_chunk(const std::vector<uint8_t>& png, const char* type) {
  for (size_t at = 12; at + 4 <= png.size(); at += 4 + chunk_length(png, at) + 4 + 4)
    if (std::equal(type, type + 4, png.begin() + static_cast<long>(at))) return at;
  FAIL("no " << type << " chunk");
  return 0;
}

void put_u32(std::vector<uint8_t>& bytes, size_t at, uint32_t value) {
  for (int i = 0; i < 4; ++i) bytes[at + size_t(i)] = uint8_t(value >> (24 - 8 * i));
}

// Recomputes the CRC of the chunk whose type starts at type_at, after the test has edited it.
void fix_crc(std::vector<uint8_t>& png, size_t type_at) {
  const uint32_t length = chunk_length(png, type_at);
  put_u32(png, type_at + 4 + length, uint32_t(crc32(0, png.data() + type_at, length + 4)));
}

// Writes a PNG of any colour type and bit depth with libpng directly (rows already packed as the file stores
// them), so the reader is tested on files it did not write. Plain arguments only: libpng errors longjmp here.
bool write_raw_png(const char* path, png_uint_32 width, png_uint_32 height, int bit_depth, int color_type,
                   int interlace, png_bytepp rows, png_const_colorp palette, int palette_size,
                   png_const_bytep trans, int trans_count) {
  FILE* file = std::fopen(path, "wb");
  if (!file) return false;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(file);
    return false;
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, width, height, bit_depth, color_type, interlace, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (palette) png_set_PLTE(png, info, palette, palette_size);
  if (trans) png_set_tRNS(png, info, trans, trans_count, nullptr);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return std::fclose(file) == 0;
}

void write_raw(const std::string& path, int width, int height, int bit_depth, int color_type,
               std::vector<uint8_t> packed, int interlace = PNG_INTERLACE_NONE,
               const std::vector<png_color>& palette = {}, const std::vector<png_byte>& trans = {}) {
  const size_t row_bytes = packed.size() / size_t(height);
  std::vector<png_bytep> rows;
  rows.reserve(size_t(height));
  for (int y = 0; y < height; ++y) rows.push_back(packed.data() + size_t(y) * row_bytes);
  REQUIRE(write_raw_png(path.c_str(), png_uint_32(width), png_uint_32(height), bit_depth, color_type, interlace,
                        rows.data(), palette.empty() ? nullptr : palette.data(), int(palette.size()),
                        trans.empty() ? nullptr : trans.data(), int(trans.size())));
}

std::vector<uint8_t> grey_rgb(std::initializer_list<int> levels) {
  std::vector<uint8_t> rgb;
  for (int level : levels) rgb.insert(rgb.end(), 3, uint8_t(level));
  return rgb;
}

int reduce_16(int v) { return (v * 255 + 32767) / 65535; }

Image test_image(int width, int height) {
  Image image{width, height, std::vector<uint8_t>(size_t(width * height * 3))};
  uint32_t state = 12345;
  for (uint8_t& v : image.rgb) v = uint8_t((state = state * 1103515245u + 12345u) >> 24);
  return image;
}

// The message of the ToolError that f throws.
template <class F>
std::string tool_error(F&& f) {
  try {
    f();
  } catch (const ToolError& e) {
    return e.what();
  }
  FAIL("no ToolError");
  return "";
}

}  // namespace

TEST_CASE("RGB PNGs round-trip exactly, odd widths included") {
  TempDir dir;
  for (auto [width, height] : {std::pair{1, 1}, {7, 5}, {33, 2}}) {
    const Image image = test_image(width, height);
    write_png(dir.file("c.png"), image);
    const Image back = read_png(dir.file("c.png"));
    CHECK(back.width == width);
    CHECK(back.height == height);
    CHECK(back.rgb == image.rgb);
  }
  CHECK(dir.names() == std::set<std::string>{"c.png"});  // overwritten in place, no temporary files left
}

TEST_CASE("16-bit depth PNGs round-trip exactly") {
  TempDir dir;
  DepthImage depth{5, 3, {0, 1, 255, 256, 257, 0x1234, 0x8000, 0xABCD, 65534, 65535, 300, 4095, 4096, 7, 0xFF00}};
  write_depth_png(dir.file("d.png"), depth);
  const DepthImage back = read_depth_png(dir.file("d.png"));
  CHECK(back.width == 5);
  CHECK(back.height == 3);
  CHECK(back.depth == depth.depth);
}

TEST_CASE("16-bit samples are rounded to 8 bits as (v * 255 + 32767) / 65535") {
  TempDir dir;
  DepthImage all{256, 256, std::vector<uint16_t>(65536)};
  for (size_t v = 0; v < all.depth.size(); ++v) all.depth[v] = uint16_t(v);
  write_depth_png(dir.file("all.png"), all);
  const Image image = read_png(dir.file("all.png"));
  REQUIRE(image.rgb.size() == 3 * 65536);
  int wrong = 0;
  for (int v = 0; v < 65536; ++v)
    for (int c = 0; c < 3; ++c) wrong += image.rgb[3 * size_t(v) + size_t(c)] != reduce_16(v);
  CHECK(wrong == 0);
}

TEST_CASE("every PNG colour type reads as RGB8") {
  TempDir dir;
  const std::string path = dir.file("t.png");
  SECTION("8-bit grey") {
    write_raw(path, 3, 1, 8, PNG_COLOR_TYPE_GRAY, {0, 128, 255});
    CHECK(read_png(path).rgb == grey_rgb({0, 128, 255}));
  }
  SECTION("2-bit grey, odd width") {
    write_raw(path, 3, 1, 2, PNG_COLOR_TYPE_GRAY, {0b00'01'11'00});
    CHECK(read_png(path).rgb == grey_rgb({0, 85, 255}));
  }
  SECTION("1-bit grey") {
    write_raw(path, 9, 1, 1, PNG_COLOR_TYPE_GRAY, {0b1010'0000, 0b1000'0000});
    CHECK(read_png(path).rgb == grey_rgb({255, 0, 255, 0, 0, 0, 0, 0, 255}));
  }
  SECTION("grey + alpha, 8 and 16 bit: alpha dropped") {
    write_raw(path, 2, 1, 8, PNG_COLOR_TYPE_GRAY_ALPHA, {10, 0, 200, 99});
    CHECK(read_png(path).rgb == grey_rgb({10, 200}));
    write_raw(path, 2, 1, 16, PNG_COLOR_TYPE_GRAY_ALPHA, {0x12, 0x34, 0, 0, 0xFF, 0x7F, 0xFF, 0xFF});
    CHECK(read_png(path).rgb == grey_rgb({reduce_16(0x1234), reduce_16(0xFF7F)}));
  }
  SECTION("RGBA, 8 and 16 bit") {
    write_raw(path, 1, 1, 8, PNG_COLOR_TYPE_RGBA, {1, 2, 3, 4});
    CHECK(read_png(path).rgb == std::vector<uint8_t>{1, 2, 3});
    write_raw(path, 1, 1, 16, PNG_COLOR_TYPE_RGBA, {0x00, 0x80, 0x01, 0x00, 0xFF, 0xFF, 0, 0});
    CHECK(read_png(path).rgb == std::vector<uint8_t>{uint8_t(reduce_16(0x80)), uint8_t(reduce_16(0x100)), 255});
  }
  SECTION("16-bit RGB") {
    write_raw(path, 1, 1, 16, PNG_COLOR_TYPE_RGB, {0x7F, 0xFF, 0x80, 0x00, 0x00, 0x81});
    CHECK(read_png(path).rgb ==
          std::vector<uint8_t>{uint8_t(reduce_16(0x7FFF)), uint8_t(reduce_16(0x8000)), uint8_t(reduce_16(0x81))});
  }
  SECTION("4-bit palette with transparency") {
    write_raw(path, 3, 1, 4, PNG_COLOR_TYPE_PALETTE, {0x01, 0x20}, PNG_INTERLACE_NONE,
              {{10, 20, 30}, {40, 50, 60}, {70, 80, 90}}, {0, 128});
    CHECK(read_png(path).rgb == std::vector<uint8_t>{10, 20, 30, 40, 50, 60, 70, 80, 90});
  }
  SECTION("interlaced RGB") {
    const Image image = test_image(11, 9);
    write_raw(path, 11, 9, 8, PNG_COLOR_TYPE_RGB, image.rgb, PNG_INTERLACE_ADAM7);
    CHECK(read_png(path).rgb == image.rgb);
  }
}

TEST_CASE("bad files give one-line ToolErrors naming the file") {
  TempDir dir;
  write_png(dir.file("good.png"), test_image(40, 30));
  const std::vector<uint8_t> good = load(dir.file("good.png"));
  const size_t ihdr = find_chunk(good, "IHDR"), idat = find_chunk(good, "IDAT");
  const std::string path = dir.file("bad.png");

  auto expect_read_error = [&](const std::string& file, const std::string& problem) {
    const std::set<std::string> before = dir.names();
    const std::string message = tool_error([&] { read_png(file); });
    INFO(message);
    CHECK(message.rfind(file + ": ", 0) == 0);
    CHECK(message.find(problem) != std::string::npos);
    CHECK(message.find('\n') == std::string::npos);
    CHECK(dir.names() == before);
  };

  SECTION("missing") { expect_read_error(dir.file("none.png"), "No such file"); }
  SECTION("a directory") { expect_read_error(dir.path, "directory"); }
  SECTION("empty") {
    save(path, {});
    expect_read_error(path, "empty");
  }
  SECTION("not a PNG") {
    save(path, {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd', '\n'});
    expect_read_error(path, "not a PNG");
  }
  SECTION("shorter than a signature") {
    save(path, {good.begin(), good.begin() + 5});
    expect_read_error(path, "not a PNG");
  }
  SECTION("truncated in the header") {
    save(path, {good.begin(), good.begin() + 20});
    expect_read_error(path, "truncated");
  }
  SECTION("truncated in the image data") {
    save(path, {good.begin(), good.begin() + static_cast<long>(idat + 40)});
    expect_read_error(path, "truncated");
  }
  SECTION("corrupt CRC") {
    std::vector<uint8_t> bytes = good;
    bytes[idat + 4 + chunk_length(bytes, idat)] ^= 0x55;  // the CRC field itself
    save(path, bytes);
    expect_read_error(path, "CRC");
  }
  SECTION("corrupt zlib data with a valid CRC") {
    std::vector<uint8_t> bytes = good;
    std::fill_n(bytes.begin() + static_cast<long>(idat + 4 + 2), chunk_length(bytes, idat) - 2, uint8_t(0xFF));
    fix_crc(bytes, idat);
    save(path, bytes);
    expect_read_error(path, "invalid");
  }
  SECTION("absurd dimensions") {
    for (auto [width, height] : {std::pair{20000u, 10u}, {10u, 16385u}, {10000u, 10000u}}) {
      std::vector<uint8_t> bytes = good;
      put_u32(bytes, ihdr + 4, width);
      put_u32(bytes, ihdr + 8, height);
      fix_crc(bytes, ihdr);
      save(path, bytes);
      expect_read_error(path, "too large");
    }
  }
  SECTION("a large header in a small file") {
    std::vector<uint8_t> bytes = good;
    put_u32(bytes, ihdr + 4, 16000);
    put_u32(bytes, ihdr + 8, 4000);
    fix_crc(bytes, ihdr);
    save(path, bytes);
    expect_read_error(path, "truncated");
  }
  SECTION("a colour PNG is not a depth PNG") {
    const std::string message = tool_error([&] { read_depth_png(dir.file("good.png")); });
    CHECK(message == dir.file("good.png") + ": not a 16-bit grey depth PNG");
  }
}

TEST_CASE("failed writes throw and leave no file behind") {
  TempDir dir;
  const Image image = test_image(4, 4);
  SECTION("missing folder") {
    const std::string path = dir.file("no/such/out.png");
    CHECK(tool_error([&] { write_png(path, image); }).rfind(path + ": ", 0) == 0);
    CHECK(dir.names().empty());
  }
  SECTION("target is a directory: the rename fails after encoding") {
    fs::create_directory(dir.file("taken.png"));
    const std::string path = dir.file("taken.png");
    CHECK(tool_error([&] { write_png(path, image); }).rfind(path + ": ", 0) == 0);
    CHECK(dir.names() == std::set<std::string>{"taken.png"});
  }
  SECTION("inconsistent images") {
    const std::string path = dir.file("out.png");
    CHECK(tool_error([&] { write_png(path, Image{}); }).rfind(path + ": ", 0) == 0);
    CHECK(tool_error([&] { write_png(path, Image{4, 5, image.rgb}); }).rfind(path + ": ", 0) == 0);
    CHECK(tool_error([&] { write_depth_png(path, DepthImage{2, 2, {1, 2, 3}}); }).rfind(path + ": ", 0) == 0);
    CHECK(dir.names().empty());
  }
}

TEST_CASE("a PNG file gets the permissions of any new file, and a refused write leaves the old one intact") {
  TempDir dir;
  const std::string path = dir.file("kept.png");
  write_png(path, test_image(6, 4));
  const std::vector<uint8_t> before = load(path);
  struct stat status {};
  REQUIRE(stat(path.c_str(), &status) == 0);
  const mode_t mask = umask(0);
  umask(mask);
  CHECK((status.st_mode & 0777) == (0666 & ~mask));
  CHECK_THROWS_AS(write_depth_png(path, DepthImage{3, 3, {1, 2}}), ToolError);
  CHECK(load(path) == before);
  CHECK(dir.names() == std::set<std::string>{"kept.png"});
}
