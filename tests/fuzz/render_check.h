// SPDX-License-Identifier: MIT
// Rendering under watch, for the fuzz targets that draw: firmware_core's Renderer over colour, depth and scratch
// memory fenced by guard bytes, every band checked as it arrives, the frame statistics checked against what
// renderer.h promises, and the frame rendered again in one band, which must give the same bits (renderer.h: "the
// output is bit-identical for every band height"). Also what the drawing targets set up alike: a baked mesh in view,
// meshes and a texture built in code, and a texture's sampling from three bits.
#pragma once
#include <fixel/renderer.h>
#include <fixel/texture.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "bake.h"
#include "baked_mesh_file.h"
#include "baked_texture_file.h"
#include "fuzz_common.h"
#include "texture_bake.h"
#include "texture_gen.h"

namespace fixel::fuzz {

// Memory with guard bytes on both sides holding a known pattern (and the payload starting out with it too):
// intact() is false once anything outside the payload was written. The payload is 8-byte aligned.
class Guarded {
 public:
  static constexpr size_t guard_bytes = 64;
  static constexpr uint8_t pattern = 0xA5;

  explicit Guarded(size_t bytes) : bytes_(bytes), words_((2 * guard_bytes + bytes + 7) / 8) {
    std::memset(words_.data(), pattern, words_.size() * 8);
  }
  uint8_t* data() { return base() + guard_bytes; }
  size_t size() const { return bytes_; }
  bool intact() const {
    const uint8_t* b = reinterpret_cast<const uint8_t*>(words_.data());
    const auto clean = [b](size_t from, size_t to) {
      for (size_t i = from; i < to; ++i)
        if (b[i] != pattern) return false;
      return true;
    };
    return clean(0, guard_bytes) && clean(guard_bytes + bytes_, words_.size() * 8);
  }

 private:
  uint8_t* base() { return reinterpret_cast<uint8_t*>(words_.data()); }
  size_t bytes_;
  std::vector<uint64_t> words_;
};

// The bytes after each row's pixels, up to the stride: no stage may write there either.
inline bool row_padding_intact(const uint8_t* rows, int32_t count, int32_t stride, int32_t row_bytes) {
  for (int32_t y = 0; y < count; ++y)
    for (int32_t x = row_bytes; x < stride; ++x)
      if (rows[size_t(y) * size_t(stride) + size_t(x)] != Guarded::pattern) return false;
  return true;
}

// The level a channel value v = raw / 2^30 in [0, 1] becomes: round(v · max) (docs/pipeline.md, "Colour quantization").
inline uint32_t level_of(q30 v, int32_t max) {
  return uint32_t((int64_t{v.raw} * max + (int64_t{1} << 29)) >> 30);
}

struct DrawCall {
  MeshView mesh;
  Affine model;
  Material material;
  Shading shading = Shading::gouraud;
  Culling culling = Culling::back;
};

struct FrameCase {
  int32_t width = 1, height = 1, band_height = 1;
  PixelFormat format = PixelFormat::rgb565;
  int32_t stride_padding = 0;  // bytes after each row of the colour band
  FrameSetup setup;            // setup.lights is pointed at `lights` for the render
  std::array<Light, max_lights> lights{};
  std::vector<DrawCall> draws;
  uint8_t scratch_share = 255;  // scratch memory as a share (of 255) of what the draws can need, at least the minimum;
                                // streamed, the share of 64 KB beyond the minimum
};

struct FrameOutcome {
  Status begin = Status::ok, end = Status::ok;
  std::vector<Status> draws;
  FrameStats stats;
  std::vector<uint8_t> color;  // the whole frame, width · bytes per pixel a row
  std::vector<uint16_t> depth;
};

namespace detail {

struct BandWatch {
  const FrameCase* frame;
  Guarded* color;
  Guarded* depth;
  Guarded* scratch;
  int32_t band_height, stride;
  int32_t next_row = 0;
  FrameOutcome* out;
};

inline void watch_band(void* user, const Band& band) {
  BandWatch& w = *static_cast<BandWatch*>(user);
  const FrameCase& c = *w.frame;
  const int32_t row_bytes = c.width * bytes_per_pixel(c.format);
  FIXEL_FUZZ_CHECK(w.color->intact() && w.depth->intact() && w.scratch->intact());
  FIXEL_FUZZ_CHECK(row_padding_intact(w.color->data(), w.band_height, w.stride, row_bytes));
  // Bands arrive in order, each band_height rows (the last one what is left), in the configured memory.
  FIXEL_FUZZ_CHECK(band.y_begin == w.next_row);
  FIXEL_FUZZ_CHECK(band.y_end == std::min(band.y_begin + w.band_height, c.height));
  FIXEL_FUZZ_CHECK(band.color->pixels == w.color->data() && band.color->width == c.width &&
                   band.color->height == band.y_end - band.y_begin && band.color->stride == w.stride &&
                   band.color->format == c.format);
  FIXEL_FUZZ_CHECK(band.depth == reinterpret_cast<const uint16_t*>(w.depth->data()));
  w.next_row = band.y_end;
  for (int32_t y = band.y_begin; y < band.y_end; ++y) {
    const size_t local = size_t(y - band.y_begin);
    std::memcpy(w.out->color.data() + size_t(y) * size_t(row_bytes), band.color->pixels + local * size_t(w.stride),
                size_t(row_bytes));
    std::memcpy(w.out->depth.data() + size_t(y) * size_t(c.width), band.depth + local * size_t(c.width),
                size_t(c.width) * 2);
  }
}

}  // namespace detail

// Renders the case in bands of band_height rows, checking memory and bands on the way and the statistics at the end.
inline FrameOutcome render_watched(const FrameCase& c, int32_t band_height, Geometry geometry = Geometry::stored) {
  const int bpp = bytes_per_pixel(c.format);
  const int32_t stride = c.width * bpp + c.stride_padding;
  uint32_t vertices = 0, triangles = 0;
  for (const DrawCall& d : c.draws) {
    vertices += d.mesh.vertex_count();
    triangles += d.mesh.triangle_count();
  }
  const bool streamed = geometry == Geometry::streamed;
  const size_t least = streamed ? min_streamed_scratch_bytes : scratch_bytes(0, 0, 0);
  const size_t most = streamed ? 65536 : scratch_bytes(vertices, triangles, triangles);
  const size_t share = least + (most - least) * c.scratch_share / 255;

  Guarded color(size_t(stride) * size_t(band_height));
  Guarded depth(2 * size_t(c.width) * size_t(band_height));
  Guarded scratch(share);
  RendererConfig config;
  config.width = c.width;
  config.height = c.height;
  config.format = c.format;
  config.band_height = band_height;
  config.color = color.data();
  config.color_stride = stride;
  config.depth = reinterpret_cast<uint16_t*>(depth.data());
  config.scratch = scratch.data();
  config.scratch_bytes = scratch.size();
  config.geometry = geometry;
  std::vector<DrawRecord> records(std::min(c.draws.size(), size_t(max_draws_limit)));  // a record for each draw
  if (!records.empty()) config.draws = records.data(), config.max_draws = int32_t(records.size());
  const auto renderer = std::make_unique<Renderer>();
  FIXEL_FUZZ_CHECK(renderer->init(config) == Status::ok);

  FrameOutcome out;
  out.color.assign(size_t(c.width) * size_t(bpp) * size_t(c.height), 0);
  out.depth.assign(size_t(c.width) * size_t(c.height), 0);
  FrameSetup setup = c.setup;
  setup.lights = c.lights.data();
  out.begin = renderer->begin_frame(setup);
  uint32_t submitted = 0;
  for (const DrawCall& d : c.draws) {
    out.draws.push_back(renderer->draw(d.mesh, d.model, d.material, d.shading, d.culling));
    if (out.draws.back() == Status::ok || out.draws.back() == Status::scratch_full) submitted += d.mesh.triangle_count();
  }
  detail::BandWatch watch{&c, &color, &depth, &scratch, band_height, stride, 0, &out};
  out.end = renderer->end_frame(detail::watch_band, &watch);
  out.stats = renderer->stats();
  FIXEL_FUZZ_CHECK(color.intact() && depth.intact() && scratch.intact());

  const FrameStats& s = out.stats;
  if (out.begin != Status::ok) {  // nothing was drawn, and every later call says so
    for (const Status d : out.draws) FIXEL_FUZZ_CHECK(d == Status::not_in_frame);
    FIXEL_FUZZ_CHECK(out.end == Status::not_in_frame && watch.next_row == 0);
    return out;
  }
  FIXEL_FUZZ_CHECK(out.end == Status::ok && watch.next_row == c.height);
  FIXEL_FUZZ_CHECK(s.bands == uint32_t((c.height + band_height - 1) / band_height));
  // Every triangle submitted ends up in exactly one of the four outcomes when every draw succeeded; the clipped
  // ones are also counted in one of them.
  const bool all_drawn = std::all_of(out.draws.begin(), out.draws.end(), [](Status d) { return d == Status::ok; });
  const uint64_t outcomes = uint64_t{s.rejected_frustum} + s.rejected_backface + s.rejected_degenerate + s.rasterized;
  FIXEL_FUZZ_CHECK(s.triangles_submitted == submitted);
  FIXEL_FUZZ_CHECK(all_drawn ? outcomes == s.triangles_submitted : outcomes <= s.triangles_submitted);
  FIXEL_FUZZ_CHECK(s.clipped <= s.triangles_submitted);
  FIXEL_FUZZ_CHECK(s.pixels_written + s.pixels_depth_rejected == s.pixels_tested);
  FIXEL_FUZZ_CHECK(s.rasterized > 0 || s.pixels_tested == 0);

  // A pixel still at the clear depth was never written, so it shows the background; every written pixel has a
  // nearer code (depth.h: every surface in range has a code below the clear value).
  const ChannelMax m = channel_max(c.format);
  const Levels background{level_of(c.setup.background.r, m.r), level_of(c.setup.background.g, m.g),
                          level_of(c.setup.background.b, m.b)};
  const Target frame{out.color.data(), c.width, c.height, c.width * bpp, c.format};
  uint64_t drawn = 0;
  for (int32_t y = 0; y < c.height; ++y)
    for (int32_t x = 0; x < c.width; ++x) {
      if (out.depth[size_t(y) * size_t(c.width) + size_t(x)] != depth_clear) {
        ++drawn;
        continue;
      }
      const Levels l = load_pixel(frame, x, y);
      FIXEL_FUZZ_CHECK(l.r == background.r && l.g == background.g && l.b == background.b);
    }
  FIXEL_FUZZ_CHECK(drawn <= s.pixels_written && (drawn == 0) == (s.pixels_written == 0));
  return out;
}

// One baked mesh in view, as the targets that draw a single mesh set it up: the camera at the origin looking down
// -Z, model = translate(0, 0, -distance) · Rz · Ry · Rx · translate(-bound centre) with the angles in 1/256 turn
// (the bound as the header states it), a directional and a point light with specular, a warm material. Returns the
// draw for the caller to choose its shading, culling and texture.
inline DrawCall mesh_in_view(FrameCase& c, const MeshView& mesh, const std::array<uint8_t, 3>& angles,
                             int32_t distance) {
  const MeshHeader& h = *mesh.header;
  c.setup.camera = {{}, make_vec3(0, 0, -q16::one_raw), make_vec3(0, q16::one_raw, 0), Angle{0x2AAAAAAB},
                    q16::from_raw(distance / 8), q16::from_raw(distance * 4)};
  c.setup.background = {q30::ratio(1, 10), q30::ratio(2, 10), q30::ratio(3, 10)};
  c.setup.light_count = 2;
  c.lights[0].vector = make_vec3(q16::one_raw, q16::one_raw, q16::one_raw);
  c.lights[0].ambient = {q30::ratio(1, 10), q30::ratio(1, 10), q30::ratio(1, 10)};
  c.lights[0].diffuse = {q30::ratio(7, 10), q30::ratio(7, 10), q30::ratio(7, 10)};
  c.lights[0].specular = {q30::ratio(1, 2), q30::ratio(1, 2), q30::ratio(1, 2)};
  c.lights[1].kind = LightKind::point;
  c.lights[1].vector = make_vec3(-distance, distance / 2, 0);
  c.lights[1].diffuse = {q30::ratio(1, 2), q30::ratio(1, 4), q30::ratio(1, 4)};
  c.lights[1].specular = {q30::ratio(1, 2), q30::ratio(1, 2), q30::ratio(1, 2)};
  DrawCall d;
  d.mesh = mesh;
  d.model = translate(make_vec3(0, 0, -distance)) * rotate_z(Angle{uint32_t{angles[2]} << 24}) *
            rotate_y(Angle{uint32_t{angles[1]} << 24}) * rotate_x(Angle{uint32_t{angles[0]} << 24}) *
            translate(-make_vec3(h.bound_center[0], h.bound_center[1], h.bound_center[2]));
  d.material.ambient = d.material.diffuse = {q30::one(), q30::ratio(3, 4), q30::ratio(45, 100)};
  d.material.specular = {q30::ratio(1, 2), q30::ratio(1, 2), q30::ratio(1, 2)};
  return d;
}

// A mesh built in code, baked and validated as a file's would be: for the targets that draw meshes their input does
// not hold.
inline platform::BakedMeshFile bake_in_memory(const host::HostMesh& mesh, const std::string& name) {
  const std::vector<uint8_t> blob = host::bake_mesh(mesh, name);
  return {blob.data(), blob.size(), name};
}

// How `texture` is sampled, from three bits: filter (bit 0: bilinear), wrap (bit 1: clamp), mipmaps (bit 2).
inline Texturing texturing_of(const TextureView* texture, uint32_t bits) {
  return {texture, (bits & 1) != 0 ? TextureFilter::bilinear : TextureFilter::nearest,
          (bits & 2) != 0 ? TextureWrap::clamp : TextureWrap::repeat, (bits & 4) != 0};
}

// A texture for the targets whose input holds none: texture_gen.h's test card (every texel's neighbourhood
// distinct, so a wrong texel changes the frame), 16 × 16 rgb565 with its 5 levels.
inline const TextureView& test_texture() {
  static const platform::BakedTextureFile file = [] {
    const std::vector<uint8_t> blob =
        host::bake_texture(host::make_test_card(16), TexelFormat::rgb565, true, "test-card");
    return platform::BakedTextureFile(blob.data(), blob.size(), "test-card");
  }();
  return file.view();
}


namespace detail {

// The same frame two ways: the same bits and statistics (but for the band count and the vertex counts, which
// streamed geometry counts each time it transforms one).
inline void check_same(const FrameOutcome& a, const FrameOutcome& b) {
  FIXEL_FUZZ_CHECK(a.begin == b.begin && a.end == b.end && a.draws == b.draws);
  const FrameStats& s = a.stats;
  const FrameStats& t = b.stats;
  FIXEL_FUZZ_CHECK(s.triangles_submitted == t.triangles_submitted && s.rejected_frustum == t.rejected_frustum &&
                   s.rejected_backface == t.rejected_backface && s.rejected_degenerate == t.rejected_degenerate &&
                   s.clipped == t.clipped && s.rasterized == t.rasterized);
  FIXEL_FUZZ_CHECK(s.pixels_tested == t.pixels_tested && s.pixels_written == t.pixels_written);
  FIXEL_FUZZ_CHECK(a.color == b.color);
  FIXEL_FUZZ_CHECK(a.depth == b.depth);
}

}  // namespace detail

// Renders the case at its band height and, if that is not the whole frame, again in one band, and streamed at its
// band height: same bits, same statistics, wherever the stored frame had the scratch memory it needed.
inline FrameOutcome check_frame(const FrameCase& c) {
  FrameOutcome banded = render_watched(c, c.band_height);
  const FrameOutcome whole = c.band_height == c.height ? banded : render_watched(c, c.height);
  if (c.band_height != c.height) detail::check_same(banded, whole);
  const FrameOutcome streamed = render_watched(c, c.band_height, Geometry::streamed);
  if (std::none_of(whole.draws.begin(), whole.draws.end(), [](Status d) { return d == Status::scratch_full; }))
    detail::check_same(streamed, whole);
  return banded;
}

}  // namespace fixel::fuzz
