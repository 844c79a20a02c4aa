// SPDX-License-Identifier: MIT
// The README's firmware example ("In your firmware"), built and run by CTest (readme_example) so that it stays
// true; readme_example_matches checks that the README's code blocks there are this file's, verbatim. After the
// README's code, a panel_write that checks what the band sink sends, and traps on a fault: no library calls, since
// tests/package also builds this for the bare-metal board.
#include <fixel/renderer.h>

#include "meshes/icosphere4_mesh.h"  // const array from `fixel-sim mesh ... --header`

using namespace fixel;

static uint8_t color[320 * 16 * 2];   // one 16-row band, RGB565 big-endian, as SPI panels take it
static uint16_t depth[320 * 16];
alignas(8) static uint8_t scratch[24 * 1024];  // the geometry, streamed: the same for any mesh
static_assert(sizeof scratch >= min_streamed_scratch_bytes);
static Renderer r;                              // 13 KB: static, not on a microcontroller's small stack

// The board's SPI link to the panel: the command byte with D/C low, then its data with D/C high.
void panel_write(uint8_t command, const uint8_t* data, size_t size);

// A band to an ILI9341 or ST7789 in landscape: the window of its rows (CASET, RASET), then its pixels (RAMWR),
// whole rows, since color_stride is the row's width.
void send_band(void*, const Band& band) {
  const int32_t last_x = band.color->width - 1, last_y = band.y_end - 1;
  const uint8_t columns[] = {0, 0, uint8_t(last_x >> 8), uint8_t(last_x)};
  const uint8_t rows[] = {uint8_t(band.y_begin >> 8), uint8_t(band.y_begin), uint8_t(last_y >> 8), uint8_t(last_y)};
  panel_write(0x2A, columns, sizeof columns);
  panel_write(0x2B, rows, sizeof rows);
  panel_write(0x2C, band.color->pixels, size_t(band.color->stride) * size_t(band.y_end - band.y_begin));
}

int main() {
  MeshView mesh;
  if (validate_mesh(icosphere4_mesh, icosphere4_mesh_size, &mesh) != MeshError::ok) return 1;
  RendererConfig cfg;
  cfg.width = 320; cfg.height = 240; cfg.format = PixelFormat::rgb565_be; cfg.band_height = 16;
  cfg.color = color; cfg.color_stride = 320 * 2; cfg.depth = depth;
  cfg.scratch = scratch; cfg.scratch_bytes = sizeof scratch; cfg.geometry = Geometry::streamed;
  if (r.init(cfg) != Status::ok) return 1;

  const q16 one = q16::one();
  Light sun;
  sun.vector = {one, one, one};                                   // toward the light, world space
  sun.ambient = {q30::ratio(15, 100), q30::ratio(15, 100), q30::ratio(15, 100)};
  sun.diffuse = {q30::ratio(85, 100), q30::ratio(85, 100), q30::ratio(85, 100)};
  Material m;
  m.ambient = m.diffuse = {q30::one(), q30::ratio(3, 4), q30::ratio(45, 100)};
  FrameSetup frame;
  frame.camera = {{}, {q16{}, q16{}, -one}, {q16{}, one, q16{}}, Angle{0x2AAAAAAB} /* 60° */, one, q16::from_int(10)};
  frame.lights = &sun;
  frame.light_count = 1;

  for (uint32_t t = 0;; t += 0x01000000) {                       // a little more of a turn each frame
    r.begin_frame(frame);
    r.draw(mesh, translate({q16{}, q16{}, q16::from_int(-3)}) * rotate_y(Angle{t}), m, Shading::gouraud, Culling::back);
    r.end_frame(send_band, nullptr);
    if (t > 0x10000000) break;
  }
  return r.stats().pixels_written > 0 ? 0 : 1;
}

namespace {

// What the panel has been sent: the window's rows, and the next row a frame's bands must start at.
int32_t window_first = 0, window_last = 0, next_row = 0;

int32_t word(const uint8_t* data) { return data[0] << 8 | data[1]; }

void require(bool holds) {
  if (!holds) __builtin_trap();
}

}  // namespace

// The panel's side: each band a window of whole 320-pixel rows, bands top to bottom, each frame all 240 rows.
void panel_write(uint8_t command, const uint8_t* data, size_t size) {
  if (command == 0x2A) require(size == 4 && word(data) == 0 && word(data + 2) == 319);
  if (command == 0x2B) {
    require(size == 4);
    window_first = word(data);
    window_last = word(data + 2);
    require(window_first == next_row && window_last >= window_first && window_last <= 239);
  }
  if (command == 0x2C) {
    require(size == size_t(window_last - window_first + 1) * 320 * 2);
    next_row = window_last == 239 ? 0 : window_last + 1;
  }
}
