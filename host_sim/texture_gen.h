// SPDX-License-Identifier: MIT
// The project's own procedural textures: images with known content for the tests, the benchmark and the precision
// scenes, made here so that no texture in the repository is copied from elsewhere.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "image.h"

namespace fixel::host {

using Rgb8 = std::array<uint8_t, 3>;

// size × size texels of cells × cells squares (size divisible by cells), alternating a and b, a at the top left.
Image make_checker(int size, int cells, Rgb8 a, Rgb8 b);

// size × size (size >= 16): a checker of 8 × 8 cells whose colours run in hue across and in brightness down, with a
// white grid line at each cell's top and left edge: every texel's neighbourhood is distinct, so a wrong texel,
// flip or wrap shows, and the lines and edges alias when sampled too coarsely.
Image make_test_card(int size);

// The standard set tools/make-meshes.sh writes to meshes/ (as PNG and baked .fxt), in a fixed order.
std::vector<std::string> texture_generator_names();
std::string texture_generator_description(const std::string& name);
// Builds a standard texture by name; throws ToolError for an unknown name.
Image generate_texture(const std::string& name);

}  // namespace fixel::host
