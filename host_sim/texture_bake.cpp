// SPDX-License-Identifier: MIT
// Texture baking: the mipmap chain in 8-bit RGB, then each level packed into the layout of fixel/texture.h.
#include "texture_bake.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cstring>
#include <filesystem>

#include "baked_texture_file.h"
#include "tool_error.h"

// The header and 565 words are assembled from host integers, so the host must share the format's byte order.
static_assert(std::endian::native == std::endian::little, "baked textures are little-endian");

namespace fixel::host {

namespace {

std::string size_text(int width, int height) { return std::to_string(width) + "×" + std::to_string(height); }

// The power of two nearest n (the larger on a tie), at most texture_max_side: the size to suggest.
int nearest_power_of_two(int n) {
  const int below = int(std::bit_floor(unsigned(std::max(n, 1)))), above = below * 2;
  return std::min(n - below < above - n ? below : above, int(texture_max_side));
}

void check_bakeable(const Image& image, const std::string& name) {
  const int w = image.width, h = image.height;
  if (w <= 0 || h <= 0 || image.rgb.size() != size_t(w) * size_t(h) * 3) fail(name, "an empty or malformed image");
  const std::string resize =
      "; resize it (e.g. to " + size_text(nearest_power_of_two(w), nearest_power_of_two(h)) + ")";
  if (!std::has_single_bit(unsigned(w)) || !std::has_single_bit(unsigned(h)))
    fail(name, size_text(w, h) + " is not a power of two on each side" + resize);
  if (unsigned(w) > texture_max_side || unsigned(h) > texture_max_side)
    fail(name, size_text(w, h) + " is beyond " + std::to_string(texture_max_side) + " texels a side" + resize);
}

size_t texel_at(const Image& image, int x, int y) { return (size_t(y) * size_t(image.width) + size_t(x)) * 3; }

// The next mipmap level: each texel the rounded mean of the 2×2 (or, along a side already 1 wide, 2) it covers.
Image half_size(const Image& from) {
  Image to;
  to.width = std::max(1, from.width / 2);
  to.height = std::max(1, from.height / 2);
  to.rgb.resize(size_t(to.width) * size_t(to.height) * 3);
  const int xs = from.width > 1 ? 2 : 1, ys = from.height > 1 ? 2 : 1, count = xs * ys;
  for (int y = 0; y < to.height; ++y)
    for (int x = 0; x < to.width; ++x)
      for (int c = 0; c < 3; ++c) {
        int sum = 0;
        for (int dy = 0; dy < ys; ++dy)
          for (int dx = 0; dx < xs; ++dx) sum += from.rgb[texel_at(from, x * xs + dx, y * ys + dy) + size_t(c)];
        to.rgb[texel_at(to, x, y) + size_t(c)] = uint8_t((sum + count / 2) / count);
      }
  return to;
}

uint16_t to_rgb565(const uint8_t* rgb) {
  const unsigned r5 = (rgb[0] * 31u + 127) / 255, g6 = (rgb[1] * 63u + 127) / 255, b5 = (rgb[2] * 31u + 127) / 255;
  return uint16_t(r5 << 11 | g6 << 5 | b5);
}

// One level's texels at `out`, row-major from the top row.
void pack_level(const Image& level, TexelFormat format, uint8_t* out) {
  if (format == TexelFormat::rgb888) {
    std::memcpy(out, level.rgb.data(), level.rgb.size());
    return;
  }
  for (size_t i = 0; i < level.rgb.size() / 3; ++i) {
    const uint16_t word = to_rgb565(&level.rgb[3 * i]);
    std::memcpy(out + 2 * i, &word, 2);
  }
}

}  // namespace

std::vector<uint8_t> bake_texture(const Image& image, TexelFormat format, bool mipmaps, const std::string& name) {
  check_bakeable(image, name);
  const int width_bits = std::countr_zero(unsigned(image.width));
  const int height_bits = std::countr_zero(unsigned(image.height));
  const int levels = mipmaps ? std::max(width_bits, height_bits) + 1 : 1;
  TextureHeader h{};
  h.magic = texture_magic;
  h.version = texture_version;
  h.format = uint8_t(format);
  h.level_count = uint8_t(levels);
  h.width_bits = uint8_t(width_bits);
  h.height_bits = uint8_t(height_bits);
  h.total_bytes = uint32_t(baked_texture_size(width_bits, height_bits, levels, format));
  std::vector<uint8_t> blob(h.total_bytes);
  Image level = image;
  for (int l = 0; l < levels; ++l) {
    // Where the first l levels end is where level l starts: the core's own layout rule.
    h.level_offset[l] = l == 0 ? uint32_t(sizeof h) : uint32_t(baked_texture_size(width_bits, height_bits, l, format));
    if (l > 0) level = half_size(level);
    pack_level(level, format, blob.data() + h.level_offset[l]);
  }
  std::memcpy(blob.data(), &h, sizeof h);
  texture_view(blob, name);  // never hand on a blob the device would refuse
  return blob;
}

TextureView texture_view(const std::vector<uint8_t>& blob, const std::string& name) {
  TextureView view;
  const TextureError error = validate_texture(blob.data(), blob.size(), &view);
  if (error != TextureError::ok) fail(name, texture_error_text(error));
  return view;
}

Image texture_level_image(const TextureView& view, int level) {
  if (level < 0 || level >= view.level_count())
    fail("texture", "no level " + std::to_string(level) + " of " + std::to_string(view.level_count()));
  Image image;
  image.width = 1 << view.width_bits(level);
  image.height = 1 << view.height_bits(level);
  const size_t texels = size_t(image.width) * size_t(image.height);
  const uint8_t* in = view.levels[level];
  if (view.format() == TexelFormat::rgb888) {
    image.rgb.assign(in, in + 3 * texels);
    return image;
  }
  image.rgb.resize(3 * texels);
  for (size_t i = 0; i < texels; ++i) {
    const unsigned word = in[2 * i] | unsigned(in[2 * i + 1]) << 8;
    const unsigned r5 = word >> 11, g6 = (word >> 5) & 63, b5 = word & 31;
    image.rgb[3 * i] = uint8_t(r5 << 3 | r5 >> 2);
    image.rgb[3 * i + 1] = uint8_t(g6 << 2 | g6 >> 4);
    image.rgb[3 * i + 2] = uint8_t(b5 << 3 | b5 >> 2);
  }
  return image;
}

std::vector<uint8_t> load_texture(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".png") return bake_texture(read_png(path), TexelFormat::rgb565, true, path);
  if (ext != ".fxt") fail(path, "unknown texture format '" + ext + "' (expected .png or .fxt)");
  try {
    const platform::BakedTextureFile file(path);
    return std::vector<uint8_t>(file.data(), file.data() + file.size());
  } catch (const platform::TextureFileError& e) {
    throw ToolError(e.what());
  }
}

const char* texel_format_name(TexelFormat format) { return format == TexelFormat::rgb565 ? "rgb565" : "rgb888"; }

std::string texture_summary(const TextureView& view) {
  return size_text(1 << view.width_bits(0), 1 << view.height_bits(0)) + " " + texel_format_name(view.format()) + ", " +
         std::to_string(view.level_count()) + (view.level_count() == 1 ? " level, " : " levels, ") +
         std::to_string(view.header->total_bytes) + " bytes";
}

std::string texture_report(const std::string& title, const TextureView& view) {
  std::string text = title + ": " + texture_summary(view) + "\n";
  for (int l = 0; l < view.level_count(); ++l) {
    const int w = 1 << view.width_bits(l), h = 1 << view.height_bits(l);
    text += "  level " + std::to_string(l) + ": " + size_text(w, h) + " at byte " +
            std::to_string(view.header->level_offset[l]) + ", " +
            std::to_string(size_t(w) * size_t(h) * texel_bytes(view.format())) + " bytes\n";
  }
  return text;
}

}  // namespace fixel::host
