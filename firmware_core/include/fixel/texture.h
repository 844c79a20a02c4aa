// SPDX-License-Identifier: MIT
// Textures: the baked form of a texture image, used in place as baked meshes are (mesh.h), and how a draw samples it.
//
// A baked texture is one contiguous little-endian blob ("FXT1"): a header and its mipmap levels, level 0 the full
// image and each next one half the size in each direction (at least 1), down to level_count − 1. Texels are stored
// row-major from the image's top row, in one of two formats:
//   rgb565  a 16-bit little-endian word r5 g6 b5 (red in bits 15..11): 2 bytes a texel;
//   rgb888  3 bytes R, G, B.
// A channel's value is its number over its largest: r5/31, g6/63, b5/31, or c/255 (in the reference as in the core;
// filters blend the numbers, one scale after). Host tools that show a 565 level as an 8-bit image widen it by bit
// replication, which is within one 8-bit step of that value.
//
// Sizes: width and height are powers of two, 1..texture_max_side (2048). Powers of two make repeat addressing a mask
// and each mipmap level exactly half the last; 2048 keeps a texel coordinate of level 0 within the fixed-point range
// the rasterizer proves (raster.cpp: Q16.16 texels, reduced modulo 2^16 texels, which every size divides). A texture
// that is not a power of two is refused by the baker, which says so (host_sim/texture_bake.h).
//
// Texture coordinates (s, t) are the mesh's (mesh.h): s across from the image's left edge, t down from its top edge,
// 1.0 one whole image. Texel (i, j) of a level of size w × h covers s in [i/w, (i+1)/w) and t in [j/h, (j+1)/h): its
// centre is at ((i + 0.5)/w, (j + 0.5)/h).
#pragma once
#include <cstddef>
#include <cstdint>

namespace fixel {

inline constexpr uint32_t texture_magic = 0x31545846;  // "FXT1" read as little-endian bytes
inline constexpr uint16_t texture_version = 1;
inline constexpr int texture_max_side_bits = 11;
inline constexpr uint32_t texture_max_side = 1u << texture_max_side_bits;
inline constexpr int texture_max_levels = texture_max_side_bits + 1;

enum class TexelFormat : uint8_t { rgb565 = 0, rgb888 = 1 };

constexpr uint32_t texel_bytes(TexelFormat f) { return f == TexelFormat::rgb565 ? 2u : 3u; }

struct TextureHeader {
  uint32_t magic;
  uint16_t version;
  uint8_t format;       // TexelFormat
  uint8_t level_count;  // 1..(1 + log2 of the larger side)
  uint8_t width_bits;   // width = 2^width_bits, 0..11
  uint8_t height_bits;  // height = 2^height_bits, 0..11
  uint16_t zero;        // 0
  uint32_t total_bytes; // size of the whole blob
  uint32_t level_offset[texture_max_levels];  // from the start of the blob, 4-byte aligned; 0 past level_count
};
static_assert(sizeof(TextureHeader) == 64, "TextureHeader is part of the file format");

// A validated texture: pointers into the blob it was checked from. Cheap to copy.
struct TextureView {
  const TextureHeader* header = nullptr;
  const uint8_t* levels[texture_max_levels] = {};

  TexelFormat format() const { return TexelFormat(header->format); }
  int level_count() const { return header->level_count; }
  // Level L's size in bits: each side halves, down to 1 texel.
  int width_bits(int level) const { return header->width_bits > level ? header->width_bits - level : 0; }
  int height_bits(int level) const { return header->height_bits > level ? header->height_bits - level : 0; }
};

enum class TextureError : uint8_t {
  ok,
  too_small,      // shorter than a texture header
  misaligned,     // blob not 4-byte aligned in memory
  bad_magic,
  bad_version,
  bad_format,     // unknown texel format, or a non-zero reserved field
  bad_size,       // a side beyond texture_max_side, or a level count the sizes do not allow
  bad_layout,     // a level's offset is not where the layout puts it, or total_bytes is not the layout's end
  size_mismatch,  // total_bytes differs from the size given
};

const char* texture_error_text(TextureError error);

// Bytes a baked texture with these sizes and levels occupies: the header, then each level 4-byte aligned. 0 when the
// arguments are out of range.
size_t baked_texture_size(int width_bits, int height_bits, int level_count, TexelFormat format);

// Checks the header and layout. On ok, *out points into data.
TextureError validate_texture(const void* data, size_t size, TextureView* out);

// How a draw samples its texture.
//   nearest   the texel whose square holds the sample point;
//   bilinear  the four texels whose centres surround it, weighted by the point's distance from them in 1/256 texel.
// Addressing, for points outside 0..1: repeat takes s and t modulo 1; clamp holds them to the edge texels' centres.
// Mipmaps (when the texture has levels and `mipmaps` is set): the level is chosen per span segment (raster.cpp) from
// the largest of the sample point's texel steps per pixel, across and down the screen, rounded to the nearest level;
// a triangle drawn affine (raster.h's texture_affine_error) chooses it once, by the same rule, from its gradients.
enum class TextureFilter : uint8_t { nearest, bilinear };
enum class TextureWrap : uint8_t { repeat, clamp };

struct Texturing {
  const TextureView* texture = nullptr;  // nullptr: the draw is not textured
  TextureFilter filter = TextureFilter::bilinear;
  TextureWrap wrap = TextureWrap::repeat;
  bool mipmaps = true;
};

}  // namespace fixel
