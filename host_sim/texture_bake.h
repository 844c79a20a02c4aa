// SPDX-License-Identifier: MIT
// Baking: an RGB8 image → the texture blob firmware_core samples (fixel/texture.h), and back, for the host tools.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "fixel/texture.h"
#include "image.h"

namespace fixel::host {

// The baked form of image. With mipmaps, each level is made from the one before it by a 2×2 box average in 8 bits a
// channel, rounded to nearest (a side already 1 texel wide averages 2 texels), down to 1 × 1; then every level is
// converted to the texel format: rgb565 rounds each channel to the nearest 5- or 6-bit level (r5 = (r8·31 + 127) /
// 255), rgb888 keeps it. Throws ToolError "name: problem" for an empty image, a side that is not a power of two
// (suggesting the nearest sizes that are) or beyond texture_max_side.
std::vector<uint8_t> bake_texture(const Image& image, TexelFormat format, bool mipmaps, const std::string& name);

// The validated view of a blob; ToolError "name: <texture_error_text>" when firmware_core would refuse it.
TextureView texture_view(const std::vector<uint8_t>& blob, const std::string& name);

// Level `level` of a validated texture as an RGB8 image: rgb565 widened by bit replication (r8 = r5 << 3 | r5 >> 2,
// g8 = g6 << 2 | g6 >> 4), as fixel/texture.h states sampling does.
Image texture_level_image(const TextureView& view, int level);

// A texture by its extension (case-insensitive): .fxt read whole and validated (platform/baked_texture_file.h),
// .png baked as rgb565 with mipmaps. ToolError "path: problem".
std::vector<uint8_t> load_texture(const std::string& path);

const char* texel_format_name(TexelFormat format);  // "rgb565", "rgb888"

// "256×128 rgb565, 9 levels, 87448 bytes": level 0's size, the format, the levels and the blob's bytes.
std::string texture_summary(const TextureView& view);

// The summary, then a line for each level: its size, where it starts and its texels' bytes. For the commands.
std::string texture_report(const std::string& title, const TextureView& view);

}  // namespace fixel::host
