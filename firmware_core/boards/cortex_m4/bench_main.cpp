// SPDX-License-Identifier: MIT
// The Cortex-M4 bench firmware (bench.elf): draws one case of the benchmark's scenes (../bench_scene.h, the frames
// fixel-bench draws) for N frames, as tools/bench.sh counts them: every case but the 20,000-triangle torus's, from the
// meshes compiled in (meshes/*_mesh.h and icosphere4_textured.h: 365 KB of flash). The semihosting command line names
// the case and N (QEMU: -semihosting-config enable=on,target=native,arg=standard,arg=31). It prints fixel-bench's
// per-frame statistics and the last frame's CRC-32; only the last frame goes to a sink, so the other frames cost what
// fixel-bench's render_frame() does and the CRC cancels out of (count of 31 frames − count of 1) / 30.
#include <cstring>
#include <iterator>

#include "bench_scene.h"
#include "frame.h"
#include "meshes/cube_mesh.h"
#include "meshes/icosphere4_mesh.h"
#include "meshes/icosphere4_textured.h"
#include "meshes/quad_mesh.h"
#include "meshes/torus_mesh.h"
#include "semihosting.h"
#include "startup.h"

namespace fixel::board {
namespace {

constexpr uint32_t clip_reserve = 64;  // as fixel-bench

// The cases the board draws: all but the 20,000-triangle torus's (baked on the host; 1.6 MB as a header).
constexpr bool on_board(const bench::Case& c) { return c.meshes != bench::CaseMeshes::torus20k; }

struct BakedMesh {
  const unsigned char* data;
  unsigned size;
};
constexpr size_t max_meshes = std::size(bench::scene_objects);
constexpr size_t mesh_count(const bench::Case& c) { return c.meshes == bench::CaseMeshes::objects ? max_meshes : 1; }
constexpr BakedMesh scene_mesh(bench::SceneMesh m) {
  switch (m) {
    case bench::SceneMesh::quad: return {quad_mesh, quad_mesh_size};
    case bench::SceneMesh::cube: return {cube_mesh, cube_mesh_size};
    case bench::SceneMesh::torus: return {torus_mesh, torus_mesh_size};
    case bench::SceneMesh::icosphere: break;
  }
  return {icosphere4_mesh, icosphere4_mesh_size};
}
// Mesh i of case c, in bench_scene.h's order.
constexpr BakedMesh case_mesh(const bench::Case& c, size_t i) {
  if (c.meshes == bench::CaseMeshes::objects) return scene_mesh(bench::scene_objects[i].mesh);
  if (c.meshes == bench::CaseMeshes::textured) return {icosphere4_textured, icosphere4_textured_size};
  return {icosphere4_mesh, icosphere4_mesh_size};
}

// Buffers for the largest of the board's cases.
constexpr size_t max_over_cases(size_t (*size)(const bench::Case&)) {
  size_t m = 0;
  for (const bench::Case& c : bench::cases)
    if (on_board(c) && size(c) > m) m = size(c);
  return m;
}
// The render's band (at the render size), and an upscaled case's output band and input rows.
constexpr size_t color_size(const bench::Case& c) {
  return size_t(bench::render_width(c) * bench::render_band_height(c) * bytes_per_pixel(c.format));
}
constexpr size_t depth_size(const bench::Case& c) {
  return size_t(bench::render_width(c) * bench::render_band_height(c));
}
constexpr bool upscaled(const bench::Case& c) { return c.render_divisor > 1; }
constexpr size_t output_band_size(const bench::Case& c) {
  return upscaled(c) ? size_t(c.width * c.band_height * bytes_per_pixel(c.format)) : 0;
}
constexpr size_t row_words(const bench::Case& c) { return upscaled(c) ? upscale_row_words(bench::render_width(c)) : 0; }
constexpr size_t luma_entries(const bench::Case& c) {
  return upscaled(c) ? upscale_luma_entries(bench::render_width(c)) : 0;
}
constexpr size_t scratch_size(const bench::Case& c) {
  uint32_t vertices = 0, triangles = 0;
  for (size_t i = 0; i < mesh_count(c); ++i) {
    vertices += baked_vertex_count(case_mesh(c, i).data);
    triangles += baked_triangle_count(case_mesh(c, i).data);
  }
  return scratch_bytes(vertices, triangles, clip_reserve,
                       band_count(bench::render_height(c), bench::render_band_height(c)));
}

alignas(4) uint8_t color[max_over_cases(color_size)];
uint16_t depth[max_over_cases(depth_size)];
alignas(8) uint8_t scratch[max_over_cases(scratch_size)];
alignas(4) uint8_t output_band[max_over_cases(output_band_size)];
uint32_t upscale_rows[max_over_cases(row_words)];
uint16_t upscale_luma[max_over_cases(luma_entries)];
Upscaler upscaler;
DrawRecord draws[max_meshes];
Renderer renderer;
OverlayItem text_item;
Overlay overlay{&text_item, 1};  // the scene case's text line; empty otherwise

void no_band(void*, const Band&) {}  // frames before the last: counted, not folded

bool fail(const char* what) {
  char line[160];
  append(append(append(line, "bench: "), what), "\n");
  semihosting::write0(line);
  return false;
}

// "CASE FRAMES" from the command line; false (after saying why) when it is not that.
bool parse_command_line(const bench::Case** found, uint32_t* frames) {
  char text[64];
  if (!semihosting::get_cmdline(text, sizeof text)) return fail("no semihosting command line");
  char* space = std::strchr(text, ' ');
  if (space == nullptr) return fail("usage: CASE FRAMES");
  *space = '\0';
  *found = nullptr;
  for (const bench::Case& c : bench::cases)
    if (on_board(c) && std::strcmp(c.name, text) == 0) *found = &c;
  if (*found == nullptr) return fail("no such case on the board");
  *frames = 0;
  for (const char* p = space + 1; *p != '\0' && *frames <= 100000; ++p) {
    if (*p < '0' || *p > '9') return fail("FRAMES: not a number");
    *frames = *frames * 10 + uint32_t(*p - '0');
  }
  return (*frames >= 1 && *frames <= 100000) || fail("FRAMES: 1 to 100000");
}

Status init(const bench::Case& c) {
  RendererConfig config;
  config.width = bench::render_width(c);
  config.height = bench::render_height(c);
  config.format = c.format;
  config.band_height = bench::render_band_height(c);
  config.color = color;
  config.color_stride = bench::render_width(c) * bytes_per_pixel(c.format);
  config.depth = depth;
  config.scratch = scratch;
  config.scratch_bytes = c.streamed_scratch ? c.streamed_scratch : sizeof scratch;
  config.geometry = c.streamed_scratch ? Geometry::streamed : Geometry::stored;
  config.draws = draws;
  config.max_draws = int32_t(mesh_count(c));
  return renderer.init(config);
}

// fixel-bench's statistics line (its text after the timings) and the last frame's CRC-32.
void report(const bench::Case& c, const FrameStats& t, uint32_t frames, uint32_t crc) {
  char line[320];
  char* out = bench::append_frame_stats(append(append(line, c.name), " "), t, frames);
  out = append_hex32(append(out, "\nlast frame crc32 0x"), crc);
  append(out, "\n");
  semihosting::write0(line);
}

}  // namespace

bool run() {
  const bench::Case* c = nullptr;
  uint32_t frames = 0;  // set by parse_command_line when it succeeds
  if (!parse_command_line(&c, &frames)) return false;
  MeshView meshes[max_meshes];
  for (size_t i = 0; i < mesh_count(*c); ++i) {
    const BakedMesh baked = case_mesh(*c, i);
    if (const MeshError e = validate_mesh(baked.data, baked.size, &meshes[i]); e != MeshError::ok)
      return fail(mesh_error_text(e));
  }
  TextureView texture;
  Material material = bench::material;
  if (c->meshes == bench::CaseMeshes::textured) {
    if (const TextureError e =
            validate_texture(icosphere4_textured_texture, icosphere4_textured_texture_size, &texture);
        e != TextureError::ok)
      return fail(texture_error_text(e));
    material = bench::textured_material(&texture);
  }
  if (const Status s = init(*c); s != Status::ok) return fail(status_text(s));
  if (c->meshes == bench::CaseMeshes::objects) overlay.text(4, 4, bench::scene_text, bench::grey(100));
  FrameSetup setup = bench::setup;
  setup.overlay = &overlay;
  FrameStats total{};
  uint32_t crc = ~0u;
  for (uint32_t f = 0; f < frames; ++f) {
    const BandSink sink = f + 1 == frames ? fold_band : nullptr;
    renderer.begin_frame(setup);
    bench::draw_case(renderer, c->meshes, c->shading, meshes, material, int32_t(f));
    if (upscaled(*c)) {  // the upscaler's bands, not the render's, go to the sink
      if (bench::init_upscaler(upscaler, *c, upscale_rows, upscale_luma, output_band, sink ? sink : no_band, &crc) !=
          Status::ok)
        return fail("upscaler: bad configuration");
      renderer.end_frame(Upscaler::take_band, &upscaler);
    } else {
      renderer.end_frame(sink, &crc);
    }
    total += renderer.stats();
  }
  report(*c, total, frames, ~crc);
  return true;
}

}  // namespace fixel::board
