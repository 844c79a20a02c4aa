// The README's firmware example, built and run by CTest (readme_example) so that it stays true.
#include <fixel/renderer.h>

#include "meshes/icosphere4_mesh.h"  // const array from `fixel-sim mesh ... --header`

using namespace fixel;

static uint8_t color[320 * 16 * 2];   // one 16-row band, RGB565
static uint16_t depth[320 * 16];
alignas(8) static uint8_t scratch[24 * 1024];  // the geometry, streamed: the same for any mesh
static Renderer r;                              // 13 KB: static, not on a microcontroller's small stack

void send_band(void*, const Band& band) { /* e.g. CASET/RASET/RAMWR rows band.y_begin..band.y_end */ (void)band; }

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
