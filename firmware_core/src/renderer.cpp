// SPDX-License-Identifier: MIT
// Renderer: the pipeline's driver. Data flows one way:
//   mesh → vertex stage (transform.h, shade.h) → triangle stage (cull.h, clip.h) → bins → bands (raster.h,
//   depth.h, target.h) → the caller's sink.
//
// Scratch memory layout for a frame (stored geometry): frame vertices grow up from the start, the bins' counts sit at
// the end and triangle records grow down from below them; end_frame() bins triangles in what is left between.
#include "fixel/renderer.h"

namespace fixel {

// A triangle after the triangle stage: indices of its frame vertices, its flat colour (flat shading) and the bands
// it touches (none when last_band < first_band: it covers no pixel row, and is not binned). Its draw is the last
// whose first_triangle it is not below: a draw's triangles are recorded together.
struct Renderer::Triangle {
  uint32_t v[3];
  int32_t flat[3];
  uint16_t first_band, last_band;
  bool empty() const { return last_band < first_band; }
};
static_assert(sizeof(Renderer::Triangle) == triangle_record_bytes, "renderer.h's scratch_bytes() counts 28 bytes");

namespace {

constexpr uint32_t clipped_vertex = 0xFFFFFFFFu;  // a vertex made by clipping, which has no mesh index
constexpr uint16_t vertex_lit = 1u << 0;          // Gouraud colour computed
constexpr uint16_t vertex_projected = 1u << 1;    // screen position valid
constexpr uint16_t vertex_transformed = 1u << 2;  // eye and clip position, outcode valid
constexpr uint16_t vertex_rewritten = 1u << 3;    // attributes rewritten for the rasterizer (project_attributes)

// The attributes a vertex carries (raster.h's FrameVertex): the shading's, then a textured draw's (s, t).
int attribute_count(Shading s, bool colors, bool textured) {
  const int shading = s == Shading::flat ? 0 : s == Shading::gouraud || textured || !colors ? 3 : 6;
  return shading + (textured ? 2 : 0);
}

// A vertex's eye position, which its clip position holds: x and y, and z = −w.
vec3 eye_position(const FrameVertex& v) { return {v.v.clip.x, v.v.clip.y, q16::from_raw(-v.v.clip.w.raw)}; }

int32_t levels_q20(q30 v, int32_t max) { return saturate32(round_shift(int64_t{v.raw} * max, 30 - color_fraction_bits)); }

uint32_t to_level(q30 v, int32_t max) { return uint32_t(round_shift(int64_t{v.raw} * max, 30)); }

// The first row value by value, the others copied from it: a row-sized copy, where one memset of the whole band
// would be a byte-counted `rep stosb` on x86 (and no faster on small cores).
void clear_depth(uint16_t* depth, int32_t width, int32_t rows) {
  for (int32_t x = 0; x < width; ++x) depth[x] = depth_clear;
  const size_t row_bytes = size_t(width) * sizeof(uint16_t);
  for (int32_t y = 1; y < rows; ++y) __builtin_memcpy(depth + size_t(y) * size_t(width), depth, row_bytes);
}

}  // namespace

const char* status_text(Status s) {
  switch (s) {
    case Status::ok: return "ok";
    case Status::bad_config: return "bad renderer configuration";
    case Status::bad_camera: return "bad camera";
    case Status::not_in_frame: return "call out of frame order";
    case Status::too_many_draws: return "too many draws in one frame";
    case Status::scratch_full: return "scratch memory full";
    case Status::bad_texture: return "textured draw of a mesh without texture coordinates";
  }
  return "unknown status";
}

FrameStats& FrameStats::operator+=(const FrameStats& o) {
  vertices_transformed += o.vertices_transformed;
  vertices_lit += o.vertices_lit;
  triangles_submitted += o.triangles_submitted;
  rejected_frustum += o.rejected_frustum;
  rejected_backface += o.rejected_backface;
  rejected_degenerate += o.rejected_degenerate;
  clipped += o.clipped;
  rasterized += o.rasterized;
  pixels_tested += o.pixels_tested;
  pixels_written += o.pixels_written;
  pixels_depth_rejected += o.pixels_depth_rejected;
  rows += o.rows;
  bands += o.bands;
  return *this;
}

Status Renderer::init(const RendererConfig& c) {
  ready_ = false;
  const int bpp = bytes_per_pixel(c.format);
  if (c.width < 1 || c.height < 1 || c.width > max_target_size || c.height > max_target_size) return Status::bad_config;
  if (!pixel_format_compiled(c.format)) return Status::bad_config;
  if (c.band_height < 1 || c.band_height > c.height) return Status::bad_config;
  if (c.color == nullptr || c.depth == nullptr || c.scratch == nullptr) return Status::bad_config;
  if (c.draws != nullptr ? c.max_draws < 1 || c.max_draws > max_draws_limit : c.max_draws != 0)
    return Status::bad_config;
  if (c.color_stride < c.width * bpp) return Status::bad_config;
  if ((reinterpret_cast<uintptr_t>(c.scratch) & 7u) != 0 || (reinterpret_cast<uintptr_t>(c.depth) & 1u) != 0)
    return Status::bad_config;
  const int32_t bands = band_count(c.height, c.band_height);
  if (c.geometry == Geometry::streamed) {  // at least the smallest cache (finish_geometry() sizes it)
    if (c.scratch_bytes < min_streamed_scratch_bytes) return Status::bad_config;
  } else if (c.scratch_bytes < scratch_bytes(0, 0, 0, bands)) {
    return Status::bad_config;
  }
  config_ = c;
  draws_ = c.draws != nullptr ? c.draws : &own_draw_;
  max_draws_ = c.draws != nullptr ? c.max_draws : 1;
  bands_ = bands;
  band_divisor_ = Divisor::of(static_cast<uint32_t>(c.band_height));
  // Stored: the bins' counts at the top of the scratch memory, the records below them; both stay put while draws
  // add vertices, so recording a triangle counts it into its first band's bin. The end is kept, not derived per
  // record (a division: x86-64 −20 k instructions a frame standard, −46 k bands16). Streamed geometry has neither
  // (its scratch, which may be smaller than the counts, is the vertex cache).
  uint8_t* const scratch_end = static_cast<uint8_t*>(c.scratch) + (c.scratch_bytes & ~size_t{3});
  bin_counts_ = c.geometry == Geometry::stored ? reinterpret_cast<uint32_t*>(scratch_end) - (size_t(bands) + 1)
                                               : nullptr;
  records_end_ = reinterpret_cast<Triangle*>(bin_counts_);
  ready_ = true;
  in_frame_ = false;
  binned_ = false;
  return Status::ok;
}

bool Renderer::projected_vertex(int draw, uint32_t vertex, ScreenPos& out) const {
  if (config_.geometry == Geometry::streamed) return false;  // kept only while their bands lasted
  if (draw < 0 || draw >= draw_count_ || vertex >= draws_[draw].mesh.vertex_count()) return false;
  const FrameVertex& v = vertices()[draws_[draw].base + vertex];
  if ((v.flags & vertex_projected) == 0) return false;
  out = v.screen;
  return true;
}

FrameVertex* Renderer::vertices() const { return static_cast<FrameVertex*>(config_.scratch); }

Renderer::Triangle* Renderer::triangle(uint32_t i) const { return records_end_ - 1 - i; }

size_t Renderer::free_bytes() const {
  // What is held back for end_frame()'s binning counts as used: 3 words a triangle (the bins' counts, a word a band
  // and one more, sit above the records).
  const size_t used = size_t{vertex_count_} * sizeof(FrameVertex) +
                      size_t{triangle_count_} * (sizeof(Triangle) + binning_bytes_per_triangle);
  const size_t usable = size_t(reinterpret_cast<uint8_t*>(records_end_) - static_cast<uint8_t*>(config_.scratch));
  return used > usable ? 0 : usable - used;
}

Status Renderer::begin_frame(const FrameSetup& s) {
  if (!ready_ || in_frame_) return Status::not_in_frame;
  const Camera& cam = s.camera;
  const uint32_t half_turn = 1u << 31;
  if (cam.fovy.turns == 0 || cam.fovy.turns >= half_turn || cam.near.raw <= 0 || cam.far <= cam.near ||
      (int64_t{cam.far.raw} >> 20) > cam.near.raw || cam.eye == cam.target || s.light_count < 0 ||
      s.light_count > max_lights)
    return Status::bad_camera;
  setup_ = s;
  view_ = make_view(cam.eye, cam.target, cam.up);
  projection_ = make_projection(cam.fovy, config_.width, config_.height, cam.near, cam.far);
  guard_ = make_guard_band(config_.width, config_.height);
  frustum_in_range_ = frustum_within(projection_, int64_t{1} << 30);
  depth_ = make_depth_params(cam.near, cam.far);
  const ChannelMax m = channel_max(config_.format);
  background_ = {to_level(s.background.r, m.r), to_level(s.background.g, m.g), to_level(s.background.b, m.b)};
  stats_ = FrameStats{};
  draw_count_ = 0;
  vertex_count_ = 0;
  triangle_count_ = 0;
  if (bin_counts_ != nullptr)
    for (int32_t b = 0; b < bands_; ++b) bin_counts_[b] = 0;
  in_frame_ = true;
  binned_ = false;
  return Status::ok;
}

void Renderer::light_vertex(const Draw& d, FrameVertex& fv, uint32_t i) const {
  const int16_t* n = d.mesh.normals + 3 * size_t{i};
  int64_t t[3];
  for (int r = 0; r < 3; ++r)  // Q1.30 matrix times Q1.14 normal, back to Q1.30: |sum| < sqrt(3) · 2^30
    t[r] = round_shift(int64_t{d.normals.m[r][0].raw} * n[0] + int64_t{d.normals.m[r][1].raw} * n[1] +
                           int64_t{d.normals.m[r][2].raw} * n[2],
                       14);
  const unit3 normal = normalize64(t[0], t[1], t[2]);
  const ChannelMax m = channel_max(config_.format);
  if (d.raster.shade == nullptr) {  // Gouraud: light now, keep the colour
    const vec3 eye = eye_position(fv);
    const SurfacePoint p{{eye.x.raw, eye.y.raw, eye.z.raw}, 0};
    const uint8_t* const own[1] = {d.mesh.colors ? d.mesh.colors + 4 * size_t{i} : nullptr};
    const Rgb tint = d.mesh.colors ? vertex_color_mean(own, 1) : Rgb{};
    const Rgb c = shade(d.shade, normal, p, d.mesh.colors ? &tint : nullptr);
    fv.v.attr[0] = levels_q20(c.r, m.r);
    fv.v.attr[1] = levels_q20(c.g, m.g);
    fv.v.attr[2] = levels_q20(c.b, m.b);
  } else {  // Phong: keep the normal (and vertex colour) for the pixels
    fv.v.attr[0] = normal.x.raw;
    fv.v.attr[1] = normal.y.raw;
    fv.v.attr[2] = normal.z.raw;
    if (d.mesh.colors && d.uv_slot < 0)  // a texture takes the vertex colour's place
      for (int c = 0; c < 3; ++c)  // c / 255 in Q1.30, interpolated in screen space like Gouraud colours
        fv.v.attr[3 + c] = saturate32(round_div(int64_t{d.mesh.colors[4 * size_t{i} + size_t(c)]} << 30, 255));
  }
  fv.flags |= vertex_lit;
}

// A mesh vertex's texture coordinates as a frame vertex carries them in clip space: scaled by 2^uv_shift (raster.h).
// Read only where a vertex is clipped or projected for the rasterizer, not with every transform.
void Renderer::load_uv(const Draw& d, ClipVertex& v, uint32_t mesh_index) const {
  for (int c = 0; c < 2; ++c)
    v.attr[d.uv_slot + c] = d.mesh.uvs[2 * size_t{mesh_index} + size_t(c)] * (int32_t{1} << d.raster.texture.uv_shift);
}

// A texture's (s, t)·near/w, linear in screen space (raster.h), from the mesh's coordinates (mesh vertices) or the
// clipped ones.
void Renderer::project_uv(const Draw& d, FrameVertex& fv, uint32_t mesh_index) const {
  if (mesh_index != clipped_vertex) load_uv(d, fv.v, mesh_index);
  for (int c = d.uv_slot; c < d.uv_slot + 2; ++c)
    fv.v.attr[c] = saturate32(round_shift(int64_t{fv.v.attr[c]} * fv.screen.s, 31));
}

// What the rasterizer interpolates in screen space, from a projected vertex's attributes: Phong's N·s and p/w, a
// texture's coordinates. Inlined: a call per vertex for the two tests cost Phong 9 k instructions a frame (x86-64).
[[gnu::always_inline]] inline void Renderer::project_attributes(const Draw& d, FrameVertex& fv,
                                                                uint32_t mesh_index) const {
  if (d.uv_slot >= 0) project_uv(d, fv, mesh_index);
  if (d.shading == Shading::phong) project_phong(fv);
}

void Renderer::project_phong(FrameVertex& fv) const {
  // N·s (Q1.30) and p/w (Q11.20): linear in screen space, see raster.h. p/w takes the place of the clip position's
  // x and y, which a projected vertex no longer needs.
  const uint32_t s = fv.screen.s;
  for (int c = 0; c < 3; ++c) fv.v.attr[c] = saturate32(round_shift(int64_t{fv.v.attr[c]} * s, 31));
  const Divisor w = Divisor::of(static_cast<uint32_t>(fv.v.clip.w.raw));
  const uint64_t limit = uint64_t{w.d} << 31;  // |p/w| below 2^11, as Q11.20 holds; beyond it saturates
  q16* const positions[2] = {&fv.v.clip.x, &fv.v.clip.y};
  for (q16* c : positions) {
    const int64_t a = int64_t{c->raw} * (int64_t{1} << phong_position_bits);
    const uint64_t magnitude = a < 0 ? uint64_t(-a) : uint64_t(a);
    *c = q16::from_raw(magnitude >= limit ? (a < 0 ? int32_min : int32_max) : saturate32(round_divide(a, w)));
  }
}

bool Renderer::add_triangle(uint32_t i0, uint32_t i1, uint32_t i2, const int32_t flat[3]) {
  if (triangle_room_ == 0) return false;
  --triangle_room_;
  Triangle* t = triangle(triangle_count_++);
  t->v[0] = i0;
  t->v[1] = i1;
  t->v[2] = i2;
  for (int c = 0; c < 3; ++c) t->flat[c] = flat[c];
  t->first_band = t->last_band = 0;
  if (bands_ > 1) bin_range(*t);  // a full frame is not binned: the rasterizer skips rows outside it itself
  return true;
}

// The bands a triangle's rows reach, or none (empty()) when it reaches no row of the frame.
void Renderer::bin_range(Triangle& t) {
  const FrameVertex* fv = vertices();
  int32_t ymin = fv[t.v[0]].screen.y, ymax = ymin;
  for (const uint32_t i : t.v) {
    ymin = fv[i].screen.y < ymin ? fv[i].screen.y : ymin;
    ymax = fv[i].screen.y > ymax ? fv[i].screen.y : ymax;
  }
  const int32_t first = row_at_or_below(ymin);
  const int32_t last = row_at_or_below(ymax) - 1;
  const int32_t lo = first < 0 ? 0 : first;
  const int32_t hi = last >= config_.height ? config_.height - 1 : last;
  if (lo > hi) {
    t.first_band = 1;
    t.last_band = 0;
    return;
  }
  t.first_band = static_cast<uint16_t>(band_divisor_.floor(uint32_t(lo)));
  t.last_band = static_cast<uint16_t>(band_divisor_.floor(uint32_t(hi)));
  ++bin_counts_[t.first_band];
}

// How many more triangles fit beside the frame's vertices: taken once a draw has reserved its vertices, and again
// when clipping adds some, so that recording a triangle is a count down.
void Renderer::count_triangle_room() {
  triangle_room_ = uint32_t(free_bytes() / (sizeof(Triangle) + binning_bytes_per_triangle));
}

namespace {

// The bounding sphere in eye space: its centre moved by the model-view, its radius stretched by at most
// stretch_bound() and allowed 4 steps for the rounding of the centre and of each vertex; radius −1 for an unbounded
// mesh, which is tested triangle by triangle.
EyeSphere mesh_sphere(const mat4& mv, const MeshHeader& h) {
  if (h.bound_radius == mesh_unbounded) return {{}, q16::from_raw(-1)};
  const vec3 c = transform_point(mv, make_vec3(h.bound_center[0], h.bound_center[1], h.bound_center[2]));
  const int64_t stretched = (int64_t{h.bound_radius} * stretch_bound(mv).raw + 0xFFFF) >> 16;
  return {c, q16::from_raw(saturate32(stretched + 4))};
}

SphereSide mesh_side(const Projection& projection, const EyeSphere& bound) {
  return bound.radius.raw < 0 ? SphereSide::crossing : classify_sphere(projection, bound.center, bound.radius);
}

}  // namespace

Renderer::Draw& Renderer::start_draw(const MeshView& mesh, const Affine& mv, const mat4& mv_q16,
                                     const Material& material, Shading shading, Culling culling) {
  Draw& d = draws_[draw_count_];
  d.mesh = mesh;
  d.shading = shading;
  d.culling = culling;
  ++draw_count_;
  d.base = vertex_count_;
  d.first_triangle = triangle_count_;
  d.transform = mesh_transform(mv, *mesh.header);
  d.cone = make_cone_test(mv_q16, culling);
  d.stretch = stretch_bound(mv_q16);
  d.normals = normal_matrix(mv_q16);
  d.shade = make_shade_context(setup_.lights, setup_.light_count, view_, material, setup_.camera.near);
  d.raster.depth = depth_;
  d.raster.shade = shading == Shading::phong ? &d.shade : nullptr;
  const Texturing& tex = material.texture;
  d.uv_slot = tex.texture == nullptr ? -1 : shading == Shading::flat ? 0 : 3;
  d.rewrites = tex.texture != nullptr || shading == Shading::phong;
  Texel texel = Texel::none;
  if (tex.texture != nullptr) {
    d.raster.texture = make_texture_sampler(tex, mesh.uv_bits);
    texel = tex.filter == TextureFilter::nearest ? Texel::nearest : Texel::bilinear;
  }
  d.rasterizer = select_rasterizer(shading, config_.format, setup_.dither, mesh.colors != nullptr, texel);
  return d;
}

// A vertex when a triangle first needs it: eye space, clip space, its outcode (none needed when its cluster or
// mesh is inside the frustum) and, where it needs no clipping, its screen position.
// Inlined into the triangle stage: a call per vertex cost 16 instructions of its 170 (x86-64).
template <bool MayClip>
[[gnu::always_inline]] inline void Renderer::transform_vertex(const Draw& d, FrameVertex& v, uint32_t i,
                                                              FrameStats& stats) const {
  const EyePoint moved = transform_quantized(d.transform, d.mesh.positions + 3 * size_t{i});
  // A vertex of a mesh or cluster inside the frustum is within Q15.16's range already when the frustum is.
  const EyePoint precise = MayClip || !frustum_in_range_ ? held(moved) : moved;
  const vec3 eye = to_vec3(precise);
  v.v.clip = to_clip(eye);
  v.outcode = MayClip ? outcode(projection_, guard_, v.v.clip) : 0;
  v.flags = vertex_transformed;
  if ((v.outcode & outcodes_clip) == 0) {
    v.screen = to_screen(projection_, precise);
    v.flags = vertex_transformed | vertex_projected;
  }
  ++stats.vertices_transformed;
}

// Flat shading's colour: the face normal from the eye positions, lit at the centroid with the corners' mean colour.
void Renderer::flat_color(const Draw& d, const FrameVertex* const tv[3], const uint32_t idx[3], int32_t flat[3]) const {
  int64_t p[3][3];
#pragma GCC unroll 3
  for (int k = 0; k < 3; ++k) {
    const vec3 eye = eye_position(*tv[k]);
    p[k][0] = eye.x.raw;
    p[k][1] = eye.y.raw;
    p[k][2] = eye.z.raw;
  }
  const int64_t e1[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
  const int64_t e2[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
  // Edges are below 2^32 (Q15.16 differences): two bits off each keeps every cross-product term below 2^61;
  // only the direction matters.
  const int64_t a[3] = {e1[0] >> 2, e1[1] >> 2, e1[2] >> 2}, b[3] = {e2[0] >> 2, e2[1] >> 2, e2[2] >> 2};
  const unit3 normal = normalize64(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
  const SurfacePoint centroid{{(p[0][0] + p[1][0] + p[2][0]) / 3, (p[0][1] + p[1][1] + p[2][1]) / 3,
                               (p[0][2] + p[1][2] + p[2][2]) / 3},
                              0};
  const uint8_t* colors = d.mesh.colors;
  Rgb tint{};
  if (colors) {
    const uint8_t* const corners[3] = {colors + 4 * size_t{idx[0]}, colors + 4 * size_t{idx[1]},
                                       colors + 4 * size_t{idx[2]}};
    tint = vertex_color_mean(corners, 3);  // the colour at the centroid (docs/pipeline.md)
  }
  const Rgb c = shade(d.shade, normal, centroid, colors ? &tint : nullptr);
  const ChannelMax m = channel_max(config_.format);
  flat[0] = levels_q20(c.r, m.r);
  flat[1] = levels_q20(c.g, m.g);
  flat[2] = levels_q20(c.b, m.b);
}

// A triangle crossing the near plane or the guard band, clipped to a polygon (out: room for max_clip_vertices):
// its vertex count, or 0 when nothing is left. A corner the clip stage kept is where the triangle's own vertex is,
// from its Q31.32 eye position.
int Renderer::clip_polygon(const Draw& d, const FrameVertex* const tv[3], const uint32_t idx[3], uint16_t planes,
                           FrameVertex* out, FrameStats& stats) const {
  ++stats.clipped;
  ClipVertex in[3] = {tv[0]->v, tv[1]->v, tv[2]->v};
  if (d.uv_slot >= 0)
    for (int k = 0; k < 3; ++k) load_uv(d, in[k], idx[k]);
  ClippedVertex clipped[max_clip_vertices];
  // Gouraud's colours (attributes 0-2) and Phong's vertex colours (3-5) are linear in screen space; texture
  // coordinates in clip space.
  const bool phong_colors = d.shading == Shading::phong && d.mesh.colors != nullptr && d.uv_slot < 0;
  const uint16_t screen_linear = d.shading == Shading::gouraud ? 0x7 : phong_colors ? 0x38 : 0;
  const int attrs = attribute_count(d.shading, d.mesh.colors != nullptr, d.uv_slot >= 0);
  const int n = clip_triangle(in, clipped, planes, projection_, guard_, attrs, screen_linear);
  if (n < 3) {
    ++stats.rejected_frustum;
    return 0;
  }
  for (int k = 0; k < n; ++k) {
    FrameVertex& v = out[k];
    v.v = clipped[k].vertex;
    v.outcode = 0;
    v.screen = clipped[k].corner >= 0 ? tv[clipped[k].corner]->screen : to_screen(projection_, v.v.clip);
    v.flags = vertex_projected | vertex_lit;
  }
  return n;
}

// A clipped polygon as a fan, each piece culled again by its own winding and handed to emit(k) (the piece 0, k,
// k + 1), which returns false when the frame is full.
template <class Emit>
bool Renderer::emit_fan(const Draw& d, const FrameVertex* polygon, int n, FrameStats& stats, Emit emit) const {
  bool drawn = false, any_culled = false;
  for (int k = 1; k + 1 < n; ++k) {
    const int64_t piece = screen_area2(polygon[0].screen.x, polygon[0].screen.y, polygon[k].screen.x,
                                       polygon[k].screen.y, polygon[k + 1].screen.x, polygon[k + 1].screen.y);
    if (piece == 0) continue;
    if (culled(d.culling, piece)) {
      any_culled = true;
      continue;
    }
    if (!emit(k)) return false;
    drawn = true;
  }
  if (drawn)
    ++stats.rasterized;
  else if (any_culled)
    ++stats.rejected_backface;
  else
    ++stats.rejected_degenerate;
  return true;
}

// Stored geometry: the frame's vertices in the scratch memory, one per mesh vertex of each draw, and a record per
// triangle for the bands to rasterize.
class Renderer::StoredGeometry {
 public:
  StoredGeometry(Renderer& r, const Draw& d) : r_(r), vertices_(r.vertices() + d.base) {}
  FrameStats& counts() { return r_.stats_; }
  FrameStats& work() { return r_.stats_; }
  SphereSide side(const Draw& d, uint32_t k) const { return r_.cluster_side(d, k, r_.cluster_bound(d, k), r_.stats_); }
  void vertices(const uint32_t idx[3], FrameVertex* tv[3]) {
    for (int k = 0; k < 3; ++k) tv[k] = &vertices_[idx[k]];
  }
  static bool touches(const FrameVertex* const[3]) { return true; }
  static void cluster_done(const Draw&, uint32_t) {}
  Status triangle(const Draw& d, FrameVertex* const[3], const uint32_t idx[3], const int32_t flat[3]) {
    const bool fits = r_.add_triangle(d.base + idx[0], d.base + idx[1], d.base + idx[2], flat);
    return fits ? Status::ok : Status::scratch_full;
  }
  // The polygon's vertices are added to the frame, its pieces recorded.
  Status clipped(const Draw& d, const FrameVertex* const tv[3], const uint32_t idx[3], uint16_t planes,
                 const int32_t flat[3]) {
    FrameVertex polygon[max_clip_vertices];
    const int n = r_.clip_polygon(d, tv, idx, planes, polygon, r_.stats_);
    if (n == 0) return Status::ok;
    if (r_.free_bytes() <
        size_t(n) * sizeof(FrameVertex) + size_t(n - 2) * (sizeof(Triangle) + binning_bytes_per_triangle))
      return Status::scratch_full;
    const uint32_t first = r_.vertex_count_;
    for (int k = 0; k < n; ++k) r_.vertices()[r_.vertex_count_++] = polygon[k];
    r_.count_triangle_room();
    const bool fits = r_.emit_fan(d, polygon, n, r_.stats_, [&](int k) {
      return r_.add_triangle(first, first + uint32_t(k), first + uint32_t(k) + 1, flat);
    });
    return fits ? Status::ok : Status::scratch_full;
  }

 private:
  Renderer& r_;
  FrameVertex* vertices_;
};

namespace {

// A line of constant screen y through the eye, at the row boundary y (pixels): the plane p11·y_eye = k·w with
// k = (height − 2y) / height in Q16 (truncated: the line moves by under 2^-16 of the half height), and the length
// of its normal (p11, −k), rounded up in Q16 as classify_sphere's side planes are.
struct RowLine {
  int64_t k = 0, norm = 0;
  bool used = false;
};

RowLine row_line(const Projection& p, int32_t y) {
  const int32_t k = (p.height - 2 * y) * 65536 / p.height;  // |height − 2y| <= height + 2: the product below 2^29
  const int64_t p11 = p.p11.raw;
  return {k, int64_t{isqrt64(uint64_t(p11 * p11) + uint64_t(int64_t{k} * k))} + 1, true};
}

// p11·y − k·w of the centre (Q32, below 2^63 as in classify_sphere) against the radius times the normal's length:
// the sphere lies entirely above the line (every point's screen y smaller), or entirely below it.
int64_t line_offset(const Projection& p, const RowLine& l, const EyeSphere& s) {
  return int64_t{p.p11.raw} * s.center.y.raw + l.k * s.center.z.raw;  // w = −z
}
bool above(const Projection& p, const RowLine& l, const EyeSphere& s) {
  return line_offset(p, l, s) > int64_t{s.radius.raw} * l.norm;
}
bool below(const Projection& p, const RowLine& l, const EyeSphere& s) {
  return line_offset(p, l, s) < -int64_t{s.radius.raw} * l.norm;
}

// Where the lines do not tell: an unbounded sphere (radius −1), or one whose triangles may be clipped, as it reaches
// the near plane or past the guard band (|x| = kx·w, |y| = ky·w: planes through the eye like the frustum's sides).
// A clipped polygon's new vertices are interpolated in Q15.16 eye space, and close to the eye a step of it is many
// pixels on screen: the sphere no longer bounds where they land.
struct ClipReach {
  const Projection* projection;
  const GuardBand* guard;
  int64_t x_norm, y_norm;  // |(p00, kx)| and |(p11, ky)| in Q16, rounded up
  bool everywhere(const EyeSphere& s) const {
    const int64_t w = -int64_t{s.center.z.raw}, r = s.radius.raw;
    if (r < 0 || w - r < projection->near.raw) return true;
    const int64_t x = int64_t{projection->p00.raw} * s.center.x.raw, y = int64_t{projection->p11.raw} * s.center.y.raw;
    // kx·w − |p00·x| against r·|(p00, kx)|, in Q32: each below 2^62 (kx < 2^21, |w| < 2^31; cull.cpp's bounds).
    return guard->kx.raw * w - (x < 0 ? -x : x) < r * x_norm || guard->ky.raw * w - (y < 0 ? -y : y) < r * y_norm;
  }
};

ClipReach clip_reach(const Projection& p, const GuardBand& g) {
  auto norm = [](int64_t a, int64_t b) { return int64_t{isqrt64(uint64_t(a * a) + uint64_t(b * b))} + 1; };
  return {&p, &g, norm(p.p00.raw, g.kx.raw), norm(p.p11.raw, g.ky.raw)};
}

// Which spheres a band's triangles can come from: not entirely above a line a pixel above its first row, nor
// entirely below one a pixel below its last (the first band tests no line above, the last none below, so every
// sphere reaches some band, and the bands it reaches are consecutive). The pixel covers a vertex's rounding many
// times over: a triangle whose vertices all lie above the band's first row centre, or below its last, has no row
// in it. A sphere whose triangles may be clipped reaches every band (ClipReach). `first`: the band is the first the
// sphere reaches, which is when it lies entirely below the line a pixel below the band before.
struct BandLines {
  const ClipReach* clip;
  RowLine top, bottom, before;
  bool reaches(const EyeSphere& s, bool& first) const {
    if (clip->everywhere(s)) return true;
    const Projection& p = *clip->projection;
    const bool in = !(top.used && above(p, top, s)) && !(bottom.used && below(p, bottom, s));
    first = in && (!before.used || below(p, before, s));
    return in;
  }
};

// The first band a sphere reaches, and the last, by bisection over the bands' lines (top[b], bottom[b]; the first
// band's top and the last band's bottom unused), as BandLines::reaches() decides band by band.
int32_t first_band_reached(const Projection& p, const RowLine* bottom, int32_t bands, const EyeSphere& s) {
  int32_t lo = 0, hi = bands - 1;
  while (lo < hi) {
    const int32_t mid = (lo + hi) / 2;
    if (below(p, bottom[mid], s))
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo;
}

int32_t last_band_reached(const Projection& p, const RowLine* top, int32_t first, int32_t bands, const EyeSphere& s) {
  int32_t lo = first, hi = bands - 1;
  while (lo < hi) {
    const int32_t mid = (lo + hi + 1) / 2;
    if (above(p, top[mid], s))
      hi = mid - 1;
    else
      lo = mid;
  }
  return lo;
}

BandLines band_lines(const ClipReach& clip, int32_t y_begin, int32_t y_end) {
  const Projection& p = *clip.projection;
  BandLines lines{&clip, {}, {}, {}};
  if (y_begin > 0) {
    lines.top = row_line(p, y_begin - 1);
    lines.before = row_line(p, y_begin + 1);
  }
  if (y_end < p.height) lines.bottom = row_line(p, y_end + 1);
  return lines;
}

}  // namespace

// Streamed geometry's table for the frame, at the end of the scratch memory when it fits beside the smallest cache:
// the lines above and below each band, then each cluster's bands, so that a band looks its clusters up (two
// compares) instead of moving and testing their spheres. Clusters outside the frustum or facing away are counted
// here, once.
struct Renderer::ClusterReach {
  uint16_t first_band, last_band;  // the bands its sphere reaches; none when first_band > last_band (culled)
  bool inside;                      // inside the frustum: its vertices need no outcodes
};

// Streamed geometry, one band: the clusters whose spheres reach the band's rows (BandLines), their vertices through
// the worker's cache, their triangles rasterized into the band as they come, in submission order as the stored
// frame draws them. A cluster's triangles are counted in the first band it reaches.
//
// The cache is direct-mapped by mesh vertex index (the baker numbers a mesh's vertices in the order its clusters
// first use them, so a cluster's vertices mostly take distinct entries), tagged with the vertex and its draw; a
// vertex of a triangle whose entry another vertex of the same triangle holds takes one of the 3 spare entries, which
// keep nothing. Phong's cached vertices are rewritten for the rasterizer when first drawn (project_phong), so a
// clipped triangle's corners are transformed and lit again from the mesh: the same bits, for a rare case.
//
// A worker that draws every band in order (end_frame()'s) also narrows the table as it goes: in a cluster's first
// band it sees every triangle the cluster keeps, and where none was clipped, the last row those reach ends the
// cluster's bands (the sphere is looser, and a cluster its cone did not drop may keep no triangle at all).
class Renderer::StreamedGeometry {
 public:
  StreamedGeometry(const Renderer& r, BandWorker& w, const BandBuffers& band, const BandLines& lines,
                   int32_t band_index)
      : r_(r), w_(w), band_(band), lines_(lines), band_index_(band_index),
        narrows_(r.reach_ != nullptr && w.claim == nullptr && w.first == 0 && w.step == 1) {
    entries_ = reinterpret_cast<FrameVertex*>(w.lists);
    tags_ = reinterpret_cast<uint32_t*>(entries_ + r.cache_entries_ + cache_spare_entries);
    slots_ = Modulus::of(r.cache_entries_);
  }
  void start_draw(uint32_t draw) { draw_tag_ = draw << 24; }
  FrameStats& counts() { return *counts_; }
  FrameStats& work() { return w_.geometry; }
  // From the frame's table where there is one, else tested here; counted in the cluster's first band.
  SphereSide side(const Draw& d, uint32_t k) {
    if (const ClusterReach* table = r_.reach_) {
      const ClusterReach& c = table[d.reach_base + k];
      if (band_index_ < c.first_band || band_index_ > c.last_band) return SphereSide::outside;
      const bool first = band_index_ == c.first_band;
      counts_ = first ? &w_.geometry : &discarded_;
      narrowing_ = narrows_ && first;
      lowest_ = int32_min;
      return c.inside ? SphereSide::inside : SphereSide::crossing;
    }
    const EyeSphere sphere = r_.cluster_bound(d, k);
    bool first = band_index_ == 0;
    if (!lines_.reaches(sphere, first)) return SphereSide::outside;
    counts_ = first ? &w_.geometry : &discarded_;
    return r_.cluster_side(d, k, sphere, *counts_);
  }
  void vertices(const uint32_t idx[3], FrameVertex* tv[3]) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t tag = draw_tag_ | idx[k];
      const uint32_t slot = slots_.of_value(idx[k]);  // a run of numbers shorter than the cache: distinct entries
      FrameVertex* e = &entries_[slot];
      if (tags_[slot] != tag) {
        if ((k > 0 && tv[0] == e) || (k > 1 && tv[1] == e)) {  // held by another vertex of the triangle
          e = &entries_[r_.cache_entries_ + uint32_t(k)];
        } else {
          tags_[slot] = tag;
        }
        e->flags = 0;
      }
      tv[k] = e;
    }
  }
  bool touches(const FrameVertex* const tv[3]) {
    const int32_t y0 = tv[0]->screen.y, y1 = tv[1]->screen.y, y2 = tv[2]->screen.y;
    const int32_t low = y0 < y1 ? (y0 < y2 ? y0 : y2) : (y1 < y2 ? y1 : y2);
    const int32_t high = y0 > y1 ? (y0 > y2 ? y0 : y2) : (y1 > y2 ? y1 : y2);
    if (high > lowest_) lowest_ = high;
    return row_at_or_below(low) < band_.y_end && row_at_or_below(high) > band_.y_begin;
  }
  // After cluster k in the band: its last band narrowed to its kept triangles' last row (renderer.cpp above).
  void cluster_done(const Draw& d, uint32_t k) {
    if (!narrowing_) return;
    narrowing_ = false;
    ClusterReach& c = r_.reach_[d.reach_base + k];
    const int32_t last_row = row_at_or_below(lowest_) - 1;  // int32_min when it kept none: no row
    const int32_t last = last_row < band_.y_end ? band_index_ : int32_t(r_.band_divisor_.floor(uint32_t(last_row)));
    if (last < c.last_band) c.last_band = uint16_t(last);
  }
  Status triangle(const Draw& d, FrameVertex* const tv[3], const uint32_t idx[3], const int32_t flat[3]) {
    if (d.rewrites)
      for (int k = 0; k < 3; ++k)
        if ((tv[k]->flags & vertex_rewritten) == 0) {
          r_.project_attributes(d, *tv[k], idx[k]);
          tv[k]->flags |= vertex_rewritten;
        }
    const FrameVertex* const v[3] = {tv[0], tv[1], tv[2]};
    d.rasterizer(v, flat, d.raster, band_, w_.counters, nullptr, nullptr);
    return Status::ok;
  }
  Status clipped(const Draw& d, const FrameVertex* const tv[3], const uint32_t idx[3], uint16_t planes,
                 const int32_t flat[3]) {
    narrowing_ = false;  // the polygon's rows are not the triangle's
    FrameVertex raw[3];
    const FrameVertex* in[3] = {tv[0], tv[1], tv[2]};
    if (d.rewrites)
      for (int k = 0; k < 3; ++k)
        if ((tv[k]->flags & vertex_rewritten) != 0) {
          r_.transform_vertex<true>(d, raw[k], idx[k], w_.geometry);
          if (d.shading != Shading::flat) r_.light_vertex(d, raw[k], idx[k]);
          in[k] = &raw[k];
        }
    FrameVertex polygon[max_clip_vertices];
    const int n = r_.clip_polygon(d, in, idx, planes, polygon, counts());
    if (n == 0) return Status::ok;
    if (d.rewrites)
      for (int k = 0; k < n; ++k) r_.project_attributes(d, polygon[k], clipped_vertex);
    r_.emit_fan(d, polygon, n, counts(), [&](int k) {
      const FrameVertex* const v[3] = {&polygon[0], &polygon[k], &polygon[k + 1]};
      d.rasterizer(v, flat, d.raster, band_, w_.counters, nullptr, nullptr);
      return true;
    });
    return Status::ok;
  }

 private:
  const Renderer& r_;
  BandWorker& w_;
  const BandBuffers& band_;
  const BandLines& lines_;
  int32_t band_index_;
  bool narrows_;            // this worker narrows the table (it draws every band in order)
  bool narrowing_ = false;  // in the current cluster's first band
  int32_t lowest_ = 0;      // the largest screen y of the cluster's kept triangles so far
  FrameVertex* entries_;
  uint32_t* tags_;
  Modulus slots_;  // the vertex number's entry
  uint32_t draw_tag_ = 0;
  FrameStats* counts_ = nullptr;
  FrameStats discarded_{};  // a cluster's triangles in the bands after its first
};

// Each triangle: rejected by outcodes, winding or zero area; lit (once per vertex, or once per face); recorded, or
// clipped first. MayClip is false for a mesh inside the frustum: its vertices have no outcodes to test.
template <bool MayClip, class Geometry, class Index>
Status Renderer::triangle_stage(const Draw& d, const Index* indices, uint32_t first, uint32_t end, Geometry& g) const {
  for (uint32_t t = first; t < end; ++t) {
    const uint32_t idx[3] = {indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]};
    FrameVertex* tv[3];
    g.vertices(idx, tv);
#pragma GCC unroll 3
    for (int k = 0; k < 3; ++k)
      if ((tv[k]->flags & vertex_transformed) == 0) transform_vertex<MayClip>(d, *tv[k], idx[k], g.work());
    uint16_t clip_planes = 0;
    if constexpr (MayClip) {
      if (tv[0]->outcode & tv[1]->outcode & tv[2]->outcode & outcodes_frustum) {
        ++g.counts().rejected_frustum;
        continue;
      }
      clip_planes = (tv[0]->outcode | tv[1]->outcode | tv[2]->outcode) & outcodes_clip;
    }
    if (clip_planes == 0) {
      const int64_t area2 = screen_area2(tv[0]->screen.x, tv[0]->screen.y, tv[1]->screen.x, tv[1]->screen.y,
                                         tv[2]->screen.x, tv[2]->screen.y);
      if (area2 == 0) {
        ++g.counts().rejected_degenerate;
        continue;
      }
      if (culled(d.culling, area2)) {
        ++g.counts().rejected_backface;
        continue;
      }
      ++g.counts().rasterized;
      if (!g.touches(tv)) continue;
    }
    int32_t flat[3] = {0, 0, 0};
    if (d.shading == Shading::flat) {
      flat_color(d, tv, idx, flat);
    } else {
#pragma GCC unroll 3  // keeps idx and tv in registers: the cheap rejections above run for every triangle
      for (int k = 0; k < 3; ++k)
        if ((tv[k]->flags & vertex_lit) == 0) {
          light_vertex(d, *tv[k], idx[k]);
          ++g.work().vertices_lit;
        }
    }
    const Status s = clip_planes == 0 ? g.triangle(d, tv, idx, flat) : g.clipped(d, tv, idx, clip_planes, flat);
    if (s != Status::ok) return s;
  }
  return Status::ok;
}

// Cluster k of a draw, or its whole mesh when it has no clusters (k = 0): its sphere in eye space.
EyeSphere Renderer::cluster_bound(const Draw& d, uint32_t k) const {
  return d.mesh.clusters ? cluster_sphere(d.transform, d.stretch, d.mesh.clusters[k]) : d.bound;
}

// Where cluster k lies: outside the frustum or facing away (cull.h; its triangles counted so in `counts`), inside
// the frustum, or crossing it. A mesh without clusters was tested whole by draw().
SphereSide Renderer::cluster_side(const Draw& d, uint32_t k, const EyeSphere& sphere, FrameStats& counts) const {
  if (d.mesh.clusters == nullptr) return d.inside ? SphereSide::inside : SphereSide::crossing;
  const MeshCluster& c = d.mesh.clusters[k];
  const SphereSide side = d.inside ? SphereSide::inside : classify_sphere(projection_, sphere.center, sphere.radius);
  if (side == SphereSide::outside) {
    counts.rejected_frustum += c.triangle_count;
  } else if (cone_culled(d.cone, c, sphere)) {
    counts.rejected_backface += c.triangle_count;
    return SphereSide::outside;
  }
  return side;
}

// The mesh's clusters in order (a mesh without clusters is one), each dropped whole where the geometry says so
// (culled, or not reaching the band), else its triangles. A cluster inside the frustum needs no outcodes.
template <class Geometry, class Index>
Status Renderer::cluster_stage(const Draw& d, const Index* indices, Geometry& g) const {
  const MeshView& mesh = d.mesh;
  const uint32_t clusters = mesh.clusters ? mesh.cluster_count() : 1;
  for (uint32_t k = 0; k < clusters; ++k) {
    const SphereSide side = g.side(d, k);
    if (side == SphereSide::outside) continue;
    const uint32_t first = mesh.clusters ? mesh.clusters[k].first_triangle : 0;
    const uint32_t end = mesh.clusters ? first + mesh.clusters[k].triangle_count : mesh.triangle_count();
    const Status s = side == SphereSide::inside ? triangle_stage<false>(d, indices, first, end, g)
                                                : triangle_stage<true>(d, indices, first, end, g);
    if (s != Status::ok) return s;
    g.cluster_done(d, k);
  }
  return Status::ok;
}

Status Renderer::draw(const MeshView& mesh, const Affine& model, const Material& material, Shading shading,
                      Culling culling) {
  if (!in_frame_) return Status::not_in_frame;
  if (material.texture.texture != nullptr && mesh.uvs == nullptr) return Status::bad_texture;
  const MeshHeader& h = *mesh.header;
  const Affine mv = model_view(view_, model);
  const mat4 mv_q16 = to_mat4(mv);  // for the tests that carry their own margins: spheres, cones, normals
  const EyeSphere bound = mesh_sphere(mv_q16, h);
  const SphereSide side = mesh_side(projection_, bound);
  if (side != SphereSide::outside && draw_count_ == max_draws_) return Status::too_many_draws;  // outside: no record
  stats_.triangles_submitted += h.triangle_count;
  if (side == SphereSide::outside) {
    stats_.rejected_frustum += h.triangle_count;
    return Status::ok;
  }
  const bool streamed = config_.geometry == Geometry::streamed;
  if (!streamed && free_bytes() < size_t{h.vertex_count} * sizeof(FrameVertex)) return Status::scratch_full;

  Draw& d = start_draw(mesh, mv, mv_q16, material, shading, culling);
  d.bound = bound;
  d.inside = side == SphereSide::inside;
  if (streamed) return Status::ok;  // the bands do the rest
  FrameVertex* fv = vertices() + d.base;
  for (uint32_t i = 0; i < h.vertex_count; ++i) fv[i].flags = 0;  // transformed when a triangle needs it
  vertex_count_ += h.vertex_count;
  count_triangle_room();
  // One loop per index width (mesh.index() would test the width at every index) and per need of clipping.
  StoredGeometry g(*this, d);
  const Status status = mesh.indices32 ? cluster_stage(d, mesh.indices32, g) : cluster_stage(d, mesh.indices16, g);
  // Every vertex a kept triangle may use: projected, and lit unless the shading is per face.
  const uint16_t used = shading == Shading::flat ? vertex_projected : vertex_projected | vertex_lit;
  if (d.rewrites) {
    FrameVertex* const v = vertices() + d.base;
    for (uint32_t i = 0; i < h.vertex_count; ++i)
      if ((v[i].flags & used) == used) project_attributes(d, v[i], i);
    for (uint32_t i = h.vertex_count; i < vertex_count_ - d.base; ++i)  // clipping's, after the mesh's
      if ((v[i].flags & used) == used) project_attributes(d, v[i], clipped_vertex);
  }
  return status;
}

BandBuffers Renderer::band_buffers(const BandWorker& w, int32_t band) const {
  const int32_t y_begin = band * config_.band_height;
  const int32_t y_end = y_begin + config_.band_height < config_.height ? y_begin + config_.band_height : config_.height;
  return {{w.color, config_.width, y_end - y_begin, w.color_stride, config_.format}, w.depth, y_begin, y_end};
}

void Renderer::clear_band(const BandBuffers& band) const {
  fill_target(band.color, background_);
  clear_depth(band.depth, band.color.width, band.y_end - band.y_begin);
}

// The draw of triangle t, for triangles asked for in increasing order from `cursor` (a draw index, 0 at first).
const Renderer::Draw& Renderer::draw_of(uint32_t t, int& cursor) const {
  if (draw_count_ > 1) [[unlikely]]
    while (cursor + 1 < draw_count_ && t >= draws_[cursor + 1].first_triangle) ++cursor;
  return draws_[cursor];
}

bool Renderer::rasterize(uint32_t triangle_index, const Draw& d, const BandBuffers& band, RasterCounters& counters,
                         const WalkState* from, WalkState* to) const {
  const Triangle& t = *triangle(triangle_index);
  const FrameVertex* fv = vertices();
  const FrameVertex* const v[3] = {&fv[t.v[0]], &fv[t.v[1]], &fv[t.v[2]]};
  return d.rasterizer(v, t.flat, d.raster, band, counters, from, to);
}

namespace {

// Whether the worker draws band b: the band it claims, or the next of its share by first and step.
bool takes_band(const BandWorker& w, int32_t b, int32_t& next) {
  if (w.claim) return w.claim(w.claim_user, b);
  if (b != next) return false;
  next += w.step;
  return true;
}

}  // namespace

void Renderer::finish_band(BandWorker& w, const BandBuffers& band) const {
  if (setup_.overlay) setup_.overlay->draw(band.color, band.y_begin);
  if (w.sink) w.sink(w.user, Band{&band.color, band.depth, band.y_begin, band.y_end});
}

// The triangles sorted by first band, after the frame's vertices, then the list memory end_frame()'s worker uses;
// the bins' ends are bin_counts_, once finish_geometry() has made the counts into them.
uint32_t* Renderer::sorted_triangles() const { return reinterpret_cast<uint32_t*>(vertices() + vertex_count_); }

// Bins, in the space every draw reserved for it (free_bytes() keeps it back): a stable counting sort of the
// triangles by first band, counted as they were recorded. A full frame needs none: it draws every triangle in
// submission order.
Status Renderer::finish_geometry() {
  if (!in_frame_) return Status::not_in_frame;
  in_frame_ = false;
  binned_ = true;
  if (config_.geometry == Geometry::streamed) {
    plan_streamed();
    return Status::ok;
  }
  if (bands_ == 1) return Status::ok;
  uint32_t* bin_end = bin_counts_;
  uint32_t* sorted = sorted_triangles();
  uint32_t sum = 0;
  for (int32_t b = 0; b < bands_; ++b) {  // bin_end[b] = first slot of bin b
    const uint32_t count = bin_end[b];
    bin_end[b] = sum;
    sum += count;
  }
  for (uint32_t t = 0; t < triangle_count_; ++t)  // afterwards bin_end[b] is one past bin b's last slot
    if (!triangle(t)->empty()) sorted[bin_end[triangle(t)->first_band]++] = t;
  return Status::ok;
}

// One band's triangles (`active`, in submission order), each going on from its walk in `saved` where the band before
// saved one, and saving its own in `saving` while there is room: returns how many it saved. A 64-bit core keeps no
// walks (raster.h), and no bookkeeping for them.
uint32_t Renderer::draw_band(const uint32_t* active, uint32_t count, const BandBuffers& band, BandWorker& w,
                             const WalkState* saved, uint32_t saved_count, WalkState* saving) const {
  int cursor = 0;
  if constexpr (!walks_kept) {
    for (uint32_t k = 0; k < count; ++k)
      rasterize(active[k], draw_of(active[k], cursor), band, w.counters, nullptr, nullptr);
    return 0;
  } else {
    uint32_t saving_count = 0;
    for (uint32_t k = 0, s = 0; k < count; ++k) {
      const uint32_t t = active[k];
      while (s < saved_count && saved[s].tag < t) ++s;  // walks of triangles that left the list
      const WalkState* from = s < saved_count && saved[s].tag == t ? &saved[s] : nullptr;
      WalkState* to = saving_count < w.walk_count / 2 ? &saving[saving_count] : nullptr;
      const bool saved_walk = rasterize(t, draw_of(t, cursor), band, w.counters, from, to);  // into a `to` given
      if (saved_walk && to != nullptr) {
        to->tag = t;
        ++saving_count;
      }
    }
    return saving_count;
  }
}

// The triangles of `list` whose rows reach band b or below, in place and in order: how many.
uint32_t Renderer::keep_reaching(uint32_t* list, uint32_t count, int32_t b) const {
  uint32_t kept = 0;
  for (uint32_t k = 0; k < count; ++k) {
    const uint32_t t = list[k];
    list[kept] = t;
    kept += triangle(t)->last_band >= b ? 1u : 0u;  // no branch: which triangles end where is no pattern
  }
  return kept;
}

// Two lists of triangle indices, each increasing, merged into `out`: how many.
uint32_t Renderer::merge_lists(const uint32_t* a, uint32_t a_count, const uint32_t* b, uint32_t b_count,
                               uint32_t* out) {
  uint32_t i = 0, j = 0, n = 0;
  while (i < a_count && j < b_count) out[n++] = a[i] < b[j] ? a[i++] : b[j++];
  while (i < a_count) out[n++] = a[i++];
  while (j < b_count) out[n++] = b[j++];
  return n;
}

// A sweep over every band keeps the triangles touching it sorted by index (the bins merged in as their band comes,
// those past their last band dropped), so that each band draws in submission order, as a full frame does, and ties
// in depth resolve the same way at any band height. Each worker sweeps every band (a few instructions a triangle)
// and draws its own.
Status Renderer::render_stored(BandWorker& w) const {
  if (bands_ == 1) {
    int32_t next = w.first;
    if (takes_band(w, 0, next)) {
      const BandBuffers band = band_buffers(w, 0);
      clear_band(band);
      int cursor = 0;  // a full frame is not binned: every triangle, in order
      for (uint32_t t = 0; t < triangle_count_; ++t)
        rasterize(t, draw_of(t, cursor), band, w.counters, nullptr, nullptr);
      finish_band(w, band);
    }
    return Status::ok;
  }
  const uint32_t* bin_end = bin_counts_;
  const uint32_t* sorted = sorted_triangles();
  uint32_t* active = w.lists;
  uint32_t* merged = w.lists + triangle_count_;
  uint32_t active_count = 0;
  // The walks saved in the band before (`saved`, in list order) and those this band saves (`saving`).
  WalkState* saved = w.walks;
  WalkState* saving = w.walks + w.walk_count / 2;
  uint32_t saved_count = 0;
  for (int32_t b = 0, next = w.first; b < bands_; ++b) {
    active_count = keep_reaching(active, active_count, b);
    const uint32_t bin_begin = b == 0 ? 0 : bin_end[b - 1];
    if (bin_end[b] > bin_begin) {
      active_count = merge_lists(active, active_count, sorted + bin_begin, bin_end[b] - bin_begin, merged);
      uint32_t* swap = active;
      active = merged;
      merged = swap;
    }
    if (!takes_band(w, b, next)) {
      saved_count = 0;  // a band not drawn here saved no walks
      continue;
    }
    const BandBuffers band = band_buffers(w, b);
    clear_band(band);
    const uint32_t saving_count = draw_band(active, active_count, band, w, saved, saved_count, saving);
    WalkState* swap_walks = saved;
    saved = saving;
    saving = swap_walks;
    saved_count = saving_count;
    finish_band(w, band);
  }
  return Status::ok;
}

void Renderer::plan_streamed() {
  uint32_t clusters = 0;
  for (int i = 0; i < draw_count_; ++i) {
    draws_[i].reach_base = clusters;
    clusters += draws_[i].mesh.clusters ? draws_[i].mesh.cluster_count() : 1;
  }
  const size_t table_bytes = 2 * size_t(bands_) * sizeof(RowLine) + size_t{clusters} * sizeof(ClusterReach);
  const size_t table = (table_bytes + 7) & ~size_t{7};
  size_t cache_room = config_.scratch_bytes;
  reach_ = nullptr;
  if (cache_room >= table + streamed_scratch_bytes(min_cache_entries)) {
    cache_room = (cache_room - table) & ~size_t{7};
    auto* top = reinterpret_cast<RowLine*>(static_cast<uint8_t*>(config_.scratch) + cache_room);
    RowLine* bottom = top + bands_;
    auto* reach = reinterpret_cast<ClusterReach*>(bottom + bands_);
    const ClipReach clip = clip_reach(projection_, guard_);
    for (int32_t b = 0; b < bands_; ++b) {
      const BandLines lines = band_lines(clip, b * config_.band_height,
                                         b + 1 < bands_ ? (b + 1) * config_.band_height : config_.height);
      top[b] = lines.top;
      bottom[b] = lines.bottom;
    }
    for (int i = 0; i < draw_count_; ++i) {
      const Draw& d = draws_[i];
      const uint32_t count = d.mesh.clusters ? d.mesh.cluster_count() : 1;
      for (uint32_t k = 0; k < count; ++k) {
        const EyeSphere sphere = cluster_bound(d, k);
        const SphereSide side = cluster_side(d, k, sphere, stats_);
        ClusterReach& r = reach[d.reach_base + k];
        r = {1, 0, side == SphereSide::inside};
        if (side == SphereSide::outside) continue;
        const bool everywhere = clip.everywhere(sphere);
        const int32_t first = everywhere ? 0 : first_band_reached(projection_, bottom, bands_, sphere);
        const int32_t last = everywhere ? bands_ - 1 : last_band_reached(projection_, top, first, bands_, sphere);
        r.first_band = uint16_t(first);
        r.last_band = uint16_t(last);
      }
    }
    reach_ = reach;
  }
  const size_t per_entry = sizeof(FrameVertex) + sizeof(uint32_t);
  const size_t fits = (cache_room - cache_spare_entries * sizeof(FrameVertex)) / per_entry;
  cache_entries_ = uint32_t(fits < mesh_max_vertices ? fits : mesh_max_vertices);
}

// Each band the worker takes: the clusters that reach it, through the worker's vertex cache (emptied first: the
// draws are new), straight into the band.
Status Renderer::render_streamed(BandWorker& w) const {
  auto* tags = reinterpret_cast<uint32_t*>(reinterpret_cast<FrameVertex*>(w.lists) + cache_entries_ +
                                           cache_spare_entries);
  for (uint32_t i = 0; i < cache_entries_; ++i) tags[i] = ~0u;  // no draw's (renderer.h's max_draws_limit)
  const ClipReach clip = clip_reach(projection_, guard_);
  for (int32_t b = 0, next = w.first; b < bands_; ++b) {
    if (!takes_band(w, b, next)) continue;
    const BandBuffers band = band_buffers(w, b);
    clear_band(band);
    // The lines only where there is no table: the table holds what they would tell.
    const BandLines lines = reach_ ? BandLines{&clip, {}, {}, {}} : band_lines(clip, band.y_begin, band.y_end);
    StreamedGeometry g(*this, w, band, lines, b);
    for (int k = 0; k < draw_count_; ++k) {
      const Draw& d = draws_[k];
      g.start_draw(uint32_t(k));
      const Status s = d.mesh.indices32 ? cluster_stage(d, d.mesh.indices32, g) : cluster_stage(d, d.mesh.indices16, g);
      if (s != Status::ok) return s;
    }
    finish_band(w, band);
  }
  return Status::ok;
}

uint32_t Renderer::worker_list_words() const {
  if (config_.geometry == Geometry::streamed)
    return uint32_t(streamed_scratch_bytes(cache_entries_) / sizeof(uint32_t));
  return 2 * triangle_count_;
}

Status Renderer::render_bands(BandWorker& w) const {
  if (!binned_) return Status::not_in_frame;
  const bool streamed = config_.geometry == Geometry::streamed;
  if (w.color == nullptr || w.depth == nullptr || w.color_stride < config_.width * bytes_per_pixel(config_.format) ||
      w.first < 0 || w.step < 1 || ((bands_ > 1 || streamed) && w.lists == nullptr))
    return Status::bad_config;
  return streamed ? render_streamed(w) : render_stored(w);
}

Status Renderer::end_frame(BandSink sink, void* user) {
  if (const Status s = finish_geometry(); s != Status::ok) return s;
  const bool streamed = config_.geometry == Geometry::streamed;
  // Stored: in the space free_bytes() kept back; streamed: the vertex cache is the scratch memory.
  uint32_t* lists = streamed ? static_cast<uint32_t*>(config_.scratch) : sorted_triangles() + triangle_count_;
  BandWorker w{config_.color, config_.color_stride, config_.depth, lists, 0, 1, sink, user, {}};
  if (walks_kept && !streamed) {  // the walks in what is left between the lists and the triangle records
    const auto walks_at = (reinterpret_cast<uintptr_t>(lists + 2 * size_t{triangle_count_}) + 7) & ~uintptr_t{7};
    const auto records_at = reinterpret_cast<uintptr_t>(triangle_count_ > 0 ? triangle(triangle_count_ - 1)
                                                                            : triangle(0) + 1);
    if (bands_ > 1 && records_at > walks_at) {
      w.walks = reinterpret_cast<WalkState*>(walks_at);
      w.walk_count = uint32_t((records_at - walks_at) / sizeof(WalkState));
    }
  }
  const Status s = render_bands(w);
  add_band_counters(w.counters, w.geometry);
  return s;
}

void Renderer::add_band_counters(const RasterCounters& c, const FrameStats& geometry) {
  stats_ += geometry;
  stats_.bands = uint32_t(bands_);
  stats_.pixels_tested += c.tested;
  stats_.pixels_written += c.written;
  stats_.pixels_depth_rejected += c.tested - c.written;
  stats_.rows += c.rows;
}

}  // namespace fixel
