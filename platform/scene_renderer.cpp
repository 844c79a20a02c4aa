// SPDX-License-Identifier: MIT
// Scene renderer: buffers sized from the scene and the mesh, then begin_frame / draw / end_frame per frame.
#include "scene_renderer.h"

#include <algorithm>
#include <cstring>
#include <new>

namespace fixel::platform {

namespace {

// Clipping room to start with: in ordinary scenes only a sliver of the mesh crosses the near plane or the guard band.
// A frame that needs more grows it (draw_frame); room for every triangle, the most any frame can need, is the cap.
uint32_t initial_clip_budget(const MeshView& mesh) {
  return std::min(mesh.triangle_count(), mesh.triangle_count() / 32 + 64);
}

// The band's colour rows into their place in `to`, a whole frame.
void copy_color(const Band& band, const Target& to) {
  const size_t row_bytes = size_t(band.color->width) * size_t(bytes_per_pixel(band.color->format));
  for (int32_t y = band.y_begin; y < band.y_end; ++y)
    std::memcpy(to.pixels + size_t(y) * size_t(to.stride), band.color->pixels + (y - band.y_begin) * band.color->stride,
                row_bytes);
}

void copy_to_target(void* user, const Band& band) { copy_color(band, *static_cast<const Target*>(user)); }

void copy_band(void* user, const Band& band) {
  FrameImage& out = *static_cast<FrameImage*>(user);
  copy_color(band, out.target());
  const size_t row = size_t(out.width);
  std::memcpy(out.depth.data() + size_t(band.y_begin) * row, band.depth,
              size_t(band.y_end - band.y_begin) * row * sizeof(uint16_t));
}

}  // namespace

SceneRenderer::SceneRenderer(const Scene& scene, const MeshView& mesh, const std::string& name, bool direct,
                             int threads)
    : scene_(scene), name_(name), setup_(make_scene_setup(scene, name)), mesh_(mesh),
      clip_budget_(initial_clip_budget(mesh)) {
  if (threads < 1 || threads > max_band_threads)
    throw SceneError(name + ": " + std::to_string(threads) + " threads, expected 1.." +
                     std::to_string(max_band_threads));
  setup_.frame.lights = setup_.lights;
  const int32_t w = scene.width, h = scene.height, band = setup_.band_height;
  const int bpp = bytes_per_pixel(setup_.format);
  const size_t color_bytes = size_t(w) * size_t(band) * size_t(bpp);
  const size_t depth_count = size_t(w) * size_t(direct ? h : band);
  try {
    color_.resize(color_bytes);
    depth_.resize(depth_count);
  } catch (const std::bad_alloc&) {
    throw out_of_memory(color_bytes + depth_count * sizeof(uint16_t) + scratch_size(clip_budget_));
  }
  allocate_scratch();
  RendererConfig cfg;
  cfg.width = w;
  cfg.height = h;
  cfg.format = setup_.format;
  cfg.band_height = band;
  cfg.color = color_.data();
  cfg.color_stride = w * bpp;
  cfg.depth = depth_.data();
  cfg.scratch = scratch_.data();
  cfg.scratch_bytes = scratch_.size() * sizeof(uint64_t);
  cfg.geometry = scene.scratch > 0 ? Geometry::streamed : Geometry::stored;
  const Status s = renderer_.init(cfg);
  if (s != Status::ok) throw SceneError(name + ": " + status_text(s));
  banded_ = cfg;
  if (threads > 1) pool_ = std::make_unique<BandThreads>(threads);
}

size_t SceneRenderer::memory_bytes() const {
  return color_.size() + depth_.size() * sizeof(uint16_t) + scratch_.size() * sizeof(uint64_t) +
         (pool_ ? pool_->memory_bytes() : 0);
}

size_t SceneRenderer::scratch_size(uint32_t clip_budget) const {
  if (scene_.scratch > 0) return size_t(scene_.scratch) / sizeof(uint64_t) * sizeof(uint64_t);  // streamed
  return scratch_bytes(mesh_.vertex_count(), mesh_.triangle_count(), clip_budget,
                       band_count(scene_.height, setup_.band_height));
}

SceneError SceneRenderer::out_of_memory(size_t bytes) const {
  return SceneError(name_ + ": needs " + std::to_string(bytes) + " bytes to render (" + std::to_string(scene_.width) +
                    "x" + std::to_string(scene_.height) + ", " + std::to_string(mesh_.vertex_count()) + " vertices, " +
                    std::to_string(mesh_.triangle_count()) + " triangles, clipping room for " +
                    std::to_string(clip_budget_) + "); not enough memory");
}

void SceneRenderer::allocate_scratch() {
  const size_t bytes = scratch_size(clip_budget_);
  scratch_ = {};  // it holds nothing between frames: only the new size need fit
  try {
    // Whole words: scratch_bytes() is a multiple of 56, and scratch_size() rounds a streamed size down to 8.
    scratch_.resize(bytes / sizeof(uint64_t));
  } catch (const std::bad_alloc&) {
    throw out_of_memory(color_.size() + depth_.size() * sizeof(uint16_t) + bytes);
  }
}

Status SceneRenderer::render(int frame, BandSink sink, void* user) { return draw_frame(frame, banded_, sink, user); }

Status SceneRenderer::render(int frame, const Target& into) {
  if (into.width != banded_.width || into.height != banded_.height || into.format != banded_.format ||
      depth_.size() < size_t(into.width) * size_t(into.height))
    return Status::bad_config;
  if (threaded()) {
    Target to = into;
    return draw_frame(frame, banded_, copy_to_target, &to);
  }
  RendererConfig cfg = banded_;
  cfg.band_height = into.height;
  cfg.color = into.pixels;
  cfg.color_stride = into.stride;
  return draw_frame(frame, cfg, nullptr, nullptr);
}

// draw() only fills the scratch memory; bands are rendered and handed on by end_frame(). So a frame whose clipping
// overflows the scratch is drawn again with more room before anything reaches the sink or the target.
Status SceneRenderer::draw_frame(int frame, RendererConfig cfg, BandSink sink, void* user) {
  for (;;) {
    cfg.scratch = scratch_.data();
    cfg.scratch_bytes = scratch_.size() * sizeof(uint64_t);
    Status s = renderer_.init(cfg);  // cheap: checks
    if (s == Status::ok) s = renderer_.begin_frame(setup_.frame);
    if (s == Status::ok)
      s = renderer_.draw(mesh_, model_matrix(scene_, frame), setup_.material, setup_.shading, setup_.culling);
    if (s == Status::ok) return finish_frame(cfg, sink, user);
    if (s != Status::scratch_full || clip_budget_ == mesh_.triangle_count()) return s;
    clip_budget_ = uint32_t(std::min(uint64_t{mesh_.triangle_count()}, uint64_t{clip_budget_} * 2));
    allocate_scratch();
  }
}

// end_frame(), or the pool drawing the bands and its pixel counts added to the renderer's statistics.
Status SceneRenderer::finish_frame(const RendererConfig& cfg, BandSink sink, void* user) {
  if (!threaded()) return renderer_.end_frame(sink, user);
  const Status s = renderer_.finish_geometry();
  return s == Status::ok ? pool_->render(renderer_, cfg, sink, user) : s;
}

Status SceneRenderer::render(int frame, FrameImage& out) {
  if (out.pixels.empty()) {
    out.width = scene_.width;
    out.height = scene_.height;
    out.format = setup_.format;
    out.stride = scene_.width * bytes_per_pixel(setup_.format);
    out.pixels.resize(size_t(out.stride) * size_t(out.height));
    out.depth.resize(size_t(out.width) * size_t(out.height));
  }
  return render(frame, copy_band, &out);
}

}  // namespace fixel::platform
