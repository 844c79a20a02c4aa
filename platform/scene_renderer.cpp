// Scene renderer: buffers sized from the scene and the mesh, then begin_frame / draw / end_frame per frame.
#include "scene_renderer.h"

#include <cstring>

namespace fixel::platform {

namespace {

// Triangles that may be clipped at the near plane or the guard band: all of them at worst, which for the meshes a
// host renders is affordable and makes scratch_full impossible.
uint32_t clip_budget(const MeshView& mesh) { return mesh.triangle_count(); }

void copy_band(void* user, const Band& band) {
  FrameImage& out = *static_cast<FrameImage*>(user);
  const size_t row_bytes = size_t(band.color->width) * size_t(bytes_per_pixel(band.color->format));
  for (int32_t y = band.y_begin; y < band.y_end; ++y) {
    const int32_t local = y - band.y_begin;
    std::memcpy(out.pixels.data() + size_t(y) * size_t(out.stride), band.color->pixels + local * band.color->stride,
                row_bytes);
    std::memcpy(out.depth.data() + size_t(y) * size_t(out.width), band.depth + size_t(local) * size_t(out.width),
                size_t(out.width) * sizeof(uint16_t));
  }
}

}  // namespace

SceneRenderer::SceneRenderer(const Scene& scene, const MeshView& mesh, const std::string& name, bool direct)
    : scene_(scene), setup_(make_scene_setup(scene, name)), mesh_(mesh) {
  setup_.frame.lights = setup_.lights;
  const int32_t w = scene.width, h = scene.height, band = setup_.band_height;
  const int bpp = bytes_per_pixel(setup_.format);
  color_.resize(size_t(w) * size_t(band) * size_t(bpp));
  depth_.resize(size_t(w) * size_t(direct ? h : band));
  scratch_.resize(scratch_bytes(mesh.vertex_count(), mesh.triangle_count(), clip_budget(mesh), band_count(h, band)) / 8);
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
  const Status s = renderer_.init(cfg);
  if (s != Status::ok) throw SceneError(name + ": " + status_text(s));
  banded_ = cfg;
}

Status SceneRenderer::render(int frame, BandSink sink, void* user) {
  if (renderer_.init(banded_) != Status::ok) return Status::bad_config;  // back to the own buffers (cheap: checks)
  return draw_frame(frame, sink, user);
}

Status SceneRenderer::render(int frame, const Target& into) {
  if (into.width != banded_.width || into.height != banded_.height || into.format != banded_.format ||
      depth_.size() < size_t(into.width) * size_t(into.height))
    return Status::bad_config;
  RendererConfig cfg = banded_;
  cfg.band_height = into.height;
  cfg.color = into.pixels;
  cfg.color_stride = into.stride;
  const Status s = renderer_.init(cfg);
  return s != Status::ok ? s : draw_frame(frame, nullptr, nullptr);
}

Status SceneRenderer::draw_frame(int frame, BandSink sink, void* user) {
  Status s = renderer_.begin_frame(setup_.frame);
  if (s != Status::ok) return s;
  s = renderer_.draw(mesh_, model_matrix(scene_, frame), setup_.material, setup_.shading, setup_.culling);
  const Status end = renderer_.end_frame(sink, user);
  return s != Status::ok ? s : end;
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
