// SPDX-License-Identifier: MIT
// PNG files of the host tools: 8-bit RGB colour images and 16-bit grey depth-code images (libpng).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace fixel::host {

// RGB8, row-major, no row padding: pixel (x, y) starts at rgb[3 * (y * width + x)].
struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
};

// One 16-bit depth code per pixel, row-major.
struct DepthImage {
  int width = 0, height = 0;
  std::vector<uint16_t> depth;
};

// Largest image the tools read or write: a larger header is rejected before anything is allocated.
inline constexpr int kMaxImageSide = 16384;
inline constexpr long kMaxImagePixels = 64L << 20;

// Any PNG colour type and bit depth becomes RGB8: grey is replicated, palettes expanded, alpha dropped,
// 16-bit samples rounded to (v * 255 + 32767) / 65535. Throws ToolError "path: problem".
Image read_png(const std::string& path);
// Only a 16-bit grey PNG, values kept exactly.
DepthImage read_depth_png(const std::string& path);

// The PNG file's bytes, for an OutputSet (output_files.h); path only names the file in a ToolError.
std::string encode_png(const std::string& path, const Image& image);
std::string encode_depth_png(const std::string& path, const DepthImage& depth);  // 16-bit grey

// Encoded and written as a set of one file (write_file); throws ToolError on failure.
void write_png(const std::string& path, const Image& image);
void write_depth_png(const std::string& path, const DepthImage& depth);

}  // namespace fixel::host
