// SPDX-License-Identifier: MIT
// The frame the Cortex-M4 firmware renders: one scene, one compiled-in baked mesh, 320×240 RGB565 in 16-row bands,
// folded into a CRC-32 instead of sent to a display. The host build renders the same frame from the same source
// (tests/CMakeLists.txt, bare_metal_host), so equal checksums mean firmware_core is bit-exact on the Cortex-M4.
#pragma once
#include <cstddef>
#include <cstdint>

#include <fixel/renderer.h>

#include "../text.h"

namespace fixel::board {

inline constexpr int32_t frame_width = 320;
inline constexpr int32_t frame_height = 240;
inline constexpr int32_t band_rows = 16;
inline constexpr PixelFormat frame_format = PixelFormat::rgb565;
// The geometry is streamed through this much scratch memory (renderer.h, Geometry::streamed), whatever the mesh:
// with the bands, the Renderer and the stack, the firmware's RAM stays within 64 KB.
inline constexpr size_t scratch_size = 24 * 1024;

struct FrameResult {
  const char* error = nullptr;  // what failed (the mesh, the scratch size, a renderer Status), or nullptr
  uint32_t crc32 = 0;          // of the frame's bytes, row after row
  FrameStats stats{};
};

// The counts in a baked mesh's header (mesh.h: vertex_count at byte 8, triangle_count at 12, little-endian), read at
// compile time (the bench firmware sizes its stored scratch with them).
constexpr uint32_t baked_le32(const unsigned char* p) {
  return uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24;
}
constexpr uint32_t baked_vertex_count(const unsigned char* baked) { return baked_le32(baked + 8); }
constexpr uint32_t baked_triangle_count(const unsigned char* baked) { return baked_le32(baked + 12); }

// An end_frame sink: folds each band's bytes into the CRC-32 at `user` (a uint32_t), kept inverted as zlib does:
// start at ~0u, invert after the last band.
void fold_band(void* user, const Band& band);

// Renders the frame with one shading mode into static band buffers and scratch memory, streaming the geometry.
FrameResult render_frame(Shading shading);

// What the frame's memory is: the static buffers, and what firmware_core says the mesh needs.
struct FrameMemory {
  size_t band_bytes;      // colour and depth band
  size_t scratch_bytes;   // the static scratch array, scratch_size whatever the mesh
  size_t renderer_bytes;  // sizeof(Renderer)
  uint32_t mesh_vertices, mesh_triangles, mesh_bytes;
};
FrameMemory frame_memory();

// "<mesh> <shading>: crc32 0x…, N triangles rasterized, N pixels written\n" (or the error), into `out` (≥ 160
// bytes), NUL-terminated: the line both builds print and the CTest compares. No stdio, so it fits the firmware.
void format_result(char* out, Shading shading, const FrameResult& result);

}  // namespace fixel::board
