// SPDX-License-Identifier: MIT
// Scene renderer: buffers sized from the scene and the mesh, then begin_frame / draw / end_frame per frame.
#include "scene_renderer.h"

#include <fixel/font.h>

#include <algorithm>
#include <cstring>
#include <cstdint>
#include <new>
#include <utility>

#include "scene_file.h"

namespace fixel::platform {

namespace {

constexpr size_t hud_items = 2;  // set_hud(): a rectangle and a line

// Clipping room to start with: in ordinary scenes only a sliver of the mesh crosses the near plane or the guard band.
// A frame that needs more grows it (draw_frame); room for every triangle, the most any frame can need, is the cap.
uint32_t initial_clip_budget(uint32_t triangles) { return std::min(triangles, triangles / 32 + 64); }

// Vertices or triangles of every mesh, which draw() puts in one frame: within 2^32 as the scratch's counts are.
uint32_t total(const std::vector<MeshView>& meshes, uint32_t (MeshView::*count)() const, const std::string& name) {
  uint64_t sum = 0;
  for (const MeshView& m : meshes) sum += (m.*count)();
  if (sum > UINT32_MAX) throw SceneError(name + ": the objects' meshes hold more than 2^32 vertices or triangles");
  return uint32_t(sum);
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
  if (band.depth == nullptr) return;  // upscaled: the depth codes stay at the render size, and the frame has none
  std::memcpy(out.depth.data() + size_t(band.y_begin) * row, band.depth,
              size_t(band.y_end - band.y_begin) * row * sizeof(uint16_t));
}

}  // namespace

void require_texture_coordinates(const Scene& scene, size_t i, const MeshView& mesh, const std::string& name) {
  const SceneObject& o = scene.objects.at(i);
  if (o.texture.file.empty() || mesh.uvs) return;
  throw SceneError(name + ": " + object_key(scene, i) + "texture.file " + printable(o.texture.file) +
                   " needs texture coordinates, and the mesh " + printable(o.mesh) +
                   " has none (bake it from a mesh file that has them)");
}

SceneRenderer::SceneRenderer(const Scene& scene, std::vector<MeshView> meshes,
                             const std::vector<const TextureView*>& textures, const std::string& name, bool direct,
                             int threads)
    : scene_(scene), name_(name), setup_(make_scene_setup(scene, name)), meshes_(std::move(meshes)),
      vertices_(total(meshes_, &MeshView::vertex_count, name)),
      triangles_(total(meshes_, &MeshView::triangle_count, name)), clip_budget_(initial_clip_budget(triangles_)) {
  if (meshes_.size() != scene.objects.size())
    throw SceneError(name + ": " + std::to_string(meshes_.size()) + " meshes for " +
                     std::to_string(scene.objects.size()) + " objects");
  set_textures(textures);
  if (threads < 1 || threads > max_band_threads)
    throw SceneError(name + ": " + std::to_string(threads) + " threads, expected 1.." +
                     std::to_string(max_band_threads));
  setup_.frame.lights = setup_.lights;
  // The 3D frame at its render size; when that is below the scene's, the upscaler's buffers beside it.
  const int32_t w = setup_.render_width, h = setup_.render_height, band = setup_.render_band_height;
  const int bpp = bytes_per_pixel(setup_.format);
  const size_t color_bytes = size_t(w) * size_t(band) * size_t(bpp);
  const size_t depth_count = size_t(w) * size_t(direct && !setup_.upscaled ? h : band);
  const size_t upscale_band_bytes =
      setup_.upscaled ? size_t(scene.width) * size_t(setup_.band_height) * size_t(bpp) : 0;
  try {
    color_.resize(color_bytes);
    depth_.resize(depth_count);
    draws_.resize(meshes_.size());
    if (setup_.upscaled) {
      upscale_rows_.resize(upscale_row_words(w));
      upscale_luma_.resize(upscale_luma_entries(w));
      upscale_band_.resize(upscale_band_bytes);
    }
  } catch (const std::bad_alloc&) {
    throw out_of_memory(color_bytes + depth_count * sizeof(uint16_t) + meshes_.size() * sizeof(DrawRecord) +
                        upscale_band_bytes + scratch_size(clip_budget_));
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
  cfg.draws = draws_.data();
  cfg.max_draws = int32_t(draws_.size());
  const Status s = renderer_.init(cfg);
  if (s != Status::ok) throw SceneError(name + ": " + status_text(s));
  banded_ = cfg;
  if (threads > 1 && !setup_.upscaled) pool_ = std::make_unique<BandThreads>(threads);  // the upscaler takes bands in order
  overlay_items_.resize(scene.texts.size() + hud_items);
  overlay_ = Overlay(overlay_items_.data(), uint32_t(overlay_items_.size()));
  setup_.frame.overlay = setup_.upscaled ? nullptr : &overlay_;  // upscaled: drawn after, at the frame's size
}

// The upscaler over the frame's rows `color` (band_height of them, `stride` bytes apart) and the sink they go to.
Status SceneRenderer::start_upscale(uint8_t* color, int32_t stride, int32_t band_height, BandSink sink, void* user) {
  UpscaleConfig c;
  c.in_width = setup_.render_width;
  c.in_height = setup_.render_height;
  c.out_width = scene_.width;
  c.out_height = scene_.height;
  c.format = setup_.format;
  c.filter = setup_.upscale_filter;
  c.rows = upscale_rows_.data();
  c.luma = upscale_luma_.data();
  c.band_height = band_height;
  c.color = color;
  c.color_stride = stride;
  c.sink = sink;
  c.user = user;
  const Status s = upscaler_.init(c);
  if (s == Status::ok) upscaler_.begin_frame(&overlay_);
  return s;
}

// Each object's texture into its material, once it is known to be the one the scene names, for a mesh that can take
// it: a caller that loaded no texture (or the wrong ones) is told so rather than drawing the object plain.
void SceneRenderer::set_textures(const std::vector<const TextureView*>& textures) {
  if (textures.size() != meshes_.size())
    throw SceneError(name_ + ": " + std::to_string(textures.size()) + " textures for " +
                     std::to_string(meshes_.size()) + " objects");
  for (size_t i = 0; i < textures.size(); ++i) {
    const SceneTexture& t = scene_.objects[i].texture;
    const std::string key = name_ + ": " + object_key(scene_, i) + "texture.file";
    if (textures[i] && t.file.empty()) throw SceneError(key + " is not given, yet a texture was passed for it");
    if (!textures[i] && !t.file.empty()) throw SceneError(key + " " + printable(t.file) + " was not loaded");
    if (!textures[i]) continue;
    require_texture_coordinates(scene_, i, meshes_[i], name_);
    setup_.objects[i].material.texture = Texturing{textures[i], t.filter, t.wrap, t.mipmaps};
  }
}

void SceneRenderer::set_hud(const std::string& line) { hud_ = line; }

// The frame's overlay: every scene text, then the HUD. Nothing to allocate: the queue holds what its items can be.
void SceneRenderer::queue_overlay() {
  overlay_.clear();
  for (size_t i = 0; i < scene_.texts.size(); ++i) {
    const SceneText& t = scene_.texts[i];
    overlay_.text(t.position[0], t.position[1], t.text.data(), uint32_t(t.text.size()), setup_.text_colors[i],
                  t.scale);
  }
  if (hud_.empty()) return;
  const int32_t margin = 2;  // black around the text, so it reads over any scene
  overlay_.rect(0, 0, int32_t(hud_.size()) * glyph_width + 2 * margin, glyph_height + 2 * margin, fixel::Rgb{});
  const q30 one = q30::from_raw(int32_t{1} << 30);
  overlay_.text(margin, margin, hud_.data(), uint32_t(hud_.size()), fixel::Rgb{one, one, one});
}

size_t SceneRenderer::memory_bytes() const {
  return color_.size() + depth_.size() * sizeof(uint16_t) + scratch_.size() * sizeof(uint64_t) +
         draws_.size() * sizeof(DrawRecord) + (pool_ ? pool_->memory_bytes() : 0) +
         upscale_rows_.size() * sizeof(uint32_t) + upscale_luma_.size() * sizeof(uint16_t) + upscale_band_.size();
}

size_t SceneRenderer::scratch_size(uint32_t clip_budget) const {
  if (scene_.scratch > 0) return size_t(scene_.scratch) / sizeof(uint64_t) * sizeof(uint64_t);  // streamed
  return scratch_bytes(vertices_, triangles_, clip_budget,
                       band_count(setup_.render_height, setup_.render_band_height));
}

SceneError SceneRenderer::out_of_memory(size_t bytes) const {
  return SceneError(name_ + ": needs " + std::to_string(bytes) + " bytes to render (" + std::to_string(scene_.width) +
                    "x" + std::to_string(scene_.height) + ", " + std::to_string(vertices_) + " vertices, " +
                    std::to_string(triangles_) + " triangles, clipping room for " +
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

Status SceneRenderer::render(int frame, BandSink sink, void* user) {
  if (!setup_.upscaled) return draw_frame(frame, banded_, sink, user);
  const Status s = start_upscale(upscale_band_.data(), scene_.width * bytes_per_pixel(setup_.format),
                                 setup_.band_height, sink, user);
  return s == Status::ok ? draw_frame(frame, banded_, Upscaler::take_band, &upscaler_) : s;
}

namespace {
void rows_in_place(void*, const Band&) {}  // the upscaler wrote them where they go
}  // namespace

Status SceneRenderer::render(int frame, const Target& into) {
  if (into.width != scene_.width || into.height != scene_.height || into.format != banded_.format)
    return Status::bad_config;
  if (setup_.upscaled) {
    const Status s = start_upscale(into.pixels, into.stride, into.height, rows_in_place, nullptr);
    return s == Status::ok ? draw_frame(frame, banded_, Upscaler::take_band, &upscaler_) : s;
  }
  if (depth_.size() < size_t(into.width) * size_t(into.height)) return Status::bad_config;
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
  queue_overlay();
  for (;;) {
    cfg.scratch = scratch_.data();
    cfg.scratch_bytes = scratch_.size() * sizeof(uint64_t);
    Status s = renderer_.init(cfg);  // cheap: checks
    if (s == Status::ok) s = renderer_.begin_frame(setup_.frame);
    for (size_t i = 0; s == Status::ok && i < meshes_.size(); ++i) {
      const ObjectSetup& o = setup_.objects[i];
      s = renderer_.draw(meshes_[i], model_matrix(scene_.objects[i], frame), o.material, o.shading, o.culling);
    }
    if (s == Status::ok) {
      s = finish_frame(cfg, sink, user);
      return s == Status::ok && setup_.upscaled && !upscaler_.frame_complete() ? Status::bad_config : s;
    }
    if (s != Status::scratch_full || clip_budget_ == triangles_) return s;
    clip_budget_ = uint32_t(std::min(uint64_t{triangles_}, uint64_t{clip_budget_} * 2));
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
