// SPDX-License-Identifier: MIT
// firmware_core built with only some pixel formats (FIXEL_PIXEL_FORMATS, target.h), as a firmware for one display
// is: the formats compiled in render, the others are refused by Renderer::init. Built against firmware_core's
// sources directly with FIXEL_PIXEL_FORMATS=0x2 (rgb565_be only); exit status 0 when all holds.
#include <fixel/renderer.h>

#include <cstdio>

using namespace fixel;

static_assert(pixel_format_compiled(PixelFormat::rgb565_be) && !pixel_format_compiled(PixelFormat::rgb565));

int main() {
  static uint8_t color[16 * 16 * 4];
  static uint16_t depth[16 * 16];
  alignas(8) static uint8_t scratch[scratch_bytes(0, 0, 0, 1)];
  int failures = 0;
  for (int f = 0; f < pixel_format_count; ++f) {
    const auto format = PixelFormat(f);
    RendererConfig c;
    c.width = c.height = c.band_height = 16;
    c.format = format;
    c.color = color;
    c.color_stride = 16 * bytes_per_pixel(format);
    c.depth = depth;
    c.scratch = scratch;
    c.scratch_bytes = sizeof scratch;
    Renderer r;
    const Status want = format == PixelFormat::rgb565_be ? Status::ok : Status::bad_config;
    if (r.init(c) != want) {
      std::printf("format %d: init gave '%s', want '%s'\n", f, status_text(r.init(c)), status_text(want));
      ++failures;
    }
  }
  return failures == 0 ? 0 : 1;
}
