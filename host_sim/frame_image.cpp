// SPDX-License-Identifier: MIT
// firmware_core's frames as host images.
#include "frame_image.h"

#include <algorithm>
#include <vector>

#include "tool_error.h"

namespace fixel::host {

namespace {

std::array<uint8_t, 3> widen(Levels l, ChannelMax m) {
  return {widen_level(l.r, m.r), widen_level(l.g, m.g), widen_level(l.b, m.b)};
}

struct OnePixel {
  Levels levels{};
};

void keep_pixel(void* user, const Band& band) { static_cast<OnePixel*>(user)->levels = load_pixel(*band.color, 0, 0); }

}  // namespace

uint8_t widen_level(uint32_t level, int32_t max) {
  return uint8_t((level * 255u + uint32_t(max) / 2) / uint32_t(max));
}

Image to_image(const platform::FrameImage& frame) {
  Image image;
  image.width = frame.width;
  image.height = frame.height;
  image.rgb.resize(size_t(frame.width) * size_t(frame.height) * 3);
  // Target holds a mutable pointer for rendering; load_pixel only reads through it.
  const Target t{const_cast<uint8_t*>(frame.pixels.data()), frame.width, frame.height, frame.stride, frame.format};
  const ChannelMax m = channel_max(frame.format);
  for (int32_t y = 0; y < frame.height; ++y)
    for (int32_t x = 0; x < frame.width; ++x) {
      const std::array<uint8_t, 3> rgb = widen(load_pixel(t, x, y), m);
      const size_t at = (size_t(y) * size_t(frame.width) + size_t(x)) * 3;
      std::copy(rgb.begin(), rgb.end(), image.rgb.begin() + std::ptrdiff_t(at));
    }
  return image;
}

std::array<uint8_t, 3> firmware_background(const platform::SceneSetup& setup, const std::string& name) {
  std::vector<uint8_t> color(size_t(bytes_per_pixel(setup.format)));
  uint16_t depth = 0;
  std::vector<uint64_t> scratch(scratch_bytes(0, 0, 0) / sizeof(uint64_t) + 1);
  RendererConfig cfg;
  cfg.width = 1;
  cfg.height = 1;
  cfg.format = setup.format;
  cfg.band_height = 1;
  cfg.color = color.data();
  cfg.color_stride = bytes_per_pixel(setup.format);
  cfg.depth = &depth;
  cfg.scratch = scratch.data();
  cfg.scratch_bytes = scratch.size() * sizeof(uint64_t);
  Renderer renderer;
  OnePixel pixel;
  Status s = renderer.init(cfg);
  if (s == Status::ok) s = renderer.begin_frame(setup.frame);
  if (s == Status::ok) s = renderer.end_frame(keep_pixel, &pixel);
  if (s != Status::ok) fail(name, std::string("background frame: ") + status_text(s));
  return widen(pixel.levels, channel_max(setup.format));
}

}  // namespace fixel::host
