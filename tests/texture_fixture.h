// SPDX-License-Identifier: MIT
// Baked textures written by hand from texture.h's layout, for the tests that sample or pass them.
#pragma once
#include <fixel/texture.h>

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace fixel::test {

struct TestTexture {
  std::vector<uint32_t> words;  // the blob, 4-byte aligned
  TextureView view;             // points into words
};

// The header, then each level 4-byte aligned. levels[L] holds level L's texels row-major from the top, each as its
// stored value: 0xRRGGBB for rgb888, the 16-bit word for rgb565. Throws when validate_texture refuses the result.
inline TestTexture make_texture(int width_bits, int height_bits, TexelFormat format,
                                const std::vector<std::vector<uint32_t>>& levels) {
  std::vector<uint8_t> bytes(sizeof(TextureHeader));
  TextureHeader header{};
  header.magic = texture_magic;
  header.version = texture_version;
  header.format = uint8_t(format);
  header.level_count = uint8_t(levels.size());
  header.width_bits = uint8_t(width_bits);
  header.height_bits = uint8_t(height_bits);
  for (size_t l = 0; l < levels.size(); ++l) {
    header.level_offset[l] = uint32_t(bytes.size());
    for (const uint32_t texel : levels[l]) {
      if (format == TexelFormat::rgb888)
        bytes.insert(bytes.end(), {uint8_t(texel >> 16), uint8_t(texel >> 8), uint8_t(texel)});
      else
        bytes.insert(bytes.end(), {uint8_t(texel), uint8_t(texel >> 8)});
    }
    bytes.resize((bytes.size() + 3) / 4 * 4);
  }
  header.total_bytes = uint32_t(bytes.size());
  std::memcpy(bytes.data(), &header, sizeof header);
  TestTexture t;
  t.words.resize(bytes.size() / 4);
  std::memcpy(t.words.data(), bytes.data(), bytes.size());
  const TextureError e = validate_texture(t.words.data(), bytes.size(), &t.view);
  if (e != TextureError::ok) throw std::runtime_error(std::string("test texture: ") + texture_error_text(e));
  return t;
}

}  // namespace fixel::test
