// SPDX-License-Identifier: MIT
// The Cortex-M4 bench firmware (bench.elf): draws one case of the benchmark's scenes (../bench_scene.h, the frames
// fixel-bench draws) for N frames, as tools/bench.sh counts them: the cases of the two icospheres compiled in. The semihosting command line names the case and
// N (QEMU: -semihosting-config enable=on,target=native,arg=standard,arg=31). It prints fixel-bench's per-frame
// statistics and the last frame's CRC-32; only the last frame goes to a sink, so the other frames cost what
// fixel-bench's render_frame() does and the CRC cancels out of (count of 31 frames − count of 1) / 30.
#include <cstring>
#include <iterator>

#include "bench_scene.h"
#include "frame.h"
#include "meshes/icosphere4_mesh.h"
#include "meshes/icosphere4_textured.h"
#include "semihosting.h"
#include "startup.h"

namespace fixel::board {
namespace {

constexpr uint32_t clip_reserve = 64;  // as fixel-bench

// The cases the board draws: those of the two icospheres compiled in (the others' meshes are baked on the host).
constexpr bool on_board(const bench::Case& c) {
  return c.meshes == bench::CaseMeshes::icosphere || c.meshes == bench::CaseMeshes::textured;
}
constexpr const unsigned char* case_mesh(const bench::Case& c) {
  return c.meshes == bench::CaseMeshes::textured ? icosphere4_textured : icosphere4_mesh;
}
constexpr unsigned case_mesh_size(const bench::Case& c) {
  return c.meshes == bench::CaseMeshes::textured ? icosphere4_textured_size : icosphere4_mesh_size;
}

// Buffers for the largest of the board's cases.
constexpr size_t max_over_cases(size_t (*size)(const bench::Case&)) {
  size_t m = 0;
  for (const bench::Case& c : bench::cases)
    if (on_board(c) && size(c) > m) m = size(c);
  return m;
}
constexpr size_t color_size(const bench::Case& c) {
  return size_t(bench::frame_width * c.band_height * bytes_per_pixel(c.format));
}
constexpr size_t depth_size(const bench::Case& c) { return size_t(bench::frame_width * c.band_height); }
constexpr size_t scratch_size(const bench::Case& c) {
  return scratch_bytes(baked_vertex_count(case_mesh(c)), baked_triangle_count(case_mesh(c)), clip_reserve,
                       band_count(bench::frame_height, c.band_height));
}

alignas(4) uint8_t color[max_over_cases(color_size)];
uint16_t depth[max_over_cases(depth_size)];
alignas(8) uint8_t scratch[max_over_cases(scratch_size)];
Renderer renderer;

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
  config.width = bench::frame_width;
  config.height = bench::frame_height;
  config.format = c.format;
  config.band_height = c.band_height;
  config.color = color;
  config.color_stride = bench::frame_width * bytes_per_pixel(c.format);
  config.depth = depth;
  config.scratch = scratch;
  config.scratch_bytes = c.streamed_scratch ? c.streamed_scratch : sizeof scratch;
  config.geometry = c.streamed_scratch ? Geometry::streamed : Geometry::stored;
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
  MeshView mesh;
  if (const MeshError e = validate_mesh(case_mesh(*c), case_mesh_size(*c), &mesh); e != MeshError::ok)
    return fail(mesh_error_text(e));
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
  FrameStats total{};
  uint32_t crc = ~0u;
  for (uint32_t f = 0; f < frames; ++f) {
    renderer.begin_frame(bench::setup);
    renderer.draw(mesh, bench::model(int32_t(f)), material, c->shading, Culling::back);
    renderer.end_frame(f + 1 == frames ? fold_band : nullptr, &crc);
    total += renderer.stats();
  }
  report(*c, total, frames, ~crc);
  return true;
}

}  // namespace fixel::board
