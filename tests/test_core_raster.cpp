// SPDX-License-Identifier: MIT
// Raster rules: coverage equals an exact edge-function evaluation with the top-left rule, meshes that tile a
// rectangle cover each of its pixels exactly once, zero-area triangles draw nothing.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "fixel/raster.h"

using namespace fixel;

namespace {

struct P {
  int32_t x, y;  // 1/256 pixel
};

constexpr int W = 61, H = 47;  // odd sizes: nothing lines up by accident

// Exact coverage of pixel (i, j) by triangle abc, by edge functions in 64-bit integers with the top-left rule.
bool covers(P a, P b, P c, int i, int j) {
  int64_t area = (int64_t{b.x} - a.x) * (int64_t{c.y} - a.y) - (int64_t{c.x} - a.x) * (int64_t{b.y} - a.y);
  if (area == 0) return false;
  if (area < 0) std::swap(b, c);
  const P pts[3] = {a, b, c};
  const int64_t px = int64_t{i} * 256 + 128, py = int64_t{j} * 256 + 128;
  for (int k = 0; k < 3; ++k) {
    const P p = pts[k], q = pts[(k + 1) % 3];
    const int64_t dx = int64_t{q.x} - p.x, dy = int64_t{q.y} - p.y;
    const int64_t e = dx * (py - p.y) - dy * (px - p.x);
    if (e < 0) return false;
    // On the edge: inside only for a top edge (horizontal, going right here) or a left edge (going up here).
    if (e == 0 && !((dy == 0 && dx > 0) || dy < 0)) return false;
  }
  return true;
}

// Rasterizes one triangle alone and returns which pixels it wrote (depth cleared first).
std::vector<uint8_t> rasterize_alone(P a, P b, P c, RasterCounters* counters = nullptr) {
  std::vector<uint8_t> color(W * H * 3, 0);
  std::vector<uint16_t> depth(W * H, depth_clear);
  FrameVertex v[3]{};
  const P in[3] = {a, b, c};
  for (int k = 0; k < 3; ++k) v[k].screen = {in[k].x, in[k].y, 1u << 30};
  const FrameVertex* const pv[3] = {&v[0], &v[1], &v[2]};
  RasterState st;
  st.depth = make_depth_params(q16::from_int(1), q16::from_int(10));
  BandBuffers band{{color.data(), W, H, W * 3, PixelFormat::rgb888}, depth.data(), 0, H};
  const int32_t flat[3] = {200 << color_fraction_bits, 100 << color_fraction_bits, 50 << color_fraction_bits};
  RasterCounters local;
  select_rasterizer(Shading::flat, PixelFormat::rgb888, false, false)(pv, flat, st, band, counters ? *counters : local,
                                                                      nullptr, nullptr);
  std::vector<uint8_t> covered(W * H);
  for (size_t k = 0; k < covered.size(); ++k) covered[k] = depth[k] != depth_clear;
  return covered;
}

P random_point(std::mt19937& rng, int margin_px) {
  std::uniform_int_distribution<int32_t> x(-margin_px * 256, (W + margin_px) * 256);
  std::uniform_int_distribution<int32_t> y(-margin_px * 256, (H + margin_px) * 256);
  return {x(rng), y(rng)};
}

}  // namespace

TEST_CASE("coverage equals exact edge functions with the top-left rule") {
  std::mt19937 rng(11);
  for (int n = 0; n < 3000; ++n) {
    P a = random_point(rng, n % 3 == 0 ? 40 : 2), b = random_point(rng, 2), c = random_point(rng, 2);
    if (n % 4 == 1) {  // on the pixel-centre grid and on whole pixels: ties on edges and vertices everywhere
      for (P* p : {&a, &b, &c}) p->x = (p->x / 256) * 256 + ((n / 4) % 2 ? 128 : 0), p->y = (p->y / 256) * 256 + 128;
    }
    if (n % 4 == 2) {  // a sliver: c almost on the line ab
      c = {a.x + (b.x - a.x) / 3 + 1, a.y + (b.y - a.y) / 3};
    }
    const std::vector<uint8_t> got = rasterize_alone(a, b, c);
    for (int j = 0; j < H; ++j)
      for (int i = 0; i < W; ++i) {
        INFO("triangle " << n << " pixel " << i << "," << j);
        REQUIRE(bool(got[size_t(j * W + i)]) == covers(a, b, c, i, j));
      }
  }
}

TEST_CASE("a jittered grid tiling a rectangle covers each pixel exactly once") {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 40; ++trial) {
    const int cols = 2 + trial % 9, rows = 2 + (trial * 7) % 8;
    // The rectangle, in 1/256 pixel, partly off screen in some trials.
    const int32_t x0 = -300 + trial * 37, y0 = -200 + trial * 29;
    const int32_t x1 = x0 + W * 256 - trial * 50, y1 = y0 + H * 256 - trial * 40;
    std::uniform_int_distribution<int32_t> jitter(-60, 60);
    std::vector<P> grid(size_t((cols + 1) * (rows + 1)));
    for (int r = 0; r <= rows; ++r)
      for (int c = 0; c <= cols; ++c) {
        P p{x0 + (x1 - x0) * c / cols, y0 + (y1 - y0) * r / rows};
        if (c > 0 && c < cols) p.x += jitter(rng);  // boundary points move only along the boundary
        if (r > 0 && r < rows) p.y += jitter(rng);
        grid[size_t(r) * size_t(cols + 1) + size_t(c)] = p;
      }
    std::vector<int> count(W * H, 0);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        const P p00 = grid[size_t(r) * size_t(cols + 1) + size_t(c)], p10 = grid[size_t(r) * size_t(cols + 1) + size_t(c) + 1];
        const P p01 = grid[size_t(r + 1) * size_t(cols + 1) + size_t(c)], p11 = grid[size_t(r + 1) * size_t(cols + 1) + size_t(c) + 1];
        const bool diagonal = (rng() & 1u) != 0;
        const P tris[2][3] = {{p00, p10, diagonal ? p11 : p01}, {diagonal ? p00 : p10, p11, p01}};
        for (const auto& t : tris) {
          const std::vector<uint8_t> got = rasterize_alone(t[0], t[1], t[2]);
          for (size_t k = 0; k < count.size(); ++k) count[k] += got[k];
        }
      }
    for (int j = 0; j < H; ++j)
      for (int i = 0; i < W; ++i) {
        const int32_t cx = i * 256 + 128, cy = j * 256 + 128;
        const bool inside = cx >= x0 && cx < x1 && cy >= y0 && cy < y1;
        INFO("trial " << trial << " pixel " << i << "," << j);
        REQUIRE(count[size_t(j * W + i)] == (inside ? 1 : 0));
      }
  }
}

TEST_CASE("a fan around a shared vertex covers each pixel of its polygon exactly once") {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 30; ++trial) {
    const P centre = random_point(rng, 0);
    const int spokes = 3 + trial % 20;
    std::vector<P> ring;
    for (int k = 0; k < spokes; ++k) {
      // A convex ring: points on a circle at increasing angles, rounded to the subpixel grid.
      const double angle = 6.283185307179586 * (k + 0.3 * double(rng() % 100) / 100.0) / spokes;
      ring.push_back({centre.x + int32_t(9000 * std::cos(angle)), centre.y + int32_t(7000 * std::sin(angle))});
    }
    std::vector<int> count(W * H, 0), expected(W * H, 0);
    for (int k = 0; k < spokes; ++k) {
      const P a = centre, b = ring[size_t(k)], c = ring[size_t((k + 1) % spokes)];
      const std::vector<uint8_t> got = rasterize_alone(a, b, c);
      for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
          count[size_t(j) * size_t(W) + size_t(i)] += got[size_t(j) * size_t(W) + size_t(i)];
          expected[size_t(j) * size_t(W) + size_t(i)] += covers(a, b, c, i, j);
        }
    }
    for (size_t k = 0; k < count.size(); ++k) {
      REQUIRE(count[k] <= 1);
      REQUIRE(count[k] == expected[k]);
    }
  }
}

TEST_CASE("zero-area triangles write nothing") {
  std::mt19937 rng(14);
  for (int n = 0; n < 500; ++n) {
    const P a = random_point(rng, 5), b = random_point(rng, 5);
    const int32_t k = int32_t(rng() % 5) - 2;
    const P c{a.x + k * (b.x - a.x), a.y + k * (b.y - a.y)};  // on the line through a and b (or repeated)
    RasterCounters counters;
    const std::vector<uint8_t> got = rasterize_alone(a, b, c, &counters);
    REQUIRE(counters.tested == 0);
    for (uint8_t g : got) REQUIRE(g == 0);
  }
}
