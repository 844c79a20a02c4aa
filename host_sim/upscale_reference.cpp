// SPDX-License-Identifier: MIT
// The upscaling reference (upscale_reference.h): each filter one function of an output pixel's input position.
#include "upscale_reference.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "tool_error.h"

namespace fixel::host {

namespace {

using Rgb = std::array<double, 3>;

// The input's levels, with the edge pixels repeated beyond it, and the luma upscale.h defines.
struct Source {
  const Target& image;
  ChannelMax max = channel_max(image.format);
  Levels at(int32_t x, int32_t y) const {
    return load_pixel(image, std::clamp(x, 0, image.width - 1), std::clamp(y, 0, image.height - 1));
  }
  static int32_t widen(uint32_t level, int32_t max) {  // bit replication to 8 bits
    return max == 31 ? int32_t(level << 3 | level >> 2) : max == 63 ? int32_t(level << 2 | level >> 4) : int32_t(level);
  }
  int32_t luma(int32_t x, int32_t y) const {
    const Levels l = at(x, y);
    return widen(l.r, max.r) + 2 * widen(l.g, max.g) + widen(l.b, max.b);
  }
};

Rgb rgb(Levels l) { return {double(l.r), double(l.g), double(l.b)}; }
bool equal(Levels a, Levels b) { return a.r == b.r && a.g == b.g && a.b == b.b; }

Rgb bilinear(const Source& s, int32_t x, int32_t y, double fx, double fy) {
  const Rgb a = rgb(s.at(x, y)), b = rgb(s.at(x + 1, y)), c = rgb(s.at(x, y + 1)), d = rgb(s.at(x + 1, y + 1));
  Rgb out{};
  for (size_t k = 0; k < 3; ++k) out[k] = (a[k] * (1 - fx) + b[k] * fx) * (1 - fy) + (c[k] * (1 - fx) + d[k] * fx) * fy;
  return out;
}

double sinc(double x) { return x == 0 ? 1 : std::sin(std::numbers::pi * x) / (std::numbers::pi * x); }
double lanczos2(double r) { return r < 2 ? sinc(r) * sinc(r / 2) : 0; }

// Step 3 of upscale.h's edge filter.
Rgb edge_kernel(const Source& s, int32_t x, int32_t y, double fx, double fy, int bin) {
  const double angle = bin * std::numbers::pi / upscale_directions;
  const double c = std::cos(angle), sn = std::sin(angle);
  const double stretch = double(upscale_stretch_num) / upscale_stretch_den;
  constexpr int taps[12][2] = {{0, -1}, {1, -1}, {-1, 0}, {0, 0}, {1, 0}, {2, 0},
                               {-1, 1}, {0, 1},  {1, 1},  {2, 1}, {0, 2}, {1, 2}};
  Rgb sum{};
  double weights = 0;
  for (const auto& t : taps) {
    const double dx = t[0] - fx, dy = t[1] - fy;
    const double across = dx * c + dy * sn, along = (dy * c - dx * sn) / stretch;
    const double w = lanczos2(std::sqrt(across * across + along * along));
    const Rgb v = rgb(s.at(x + t[0], y + t[1]));
    for (size_t k = 0; k < 3; ++k) sum[k] += w * v[k];
    weights += w;
  }
  const Levels corners[4] = {s.at(x, y), s.at(x + 1, y), s.at(x, y + 1), s.at(x + 1, y + 1)};
  Rgb out{};
  for (size_t k = 0; k < 3; ++k) {
    double lo = 1e9, hi = -1e9;
    for (const Levels& l : corners) lo = std::min(lo, rgb(l)[k]), hi = std::max(hi, rgb(l)[k]);
    out[k] = std::clamp(sum[k] / weights, lo, hi);
  }
  return out;
}

Rgb edge_adaptive(const Source& s, int32_t x, int32_t y, double fx, double fy) {
  const Levels a = s.at(x, y);
  if (equal(a, s.at(x + 1, y)) && equal(a, s.at(x, y + 1)) && equal(a, s.at(x + 1, y + 1))) return rgb(a);
  const int32_t l[4] = {s.luma(x, y), s.luma(x + 1, y), s.luma(x, y + 1), s.luma(x + 1, y + 1)};
  if (*std::max_element(l, l + 4) - *std::min_element(l, l + 4) < upscale_edge_contrast)
    return bilinear(s, x, y, fx, fy);
  int32_t gx = 0, gy = 0;
  for (int32_t py = y; py <= y + 1; ++py)
    for (int32_t px = x; px <= x + 1; ++px) {
      gx += s.luma(px + 1, py) - s.luma(px - 1, py);
      gy += s.luma(px, py + 1) - s.luma(px, py - 1);
    }
  if (gx == 0 && gy == 0) return bilinear(s, x, y, fx, fy);
  return edge_kernel(s, x, y, fx, fy, upscale_direction(gx, gy));
}

uint32_t level(double v, int32_t max) { return uint32_t(std::clamp(std::floor(v + 0.5), 0.0, double(max))); }

}  // namespace

bool parse_upscale_filter(const std::string& name, UpscaleFilter& out) {
  for (UpscaleFilter f : {UpscaleFilter::nearest, UpscaleFilter::bilinear, UpscaleFilter::edge})
    if (name == upscale_filter_name(f)) return out = f, true;
  return false;
}

const char* upscale_filter_name(UpscaleFilter f) {
  switch (f) {
    case UpscaleFilter::nearest: return "nearest";
    case UpscaleFilter::bilinear: return "bilinear";
    case UpscaleFilter::edge: return "edge";
  }
  return "?";
}

std::vector<Levels> upscale_reference(const Target& in, int32_t out_width, int32_t out_height, UpscaleFilter filter) {
  if (in.width < 1 || in.height < 1 || out_width < in.width || out_height < in.height ||
      out_width > 2 * in.width || out_height > 2 * in.height || out_width > max_target_size ||
      out_height > max_target_size)
    throw ToolError("upscale: " + std::to_string(in.width) + "x" + std::to_string(in.height) + " to " +
                    std::to_string(out_width) + "x" + std::to_string(out_height) +
                    ": each side must grow by 1 to 2 times, to at most " + std::to_string(max_target_size));
  const Source s{in};
  std::vector<Levels> out(size_t(out_width) * size_t(out_height));
  const double sx = double(in.width) / out_width, sy = double(in.height) / out_height;
  for (int32_t y = 0; y < out_height; ++y)
    for (int32_t x = 0; x < out_width; ++x) {
      const double px = (x + 0.5) * sx - 0.5, py = (y + 0.5) * sy - 0.5;
      const int32_t ix = int32_t(std::floor(px)), iy = int32_t(std::floor(py));
      const double fx = px - ix, fy = py - iy;
      const Rgb c = filter == UpscaleFilter::nearest  ? rgb(s.at(ix + (fx >= 0.5), iy + (fy >= 0.5)))
                    : filter == UpscaleFilter::bilinear ? bilinear(s, ix, iy, fx, fy)
                                                        : edge_adaptive(s, ix, iy, fx, fy);
      out[size_t(y) * size_t(out_width) + size_t(x)] = {level(c[0], s.max.r), level(c[1], s.max.g), level(c[2], s.max.b)};
    }
  return out;
}

}  // namespace fixel::host
