// SPDX-License-Identifier: MIT
// Fuzz target (d): the rasterizer, from the fuzzer's bytes, two ways (the first byte's low bit picks).
//
// Direct (even): raster.h's TriangleRasterizer itself, within its documented preconditions and no further: screen
// positions anywhere in the guard band (cull.h) of any target from 1×1 up, often exactly on pixel centres, pixel
// edges or the band's limits; s = near/w anywhere in [0, 1], at the far plane or just beyond it; every attribute
// anywhere in its documented range; every shading mode, pixel format, dithering and band height; untextured or with
// a texture from the bytes (any size, levels and format), any filter, wrap, mipmaps and coordinate scale. The bands
// are fenced by guard bytes (render_check.h). Checked: nothing written outside the band's pixels; the same bits and
// counts in bands as in one band; each triangle alone covers exactly the pixels the fill rule (raster.h) gives,
// counted as tested, and writes only those; a pixel keeps the background unless its depth was written; flat colours
// are exact, Gouraud colours within the vertices' levels (textured: neither above them).
//
// Pipeline (odd): Renderer over a baked mesh built from raw bytes (positions, normals, colours, indices, the
// exponent, centre and bounding sphere, texture coordinates), with model matrices, camera, lights and material
// either raw Q15.16 values over the whole int32 range or values of a sensible scene, and, for a mesh with texture
// coordinates, a texture from the bytes that each draw may take; checked by render_check.h's check_frame.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <vector>

#include "fuzz_common.h"
#include "render_check.h"

namespace fixel::fuzz {

namespace detail {

// A baked texture laid out as texture.h documents, its texels from the bytes: any side from 1 up to 2048 × 1 or
// 1 × 2048 (at most 2048 texels, so that inputs stay small), any number of levels, either format; validate_texture
// must accept it.
inline std::vector<uint32_t> read_texture(Bytes& in, TextureView* view) {
  const int wb = in.range(0, texture_max_side_bits);
  const int hb = in.range(0, texture_max_side_bits - wb);
  const int levels = in.range(1, std::max(wb, hb) + 1);
  const auto format = in.pick<TexelFormat>(2);
  const size_t total = baked_texture_size(wb, hb, levels, format);
  std::vector<uint32_t> words(total / 4);
  auto* bytes = reinterpret_cast<uint8_t*>(words.data());
  TextureHeader h{};
  h.magic = texture_magic;
  h.version = texture_version;
  h.format = uint8_t(format);
  h.level_count = uint8_t(levels);
  h.width_bits = uint8_t(wb);
  h.height_bits = uint8_t(hb);
  h.total_bytes = uint32_t(total);
  for (int l = 0; l < levels; ++l) {  // each level where the levels before it end
    h.level_offset[l] = uint32_t(l == 0 ? sizeof(TextureHeader) : baked_texture_size(wb, hb, l, format));
    const size_t texels = size_t{1} << (std::max(wb - l, 0) + std::max(hb - l, 0));
    for (size_t k = 0; k < texels * texel_bytes(format); ++k) bytes[h.level_offset[l] + k] = in.u8();
  }
  std::memcpy(bytes, &h, sizeof h);
  FIXEL_FUZZ_CHECK(validate_texture(words.data(), total, view) == TextureError::ok);
  return words;
}

// --- Direct --------------------------------------------------------------------------------------------------

struct RasterCase {
  int32_t width = 1, height = 1, band_height = 1;
  PixelFormat format = PixelFormat::rgb565;
  bool dither = false, colors = false;
  Shading shading = Shading::flat;
  int32_t stride_padding = 0;
  Levels background{};
  RasterState state;
  ShadeContext shade;
  Texel texel = Texel::none;
  TextureView texture;             // state.texture's, when texel is not none
  std::vector<uint32_t> texels;    // its blob
  std::vector<std::array<FrameVertex, 3>> triangles;
  std::vector<std::array<int32_t, 3>> flat;
};

struct Raster {
  std::vector<uint8_t> color;  // width · bytes per pixel a row
  std::vector<uint16_t> depth;
  RasterCounters counters;
};

// A screen coordinate on an axis of `size` pixels: anywhere in the guard band [-g, size + g], g = min(8 size, 4096)
// (cull.h), or exactly on a pixel centre, a pixel edge, or the guard band's limits.
inline int32_t screen_coordinate(Bytes& in, int32_t size) {
  const int32_t g = std::min(8 * size, 4096);
  const int32_t lo = -g * 256, hi = (size + g) * 256;
  switch (in.u8() % 4) {
    case 0: return in.range(lo, hi);
    case 1: return 256 * in.range(-g, size + g - 1) + 128;
    case 2: return 256 * in.range(-g, size + g);
    default: return in.flag() ? lo : hi;
  }
}

// s = near / w in Q1.31: anywhere in [0, 2^31], or exactly at the near plane, the far plane or just beyond it.
inline uint32_t depth_s(Bytes& in, const DepthParams& d) {
  switch (in.u8() % 4) {
    case 0: return in.u32() % ((1u << 31) + 1);
    case 1: return 1u << 31;
    case 2: return d.s_far;
    default: return d.s_far - 1;
  }
}

// Colour levels in Q.20 (0..max per channel), as Gouraud vertices and flat triangles carry them.
inline std::array<int32_t, 3> levels_q20(Bytes& in, PixelFormat format) {
  const ChannelMax m = channel_max(format);
  return {in.range(0, m.r << color_fraction_bits), in.range(0, m.g << color_fraction_bits),
          in.range(0, m.b << color_fraction_bits)};
}

inline q30 unit_channel(Bytes& in) { return q30::from_raw(in.range(0, q30::one_raw)); }
inline Rgb colour(Bytes& in) { return {unit_channel(in), unit_channel(in), unit_channel(in)}; }
// Every read of the input is sequenced (braced lists, separate statements): the order of a function's arguments is
// unspecified, and gcc and clang differ, so a regression input would replay as another case in the gcc builds.
inline vec3 raw3(Bytes& in) { return {q16::from_raw(in.i32()), q16::from_raw(in.i32()), q16::from_raw(in.i32())}; }

inline RasterCase read_raster_case(Bytes& in) {
  RasterCase c;
  // Any size from 1×1 to 4096 wide or high, at most 2^18 pixels, so the guard band reaches its largest extent.
  c.width = in.size(max_target_size);
  c.height = in.size(std::min(max_target_size, (1 << 18) / c.width));
  c.band_height = in.range(1, c.height);
  c.format = in.pick<PixelFormat>(pixel_format_count);
  c.dither = in.flag();
  c.shading = in.pick<Shading>(3);
  c.colors = c.shading == Shading::phong && in.flag();
  c.stride_padding = in.range(0, 7);
  const ChannelMax m = channel_max(c.format);
  c.background = {uint32_t(in.range(0, m.r)), uint32_t(in.range(0, m.g)), uint32_t(in.range(0, m.b))};

  const q16 near = q16::from_raw(in.range(1, int32_max / 2));
  const q16 far = q16::from_raw(int32_t(std::min<int64_t>(int64_t{near.raw} * in.range(2, 1 << 20), int32_max)));
  c.state.depth = make_depth_params(near, far);
  if (c.shading == Shading::phong) {
    Light lights[max_lights];
    const int count = in.range(0, max_lights);
    for (Light& l : lights) {
      l.kind = in.pick<LightKind>(2);
      l.vector = raw3(in);
      l.ambient = colour(in);
      l.diffuse = colour(in);
      l.specular = colour(in);
    }
    Material material;
    material.ambient = colour(in);
    material.diffuse = colour(in);
    material.specular = colour(in);
    material.shininess = uint16_t(in.range(0, 1024));
    const View camera_at_origin = make_view(vec3{}, make_vec3(0, 0, -q16::one_raw), make_vec3(0, q16::one_raw, 0));
    c.shade = make_shade_context(lights, count, camera_at_origin, material, near);
  }

  const int count = in.range(1, 4);
  for (int t = 0; t < count; ++t) {
    std::array<FrameVertex, 3> tri{};
    for (FrameVertex& v : tri) {
      v.screen.x = screen_coordinate(in, c.width);
      v.screen.y = screen_coordinate(in, c.height);
      v.screen.s = depth_s(in, c.state.depth);
      if (c.shading == Shading::gouraud) {
        const auto l = levels_q20(in, c.format);
        std::copy(l.begin(), l.end(), v.v.attr);
      } else if (c.shading == Shading::phong) {
        for (int k = 0; k < 3; ++k) v.v.attr[k] = in.range(-q30::one_raw, q30::one_raw);  // N·s, |N| <= 1, s <= 1
        v.v.clip.x = q16::from_raw(in.i32());  // p/w in Q11.20, saturated (where the renderer puts it)
        v.v.clip.y = q16::from_raw(in.i32());
        for (int k = 3; k < 6; ++k) v.v.attr[k] = unit_channel(in).raw;
      }
    }
    c.triangles.push_back(tri);
    c.flat.push_back(c.shading == Shading::flat ? levels_q20(in, c.format) : std::array<int32_t, 3>{});
  }
  c.state.shade = c.shading == Shading::phong ? &c.shade : nullptr;
  // A texture last, so that inputs written before the rasterizer took one read as they did: the texture, its
  // sampling, the bits the mesh's coordinates reached (uv_shift = 30 - uv_bits), and each vertex's (s, t) · 2^uv_shift
  // anywhere below 2^30, times its near/w as the renderer projects it (raster.h), after the shading's attributes.
  if (in.flag()) {
    c.texels = read_texture(in, &c.texture);
    const Texturing t = texturing_of(&c.texture, in.u8());
    c.texel = t.filter == TextureFilter::nearest ? Texel::nearest : Texel::bilinear;
    c.state.texture = make_texture_sampler(t, in.range(0, 30));
    c.colors = false;  // a textured Phong draw has no vertex colours: the texel takes their place
    const int slot = c.shading == Shading::flat ? 0 : 3;
    for (std::array<FrameVertex, 3>& tri : c.triangles)
      for (FrameVertex& v : tri)
        for (int k = slot; k < slot + 2; ++k)
          v.v.attr[k] = int32_t(round_shift(int64_t{in.range(1 - (1 << 30), (1 << 30) - 1)} * v.screen.s, 31));
  }
  return c;
}

// Rasterizes the case's triangles `which` (all when -1) band by band, checking the fences after each band. The
// even-numbered triangles go on from the walk they saved in the band before (raster.h's WalkState), the others
// are set up again in each band: both must give the whole frame's bits.
inline Raster raster_bands(const RasterCase& c, int32_t band_height, int which = -1) {
  const int bpp = bytes_per_pixel(c.format);
  const int32_t row_bytes = c.width * bpp, stride = row_bytes + c.stride_padding;
  Guarded color(size_t(stride) * size_t(band_height));
  Guarded depth(2 * size_t(c.width) * size_t(band_height));
  const TriangleRasterizer rasterize = select_rasterizer(c.shading, c.format, c.dither, c.colors, c.texel);
  FIXEL_FUZZ_CHECK(rasterize != nullptr);
  Raster out;
  out.color.resize(size_t(row_bytes) * size_t(c.height));
  out.depth.resize(size_t(c.width) * size_t(c.height));
  std::vector<WalkState> walks(c.triangles.size());
  for (WalkState& w : walks) w.next_row = -1;
  for (int32_t y0 = 0; y0 < c.height; y0 += band_height) {
    const int32_t rows = std::min(band_height, c.height - y0);
    const BandBuffers band{{color.data(), c.width, rows, stride, c.format},
                           reinterpret_cast<uint16_t*>(depth.data()), y0, y0 + rows};
    fill_target(band.color, c.background);
    std::fill(band.depth, band.depth + size_t(c.width) * size_t(rows), depth_clear);
    for (size_t t = 0; t < c.triangles.size(); ++t) {
      if (which >= 0 && t != size_t(which)) continue;
      const std::array<FrameVertex, 3>& tri = c.triangles[t];
      const FrameVertex* const v[3] = {&tri[0], &tri[1], &tri[2]};
      const RasterCounters before = out.counters;
      WalkState* walk = t % 2 == 0 ? &walks[t] : nullptr;  // read at the start, written at the end
      rasterize(v, c.flat[t].data(), c.state, band, out.counters, walk, walk);
      const uint64_t tested = out.counters.tested - before.tested, written = out.counters.written - before.written;
      FIXEL_FUZZ_CHECK(written <= tested && tested <= uint64_t(c.width) * uint64_t(rows));
    }
    FIXEL_FUZZ_CHECK(color.intact() && depth.intact());
    FIXEL_FUZZ_CHECK(row_padding_intact(color.data(), rows, stride, row_bytes));
    for (int32_t y = 0; y < rows; ++y) {
      std::memcpy(out.color.data() + size_t(y0 + y) * size_t(row_bytes), color.data() + size_t(y) * size_t(stride),
                  size_t(row_bytes));
      std::memcpy(out.depth.data() + size_t(y0 + y) * size_t(c.width), band.depth + size_t(y) * size_t(c.width),
                  2 * size_t(c.width));
    }
  }
  return out;
}

inline int64_t ceil_div(int64_t a, int64_t b) {  // b > 0
  return a >= 0 ? (a + b - 1) / b : -((-a) / b);
}

// The pixels of each row of the frame that raster.h's fill rule covers, [x0, x1) clipped to the width: a row is in
// when top.y <= centre < bottom.y, and on it the centres x with left(y) <= x < right(y), the edges' exact crossings.
inline std::vector<std::array<int32_t, 2>> covered_spans(const std::array<FrameVertex, 3>& t, int32_t width,
                                                         int32_t height) {
  std::array<ScreenPos, 3> p{t[0].screen, t[1].screen, t[2].screen};
  std::sort(p.begin(), p.end(), [](const ScreenPos& a, const ScreenPos& b) { return a.y < b.y; });
  const ScreenPos a = p[0], b = p[1], c = p[2];
  std::vector<std::array<int32_t, 2>> spans(size_t(height), {0, 0});
  if (screen_area2(a.x, a.y, b.x, b.y, c.x, c.y) == 0) return spans;  // zero area covers nothing
  // The first pixel whose centre is at or right of edge u→v (v.y > u.y) on the centre line cy.
  const auto first_right_of = [](const ScreenPos& u, const ScreenPos& v, int64_t cy) {
    const int64_t dy = int64_t{v.y} - u.y, dx = int64_t{v.x} - u.x;
    return ceil_div((int64_t{u.x} - 128) * dy + (cy - u.y) * dx, 256 * dy);
  };
  for (int32_t j = 0; j < height; ++j) {
    const int64_t cy = int64_t{j} * 256 + 128;
    if (cy < a.y || cy >= c.y) continue;
    const int64_t along_long = first_right_of(a, c, cy);
    const int64_t along_short = cy < b.y ? first_right_of(a, b, cy) : first_right_of(b, c, cy);
    const int64_t x0 = std::clamp<int64_t>(std::min(along_long, along_short), 0, width);
    const int64_t x1 = std::clamp<int64_t>(std::max(along_long, along_short), 0, width);
    spans[size_t(j)] = {int32_t(x0), int32_t(x1)};
  }
  return spans;
}

// One triangle alone in one band of the whole frame: coverage, counts and colours.
inline void check_triangle_alone(const RasterCase& c, int t) {
  const Raster r = raster_bands(c, c.height, t);
  const std::array<FrameVertex, 3>& tri = c.triangles[size_t(t)];
  const auto spans = covered_spans(tri, c.width, c.height);
  uint64_t covered = 0;
  for (const auto& s : spans) covered += uint64_t(s[1] - s[0]);
  FIXEL_FUZZ_CHECK(r.counters.tested == covered);
  // With every vertex well in front of the far plane, every covered pixel passes the depth test.
  const uint32_t s_min = std::min({tri[0].screen.s, tri[1].screen.s, tri[2].screen.s});
  if (s_min >= c.state.depth.s_far + (1u << 20)) FIXEL_FUZZ_CHECK(r.counters.written == r.counters.tested);

  const ChannelMax m = channel_max(c.format);
  const int32_t maxima[3] = {m.r, m.g, m.b};
  // Gouraud: each channel within the levels the vertices give, rounded outward.
  int32_t lo[3], hi[3];
  for (int k = 0; k < 3; ++k) {
    const int32_t a = tri[0].v.attr[k], b = tri[1].v.attr[k], d = tri[2].v.attr[k];
    lo[k] = std::min({a, b, d}) >> color_fraction_bits;
    hi[k] = (std::max({a, b, d}) + (1 << color_fraction_bits) - 1) >> color_fraction_bits;
  }
  const bool dithered = c.dither && bytes_per_pixel(c.format) == 2;
  const bool textured = c.texel != Texel::none;
  const Target frame{const_cast<uint8_t*>(r.color.data()), c.width, c.height, c.width * bytes_per_pixel(c.format),
                     c.format};
  uint64_t written = 0;
  for (int32_t y = 0; y < c.height; ++y)
    for (int32_t x = 0; x < c.width; ++x) {
      const Levels l = load_pixel(frame, x, y);
      const uint32_t got[3] = {l.r, l.g, l.b};
      if (r.depth[size_t(y) * size_t(c.width) + size_t(x)] == depth_clear) {
        FIXEL_FUZZ_CHECK(l.r == c.background.r && l.g == c.background.g && l.b == c.background.b);
        continue;
      }
      ++written;
      FIXEL_FUZZ_CHECK(x >= spans[size_t(y)][0] && x < spans[size_t(y)][1]);
      for (int k = 0; k < 3; ++k) {
        // A texel multiplies the colour by at most one: textured, each bound below holds as an upper bound only.
        if (c.shading == Shading::flat) {
          // docs/pipeline.md: level = round(v · max), or floor(v · max + d) with the ordered-dither threshold d.
          const int64_t offset = dithered ? dither_offset(x, y) + (1 << (color_fraction_bits - 1))
                                          : 1 << (color_fraction_bits - 1);
          const int64_t untextured = (c.flat[size_t(t)][size_t(k)] + offset) >> color_fraction_bits;
          FIXEL_FUZZ_CHECK(textured ? int64_t{got[k]} <= untextured : int64_t{got[k]} == untextured);
        } else if (c.shading == Shading::gouraud) {
          FIXEL_FUZZ_CHECK((textured || int32_t(got[k]) >= lo[k]) && int32_t(got[k]) <= std::min(hi[k], maxima[k]));
        }
      }
    }
  FIXEL_FUZZ_CHECK(written == r.counters.written);
}

inline void raster_direct(Bytes& in) {
  const RasterCase c = read_raster_case(in);
  const Raster banded = raster_bands(c, c.band_height);
  if (c.band_height != c.height) {
    const Raster whole = raster_bands(c, c.height);
    FIXEL_FUZZ_CHECK(banded.color == whole.color && banded.depth == whole.depth);
    FIXEL_FUZZ_CHECK(banded.counters.tested == whole.counters.tested &&
                     banded.counters.written == whole.counters.written);
  }
  for (size_t t = 0; t < c.triangles.size(); ++t) check_triangle_alone(c, int(t));
}

// --- Pipeline ------------------------------------------------------------------------------------------------

enum Wild : uint8_t {  // which values are raw over the whole int32 range rather than those of a sensible scene
  wild_positions = 1,  // the mesh's exponent and centre
  wild_bounds = 2,     // the bounding sphere (otherwise the true one)
  wild_models = 4,
  wild_camera = 8,
  wild_lights = 16,
  wild_uvs = 32,       // the mesh's texture coordinates (otherwise within 8 images of the origin)
};

inline size_t align4(size_t n) { return (n + 3) & ~size_t{3}; }

// A baked mesh laid out as mesh.h documents, from the bytes; validate_mesh must accept it. Texture coordinates are
// read last, after the bounding sphere, so that inputs written before the mesh had them read as they did.
inline std::vector<uint32_t> read_mesh(Bytes& in, uint8_t wild, MeshView* view) {
  const uint32_t vertices = uint32_t(in.range(1, 48)), triangles = uint32_t(in.range(1, 48));
  const bool colors = in.flag(), wide = in.flag();
  MeshHeader h{};
  h.magic = mesh_magic;
  h.version = mesh_version;
  h.vertex_count = vertices;
  h.triangle_count = triangles;
  h.position_exponent = (wild & wild_positions) ? in.range(-30, 15) : in.range(-15, -12);
  for (int32_t& c : h.center) c = (wild & wild_positions) ? in.i32() : in.range(-(1 << 17), 1 << 17);
  std::vector<int16_t> positions(3 * size_t{vertices}), normals(3 * size_t{vertices});
  std::vector<uint8_t> rgba(colors ? 4 * size_t{vertices} : 0);
  std::vector<uint32_t> indices(3 * size_t{triangles});
  for (int16_t& p : positions) p = int16_t(in.u16());
  for (int16_t& n : normals) n = int16_t(in.u16());
  for (uint8_t& c : rgba) c = in.u8();
  for (uint32_t& i : indices) i = in.u16() % vertices;
  int32_t sphere[4] = {};  // any sphere: validation refuses one that does not hold every vertex
  if (wild & wild_bounds)
    for (int32_t& v : sphere) v = in.i32();
  const bool has_uvs = in.flag();
  std::vector<int32_t> uvs(has_uvs ? 2 * size_t{vertices} : 0);
  for (int32_t& u : uvs) u = (wild & wild_uvs) ? in.i32() : in.range(-8 * q16::one_raw, 8 * q16::one_raw);

  const size_t total = baked_mesh_size(vertices, triangles, colors, wide, 0, has_uvs);
  h.flags = uint16_t((colors ? mesh_has_colors : 0) | (wide ? mesh_wide_indices : 0) | (has_uvs ? mesh_has_uvs : 0));
  h.positions_offset = sizeof(MeshHeader);
  h.normals_offset = uint32_t(h.positions_offset + align4(6 * size_t{vertices}));
  h.colors_offset = colors ? uint32_t(h.normals_offset + align4(6 * size_t{vertices})) : 0;
  h.indices_offset = colors ? h.colors_offset + 4 * vertices : uint32_t(h.normals_offset + align4(6 * size_t{vertices}));
  h.total_bytes = uint32_t(total);
  std::vector<uint32_t> words(total / 4);
  auto* bytes = reinterpret_cast<uint8_t*>(words.data());
  std::memcpy(bytes + h.positions_offset, positions.data(), 2 * positions.size());
  std::memcpy(bytes + h.normals_offset, normals.data(), 2 * normals.size());
  if (colors) std::memcpy(bytes + h.colors_offset, rgba.data(), rgba.size());
  for (size_t i = 0; i < indices.size(); ++i)
    if (wide)
      reinterpret_cast<uint32_t*>(bytes + h.indices_offset)[i] = indices[i];
    else
      reinterpret_cast<uint16_t*>(bytes + h.indices_offset)[i] = uint16_t(indices[i]);
  if (has_uvs) std::memcpy(bytes + total - 4 * uvs.size(), uvs.data(), 4 * uvs.size());  // the last section

  if (wild & wild_bounds) {
    std::copy(sphere, sphere + 3, h.bound_center);
    h.bound_radius = sphere[3] & int32_max;
    std::memcpy(bytes, &h, sizeof h);
    const MeshError e = validate_mesh(words.data(), total, view);
    FIXEL_FUZZ_CHECK(e == MeshError::ok || e == MeshError::bad_bounds);
    if (e == MeshError::ok) return words;
  }
  // The true bounding sphere about the centre, rounded up.
  double largest = 0;
  for (uint32_t v = 0; v < vertices; ++v)
    largest = std::max(largest, std::hypot(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]));
  const double radius = std::ceil(std::ldexp(largest, h.position_exponent + 16)) + 1;
  std::copy(std::begin(h.center), std::end(h.center), h.bound_center);
  h.bound_radius = int32_t(std::min(radius, double(int32_max)));
  std::memcpy(bytes, &h, sizeof h);
  FIXEL_FUZZ_CHECK(validate_mesh(words.data(), total, view) == MeshError::ok);
  return words;
}

inline q16 small(Bytes& in, int32_t units) { return q16::from_raw(in.range(-units * q16::one_raw, units * q16::one_raw)); }
inline vec3 small3(Bytes& in, int32_t units) { return {small(in, units), small(in, units), small(in, units)}; }

inline Affine read_model(Bytes& in, bool wild) {
  if (!wild) {
    const vec3 t = small3(in, 8);
    const Angle z{in.u32()}, y{in.u32()}, x{in.u32()};
    return translate(t) * rotate_z(z) * rotate_y(y) * rotate_x(x) * scale(small3(in, 4));
  }
  mat4 m = identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) m.m[i][j] = q16::from_raw(in.i32());
  return to_affine(m);
}

inline void raster_pipeline(Bytes& in) {
  const uint8_t wild = in.u8();
  FrameCase c;
  c.width = in.size(512);
  c.height = in.size(512);
  c.band_height = in.range(1, c.height);
  c.format = in.pick<PixelFormat>(pixel_format_count);
  c.stride_padding = in.range(0, 7);
  c.scratch_share = in.flag() ? in.u8() : 255;
  Camera& cam = c.setup.camera;
  if (wild & wild_camera) {
    cam = {raw3(in), raw3(in), raw3(in), Angle{in.u32()}, q16::from_raw(in.i32()), q16::from_raw(in.i32())};
  } else {
    cam.eye = small3(in, 2);
    cam.eye.z += q16::from_raw(in.range(q16::one_raw, 16 * q16::one_raw));
    cam.target = small3(in, 1);
    cam.up = make_vec3(0, q16::one_raw, 0) + small3(in, 1);
    cam.fovy = Angle{uint32_t(in.range(0x02000000, 0x60000000))};
    cam.near = q16::from_raw(in.range(1 << 10, 1 << 17));
    cam.far = q16::from_raw(int32_t(std::min<int64_t>(int64_t{cam.near.raw} * in.range(2, 1024), int32_max)));
  }
  c.setup.background = colour(in);
  c.setup.dither = in.flag();
  c.setup.light_count = in.range(0, max_lights);
  for (Light& l : c.lights) {
    l.kind = in.pick<LightKind>(2);
    l.vector = (wild & wild_lights) ? raw3(in) : small3(in, 16);
    l.ambient = colour(in);
    l.diffuse = colour(in);
    l.specular = colour(in);
  }
  const int draws = in.range(1, 3);
  for (int i = 0; i < draws; ++i) {
    DrawCall d;
    d.model = read_model(in, wild & wild_models);
    d.material.ambient = colour(in);
    d.material.diffuse = colour(in);
    d.material.specular = colour(in);
    d.material.shininess = uint16_t(in.range(0, 1024));
    d.shading = in.pick<Shading>(3);
    d.culling = in.pick<Culling>(3);
    c.draws.push_back(d);
  }
  MeshView mesh;
  const std::vector<uint32_t> blob = read_mesh(in, wild, &mesh);
  for (DrawCall& d : c.draws) d.mesh = mesh;
  // A mesh with texture coordinates comes with a texture, which each draw takes or not.
  TextureView texture;
  std::vector<uint32_t> texels;
  if (mesh.uvs != nullptr) {
    texels = read_texture(in, &texture);
    for (DrawCall& d : c.draws) {
      const uint8_t bits = in.u8();
      d.material.texture = texturing_of((bits & 8) != 0 ? &texture : nullptr, bits);
    }
  }
  check_frame(c);
}

}  // namespace detail

inline int raster(const uint8_t* data, size_t size) {
  Bytes in(data, size);
  if (in.u8() & 1)
    detail::raster_pipeline(in);
  else
    detail::raster_direct(in);
  return 0;
}

}  // namespace fixel::fuzz
