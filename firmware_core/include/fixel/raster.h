// SPDX-License-Identifier: MIT
// Raster: triangle setup and scanline span filling.
//
// Subpixel grid: screen positions are integers in 1/256 pixel (subpixel_bits = 8). Pixel (i, j) is sampled at its
// centre, (256·i + 128, 256·j + 128).
//
// Fill rule (top-left): a row j is inside the triangle when top.y <= centre < bottom.y; on that row the pixels
// covered are those whose centre x satisfies left(y) <= x < right(y), computed exactly: the first pixel is
// ceil((x_edge − 128) / 256) with x_edge the exact rational intersection of the edge with the row's centre line.
// A centre exactly on a left or top edge is inside, on a right or bottom edge outside, so triangles sharing an edge
// cover each pixel along it once, and a mesh tiling a rectangle covers each of its pixels exactly once. The edges are
// walked with an exact integer DDA (quotient and remainder), so there is no per-row division.
//
// Overflow bounds (all positions are inside the guard band, cull.h: |x|, |y| < 2^21 in 1/256 pixel):
//   edge height D < 2^22, so the DDA's denominator 256·D < 2^30 and its per-row step < 2^30 fit int32;
//   twice the area < 2^45; attribute gradient numerators |Δa|·|Δy| < 2^32 · 2^22, times 256 < 2^62 in int64.
//   Span accumulators are uint32 and wrap (defined behaviour); for any pixel inside a triangle the exact value
//   lies between the vertex values and the accumulated error is below 2^-8 of a colour level, so no wrap occurs in
//   practice and the pack needs no clamp (raster.cpp has the derivation).
//
// Interpolation: s = near/w (depth) is linear in screen space. Gouraud colours are interpolated linearly in screen
// space (docs/pipeline.md, "The exact rules"). Phong interpolates N·s and p/w, both linear in screen space:
// normalizing them gives exactly the perspective-correct normal and view direction, with no division per pixel.
// Attributes are set up once per triangle as gradients, in one of two forms (raster.cpp):
// - a small triangle (every edge under 16 pixels in x and y: most of a mesh's) keeps 32-bit state: gradients in
//   whole units, at each pixel centre the plane through its top vertex with those gradients, rounded, taken once
//   and then stepped by whole gradients, modulo 2^32 (error: half a unit, plus half a unit per pixel of distance
//   from the top vertex, below 32 pixels);
// - any other triangle: each attribute's value at column 0 of the row, 256·value + 128 (the plane at that pixel
//   centre before rounding), is kept exact in 64 bits and stepped by 256·dy per row; a span's start adds x0·256·dx
//   and drops 8 bits: the plane equation evaluated at (x0, row) and rounded, exactly (|256·value| < 2^40 and the
//   offsets' products are below 2^23 · 2^31 = 2^54 within the guard band; the sums are taken modulo 2^64 and only
//   their low 40 bits are used).
// Either way every step is an integer, so a pixel's value does not depend on where a band starts.
#pragma once
#include <cstdint>

#include "fixel/clip.h"
#include "fixel/depth.h"
#include "fixel/shade.h"
#include "fixel/target.h"
#include "fixel/texture.h"
#include "fixel/transform.h"

namespace fixel {

inline constexpr int subpixel_bits = 8;
// A textured span divides by near/w at its first pixel, every this many pixels on, and at its last pixel, and steps
// texel coordinates linearly in between (raster.cpp). 8, measured on scenes/closeup.toml against exact: 16 gives
// 35.6 dB, 8 46.5 dB, 4 57.3 dB (docs/pipeline.md, "Textures").
inline constexpr int texture_segment_pixels = 8;
// A textured triangle whose perspective bends its texel coordinates by at most this much, in Q16.16 texels of the
// level it samples (1/16 texel), is drawn affine: its coordinates interpolated linearly across the screen, its
// mipmap level chosen once (raster.cpp's affine_texels(), docs/pipeline.md "Textures"). Measured on the textured
// benchmark and tests/precision/textured-phong-point.toml: 1/64 takes 264 of the icosphere's 1,698 triangles and
// leaves the scene's bits, 1/16 about 1,400 (the frame 1.29 M instructions fewer on x86-64) for −0.07 dB, 1/8
// 0.49 M fewer still for −0.52 dB (docs/pipeline.md, "Textures").
inline constexpr int32_t texture_affine_error = 1 << 12;
inline constexpr int color_fraction_bits = 20;  // Gouraud colours: channel levels (0..max) in Q.20

// ceil((y − 128) / 256): the first pixel row whose centre is at or below y (1/256 pixel). Binning (renderer.cpp)
// and the edge walk (raster.cpp) must agree on it, or a triangle's rows would fall between bands.
constexpr int32_t row_at_or_below(int32_t y) { return static_cast<int32_t>((int64_t{y} + 127) >> 8); }

enum class Shading : uint8_t { flat, gouraud, phong };

// A vertex as the frame holds it: clip-space position and attributes (clipping interpolates these), its screen
// position once projected, and its outcode. The clip position is also the eye position (x, y, and z = −w: the face
// normal and centroid of flat shading, the lit point of Gouraud's). Attributes by shading mode:
//   flat     none
//   gouraud  colour levels in Q.20 in 0..2 (once lit)
//   phong    unit normal (Q1.30) in 0..2, vertex colour (Q1.30, 0..1) in 3..5; before rasterization the renderer
//            rewrites the normal as N·s and the clip x and y, no longer needed, as p/w (Q11.20).
// A textured draw adds its texture coordinates after these (flat at 0, Gouraud and Phong at 3; textured Phong has no
// vertex colours): (s, t) · 2^uv_shift in Q16.16 (TextureSampler), linear in clip space, rewritten before
// rasterization as (s, t) · 2^uv_shift · near/w (times s in Q1.31), which is linear in screen space.
// 52 bytes.
struct FrameVertex {
  ClipVertex v;
  ScreenPos screen;
  uint16_t outcode;
  uint16_t flags;  // renderer bookkeeping (lit, projected)
};

// One band of the frame: its rows of colour and depth.
struct BandBuffers {
  Target color;        // rows y_begin..y_end of the frame, row 0 = frame row y_begin
  uint16_t* depth;     // color.width × (y_end − y_begin), same row order
  int32_t y_begin, y_end;
};

// A textured draw's sampling (texture.h's rules). Texture coordinates reach the rasterizer scaled by 2^uv_shift, the
// most that keeps every vertex's |s|, |t| below 2^30 (raw Q16.16): divided by the interpolated near/w they keep 30
// bits wherever they are sampled.
struct TextureSampler {
  const TextureView* view = nullptr;
  int level_count = 1;  // the texture's levels, or 1 without mipmaps
  int uv_shift = 0;
  bool clamp = false;   // TextureWrap::clamp, else repeat
  uint32_t unit[3] = {};  // 2^32 / each channel's largest stored value (31, 63, 31 or 255), rounded down
};
// A draw's sampler for `texturing` (its texture set) on a mesh whose coordinates reach uv_bits bits (mesh.h).
TextureSampler make_texture_sampler(const Texturing& texturing, int uv_bits);

// What is fixed while a draw's triangles rasterize.
struct RasterState {
  DepthParams depth;
  const ShadeContext* shade = nullptr;  // Phong
  TextureSampler texture;               // textured draws
};

struct RasterCounters {
  uint64_t tested = 0;   // pixels whose depth was tested
  uint64_t written = 0;  // pixels that passed and were written
  uint64_t rows = 0;     // rows walked (a triangle's rows in the band, spans empty or not)
  RasterCounters& operator+=(const RasterCounters& o) {
    tested += o.tested;
    written += o.written;
    rows += o.rows;
    return *this;
  }
};

// Where a triangle's walk stopped at the end of a band (its planes and edges, raster.cpp), so that the next band
// goes on from there instead of setting the triangle up again. Every step of a walk is exact, so a band gets the
// same bits either way.
inline constexpr size_t walk_state_bytes = 336;  // the largest walk (Phong with colours, wide planes); raster.cpp
// Walks are kept on 32-bit cores, where a set-up costs about 1,000 instructions (Cortex-M4: bands16 −3.4%,
// standard −0.6%, measured). On the 64-bit cores a set-up is about 190, no more than the copies in and out (x86-64:
// +1.3% standard, +0.6% bands16): there a rasterizer neither saves nor resumes walks.
#if UINTPTR_MAX == 0xFFFFFFFFu
inline constexpr bool walks_kept = true;
#else
inline constexpr bool walks_kept = false;
#endif
struct alignas(8) WalkState {
  uint32_t tag;      // the caller's: which triangle
  int32_t next_row;  // the first row of the band that goes on from it
  unsigned char walk[walk_state_bytes];
};

// Rasterizes one triangle into one band. flat_levels: the flat colour in Q.20 levels (flat shading only). With
// `from` (a walk saved at this band's first row) the triangle goes on from it; with `to`, a triangle that goes on
// below the band saves its walk there, and the result is true.
using TriangleRasterizer = bool (*)(const FrameVertex* const v[3], const int32_t flat_levels[3],
                                    const RasterState& state, const BandBuffers& band, RasterCounters& counters,
                                    const WalkState* from, WalkState* to);

// How a rasterizer colours a pixel: from the shading alone, or modulated by a texture sampled one way or the other.
enum class Texel : uint8_t { none, nearest, bilinear };

// The rasterizer specialized for a shading mode, pixel format, dithering, (Phong) vertex colours and texture filter.
TriangleRasterizer select_rasterizer(Shading shading, PixelFormat format, bool dither, bool vertex_colors,
                                     Texel texel = Texel::none);

// 4×4 ordered dither threshold minus one half, in Q.20 levels: added to a colour before truncation.
int32_t dither_offset(int32_t x, int32_t y);

}  // namespace fixel
