// SPDX-License-Identifier: MIT
// Renderer: a frame from begin_frame() to end_frame(), drawn in horizontal bands.
//
//   begin_frame(setup)      camera, lights, background for this frame
//   draw(mesh, model, ...)  cluster stage (whole clusters culled), vertex stage (transform, light) and triangle
//                           stage (cull, clip, bin) for one mesh, into the caller's scratch memory: each shared
//                           vertex of a triangle that is not culled with its cluster is transformed and lit once
//   end_frame(sink)         for each band of band_height rows: clear, rasterize the triangles that touch it (in
//                           submission order), draw the frame's overlay over it, hand the band to the sink
//
// With band_height equal to the frame's height the band buffer is the whole frame (render straight into a
// framebuffer); smaller bands let a board with little RAM, or an SPI panel with no framebuffer, be fed band by band.
// The output is bit-identical for every band height (tests/test_render_band.cpp). All memory is the caller's; a
// Renderer holds no pointer to anything static, so any number of them coexist. Errors are values.
#pragma once
#include <cstddef>
#include <cstdint>

#include "fixel/cull.h"
#include "fixel/depth.h"
#include "fixel/linalg.h"
#include "fixel/mesh.h"
#include "fixel/overlay.h"
#include "fixel/raster.h"
#include "fixel/shade.h"
#include "fixel/target.h"
#include "fixel/transform.h"

namespace fixel {

inline constexpr int32_t max_target_size = 4096;  // width and height: bounds the guard band (cull.h)
// Draws a frame may hold: RendererConfig::draws sets how many, up to this. Streamed geometry's vertex cache tags an
// entry with draw · 2^24 + vertex (mesh.h's mesh_max_vertices is 2^24), so the draw has 8 bits, and 255 would let
// its last vertex take the empty entry's tag 2^32 − 1.
inline constexpr int32_t max_draws_limit = 255;

enum class Status : uint8_t {
  ok,
  bad_config,     // sizes, strides or buffers that cannot work (see Renderer::init)
  bad_camera,     // eye == target, near/far out of order, field of view out of range
  not_in_frame,   // draw() or end_frame() without begin_frame(), or begin_frame() twice
  too_many_draws, // more draw() calls in one frame than RendererConfig::max_draws
  scratch_full,   // the frame's geometry does not fit the scratch memory; see scratch_bytes()
  bad_texture,    // a textured material on a mesh without texture coordinates
};
const char* status_text(Status s);

// Where a frame's geometry lives between draw() and the bands (docs/pipeline.md, "Band rendering and memory"):
//   stored    draw() transforms, culls and clips every triangle into the scratch memory, and each band rasterizes
//             the records that reach it: the scratch grows with the meshes (scratch_bytes());
//   streamed  draw() only records the draw; each band walks the draws' clusters whose spheres reach its rows and
//             transforms, culls and rasterizes their triangles there and then, through a cache of transformed
//             vertices in the scratch memory (streamed_scratch_bytes()): the same few kilobytes for any mesh, and the
//             same bits as stored, at the cost of the vertices and set-ups that bands share.
enum class Geometry : uint8_t { stored, streamed };

// One draw() of a frame as the triangle stage and the bands need it: the mesh, its matrices, shading and rasterizer
// (renderer.cpp). The caller gives the renderer room for as many as its frames draw (RendererConfig::draws), so that
// a board drawing one mesh keeps one; opaque, only the Renderer reads it.
class DrawRecord;

struct RendererConfig {
  int32_t width = 0, height = 0;  // the frame, 1..max_target_size
  PixelFormat format = PixelFormat::rgb565;
  int32_t band_height = 0;     // rows per band, 1..height
  uint8_t* color = nullptr;    // band_height rows of `color_stride` bytes
  int32_t color_stride = 0;    // >= width · bytes_per_pixel(format)
  uint16_t* depth = nullptr;   // width × band_height
  void* scratch = nullptr;     // per-frame geometry, 8-byte aligned
  size_t scratch_bytes = 0;
  Geometry geometry = Geometry::stored;
  // Room for the draw() calls of a frame that are not rejected whole (1..max_draws_limit). Without an array the
  // Renderer uses one record of its own: one draw a frame.
  DrawRecord* draws = nullptr;
  int32_t max_draws = 0;
};

struct Camera {
  vec3 eye, target, up;
  Angle fovy;   // vertical field of view, 0 < fovy < 180 degrees
  q16 near, far;  // 0 < near < far, far/near <= 2^20
};

struct FrameSetup {
  Camera camera;
  const Light* lights = nullptr;  // world space, at most max_lights
  int light_count = 0;
  Rgb background{};
  bool dither = false;  // ordered dithering when the format is 565
  // Text and rectangles drawn over each band once its triangles are in (overlay.h), before the sink gets it; the
  // queue is read, not changed, until the frame's last band.
  const Overlay* overlay = nullptr;
};

// Streamed geometry counts each triangle once (in the first band its cluster reaches), but vertices each time one
// is transformed or lit: again in a band whose vertex cache lost them.
struct FrameStats {
  uint32_t vertices_transformed = 0;  // each vertex of a triangle not rejected with its mesh or cluster, once
  uint32_t vertices_lit = 0;          // Gouraud and Phong: vertices of triangles that passed culling, once each
  uint32_t triangles_submitted = 0;
  uint32_t rejected_frustum = 0;    // whole meshes by bounding sphere, and triangles by outcodes or clipping away
  uint32_t rejected_backface = 0;
  uint32_t rejected_degenerate = 0; // zero area on the subpixel grid
  uint32_t clipped = 0;             // triangles cut at the near plane or guard band (then rasterized or rejected)
  uint32_t rasterized = 0;          // triangles handed to the rasterizer
  uint64_t pixels_tested = 0;
  uint64_t pixels_written = 0;
  uint64_t pixels_depth_rejected = 0;  // tested and not written: behind what was there, or beyond the far plane
  uint64_t rows = 0;  // rows the rasterizer walked (per triangle and band)
  uint32_t bands = 0;
  FrameStats& operator+=(const FrameStats& o);  // field by field: a sum over frames
};

// One finished band: rows y_begin..y_end of the frame.
struct Band {
  const Target* color;
  const uint16_t* depth;  // color->width × rows
  int32_t y_begin, y_end;
};
using BandSink = void (*)(void* user, const Band& band);

// Scratch memory holds a frame's geometry (layout in renderer.cpp): a FrameVertex per vertex; per triangle a
// record and 3 words of binning; one binning word per band and one more. Constant, so that a firmware can size a
// static array with scratch_bytes().
inline constexpr size_t triangle_record_bytes = 28;  // Renderer::Triangle (checked in renderer.cpp)
inline constexpr size_t binning_bytes_per_triangle = 3 * sizeof(uint32_t);

constexpr int32_t band_count(int32_t height, int32_t band_height) { return (height + band_height - 1) / band_height; }

// Scratch bytes a frame needs for `vertices` and `triangles` in all its draws, of which up to `clipped_triangles`
// cross the near plane or the guard band (each may add up to 10 vertices and 6 triangles), in `bands` bands
// (band_count(); the default is the most any frame has). Rounded up to a multiple of 56: whole triangle records
// and whole 8-byte words.
constexpr size_t scratch_bytes(uint32_t vertices, uint32_t triangles, uint32_t clipped_triangles,
                               int32_t bands = max_target_size) {
  const size_t v = size_t{vertices} + size_t{clipped_triangles} * 10;
  const size_t t = size_t{triangles} + size_t{clipped_triangles} * 5;
  const size_t bytes = v * sizeof(FrameVertex) + t * (triangle_record_bytes + binning_bytes_per_triangle) +
                       (size_t(bands) + 1) * sizeof(uint32_t);
  constexpr size_t granule = 2 * triangle_record_bytes;  // 28 and 8 divide it
  return (bytes + granule - 1) / granule * granule;
}

// Streamed geometry's scratch memory: a direct-mapped cache of transformed vertices, `entries` of them (at least
// min_cache_entries), each a FrameVertex and a 32-bit tag (draw · 2^24 + vertex: mesh.h's mesh_max_vertices is
// 2^24), and 3 more FrameVertex for the vertices of a triangle that would evict each other; beside it, when it
// fits, the frame's table of the clusters' bands (renderer.cpp). Each frame the cache takes what the table leaves.
inline constexpr uint32_t min_cache_entries = 32;
inline constexpr uint32_t cache_spare_entries = 3;
constexpr size_t streamed_scratch_bytes(uint32_t entries) {
  return (size_t{entries} + cache_spare_entries) * sizeof(FrameVertex) + size_t{entries} * sizeof(uint32_t);
}
// The least scratch a streamed renderer takes, in whole 8-byte words.
inline constexpr size_t min_streamed_scratch_bytes = (streamed_scratch_bytes(min_cache_entries) + 7) / 8 * 8;

// Bytes of the band buffers: colour (width · bytes per pixel · band_height) and depth (2 · width · band_height).
constexpr size_t band_bytes(int32_t width, int32_t band_height, PixelFormat format) {
  return size_t(width) * size_t(band_height) * size_t(bytes_per_pixel(format) + 2);
}

// Bands on several cores. After the last draw(), finish_geometry() bins the frame once; from then on the frame's
// geometry is only read, so any number of threads (the caller's: the core starts none) may each call render_bands()
// at the same time, each with a BandWorker of its own: its band buffers, its list memory, and which bands it draws
// (first, first + step, ...), until the next begin_frame(). Every band gets the bits end_frame() gives it, and the
// workers' counters add up to its pixel statistics. end_frame() is finish_geometry() and one worker drawing every
// band into the configuration's buffers, plus the frame's statistics.
struct BandWorker {
  uint8_t* color = nullptr;   // band_height rows of color_stride bytes (as RendererConfig)
  int32_t color_stride = 0;
  uint16_t* depth = nullptr;  // width × band_height
  uint32_t* lists = nullptr;  // Renderer::worker_list_words() words
  int32_t first = 0, step = 1;
  BandSink sink = nullptr;    // called for each band the worker finishes, from the worker's thread
  void* user = nullptr;
  RasterCounters counters{};  // this worker's pixels
  // Bands taken as they come instead of by first and step: the worker sweeps the bands in order and draws those for
  // which claim returns true (e.g. an atomic "next band" the workers race for), so that a worker that starts late
  // takes what is left.
  bool (*claim)(void* claim_user, int32_t band) = nullptr;
  void* claim_user = nullptr;
  // Room for the walks of triangles that go on into the next band (raster.h's WalkState), which is then spared
  // their set-up: walk_count of them, half for the band being drawn and half for the one before; without it (or
  // for the triangles past it) each band sets its triangles up again. The same bits either way.
  WalkState* walks = nullptr;
  uint32_t walk_count = 0;
  FrameStats geometry{};  // streamed geometry: this worker's vertices and triangles
};

class DrawRecord {  // declared above with RendererConfig
  friend class Renderer;
  MeshView mesh;
  Shading shading;
  Culling culling;
  bool inside;          // the mesh's sphere is inside the frustum
  uint32_t base;        // its first frame vertex (stored geometry)
  uint32_t reach_base;  // its first cluster's ClusterReach (streamed geometry)
  uint32_t first_triangle;  // its first triangle record (stored geometry)
  MeshTransform transform;
  EyeSphere bound;      // the mesh's sphere in eye space, radius −1 when unbounded
  ConeTest cone;
  q16 stretch;          // stretch_bound() of the model-view: the clusters' spheres
  NormalMatrix normals;
  ShadeContext shade;
  RasterState raster;
  TriangleRasterizer rasterizer;
  int uv_slot;    // the first of the texture coordinates' two attributes, −1 untextured
  bool rewrites;  // attributes rewritten once projected (project_attributes): Phong, textures
};

class Renderer {
 public:
  Renderer() = default;
  Renderer(const Renderer&) = delete;  // draws_ may point into the object itself
  Renderer& operator=(const Renderer&) = delete;
  Status init(const RendererConfig& config);
  Status begin_frame(const FrameSetup& setup);
  Status draw(const MeshView& mesh, const Affine& model, const Material& material, Shading shading, Culling culling);
  Status end_frame(BandSink sink, void* user);
  const FrameStats& stats() const { return stats_; }
  // Where this frame put vertex `vertex` of its draw number `draw` (0 for the first draw() that was not rejected
  // whole), until the next begin_frame(): false when the vertex was not projected (no kept triangle needed it, or it
  // was clipped). For tools and tests: the precision suite's vertex snap measurement.
  bool projected_vertex(int draw, uint32_t vertex, ScreenPos& out) const;

  Status finish_geometry();
  // After finish_geometry(): stored geometry's lists, or streamed geometry's vertex cache.
  uint32_t worker_list_words() const;
  Status render_bands(BandWorker& worker) const;
  // The workers' sums, into stats() (end_frame() does it).
  void add_band_counters(const RasterCounters& counters, const FrameStats& geometry = {});

  struct Triangle;  // a triangle record in scratch memory (renderer.cpp)

 private:
  using Draw = DrawRecord;
  // Where the triangle stage gets its vertices and puts its triangles (renderer.cpp): the frame's records, or a
  // band there and then.
  class StoredGeometry;
  class StreamedGeometry;
  struct ClusterReach;

  FrameVertex* vertices() const;
  Triangle* triangle(uint32_t i) const;
  size_t free_bytes() const;
  Draw& start_draw(const MeshView& mesh, const Affine& model_view, const mat4& model_view_q16, const Material& material,
                   Shading shading, Culling culling);
  template <bool MayClip>
  void transform_vertex(const Draw& d, FrameVertex& v, uint32_t mesh_index, FrameStats& stats) const;
  EyeSphere cluster_bound(const Draw& d, uint32_t k) const;
  SphereSide cluster_side(const Draw& d, uint32_t k, const EyeSphere& sphere, FrameStats& counts) const;
  template <class Geometry, class Index>
  Status cluster_stage(const Draw& d, const Index* indices, Geometry& g) const;
  template <bool MayClip, class Geometry, class Index>
  Status triangle_stage(const Draw& d, const Index* indices, uint32_t first, uint32_t end, Geometry& g) const;
  void light_vertex(const Draw& d, FrameVertex& v, uint32_t mesh_index) const;
  void flat_color(const Draw& d, const FrameVertex* const tv[3], const uint32_t idx[3], int32_t flat[3]) const;
  int clip_polygon(const Draw& d, const FrameVertex* const tv[3], const uint32_t idx[3], uint16_t planes, FrameVertex* out,
                   FrameStats& stats) const;
  template <class Emit>
  bool emit_fan(const Draw& d, const FrameVertex* polygon, int n, FrameStats& stats, Emit emit) const;
  void load_uv(const Draw& d, ClipVertex& v, uint32_t mesh_index) const;
  void project_uv(const Draw& d, FrameVertex& v, uint32_t mesh_index) const;
  void project_attributes(const Draw& d, FrameVertex& v, uint32_t mesh_index) const;
  void project_phong(FrameVertex& v) const;
  bool add_triangle(uint32_t i0, uint32_t i1, uint32_t i2, const int32_t flat[3]);
  void bin_range(Triangle& t);
  void count_triangle_room();
  BandBuffers band_buffers(const BandWorker& worker, int32_t band) const;
  void clear_band(const BandBuffers& band) const;
  const Draw& draw_of(uint32_t triangle_index, int& cursor) const;
  bool rasterize(uint32_t triangle_index, const Draw& d, const BandBuffers& band, RasterCounters& counters,
                 const WalkState* from, WalkState* to) const;
  void finish_band(BandWorker& worker, const BandBuffers& band) const;
  uint32_t* sorted_triangles() const;
  uint32_t keep_reaching(uint32_t* list, uint32_t count, int32_t band) const;
  static uint32_t merge_lists(const uint32_t* a, uint32_t a_count, const uint32_t* b, uint32_t b_count,
                              uint32_t* out);
  Status render_stored(BandWorker& worker) const;
  uint32_t draw_band(const uint32_t* active, uint32_t count, const BandBuffers& band, BandWorker& worker,
                     const WalkState* saved, uint32_t saved_count, WalkState* saving) const;
  Status render_streamed(BandWorker& worker) const;
  void plan_streamed();

  RendererConfig config_{};
  bool ready_ = false;
  bool in_frame_ = false;  // between begin_frame() and finish_geometry()
  bool binned_ = false;    // between finish_geometry() and the next begin_frame()
  FrameSetup setup_{};
  View view_{};
  Projection projection_{};
  GuardBand guard_{};
  bool frustum_in_range_ = false;  // every point of the frustum within ±2^14 eye units (frustum_within)
  DepthParams depth_{};
  Levels background_{};
  FrameStats stats_{};
  int32_t bands_ = 0;  // band_count() of the configuration
  Divisor band_divisor_{};  // by band_height: a row's band
  uint32_t* bin_counts_ = nullptr;  // stored geometry's bins: a word a band and one more, at the scratch's top
  Triangle* records_end_ = nullptr;  // the triangle records end there: record i is records_end_[−1 − i]
  DrawRecord own_draw_;             // the draws when the configuration has none
  DrawRecord* draws_ = &own_draw_;  // RendererConfig::draws, or own_draw_
  int max_draws_ = 1;
  int draw_count_ = 0;
  uint32_t vertex_count_ = 0;
  uint32_t triangle_count_ = 0;
  uint32_t triangle_room_ = 0;  // triangles that still fit the scratch memory (count_triangle_room())
  uint32_t cache_entries_ = 0;  // streamed geometry's vertex cache (finish_geometry())
  ClusterReach* reach_ = nullptr;  // streamed geometry's table of the clusters' bands, if it fit (in the scratch)
};

}  // namespace fixel
