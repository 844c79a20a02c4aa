// SPDX-License-Identifier: MIT
#include "texture_gen.h"

#include "tool_error.h"

namespace fixel::host {

namespace {

void put(Image& image, int x, int y, Rgb8 c) {
  uint8_t* p = &image.rgb[3 * (size_t(y) * size_t(image.width) + size_t(x))];
  p[0] = c[0];
  p[1] = c[1];
  p[2] = c[2];
}

Image blank(int size) {
  Image image;
  image.width = image.height = size;
  image.rgb.assign(3 * size_t(size) * size_t(size), 0);
  return image;
}

// A saturated colour of hue h in 0..5 sixths (integer steps of 1/256 of a sixth), scaled by brightness 0..255.
Rgb8 hue(int h, int brightness) {
  const int sixth = h >> 8, f = h & 255;
  int r = 0, g = 0, b = 0;
  switch (sixth % 6) {
    case 0: r = 255, g = f; break;
    case 1: r = 255 - f, g = 255; break;
    case 2: g = 255, b = f; break;
    case 3: g = 255 - f, b = 255; break;
    case 4: r = f, b = 255; break;
    default: r = 255, b = 255 - f; break;
  }
  auto scale = [brightness](int c) { return uint8_t((c * brightness + 127) / 255); };
  return {scale(r), scale(g), scale(b)};
}

struct Standard {
  const char* name;
  const char* description;
  Image (*make)();
};

const Standard standards[] = {
    {"checker", "64×64 black and white checker of 8×8 cells: the floor of the mipmap scenes",
     [] { return make_checker(64, 8, {255, 255, 255}, {0, 0, 0}); }},
    {"test-card", "256×256 test card: hue across, brightness down, grid lines (the benchmark's texture)",
     [] { return make_test_card(256); }},
};

const Standard& standard(const std::string& name) {
  for (const Standard& s : standards)
    if (name == s.name) return s;
  throw ToolError("unknown texture '" + name + "'");
}

}  // namespace

Image make_checker(int size, int cells, Rgb8 a, Rgb8 b) {
  Image image = blank(size);
  const int cell = size / cells;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) put(image, x, y, ((x / cell + y / cell) & 1) == 0 ? a : b);
  return image;
}

Image make_test_card(int size) {
  Image image = blank(size);
  const int cell = size / 8;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const int h = x * 6 * 256 / size, brightness = 255 - y * 191 / size;
      const bool dark = ((x / cell + y / cell) & 1) != 0;
      const bool line = x % cell == 0 || y % cell == 0;
      put(image, x, y, line ? Rgb8{255, 255, 255} : hue(h, dark ? brightness / 2 : brightness));
    }
  return image;
}

std::vector<std::string> texture_generator_names() {
  std::vector<std::string> names;
  for (const Standard& s : standards) names.emplace_back(s.name);
  return names;
}

std::string texture_generator_description(const std::string& name) { return standard(name).description; }

Image generate_texture(const std::string& name) { return standard(name).make(); }

}  // namespace fixel::host
