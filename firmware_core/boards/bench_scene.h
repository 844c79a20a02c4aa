// SPDX-License-Identifier: MIT
// The benchmark's scenes (docs/performance.md), shared by fixel-bench (host_sim/fixel_bench.cpp) and the Cortex-M4
// bench firmware (cortex_m4/bench_main.cpp), so that every target draws exactly the same frames.
//
// The standard scene: a level-4 icosphere (meshes/icosphere4_mesh.h) at (0, 0, −3) before a camera at the origin
// looking down −Z, 60° vertical field of view, near 1, far 10, 320×240 RGB565, backface culling, Gouraud shading,
// one directional light toward (1, 1, 1) in eye space with ambient 0.15 and diffuse 0.85, material (1, 0.75, 0.45),
// turning 2° more about +Y each frame. The other cases change one thing each.
#pragma once
#include <cstddef>
#include <cstdint>
#include <iterator>

#include <fixel/renderer.h>
#include <fixel/upscale.h>

#include "text.h"

namespace fixel::bench {

inline constexpr int32_t frame_width = 320;
inline constexpr int32_t frame_height = 240;

// What a case draws. The meshes are compiled in (meshes/icosphere4_mesh.h, icosphere4_textured.h, and the scene's
// quad_mesh.h, cube_mesh.h and torus_mesh.h) but the 20,000-triangle torus, generated and baked at start-up (host
// only: the Cortex-M4 bench firmware skips its cases).
enum class CaseMeshes : uint8_t {
  icosphere,  // the standard icosphere
  torus20k,   // the 20,000-triangle torus instead
  objects,    // a small scene: scene_objects below, and scene_text over them
  textured,   // icosphere-4 with spherical texture coordinates, and textured_material's texture
};

struct Case {
  const char* name;
  const char* description;
  Shading shading;
  PixelFormat format;
  int32_t band_height;
  CaseMeshes meshes;
  uint32_t streamed_scratch = 0;  // bytes of scratch for Geometry::streamed; 0: stored, scratch for the frame
  // The frame (band_height counts its rows), and 1, or 2 for a frame rendered at half its width and height (in
  // bands of half as many rows) and upscaled to it by upscale.h's edge filter.
  int32_t width = frame_width, height = frame_height;
  int32_t render_divisor = 1;
};

inline constexpr Case cases[] = {
    {"standard", "icosphere-4, Gouraud, RGB565, full frame", Shading::gouraud, PixelFormat::rgb565, 240,
     CaseMeshes::icosphere},
    {"phong", "standard in Phong shading", Shading::phong, PixelFormat::rgb565, 240, CaseMeshes::icosphere},
    {"flat", "standard in flat shading", Shading::flat, PixelFormat::rgb565, 240, CaseMeshes::icosphere},
    {"xrgb8888", "standard into XRGB8888", Shading::gouraud, PixelFormat::xrgb8888, 240, CaseMeshes::icosphere},
    {"bands16", "standard in 16-line bands", Shading::gouraud, PixelFormat::rgb565, 16, CaseMeshes::icosphere},
    {"mesh20k", "torus of 20,000 triangles, Gouraud, RGB565", Shading::gouraud, PixelFormat::rgb565, 240,
     CaseMeshes::torus20k},
    {"streamed", "standard, geometry streamed through 32 KB", Shading::gouraud, PixelFormat::rgb565, 240,
     CaseMeshes::icosphere, 32768},
    {"bands16-32k", "bands16, geometry streamed through 32 KB", Shading::gouraud, PixelFormat::rgb565, 16,
     CaseMeshes::icosphere, 32768},
    {"mesh20k-32k", "mesh20k in 16-line bands, streamed through 32 KB", Shading::gouraud, PixelFormat::rgb565, 16,
     CaseMeshes::torus20k, 32768},
    {"scene", "a floor, the icosphere, a cube and a torus, and a text line", Shading::gouraud, PixelFormat::rgb565,
     240, CaseMeshes::objects},
    {"textured", "standard with a 256x256 texture, Gouraud-modulated, bilinear, mipmaps", Shading::gouraud,
     PixelFormat::rgb565, 240, CaseMeshes::textured},
    // In bands, so that a Cortex-M4's RAM holds them: 640 × 16 RGB565 and depth are 40 KB.
    {"native640", "standard at 640x480, in 16-line bands", Shading::gouraud, PixelFormat::rgb565, 16,
     CaseMeshes::icosphere, 0, 640, 480},
    {"upscale640", "native640 rendered at 320x240 in 8-line bands and upscaled (edge)", Shading::gouraud,
     PixelFormat::rgb565, 16, CaseMeshes::icosphere, 0, 640, 480, 2},
};

// The size and bands a case renders at, and the upscaler of a case that upscales, over the caller's memory:
// upscale_row_words(render_width(c)) rows, upscale_luma_entries(render_width(c)) luma, and c.band_height rows of
// c.width pixels for the output band, which go to the sink.
constexpr int32_t render_width(const Case& c) { return c.width / c.render_divisor; }
constexpr int32_t render_height(const Case& c) { return c.height / c.render_divisor; }
constexpr int32_t render_band_height(const Case& c) { return c.band_height / c.render_divisor; }
inline Status init_upscaler(Upscaler& u, const Case& c, uint32_t* rows, uint16_t* luma, uint8_t* band, BandSink sink,
                            void* user) {
  UpscaleConfig config;
  config.in_width = render_width(c);
  config.in_height = render_height(c);
  config.out_width = c.width;
  config.out_height = c.height;
  config.format = c.format;
  config.filter = UpscaleFilter::edge;
  config.rows = rows;
  config.luma = luma;
  config.band_height = c.band_height;
  config.color = band;
  config.color_stride = c.width * bytes_per_pixel(c.format);
  config.sink = sink;
  config.user = user;
  return u.init(config);
}

// d ≥ 0 degrees, rounded to the nearest Angle step, in 32-bit arithmetic (2^32 = 360 · 11930464 + 256) so that the
// benchmark's own per-frame work adds no 64-bit division on 32-bit targets.
constexpr Angle degrees(int32_t d) {
  const uint32_t r = static_cast<uint32_t>(d) % 360u;
  return Angle{r * 11930464u + (r * 256u + 180u) / 360u};
}

constexpr q16 units(int32_t n) { return q16::from_int(n); }  // no division: see degrees()
constexpr q30 percent(int32_t p) { return q30::ratio(p, 100); }
constexpr Rgb grey(int32_t p) { return {percent(p), percent(p), percent(p)}; }

inline constexpr Light light{LightKind::directional, {units(1), units(1), units(1)}, grey(15), grey(85), {}};
inline constexpr Material material{{percent(100), percent(75), percent(45)},
                                   {percent(100), percent(75), percent(45)}};

// The textured case's material: the standard one, its colour multiplied by the texture (a 256 × 256 RGB565 test
// card with its mipmaps, host_sim/texture_gen.h's, baked into meshes/icosphere4_textured.h), sampled bilinearly,
// repeated.
constexpr Material textured_material(const TextureView* texture) {
  Material m = material;
  m.texture = {texture, TextureFilter::bilinear, TextureWrap::repeat, true};
  return m;
}

inline constexpr FrameSetup setup = [] {
  FrameSetup s;
  s.camera = {{units(0), units(0), units(0)}, {units(0), units(0), units(-1)}, {units(0), units(1), units(0)},
              degrees(60), units(1), units(10)};
  s.lights = &light;
  s.light_count = 1;
  return s;
}();

// Frame `frame`'s model matrix: computed in the frame, as an animation would.
constexpr Affine model(int32_t frame) { return translate({units(0), units(0), units(-3)}) * rotate_y(degrees(2 * frame)); }

// The `scene` case's objects, drawn in this order: which mesh, where, and its colour. Scale and position are
// constants (hundredths converted when compiled), so that a frame divides nothing.
enum class SceneMesh : uint8_t { quad, icosphere, cube, torus };  // quad: 20 x 20; cube: half-size 1; torus 1 / 0.35
struct SceneObject {
  SceneMesh mesh;
  q16 scale;
  vec3 position;
  int32_t turns_per_frame;  // degrees about +Y added per frame
  Material material;
};
constexpr q16 hundredths(int32_t n) { return q16::ratio(n, 100); }
constexpr Material colour(int32_t r, int32_t g, int32_t b) {
  return {{percent(r), percent(g), percent(b)}, {percent(r), percent(g), percent(b)}};
}
inline constexpr SceneObject scene_objects[] = {
    {SceneMesh::quad, hundredths(25), {units(0), units(-1), hundredths(-450)}, 0, colour(60, 60, 60)},
    {SceneMesh::icosphere, hundredths(60), {hundredths(-90), hundredths(-40), units(-4)}, 2, material},
    {SceneMesh::cube, hundredths(40), {hundredths(95), hundredths(-60), hundredths(-370)}, 3, colour(45, 60, 100)},
    {SceneMesh::torus, hundredths(55), {hundredths(10), hundredths(55), hundredths(-480)}, 4, colour(40, 90, 50)},
};
inline constexpr char scene_text[] = "Fixel bench: 4 objects, 1 light";

constexpr Affine object_model(const SceneObject& o, int32_t frame) {
  return translate(o.position) * rotate_y(degrees(o.turns_per_frame * frame)) * scale({o.scale, o.scale, o.scale});
}

// Frame `frame`'s draws, as fixel-bench and the bench firmware both make them: a case's one mesh in `mesh_material`,
// or the scene's objects in order (meshes[i] for scene_objects[i]).
inline void draw_case(Renderer& r, CaseMeshes drawn, Shading shading, const MeshView* meshes,
                      const Material& mesh_material, int32_t frame) {
  if (drawn != CaseMeshes::objects) {
    r.draw(meshes[0], model(frame), mesh_material, shading, Culling::back);
    return;
  }
  for (size_t i = 0; i < std::size(scene_objects); ++i) {
    const SceneObject& o = scene_objects[i];
    r.draw(meshes[i], object_model(o, frame), o.material, shading, Culling::back);
  }
}

// The statistics per frame of `frames` frames, as fixel-bench and the bench firmware print them (tools/bench.sh
// checks them equal on every target): "tri N/frame: backface N ... ; rows N", at `out` (at most 254 bytes with the
// NUL: 113 of text, 8 numbers of up to 10 digits and 3 of up to 20).
inline char* append_frame_stats(char* out, const FrameStats& t, uint32_t frames) {
  using board::append, board::append_decimal;
  out = append_decimal(append(out, "tri "), t.triangles_submitted / frames);
  out = append_decimal(append(out, "/frame: backface "), t.rejected_backface / frames);
  out = append_decimal(append(out, " frustum "), t.rejected_frustum / frames);
  out = append_decimal(append(out, " degenerate "), t.rejected_degenerate / frames);
  out = append_decimal(append(out, " clipped "), t.clipped / frames);
  out = append_decimal(append(out, " rasterized "), t.rasterized / frames);
  out = append_decimal(append(out, "; px/frame tested "), t.pixels_tested / frames);
  out = append_decimal(append(out, " written "), t.pixels_written / frames);
  out = append_decimal(append(out, "; vertices "), t.vertices_transformed / frames);
  out = append_decimal(append(out, " lit "), t.vertices_lit / frames);
  return append_decimal(append(out, "; rows "), t.rows / frames);
}

}  // namespace fixel::bench
