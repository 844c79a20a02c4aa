// SPDX-License-Identifier: MIT
// Texture baking: the layout of fixel/texture.h (sizes, offsets, levels), the box filter and the 565 rounding
// against their rules, decoding back, refusals, every validator error reached by damaging a baked blob, loading
// .fxt and .png files, and headers holding a texture.
#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "bake.h"
#include "baked_texture_file.h"
#include "fixel/texture.h"
#include "header_check.h"
#include "image.h"
#include "mesh_gen.h"
#include "temp_dir.h"
#include "texture_bake.h"
#include "tool_error.h"

using namespace fixel;
using namespace fixel::host;
using fixel::test::TempDir;

namespace {

Image random_image(int width, int height, uint32_t seed) {
  std::mt19937 random(seed);
  Image image{width, height, std::vector<uint8_t>(size_t(width) * size_t(height) * 3)};
  for (uint8_t& v : image.rgb) v = uint8_t(random() & 0xff);
  return image;
}

const uint8_t* texel(const Image& image, int x, int y) {
  return &image.rgb[(size_t(y) * size_t(image.width) + size_t(x)) * 3];
}

// A copy in 4-byte aligned storage, as validate_texture requires.
struct Aligned {
  explicit Aligned(const std::vector<uint8_t>& blob) : size(blob.size()), words((blob.size() + 3) / 4) {
    std::memcpy(words.data(), blob.data(), blob.size());
  }
  uint8_t* data() { return reinterpret_cast<uint8_t*>(words.data()); }
  TextureHeader& header() { return *reinterpret_cast<TextureHeader*>(words.data()); }
  TextureError validate(size_t length) {
    TextureView view;
    return validate_texture(data(), length, &view);
  }
  size_t size;
  std::vector<uint32_t> words;
};

std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const ToolError& e) {
    return e.what();
  }
  return "(not refused)";
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("a 4×2 image bakes to the layout's level sizes and offsets, and validates", "[texture]") {
  const Image image = random_image(4, 2, 1);
  struct Case {
    TexelFormat format;
    bool mipmaps;
    std::vector<uint32_t> offsets;  // header 64 bytes; each level w·h·texel bytes, rounded up to 4
    uint32_t total;
  };
  for (const Case& c : {Case{TexelFormat::rgb565, true, {64, 64 + 16, 64 + 16 + 4}, 64 + 16 + 4 + 4},
                        Case{TexelFormat::rgb888, true, {64, 64 + 24, 64 + 24 + 8}, 64 + 24 + 8 + 4},
                        Case{TexelFormat::rgb565, false, {64}, 64 + 16}}) {
    INFO(texel_format_name(c.format) << (c.mipmaps ? " with mipmaps" : " without"));
    const std::vector<uint8_t> blob = bake_texture(image, c.format, c.mipmaps, "t");
    CHECK(blob.size() == c.total);
    CHECK(baked_texture_size(2, 1, int(c.offsets.size()), c.format) == c.total);
    Aligned a(blob);
    TextureView view;
    REQUIRE(validate_texture(a.data(), a.size, &view) == TextureError::ok);
    CHECK(view.format() == c.format);
    REQUIRE(view.level_count() == int(c.offsets.size()));
    for (int l = 0; l < texture_max_levels; ++l)
      CHECK(a.header().level_offset[l] == (l < view.level_count() ? c.offsets[size_t(l)] : 0));
    const int sizes[3][2] = {{4, 2}, {2, 1}, {1, 1}};
    for (int l = 0; l < view.level_count(); ++l) {
      const Image level = texture_level_image(view, l);
      CHECK(level.width == sizes[l][0]);
      CHECK(level.height == sizes[l][1]);
    }
  }
}

TEST_CASE("mipmap levels are 2×2 box averages rounded to nearest, and a 1-texel-wide side averages 2", "[texture]") {
  // Sums that round up (…+2)/4 and ones that round down, per channel.
  Image image{4, 2, std::vector<uint8_t>(4 * 2 * 3)};
  const uint8_t values[2][4][3] = {{{0, 10, 255}, {1, 11, 255}, {200, 7, 3}, {201, 8, 3}},
                                   {{1, 10, 254}, {0, 12, 254}, {100, 7, 3}, {102, 9, 4}}};
  std::memcpy(image.rgb.data(), values, sizeof values);
  const std::vector<uint8_t> blob = bake_texture(image, TexelFormat::rgb888, true, "t");
  Aligned a(blob);
  TextureView view;
  REQUIRE(validate_texture(a.data(), a.size, &view) == TextureError::ok);
  const Image level1 = texture_level_image(view, 1), level2 = texture_level_image(view, 2);
  for (int c = 0; c < 3; ++c) {
    INFO("channel " << c);
    for (int x = 0; x < 2; ++x) {
      const int sum = values[0][2 * x][c] + values[0][2 * x + 1][c] + values[1][2 * x][c] + values[1][2 * x + 1][c];
      CHECK(int(texel(level1, x, 0)[c]) == int(std::lround(sum / 4.0)));  // .5 rounds up
    }
    const int pair = texel(level1, 0, 0)[c] + texel(level1, 1, 0)[c];  // 2×1 → 1×1: the two side by side
    CHECK(int(texel(level2, 0, 0)[c]) == (pair + 1) / 2);
  }
  // The first texel by hand: (0 + 1 + 1 + 0) / 4 = 0.5 → 1; (10 + 11 + 10 + 12) / 4 = 10.75 → 11; 1018 / 4 → 255.
  CHECK(texel(level1, 0, 0)[0] == 1);
  CHECK(texel(level1, 0, 0)[1] == 11);
  CHECK(texel(level1, 0, 0)[2] == 255);

  // A column 1 × 4: each next level averages the two texels above each other.
  Image column{1, 4, {10, 0, 0, 13, 0, 0, 50, 0, 0, 51, 0, 0}};
  const std::vector<uint8_t> cblob = bake_texture(column, TexelFormat::rgb888, true, "column");
  Aligned ca(cblob);
  REQUIRE(validate_texture(ca.data(), ca.size, &view) == TextureError::ok);
  REQUIRE(view.level_count() == 3);
  const Image half = texture_level_image(view, 1);
  CHECK(half.width == 1);
  CHECK(half.height == 2);
  CHECK(half.rgb[0] == 12);  // 23 / 2 = 11.5 → 12
  CHECK(half.rgb[3] == 51);  // 101 / 2 = 50.5 → 51
  CHECK(texture_level_image(view, 2).rgb[0] == 32);  // (12 + 51) / 2 = 31.5 → 32
}

TEST_CASE("rgb565 rounds each channel to the nearest 5- or 6-bit level, red in bits 15..11", "[texture]") {
  // Every 8-bit value in each channel, the other two channels at other values.
  Image ramp{256, 1, std::vector<uint8_t>(256 * 3)};
  for (size_t i = 0; i < 256; ++i) {
    ramp.rgb[3 * i] = uint8_t(i);
    ramp.rgb[3 * i + 1] = uint8_t(255 - i);
    ramp.rgb[3 * i + 2] = uint8_t((i * 7) & 0xff);
  }
  const std::vector<uint8_t> blob = bake_texture(ramp, TexelFormat::rgb565, false, "ramp");
  REQUIRE(blob.size() == 64 + 512);
  for (int i = 0; i < 256; ++i) {
    INFO("texel " << i);
    const unsigned word = blob[64 + 2 * size_t(i)] | unsigned(blob[64 + 2 * size_t(i) + 1]) << 8;
    // The nearest level: no 8-bit value lies half-way between two (v·62 is even, 255·odd is odd).
    CHECK(long(word >> 11) == std::lround(i * 31 / 255.0));
    CHECK(long((word >> 5) & 63) == std::lround((255 - i) * 63 / 255.0));
    CHECK(long(word & 31) == std::lround(((i * 7) & 0xff) * 31 / 255.0));
  }
  // Known values: white, black, and 4 → 0 but 5 → 1 (4·31/255 = 0.49, 5·31/255 = 0.61).
  const Image known{4, 1, {255, 255, 255, 0, 0, 0, 4, 2, 5, 5, 3, 4}};
  const std::vector<uint8_t> k = bake_texture(known, TexelFormat::rgb565, false, "known");
  const std::vector<uint8_t> words(k.begin() + 64, k.end());
  CHECK(words == std::vector<uint8_t>{0xff, 0xff, 0x00, 0x00, 0x01, 0x00, 0x20, 0x08});
}

TEST_CASE("decoding: rgb888 gives level 0 back exactly, rgb565 widens by bit replication", "[texture]") {
  const Image image = random_image(16, 8, 7);
  const std::vector<uint8_t> blob = bake_texture(image, TexelFormat::rgb888, true, "t");
  Aligned a(blob);
  TextureView view;
  REQUIRE(validate_texture(a.data(), a.size, &view) == TextureError::ok);
  const Image back = texture_level_image(view, 0);
  CHECK(back.width == 16);
  CHECK(back.height == 8);
  CHECK(back.rgb == image.rgb);
  CHECK_THROWS_AS(texture_level_image(view, view.level_count()), ToolError);

  // Hand-made 565 words: r5 = 31, 16, 1; g6 = 63, 32, 1; b5 = 0, 1, 16. texture.h: r8 = r5·8 + r5/4, g8 = g6·4 + g6/16.
  const uint16_t words[4] = {uint16_t(31 << 11 | 63 << 5 | 0), uint16_t(16 << 11 | 32 << 5 | 1),
                             uint16_t(1 << 11 | 1 << 5 | 16), 0};
  std::vector<uint8_t> hand = bake_texture(random_image(4, 1, 3), TexelFormat::rgb565, false, "hand");
  std::memcpy(hand.data() + 64, words, sizeof words);
  Aligned h(hand);
  REQUIRE(validate_texture(h.data(), h.size, &view) == TextureError::ok);
  CHECK(texture_level_image(view, 0).rgb ==
        std::vector<uint8_t>{255, 255, 0, 132, 130, 8, 8, 4, 132, 0, 0, 0});
}

TEST_CASE("rgb565 round trips within half a level's step", "[texture]") {
  const Image image = random_image(32, 32, 11);
  const std::vector<uint8_t> blob = bake_texture(image, TexelFormat::rgb565, true, "t");
  Aligned a(blob);
  TextureView view;
  REQUIRE(validate_texture(a.data(), a.size, &view) == TextureError::ok);
  const Image back = texture_level_image(view, 0);
  for (size_t i = 0; i < image.rgb.size(); ++i) {
    const int error = std::abs(int(back.rgb[i]) - int(image.rgb[i]));
    CHECK(error <= (i % 3 == 1 ? 2 : 4));  // 255/63/2 and 255/31/2, plus replication's < 1/2
  }
}

TEST_CASE("sides that are not powers of two, beyond 2048 or empty are refused with the size to resize to", "[texture]") {
  CHECK(refusal([] { bake_texture(random_image(300, 200, 1), TexelFormat::rgb565, true, "wood.png"); }) ==
        "wood.png: 300×200 is not a power of two on each side; resize it (e.g. to 256×256)");
  CHECK(refusal([] { bake_texture(random_image(4096, 16, 1), TexelFormat::rgb565, true, "big.png"); }) ==
        "big.png: 4096×16 is beyond 2048 texels a side; resize it (e.g. to 2048×16)");
  CHECK(refusal([] { bake_texture(random_image(64, 3000, 1), TexelFormat::rgb888, false, "tall.png"); }) ==
        "tall.png: 64×3000 is not a power of two on each side; resize it (e.g. to 64×2048)");
  CHECK(refusal([] { bake_texture(Image{}, TexelFormat::rgb565, true, "none"); }).rfind("none: ", 0) == 0);
  // The largest side is accepted: 2048 × 1 has 12 levels.
  const std::vector<uint8_t> wide = bake_texture(random_image(2048, 1, 2), TexelFormat::rgb565, true, "wide");
  Aligned a(wide);
  TextureView view;
  REQUIRE(validate_texture(a.data(), a.size, &view) == TextureError::ok);
  CHECK(view.level_count() == texture_max_levels);
}

TEST_CASE("validate_texture refuses a damaged blob with the matching error", "[texture]") {
  const std::vector<uint8_t> blob = bake_texture(random_image(8, 4, 5), TexelFormat::rgb565, true, "t");
  struct Damage {
    const char* what;
    std::function<void(Aligned&)> damage;
    TextureError expected;
    ptrdiff_t length_change = 0;
  };
  const std::vector<Damage> cases{
      {"magic", [](Aligned& a) { a.data()[0] = 'X'; }, TextureError::bad_magic},
      {"version", [](Aligned& a) { a.header().version = 2; }, TextureError::bad_version},
      {"format", [](Aligned& a) { a.header().format = 2; }, TextureError::bad_format},
      {"reserved field", [](Aligned& a) { a.header().zero = 1; }, TextureError::bad_format},
      {"level count past 1×1", [](Aligned& a) { a.header().level_count = 5; }, TextureError::bad_size},
      {"no levels", [](Aligned& a) { a.header().level_count = 0; }, TextureError::bad_size},
      {"width beyond 2048", [](Aligned& a) { a.header().width_bits = 12; }, TextureError::bad_size},
      {"moved offset", [](Aligned& a) { a.header().level_offset[1] += 4; }, TextureError::bad_layout},
      {"offset past the levels", [](Aligned& a) { a.header().level_offset[4] = 64; }, TextureError::bad_layout},
      {"total bytes", [](Aligned& a) { a.header().total_bytes += 4; }, TextureError::bad_layout},
      {"truncated", [](Aligned&) {}, TextureError::size_mismatch, -1},
      {"shorter than a header", [](Aligned&) {}, TextureError::too_small, 63 - ptrdiff_t(blob.size())},
  };
  for (const Damage& c : cases) {
    INFO(c.what);
    Aligned a(blob);
    REQUIRE(a.validate(a.size) == TextureError::ok);
    c.damage(a);
    CHECK(a.validate(size_t(ptrdiff_t(a.size) + c.length_change)) == c.expected);
  }
  // Misaligned: the same valid bytes one byte further on.
  std::vector<uint32_t> words(blob.size() / 4 + 1);
  uint8_t* shifted = reinterpret_cast<uint8_t*>(words.data()) + 1;
  std::memcpy(shifted, blob.data(), blob.size());
  TextureView view;
  CHECK(validate_texture(shifted, blob.size(), &view) == TextureError::misaligned);
  // The file reader words it as texture_error_text does, naming the file.
  CHECK_THROWS_WITH(platform::BakedTextureFile(blob.data(), blob.size() - 1, "t.fxt"),
                    std::string("t.fxt: ") + texture_error_text(TextureError::size_mismatch));
}

TEST_CASE("load_texture: .fxt read and validated, .png baked as rgb565 with mipmaps, anything else refused",
          "[texture]") {
  TempDir dir;
  const Image image = random_image(8, 8, 9);
  const std::string png = dir.file("wood.png");
  write_png(png, image);
  CHECK(load_texture(png) == bake_texture(image, TexelFormat::rgb565, true, png));

  const std::vector<uint8_t> blob = bake_texture(image, TexelFormat::rgb888, false, "t");
  const std::string fxt = dir.write("wood.fxt", std::string(blob.begin(), blob.end()));
  CHECK(load_texture(fxt) == blob);
  const std::string upper = dir.write("WOOD.FXT", std::string(blob.begin(), blob.end()));
  CHECK(load_texture(upper) == blob);

  SECTION("through a FIFO, read to its end") {
    const std::string fifo = dir.file("pipe.fxt");
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    std::thread writer([&] { std::ofstream(fifo, std::ios::binary) << std::string(blob.begin(), blob.end()); });
    const std::vector<uint8_t> loaded = load_texture(fifo);
    writer.join();
    CHECK(loaded == blob);
  }
  SECTION("refusals name the file and the problem") {
    const std::string truncated = dir.write("short.fxt", std::string(blob.begin(), blob.end() - 1));
    CHECK(refusal([&] { load_texture(truncated); }) ==
          truncated + ": " + texture_error_text(TextureError::size_mismatch));
    const std::string mesh = dir.write("mesh.fxt", read_file(FIXEL_SOURCE_DIR "/meshes/icosphere-1.fxm"));
    CHECK(refusal([&] { load_texture(mesh); }) == mesh + ": " + texture_error_text(TextureError::bad_magic));
    const std::string empty = dir.write("empty.fxt", "");
    CHECK(refusal([&] { load_texture(empty); }) == empty + ": empty file");
    std::filesystem::create_directory(dir.file("folder.fxt"));
    CHECK(refusal([&] { load_texture(dir.file("folder.fxt")); }) ==
          dir.file("folder.fxt") + ": is a directory, not a texture file");
    std::filesystem::create_symlink("/dev/zero", dir.file("zero.fxt"));
    CHECK(refusal([&] { load_texture(dir.file("zero.fxt")); }) ==
          dir.file("zero.fxt") + ": not a regular file or a FIFO");
    CHECK(refusal([&] { load_texture(dir.file("wood.jpg")); }) ==
          dir.file("wood.jpg") + ": unknown texture format '.jpg' (expected .png or .fxt)");
    CHECK(refusal([&] { load_texture(dir.file("missing.fxt")); }).rfind(dir.file("missing.fxt") + ": ", 0) == 0);
  }
}

TEST_CASE("a header holds a mesh and its texture, each checked, and compiles", "[texture]") {
  TempDir dir;
  const std::vector<uint8_t> mesh = bake_mesh(make_icosphere(1, 1.0));
  const std::vector<uint8_t> texture = bake_texture(random_image(4, 2, 4), TexelFormat::rgb565, true, "t");
  const std::string header = dir.file("model.h");
  const std::string text = baked_header(header, {{mesh, "model"}, {texture, "model_texture"}});
  CHECK(text.find("alignas(4) inline constexpr unsigned char model[] = {") != std::string::npos);
  CHECK(text.find("alignas(4) inline constexpr unsigned char model_texture[] = {") != std::string::npos);
  CHECK(text.find("inline constexpr unsigned model_texture_size = " + std::to_string(texture.size()) + ";") !=
        std::string::npos);
  CHECK(text.find("model_texture: a baked Fixel texture (firmware_core/include/fixel/texture.h), 4×2 rgb565, 3 "
                  "levels, 88 bytes.") != std::string::npos);
  std::ofstream(header) << text;
  CHECK(fixel::test::header_compiles(
      header, "static_assert(sizeof(model) == model_size && sizeof(model_texture) == model_texture_size);\n"
              "static_assert(model_texture[0] == 'F' && model_texture[3] == '1' && model_texture_size == " +
                  std::to_string(texture.size()) + ");\n"));
  CHECK_FALSE(fixel::test::header_compiles(header, "static_assert(model_texture_size == 1);\n"));  // can fail

  CHECK(refusal([&] { baked_header(header, {{mesh, "a"}, {texture, "a"}}); }) ==
        header + ": the name 'a' would be defined twice");
  CHECK(refusal([&] { baked_header(header, {{mesh, "a_size"}, {texture, "a"}}); }) ==
        header + ": the name 'a_size' would be defined twice");
  std::vector<uint8_t> broken = texture;
  broken[4] = 9;  // version
  CHECK(refusal([&] { baked_header(header, {{broken, "t"}}); }) ==
        header + ": " + texture_error_text(TextureError::bad_version));
  CHECK(header_symbol("out/wood-256.h", "") == "wood_256");
  CHECK(header_symbol("out/wood-256.h", "given") == "given");
}
