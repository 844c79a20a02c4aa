// SPDX-License-Identifier: MIT
// Scene renderer: a scene, its objects' meshes and the buffers firmware_core renders them with, frame after frame.
//
// fixel-run's loop, fixel-sim's render command and the tests all draw through this one class, so what the simulator
// shows is what the board does. Buffers are allocated at construction. The scratch memory starts with clipping room
// for a fraction of the triangles (few cross the near plane or the guard band) and doubles, up to room for all of
// them, whenever a frame needs more: that frame's geometry is then drawn again before any band is rendered, so the
// output is the same and no sink sees a band twice. Other frames allocate nothing.
//
// With more than one thread, a frame of several bands is drawn by a BandThreads pool: the frame (pixels, depth and
// pixel counts) is the one thread's, bit for bit. The sink then receives the bands one at a time but in no fixed
// order; a frame rendered into a Target goes through the band buffers too (each band copied into place), since a
// whole-frame band would leave the other threads nothing to draw.
#pragma once
#include <fixel/renderer.h>
#include <fixel/upscale.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "band_threads.h"
#include "scene.h"
#include "scene_setup.h"

namespace fixel::platform {

// A whole frame in memory: colour in the scene's pixel format, and the depth codes.
struct FrameImage {
  int32_t width = 0, height = 0, stride = 0;
  PixelFormat format = PixelFormat::rgb565;
  std::vector<uint8_t> pixels;
  std::vector<uint16_t> depth;
  Target target() { return {pixels.data(), width, height, stride, format}; }
};

// Throws SceneError naming object `i` and its mesh when the object has a texture and `mesh` no texture coordinates.
void require_texture_coordinates(const Scene& scene, size_t i, const MeshView& mesh, const std::string& name);

class SceneRenderer {
 public:
  // `meshes`: one per scene object, in order; `textures` likewise, nullptr for an object without a texture file
  // (scene.h's SceneTexture) and a texture for each with one. Both must outlive the renderer. Throws SceneError when
  // the scene cannot be set up (a texture missing or given where none is named, a textured object's mesh without
  // texture coordinates) or its buffers not allocated (the message states the bytes needed). With `direct`, the
  // depth buffer covers the whole frame so that frames can also be rendered straight into a display's memory.
  // `threads`: 1..max_band_threads, the calling one included.
  SceneRenderer(const Scene& scene, std::vector<MeshView> meshes, const std::vector<const TextureView*>& textures,
                const std::string& name, bool direct = false, int threads = 1);
  // A scene without textures.
  SceneRenderer(const Scene& scene, std::vector<MeshView> meshes, const std::string& name, bool direct = false,
                int threads = 1)
      : SceneRenderer(scene, std::move(meshes), std::vector<const TextureView*>(scene.objects.size()), name, direct,
                      threads) {}
  // A scene of one object.
  SceneRenderer(const Scene& scene, const MeshView& mesh, const std::string& name, bool direct = false,
                int threads = 1)
      : SceneRenderer(scene, std::vector<MeshView>{mesh}, name, direct, threads) {}
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // Each render() throws SceneError when the frame needs more clipping room than memory allows.
  // Renders frame `frame` of the animation band by band into the sink.
  Status render(int frame, BandSink sink, void* user);
  // Renders frame `frame` and assembles the bands into `out` (sized on first use).
  Status render(int frame, FrameImage& out);
  // Renders frame `frame` in one band straight into `into` (the whole frame, in the scene's pixel format): a
  // framebuffer's back page. Needs `direct` at construction.
  Status render(int frame, const Target& into);

  // A line drawn over the top left of every frame from the next one on, white on black (fixel-run --hud); empty:
  // none. Drawn after the scene's texts.
  void set_hud(const std::string& line);

  const FrameStats& stats() const { return renderer_.stats(); }
  const Renderer& renderer() const { return renderer_; }  // the last frame's state (Renderer::projected_vertex)
  const SceneSetup& setup() const { return setup_; }
  // Bytes held for rendering: band (or whole-frame) colour and depth buffers, the geometry scratch, and the band
  // threads' buffers.
  size_t memory_bytes() const;

 private:
  Status draw_frame(int frame, RendererConfig config, BandSink sink, void* user);
  Status start_upscale(uint8_t* color, int32_t stride, int32_t band_height, BandSink sink, void* user);
  void queue_overlay();
  Status finish_frame(const RendererConfig& config, BandSink sink, void* user);
  bool threaded() const { return pool_ && banded_.band_height < banded_.height; }
  size_t scratch_size(uint32_t clip_budget) const;
  SceneError out_of_memory(size_t bytes) const;
  void allocate_scratch();
  void set_textures(const std::vector<const TextureView*>& textures);

  Scene scene_;
  std::string name_;
  SceneSetup setup_;
  std::vector<MeshView> meshes_;
  uint32_t vertices_ = 0, triangles_ = 0;  // of all the meshes
  uint32_t clip_budget_ = 0;  // triangles the scratch has clipping room for
  std::vector<uint8_t> color_;
  std::vector<uint16_t> depth_;
  std::vector<uint64_t> scratch_;
  std::vector<DrawRecord> draws_;  // one per object
  RendererConfig banded_;  // the configuration over the renderer's own band buffers
  std::vector<OverlayItem> overlay_items_;  // the scene's texts, then the HUD's rectangle and line
  Overlay overlay_;
  std::string hud_;
  Renderer renderer_;
  std::unique_ptr<BandThreads> pool_;  // more than one thread only
  // With a render scale below 1: the upscaler's four input rows and its band of the frame's rows.
  Upscaler upscaler_;
  std::vector<uint32_t> upscale_rows_;
  std::vector<uint16_t> upscale_luma_;
  std::vector<uint8_t> upscale_band_;
};

}  // namespace fixel::platform
