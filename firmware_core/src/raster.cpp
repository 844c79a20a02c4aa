// Raster: triangle setup, the exact edge walk, and one span loop per set of interpolated attributes.
//
// Why no clamp in the pack: the colour at a pixel centre inside the triangle is a convex combination of the vertex
// colours (each in 0..max levels), plus the error of the setup (each gradient rounded to 2^-20 of a level, times at
// most 2^14 pixels of distance from the anchor vertex: below 2^-6 of a level). The rounding offset of half a level
// (or the dither offset, at least 1/32 of a level from either end) keeps the truncated level within 0..max.
#include "fixel/raster.h"

#include <bit>

namespace fixel {

namespace {

constexpr int64_t floor_div(int64_t a, int64_t b) {  // b > 0
  const int64_t q = a / b;
  return (a % b < 0) ? q - 1 : q;
}
constexpr int64_t ceil_div(int64_t a, int64_t b) { return -floor_div(-a, b); }

// 256 / area2, set up once per triangle so that each gradient costs two multiplies instead of a 64-bit division:
// with b the bit length of |area2|, inverse = floor(2^(b+30) / |area2|) lies in (2^30, 2^31], and
//   256·num / area2 = num · inverse / 2^(b+22),
// taken in two halves, num = high·2^24 + low, so that no product passes 2^62 (|num| < 2^55, raster.h). The result
// is within 2 steps plus 2^-29 of the exact gradient. Triangles of under 1/256 pixel² take the exact division.
struct InverseArea {
  int64_t area2;
  int64_t inverse;
  int bits;
};

InverseArea inverse_area(int64_t area2) {
  const uint64_t a = uint64_t(area2 < 0 ? -area2 : area2);
  const int bits = 64 - std::countl_zero(a);
  return {area2, a >= 256 ? int64_t((uint64_t{1} << (bits + 30)) / a) : 0, bits};
}

int32_t gradient(int64_t num, const InverseArea& ia) {
  if (ia.inverse == 0) {  // tiny: exact division, the quotient clamped where the result saturates anyway
    int64_t q = num / ia.area2;
    constexpr int64_t limit = int64_t{1} << 40;
    q = q > limit ? limit : q < -limit ? -limit : q;
    return saturate32(q * 256 + (num % ia.area2) * 256 / ia.area2);
  }
  const int64_t high = num >> 24, low = num & ((int64_t{1} << 24) - 1);
  const int64_t g = ((high * ia.inverse) >> (ia.bits - 2)) + ((low * ia.inverse) >> (ia.bits + 22));
  return saturate32(ia.area2 < 0 ? -g : g);
}

// The first pixel whose centre is at or right of an edge, row by row: x = ceil((x_edge − 128) / 256) kept exact
// as x·den − num = error in [0, den), num advancing by `step` each row.
struct EdgeWalk {
  int32_t x, error, den, step_q, step_r;

  void start(const ScreenPos& p, const ScreenPos& q, int32_t row) {
    const int64_t d = int64_t{q.y} - p.y;  // > 0: rows are only walked between distinct y
    const int64_t dx = int64_t{q.x} - p.x;
    const int64_t den64 = 256 * d;
    const int64_t num = (int64_t{p.x} - 128) * d + (int64_t{row} * 256 + 128 - p.y) * dx;
    const int64_t xi = ceil_div(num, den64);
    x = static_cast<int32_t>(xi);
    den = static_cast<int32_t>(den64);
    error = static_cast<int32_t>(xi * den64 - num);
    const int64_t step = 256 * dx;
    const int64_t sq = floor_div(step, den64);
    step_q = static_cast<int32_t>(sq);
    step_r = static_cast<int32_t>(step - sq * den64);
  }
  void next_row() {
    x += step_q;
    error -= step_r;
    if (error < 0) {
      error += den;
      ++x;
    }
  }
};

// A linear attribute over the triangle: value at vertex `a` and per-pixel gradients.
struct Plane {
  int64_t at_anchor;
  int32_t dx, dy;
  // Value at the centre of pixel (x, row); anchor at (ax, ay) in 1/256 pixel.
  int64_t at(int32_t x, int32_t row, int32_t ax, int32_t ay) const {
    const int64_t ox = int64_t{x} * 256 + 128 - ax, oy = int64_t{row} * 256 + 128 - ay;
    return at_anchor + round_shift(ox * dx + oy * dy, 8);
  }
};

Plane make_plane(int64_t va, int64_t vb, int64_t vc, const ScreenPos& a, const ScreenPos& b, const ScreenPos& c,
                 const InverseArea& area2) {
  const int64_t db = vb - va, dc = vc - va;
  Plane p;
  p.at_anchor = va;
  p.dx = gradient(db * (int64_t{c.y} - a.y) - dc * (int64_t{b.y} - a.y), area2);
  p.dy = gradient(dc * (int64_t{b.x} - a.x) - db * (int64_t{c.x} - a.x), area2);
  return p;
}

constexpr int32_t bayer4[4][4] = {{0, 8, 2, 10}, {12, 4, 14, 6}, {3, 11, 1, 9}, {15, 7, 13, 5}};
constexpr int32_t half_level = 1 << (color_fraction_bits - 1);

// Offset added to a Q.20 level before truncation: the rounding half, or the dither threshold.
template <bool Dither>
struct Rounding {
  static int32_t at_start() { return Dither ? 0 : half_level; }  // folded into the span's start values
  static uint32_t at_pixel(int32_t x, int32_t y) { return Dither ? uint32_t(dither_offset(x, y)) + half_level : 0; }
};

// The span loops. Each interpolates exactly what its mode needs (TinyGL's one-loop-per-attribute-set), with the
// depth test in front: s below s_far is beyond the far plane, otherwise code < stored wins.
template <PixelFormat F, bool Dither>
struct FlatSpan {
  static constexpr int attribute_count = 0;
  static uint32_t fill(uint8_t* crow, uint16_t* zrow, int32_t x0, int32_t x1, int32_t row, uint32_t s, uint32_t ds,
                       const uint32_t*, const int32_t*, const int32_t flat[3], const DepthParams depth,
                       const ShadeContext*) {
    const uint32_t start = uint32_t(Rounding<Dither>::at_start());
    uint32_t written = 0;
    for (int32_t x = x0; x < x1; ++x, s += ds) {
      if (s < depth.s_far) continue;
      const uint32_t code = depth_code(depth, s);
      if (code >= zrow[x]) continue;
      zrow[x] = static_cast<uint16_t>(code);
      const uint32_t o = start + Rounding<Dither>::at_pixel(x, row);
      store_pixel<F>(crow, x, (uint32_t(flat[0]) + o) >> color_fraction_bits,
                     (uint32_t(flat[1]) + o) >> color_fraction_bits, (uint32_t(flat[2]) + o) >> color_fraction_bits);
      ++written;
    }
    return written;
  }
};

template <PixelFormat F, bool Dither>
struct GouraudSpan {
  static constexpr int attribute_count = 3;
  static uint32_t fill(uint8_t* crow, uint16_t* zrow, int32_t x0, int32_t x1, int32_t row, uint32_t s, uint32_t ds,
                       const uint32_t* start, const int32_t* step, const int32_t*, const DepthParams depth,
                       const ShadeContext*) {
    const uint32_t bias = uint32_t(Rounding<Dither>::at_start());
    uint32_t r = start[0] + bias, g = start[1] + bias, b = start[2] + bias;
    const uint32_t dr = uint32_t(step[0]), dg = uint32_t(step[1]), db = uint32_t(step[2]);
    uint32_t written = 0;
    for (int32_t x = x0; x < x1; ++x, s += ds, r += dr, g += dg, b += db) {
      if (s < depth.s_far) continue;
      const uint32_t code = depth_code(depth, s);
      if (code >= zrow[x]) continue;
      zrow[x] = static_cast<uint16_t>(code);
      const uint32_t o = Rounding<Dither>::at_pixel(x, row);
      store_pixel<F>(crow, x, (r + o) >> color_fraction_bits, (g + o) >> color_fraction_bits,
                     (b + o) >> color_fraction_bits);
      ++written;
    }
    return written;
  }
};

template <PixelFormat F, bool Dither, bool Colors>
struct PhongSpan {
  // N·s (3), p/w in x and y (2), and with vertex colours their levels (3; kept at attributes 6..8).
  static constexpr int attribute_count = Colors ? 8 : 5;
  static uint32_t fill(uint8_t* crow, uint16_t* zrow, int32_t x0, int32_t x1, int32_t row, uint32_t s, uint32_t ds,
                       const uint32_t* start, const int32_t* step, const int32_t*, const DepthParams depth,
                       const ShadeContext* shade_context) {
    constexpr ChannelMax max = channel_max(F);
    uint32_t a[attribute_count];
    for (int i = 0; i < attribute_count; ++i) a[i] = start[i];
    uint32_t written = 0;
    for (int32_t x = x0; x < x1; ++x, s += ds) {
      if (s >= depth.s_far) {
        const uint32_t code = depth_code(depth, s);
        if (code < zrow[x]) {
          zrow[x] = static_cast<uint16_t>(code);
          const unit3 n = normalize_raw(int32_t(a[0]), int32_t(a[1]), int32_t(a[2]));
          const SurfacePoint point{{int32_t(a[3]), int32_t(a[4]), -(int64_t{1} << phong_position_bits)}, s};
          uint8_t color[4] = {255, 255, 255, 255};
          if constexpr (Colors)
            for (int c = 0; c < 3; ++c) color[c] = static_cast<uint8_t>(a[5 + c] >> color_fraction_bits);
          const Rgb lit = shade(*shade_context, n, point, Colors ? color : nullptr);
          const uint32_t o = uint32_t(Rounding<Dither>::at_start()) + Rounding<Dither>::at_pixel(x, row);
          auto level = [&](q30 v, int32_t m) {
            return (uint32_t(round_shift(int64_t{v.raw} * m, 30 - color_fraction_bits)) + o) >> color_fraction_bits;
          };
          store_pixel<F>(crow, x, level(lit.r, max.r), level(lit.g, max.g), level(lit.b, max.b));
          ++written;
        }
      }
      for (int i = 0; i < attribute_count; ++i) a[i] += uint32_t(step[i]);
    }
    return written;
  }
};

// Which FrameVertex attribute feeds span attribute i (Phong's colours sit at 6..8 of the vertex).
template <class Span>
constexpr int source_attribute(int i) {
  return (Span::attribute_count == 8 && i >= 5) ? i + 1 : i;
}

template <class Span>
void rasterize(const FrameVertex* const in[3], const int32_t flat[3], const RasterState& st, const BandBuffers& band,
               RasterCounters& counters) {
  const FrameVertex* va = in[0];
  const FrameVertex* vb = in[1];
  const FrameVertex* vc = in[2];
  auto swap = [](const FrameVertex*& p, const FrameVertex*& q) {
    const FrameVertex* t = p;
    p = q;
    q = t;
  };
  if (vb->screen.y < va->screen.y) swap(va, vb);
  if (vc->screen.y < va->screen.y) swap(va, vc);
  if (vc->screen.y < vb->screen.y) swap(vb, vc);
  const ScreenPos &a = va->screen, &b = vb->screen, &c = vc->screen;
  const int64_t area2 = screen_area2(a.x, a.y, b.x, b.y, c.x, c.y);
  if (area2 == 0) return;

  const int32_t first_row = static_cast<int32_t>(ceil_div(int64_t{a.y} - 128, 256));
  const int32_t mid_row = static_cast<int32_t>(ceil_div(int64_t{b.y} - 128, 256));
  const int32_t end_row = static_cast<int32_t>(ceil_div(int64_t{c.y} - 128, 256));
  const int32_t row_begin = first_row > band.y_begin ? first_row : band.y_begin;
  const int32_t row_end = end_row < band.y_end ? end_row : band.y_end;
  if (row_begin >= row_end) return;

  const InverseArea inverse = inverse_area(area2);
  const Plane depth = make_plane(a.s, b.s, c.s, a, b, c, inverse);
  Plane planes[Span::attribute_count > 0 ? Span::attribute_count : 1];
  for (int i = 0; i < Span::attribute_count; ++i) {
    const int k = source_attribute<Span>(i);
    planes[i] = make_plane(va->v.attr[k], vb->v.attr[k], vc->v.attr[k], a, b, c, inverse);
  }
  int32_t steps[Span::attribute_count > 0 ? Span::attribute_count : 1];
  for (int i = 0; i < Span::attribute_count; ++i) steps[i] = planes[i].dx;

  // area2 > 0: the middle vertex is right of the long edge a→c, which is then the left edge.
  const bool long_edge_left = area2 > 0;
  EdgeWalk long_edge, short_edge;
  long_edge.start(a, c, row_begin);
  if (row_begin < mid_row)
    short_edge.start(a, b, row_begin);
  else
    short_edge.start(b, c, row_begin);

  const int32_t width = band.color.width;
  for (int32_t row = row_begin; row < row_end; ++row) {
    if (row == mid_row && row != row_begin) short_edge.start(b, c, row);
    const int32_t left = long_edge_left ? long_edge.x : short_edge.x;
    const int32_t right = long_edge_left ? short_edge.x : long_edge.x;
    const int32_t x0 = left > 0 ? left : 0;
    const int32_t x1 = right < width ? right : width;
    if (x0 < x1) {
      uint32_t start[Span::attribute_count > 0 ? Span::attribute_count : 1];
      for (int i = 0; i < Span::attribute_count; ++i) start[i] = uint32_t(planes[i].at(x0, row, a.x, a.y));
      const int32_t local = row - band.y_begin;
      counters.written += Span::fill(band.color.pixels + local * band.color.stride, band.depth + local * width, x0,
                                     x1, row, uint32_t(depth.at(x0, row, a.x, a.y)), uint32_t(depth.dx), start, steps,
                                     flat, st.depth, st.shade);
      counters.tested += uint64_t(x1 - x0);
    }
    long_edge.next_row();
    short_edge.next_row();
  }
}

template <PixelFormat F, bool Dither>
TriangleRasterizer for_format(Shading shading, bool vertex_colors) {
  switch (shading) {
    case Shading::flat: return &rasterize<FlatSpan<F, Dither>>;
    case Shading::gouraud: return &rasterize<GouraudSpan<F, Dither>>;
    case Shading::phong:
      return vertex_colors ? &rasterize<PhongSpan<F, Dither, true>> : &rasterize<PhongSpan<F, Dither, false>>;
  }
  return nullptr;
}

template <bool Dither>
TriangleRasterizer for_dither(Shading shading, PixelFormat format, bool vertex_colors) {
  switch (format) {
    case PixelFormat::rgb565: return for_format<PixelFormat::rgb565, Dither>(shading, vertex_colors);
    case PixelFormat::rgb565_be: return for_format<PixelFormat::rgb565_be, Dither>(shading, vertex_colors);
    case PixelFormat::bgr565: return for_format<PixelFormat::bgr565, Dither>(shading, vertex_colors);
    case PixelFormat::rgb888: return for_format<PixelFormat::rgb888, false>(shading, vertex_colors);
    case PixelFormat::bgr888: return for_format<PixelFormat::bgr888, false>(shading, vertex_colors);
    case PixelFormat::xrgb8888: return for_format<PixelFormat::xrgb8888, false>(shading, vertex_colors);
    case PixelFormat::xbgr8888: return for_format<PixelFormat::xbgr8888, false>(shading, vertex_colors);
  }
  return nullptr;
}

}  // namespace

int32_t dither_offset(int32_t x, int32_t y) {
  // (b + 0.5) / 16 of a level, minus the half that the rounding path adds: in −15/32 .. +15/32.
  return ((2 * bayer4[y & 3][x & 3] + 1) << (color_fraction_bits - 5)) - half_level;
}

TriangleRasterizer select_rasterizer(Shading shading, PixelFormat format, bool dither, bool vertex_colors) {
  // Dithering applies only when reducing to 565; 8-bit channels are rounded.
  return dither ? for_dither<true>(shading, format, vertex_colors) : for_dither<false>(shading, format, vertex_colors);
}

}  // namespace fixel
