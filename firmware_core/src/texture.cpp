// SPDX-License-Identifier: MIT
// Baked texture validation: every field checked, nothing trusted.
#include "fixel/texture.h"

namespace fixel {

namespace {

constexpr size_t align4(size_t n) { return (n + 3u) & ~size_t{3}; }

bool sizes_in_range(int width_bits, int height_bits, int level_count) {
  const int larger = width_bits > height_bits ? width_bits : height_bits;
  return width_bits >= 0 && height_bits >= 0 && width_bits <= texture_max_side_bits &&
         height_bits <= texture_max_side_bits && level_count >= 1 && level_count <= larger + 1;
}

// Where level `level` starts: the header, then each level before it, 4-byte aligned.
size_t level_start(int width_bits, int height_bits, int level, TexelFormat format) {
  size_t at = sizeof(TextureHeader);
  for (int l = 0; l < level; ++l) {
    const int w = width_bits > l ? width_bits - l : 0, h = height_bits > l ? height_bits - l : 0;
    at += align4((size_t{1} << (w + h)) * texel_bytes(format));
  }
  return at;
}

}  // namespace

const char* texture_error_text(TextureError error) {
  switch (error) {
    case TextureError::ok: return "ok";
    case TextureError::too_small: return "shorter than a texture header";
    case TextureError::misaligned: return "data not 4-byte aligned";
    case TextureError::bad_magic: return "not a baked Fixel texture (bad magic)";
    case TextureError::bad_version: return "unsupported baked texture version";
    case TextureError::bad_format: return "unknown texel format or non-zero reserved field";
    case TextureError::bad_size: return "sides beyond 2048 texels or a level count the sides do not allow";
    case TextureError::bad_layout: return "levels are not where the layout puts them";
    case TextureError::size_mismatch: return "size in header differs from the data's size";
  }
  return "unknown error";
}

size_t baked_texture_size(int width_bits, int height_bits, int level_count, TexelFormat format) {
  if (!sizes_in_range(width_bits, height_bits, level_count) || uint8_t(format) > uint8_t(TexelFormat::rgb888))
    return 0;
  return level_start(width_bits, height_bits, level_count, format);
}

TextureError validate_texture(const void* data, size_t size, TextureView* out) {
  if (data == nullptr || size < sizeof(TextureHeader)) return TextureError::too_small;
  if ((reinterpret_cast<uintptr_t>(data) & 3u) != 0) return TextureError::misaligned;
  const auto* h = static_cast<const TextureHeader*>(data);
  if (h->magic != texture_magic) return TextureError::bad_magic;
  if (h->version != texture_version) return TextureError::bad_version;
  if (h->format > uint8_t(TexelFormat::rgb888) || h->zero != 0) return TextureError::bad_format;
  if (!sizes_in_range(h->width_bits, h->height_bits, h->level_count)) return TextureError::bad_size;
  const auto format = TexelFormat(h->format);
  TextureView view;
  view.header = h;
  for (int l = 0; l < texture_max_levels; ++l) {
    const size_t expected = l < h->level_count ? level_start(h->width_bits, h->height_bits, l, format) : 0;
    if (h->level_offset[l] != expected) return TextureError::bad_layout;
    if (l < h->level_count) view.levels[l] = static_cast<const uint8_t*>(data) + expected;
  }
  if (h->total_bytes != level_start(h->width_bits, h->height_bits, h->level_count, format))
    return TextureError::bad_layout;
  if (size != h->total_bytes) return TextureError::size_mismatch;
  *out = view;
  return TextureError::ok;
}

}  // namespace fixel
