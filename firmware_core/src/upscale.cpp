// SPDX-License-Identifier: MIT
// Upscale (upscale.h): the input rows kept, the output rows written as soon as their input rows are in, and the
// three filters of one output pixel.
#include "fixel/upscale.h"

#include <cstddef>
#include <type_traits>

#include "fixel/fixed.h"

namespace fixel {

namespace {

constexpr int32_t min32(int32_t a, int32_t b) { return a < b ? a : b; }
constexpr int32_t max32(int32_t a, int32_t b) { return a > b ? a : b; }
constexpr int32_t abs32(int32_t a) { return a < 0 ? -a : a; }

// --- Tables, computed at compile time with integer arithmetic -------------------------------------------------

// Windowed Lanczos-2 of the squared distance q = r², L(r) = sinc(r) · sinc(r / 2) = 2 sin(πr) sin(πr/2) / (π r)²,
// in Q1.14 at q = k / 64 for k = 0..256 (r up to 2, where it ends), read with linear interpolation: a function of
// r² is smooth where one of r is not, and r² needs no square root. Interpolation error below 2^-12 (measured in
// tests/test_core_upscale.cpp).
inline constexpr int lanczos_steps_per_unit = 64;  // of q
inline constexpr int lanczos_entries = 4 * lanczos_steps_per_unit + 1;
struct LanczosTable {
  int16_t q14[lanczos_entries];
};
constexpr LanczosTable make_lanczos_table() {
  constexpr int64_t pi_squared_q24 = 165584485;  // round(π² · 2^24)
  LanczosTable t{};
  t.q14[0] = 1 << 14;
  for (int k = 1; k < lanczos_entries; ++k) {
    const uint32_t r_q16 = isqrt64(uint64_t(k) << 26);  // sqrt(k / 64) in Q16 (floor: below 2^-16)
    // π r radians are r / 2 turns: r_q16 · 2^15 in Angle's 2^32 to the turn; π r / 2 half that.
    const int64_t s1 = sin(Angle{r_q16 << 15}).raw, s2 = sin(Angle{r_q16 << 14}).raw;
    const int64_t product_q30 = (s1 * s2) >> 30;
    // 2 s1 s2 / (π² k / 64) in Q14
    t.q14[k] = int16_t(round_div(product_q30 * (int64_t{1} << 15), pi_squared_q24 * k));
  }
  t.q14[lanczos_entries - 1] = 0;  // sin 2π: the table's rounding would leave a step of noise at the end
  return t;
}
inline constexpr LanczosTable lanczos = make_lanczos_table();

// The unit vectors of the 16 directions in Q1.14: bin k at k · 11.25°.
struct DirectionTable {
  int32_t cos_q14[upscale_directions], sin_q14[upscale_directions];
};
constexpr DirectionTable make_direction_table() {
  DirectionTable t{};
  for (int k = 0; k < upscale_directions; ++k) {
    const Angle a{uint32_t(k) << 27};  // k/32 of a turn
    t.cos_q14[k] = int32_t(round_shift(int64_t{cos(a).raw}, 16));
    t.sin_q14[k] = int32_t(round_shift(int64_t{sin(a).raw}, 16));
  }
  return t;
}
inline constexpr DirectionTable directions = make_direction_table();

// tan((2m + 1) · 5.625°) in Q1.30 for m = 0..3: the bounds between the bins of the first octant.
inline constexpr int64_t octant_bounds_q30[4] = {105754339, 325716021, 573926962, 881197142};

// --- Pixels ------------------------------------------------------------------------------------------------------

// A decoded pixel: its levels packed as r | g << 8 | b << 16, so that equal pixels are equal words.
constexpr uint32_t pack(Levels l) { return l.r | l.g << 8 | l.b << 16; }
constexpr int32_t channel(uint32_t packed, int c) { return int32_t(packed >> (8 * c) & 255u); }

// A level widened to 8 bits by repeating its top bits: the luma's channels in the same scale for every format.
constexpr int32_t widen(uint32_t level, int32_t max) {
  return max == 31 ? int32_t(level << 3 | level >> 2) : max == 63 ? int32_t(level << 2 | level >> 4) : int32_t(level);
}

// The input rows j − 1..j + 2 an output row reads (clamped to the input), decoded, and their luma.
struct RowSource {
  const uint32_t* px[4];
  const uint16_t* luma[4];
  int32_t in_width, out_width;
  int32_t fy;  // Q16
  UpscaleFilter filter;
};

// The 4×4 input pixels around a cell: rows j − 1..j + 2 and columns i − 1..i + 2, clamped to the input; a, b, c,
// d (the cell's corners, the four pixels around each p in it) are (1, 1), (2, 1), (1, 2), (2, 2) as (column, row).
struct Cell {
  const RowSource& src;
  int32_t column[4];
  uint32_t px(int col, int row) const { return src.px[row][column[col]]; }
  int32_t luma(int col, int row) const { return src.luma[row][column[col]]; }
};

// What the filter does in a cell, decided once for every output pixel of the row that samples in it (two at a
// scale of 0.5): the cell's row position fy is the row's, only fx differs.
enum class CellKind : uint8_t { nearest, bilinear, edge };
struct CellPlan {
  CellKind kind;
  uint32_t left, right;          // nearest: the pixels of the nearer row
  uint32_t down_left[3], down_right[3];  // bilinear: each channel blended down the cell's columns, Q12 weights
  int32_t cos_q14, sin_q14;      // edge: the direction's unit vector
  int32_t low[3], high[3];       // edge: each channel's range over a, b, c, d
};

constexpr Levels unpack(uint32_t v) { return {uint32_t(channel(v, 0)), uint32_t(channel(v, 1)), uint32_t(channel(v, 2))}; }

// Weights in Q12: four levels of at most 255 weighted to a total of 2^24 stay below 2^32, whichever way the
// weights are applied first.
void plan_bilinear(const Cell& n, int32_t fy, CellPlan& plan) {
  const uint32_t wy = uint32_t(fy) >> 4;
  const uint32_t a = n.px(1, 1), b = n.px(2, 1), c = n.px(1, 2), d = n.px(2, 2);
  for (int k = 0; k < 3; ++k) {
    plan.down_left[k] = uint32_t(channel(a, k)) * (4096 - wy) + uint32_t(channel(c, k)) * wy;
    plan.down_right[k] = uint32_t(channel(b, k)) * (4096 - wy) + uint32_t(channel(d, k)) * wy;
  }
  plan.kind = CellKind::bilinear;
}

Levels bilinear_pixel(const CellPlan& plan, int32_t fx) {
  const uint32_t wx = uint32_t(fx) >> 4;
  uint32_t out[3];
  for (int k = 0; k < 3; ++k) out[k] = (plan.down_left[k] * (4096 - wx) + plan.down_right[k] * wx + (1u << 23)) >> 24;
  return {out[0], out[1], out[2]};
}

// The cell's gradient: the sum of the central-difference luma gradients at a, b, c, d.
void cell_gradient(const Cell& n, int32_t& gx, int32_t& gy) {
  gx = gy = 0;
  for (int row = 1; row <= 2; ++row)
    for (int col = 1; col <= 2; ++col) {
      gx += n.luma(col + 1, row) - n.luma(col - 1, row);
      gy += n.luma(col, row + 1) - n.luma(col, row - 1);
    }
}

// Steps 2 and 3 of the edge filter (upscale.h), for a cell of more than one colour: bilinear, or the edge kernel
// along a direction.
void plan_edge(const Cell& n, int32_t fy, CellPlan& plan) {
  const uint32_t a = n.px(1, 1), b = n.px(2, 1), c = n.px(1, 2), d = n.px(2, 2);
  const int32_t ya = n.luma(1, 1), yb = n.luma(2, 1), yc = n.luma(1, 2), yd = n.luma(2, 2);
  const int32_t range = max32(max32(ya, yb), max32(yc, yd)) - min32(min32(ya, yb), min32(yc, yd));
  int32_t gx = 0, gy = 0;
  if (range >= upscale_edge_contrast) cell_gradient(n, gx, gy);
  if (gx == 0 && gy == 0) return plan_bilinear(n, fy, plan);
  const int bin = upscale_direction(gx, gy);
  plan.kind = CellKind::edge;
  plan.cos_q14 = directions.cos_q14[bin];
  plan.sin_q14 = directions.sin_q14[bin];
  for (int k = 0; k < 3; ++k) {
    plan.low[k] = min32(min32(channel(a, k), channel(b, k)), min32(channel(c, k), channel(d, k)));
    plan.high[k] = max32(max32(channel(a, k), channel(b, k)), max32(channel(c, k), channel(d, k)));
  }
}

// A cell of more than one colour (write_row_in takes the others).
void plan_cell(const Cell& n, UpscaleFilter filter, int32_t fy, CellPlan& plan) {
  if (filter == UpscaleFilter::edge) {
    plan_edge(n, fy, plan);
  } else if (filter == UpscaleFilter::bilinear) {
    plan_bilinear(n, fy, plan);
  } else {
    const int row = fy >= 32768 ? 2 : 1;
    plan.kind = CellKind::nearest;
    plan.left = n.px(1, row);
    plan.right = n.px(2, row);
  }
}

// L(r) for q = r² in Q24.
int32_t lanczos_weight(int32_t q_q24) {
  if (q_q24 >= (4 << 24)) return 0;
  const int32_t k = q_q24 >> 18, frac = (q_q24 >> 6) & 4095;  // 1/64 steps, and where q is within one, in Q12
  return lanczos.q14[k] + (((lanczos.q14[k + 1] - lanczos.q14[k]) * frac) >> 12);
}

// Step 3's kernel at one output pixel: twelve taps weighted by Lanczos-2 of their distance to p, the distance
// along the edge divided by the stretch; the weighted mean clamped to the cell's range.
Levels edge_pixel(const Cell& n, const CellPlan& plan, int32_t fx_q16, int32_t fy_q16) {
  constexpr int taps[12][2] = {{1, 0}, {2, 0}, {0, 1}, {1, 1}, {2, 1}, {3, 1},
                               {0, 2}, {1, 2}, {2, 2}, {3, 2}, {1, 3}, {2, 3}};  // (column, row) in the 4×4
  constexpr int32_t along_scale_q16 = (upscale_stretch_den << 16) / upscale_stretch_num;
  const int32_t c = plan.cos_q14, s = plan.sin_q14;
  const int32_t fx = fx_q16 >> 4, fy = fy_q16 >> 4;  // Q12
  int32_t weights = 0, sum[3] = {0, 0, 0};
  for (const auto& t : taps) {
    // Offsets within ±2 in Q12, turned by a Q14 unit vector: products below 2^28, squares below 2^28.
    const int32_t dx = (t[0] - 1) * 4096 - fx, dy = (t[1] - 1) * 4096 - fy;
    const int32_t across = (dx * c + dy * s + (1 << 13)) >> 14;
    const int32_t along = (((dy * c - dx * s + (1 << 13)) >> 14) * along_scale_q16) >> 16;
    const int32_t w = lanczos_weight(across * across + along * along);
    const uint32_t v = n.px(t[0], t[1]);
    weights += w;
    for (int k = 0; k < 3; ++k) sum[k] += w * channel(v, k);
  }
  // The four nearest taps alone weigh more than 1/2 (tests/test_upscale.cpp): the sum is positive and below 2^18,
  // 2^30 / it below 2^17 (a 32-bit division: no libgcc 64-bit one on 32-bit cores), and each channel's sum (below
  // 2^26) times it fits 64 bits with room.
  const int64_t inverse = int64_t{(uint32_t{1} << 30) / uint32_t(weights)};
  uint32_t out[3];
  for (int k = 0; k < 3; ++k) {
    const int32_t v = int32_t((sum[k] * inverse + (int64_t{1} << 29)) >> 30);
    out[k] = uint32_t(min32(max32(v, plan.low[k]), plan.high[k]));
  }
  return {out[0], out[1], out[2]};
}

// Inlined into the row loop: a call per pixel cost more than the bilinear pixel itself (x86-64 callgrind).
[[gnu::always_inline]] inline Levels cell_pixel(const Cell& n, const CellPlan& plan, int32_t fx, int32_t fy) {
  switch (plan.kind) {
    case CellKind::nearest: return unpack(fx >= 32768 ? plan.right : plan.left);
    case CellKind::bilinear: return bilinear_pixel(plan, fx);
    case CellKind::edge: break;
  }
  return edge_pixel(n, plan, fx, fy);
}

// Where output row or column n samples on an axis of `in` input and `out` output pixels: at ((2n + 1) · in − out) /
// (2 · out) input pixels, i whole and f in Q16 (floor), with f's remainder over 2 · out. Every term is below
// 2 · out · 2^16 <= 2^29; three divisions.
struct Sample {
  int32_t i, f, f_rest;
};
Sample sample_at(int32_t n, int32_t in, int32_t out) {
  const int32_t numerator = (2 * n + 1) * in - out, denominator = 2 * out;
  const int32_t i = numerator < 0 ? -1 : numerator / denominator;  // numerator >= -out: never below -1
  const int32_t rest = numerator - i * denominator;
  return {i, (rest << 16) / denominator, (rest << 16) % denominator};
}

// Where an output column samples (sample_at), stepped along a row: carried from column to column with f's remainder,
// so no division per pixel.
struct ColumnStep {
  int32_t in, out, denominator;
  int32_t fx_step, fx_step_rest;
  int32_t x = 0, i = 0, fx = 0, fx_rest = 0;
  ColumnStep(int32_t in_width, int32_t out_width)
      : in(in_width), out(out_width), denominator(2 * out_width), fx_step((2 * in_width << 16) / denominator),
        fx_step_rest((2 * in_width << 16) % denominator) {}
  void seek(int32_t column) {
    x = column;
    const Sample s = sample_at(column, in, out);
    i = s.i, fx = s.f, fx_rest = s.f_rest;
  }
  void next() {  // 2 · in <= 2 · out: i moves at most one a column
    ++x;
    fx += fx_step;
    fx_rest += fx_step_rest;
    if (fx_rest >= denominator) fx_rest -= denominator, ++fx;
    if (fx >= 65536) fx -= 65536, ++i;
  }
  // The first column whose cell is `cell` or further right.
  int32_t first_column_of(int32_t cell) const {
    const int32_t numerator = (2 * cell + 1) * out + in, two_in = 2 * in;  // (2x + 1) · in − out >= 2 · cell · out
    return min32((numerator + two_in - 1) / two_in - 1, out);
  }
};

// One output row in format F, cell by cell. A cell of one colour is that colour under every filter; where the
// two rows hold one colour over several columns (the background, mostly), every cell between is filled at once.
template <PixelFormat F>
void write_row_in(const RowSource& src, uint8_t* out) {
  const int32_t in = src.in_width, out_w = src.out_width;
  if (in < 1 || out_w < in) return;  // never: init() refuses such sizes (and the divisions below need in >= 1)
  ColumnStep c(in, out_w);
  c.seek(0);
  Cell n{src, {}};
  CellPlan plan{};
  const uint32_t *top = src.px[1], *bottom = src.px[2];  // the cell's rows
  while (c.x < out_w) {
    const int32_t cell = c.i, left = max32(cell, 0), right = min32(cell + 1, in - 1);
    const uint32_t a = top[left];
    if (a == top[right] && a == bottom[left] && a == bottom[right]) {
      int32_t k = right + 1;  // columns left..k − 1 hold a in both rows: cells up to k − 2 are a alone
      while (k < in && top[k] == a && bottom[k] == a) ++k;
      const int32_t end = k == in ? out_w : c.first_column_of(k - 1);
      const Levels l = unpack(a);
      for (int32_t x = c.x; x < end; ++x) store_pixel<F>(out, x, l.r, l.g, l.b);
      c.seek(end);
      continue;
    }
    for (int col = 0; col < 4; ++col) n.column[col] = min32(max32(cell - 1 + col, 0), in - 1);
    plan_cell(n, src.filter, src.fy, plan);
    do {
      const Levels l = cell_pixel(n, plan, c.fx, src.fy);
      store_pixel<F>(out, c.x, l.r, l.g, l.b);
      c.next();
    } while (c.x < out_w && c.i == cell);
  }
}

// fn(std::integral_constant<PixelFormat, F>) for the format F of `format`, if compiled in (target.h).
template <class Fn>
void for_format(PixelFormat format, Fn&& fn) {
  switch (format) {
#define FIXEL_UPSCALE_FORMAT(F)                                    \
  case PixelFormat::F:                                             \
    if constexpr (pixel_format_compiled(PixelFormat::F)) fn(std::integral_constant<PixelFormat, PixelFormat::F>{}); \
    return;
    FIXEL_UPSCALE_FORMAT(rgb565)
    FIXEL_UPSCALE_FORMAT(rgb565_be)
    FIXEL_UPSCALE_FORMAT(bgr565)
    FIXEL_UPSCALE_FORMAT(rgb888)
    FIXEL_UPSCALE_FORMAT(bgr888)
    FIXEL_UPSCALE_FORMAT(xrgb8888)
    FIXEL_UPSCALE_FORMAT(xbgr8888)
#undef FIXEL_UPSCALE_FORMAT
  }
}

// An input row decoded: each pixel's levels packed, and its luma.
template <PixelFormat F>
void decode_row(const uint8_t* row, int32_t width, uint32_t* px, uint16_t* luma) {
  constexpr ChannelMax m = channel_max(F);
  for (int32_t x = 0; x < width; ++x) {
    const Levels l = load_pixel<F>(row, x);
    px[x] = pack(l);
    luma[x] = uint16_t(widen(l.r, m.r) + 2 * widen(l.g, m.g) + widen(l.b, m.b));
  }
}

}  // namespace

int upscale_direction(int32_t gx, int32_t gy) {
  // Into the upper half-plane (a direction and its reverse are one), then the octant's bin by its tangent.
  if (gy < 0 || (gy == 0 && gx < 0)) gx = -gx, gy = -gy;
  const int64_t ax = abs32(gx), ay = gy;
  const bool steep = ay > ax;  // past 45°: measure from the y axis
  const int64_t num = steep ? ax : ay, den = steep ? ay : ax;
  int m = 0;
  while (m < 4 && (num << 30) > octant_bounds_q30[m] * den) ++m;  // m = 0..4 bins of 11.25° from the axis
  const int from_x = steep ? 8 - m : m;                           // bins from the x axis, 0..8
  return gx < 0 ? (16 - from_x) % 16 : from_x;
}

Status Upscaler::init(const UpscaleConfig& c) {
  const bool sizes = c.in_width >= 1 && c.in_height >= 1 && c.out_width <= max_target_size &&
                     c.out_height <= max_target_size && c.in_width <= c.out_width && c.in_height <= c.out_height &&
                     c.out_width <= 2 * c.in_width && c.out_height <= 2 * c.in_height;
  const bool buffers = c.rows != nullptr && c.luma != nullptr && c.color != nullptr && c.band_height >= 1 &&
                       c.band_height <= c.out_height && c.color_stride >= c.out_width * bytes_per_pixel(c.format) &&
                       c.sink != nullptr && pixel_format_compiled(c.format) && int(c.filter) <= 2;
  if (!sizes || !buffers) return Status::bad_config;
  config_ = c;
  begin_frame(nullptr);
  return Status::ok;
}

void Upscaler::begin_frame(const Overlay* overlay) {
  overlay_ = overlay;
  next_in_ = next_out_ = band_begin_ = 0;
}

void Upscaler::take_band(void* upscaler, const Band& band) {
  auto& u = *static_cast<Upscaler*>(upscaler);
  if (band.y_begin != u.next_in_ || band.y_end > u.config_.in_height || band.color->width != u.config_.in_width)
    return;
  for (int32_t y = band.y_begin; y < band.y_end; ++y) {
    u.push_row(*band.color, y - band.y_begin);
    ++u.next_in_;
    u.emit_ready_rows();
  }
}

// Row `y` of the band becomes input row next_in_: decoded into the ring, with its luma.
void Upscaler::push_row(const Target& band, int32_t y) {
  const int32_t w = config_.in_width, slot = next_in_ % 4;
  uint32_t* px = config_.rows + size_t(slot) * size_t(w);
  uint16_t* luma = config_.luma + size_t(slot) * size_t(w);
  const uint8_t* row = band.pixels + ptrdiff_t{y} * band.stride;
  for_format(config_.format, [&](auto f) { decode_row<decltype(f)::value>(row, w, px, luma); });
}

// Every output row whose input rows j − 1..j + 2 (clamped) are in the ring: the ring holds the last four.
void Upscaler::emit_ready_rows() {
  while (next_out_ < config_.out_height) {
    const Sample s = sample_at(next_out_, config_.in_height, config_.out_height);
    if (min32(s.i + 2, config_.in_height - 1) >= next_in_) return;
    write_row(next_out_, s.i, s.f);
    ++next_out_;
    if (next_out_ - band_begin_ == config_.band_height || next_out_ == config_.out_height) finish_band();
  }
}

void Upscaler::write_row(int32_t y, int32_t input_row, int32_t fy) {
  const int32_t w = config_.in_width;
  RowSource src{};
  for (int k = 0; k < 4; ++k) {
    const int32_t row = min32(max32(input_row - 1 + k, 0), config_.in_height - 1), slot = row % 4;
    src.px[k] = config_.rows + size_t(slot) * size_t(w);
    src.luma[k] = config_.luma + size_t(slot) * size_t(w);
  }
  src.in_width = w;
  src.out_width = config_.out_width;
  src.fy = fy;
  src.filter = config_.filter;
  uint8_t* out = config_.color + ptrdiff_t{y - band_begin_} * config_.color_stride;
  for_format(config_.format, [&](auto f) { write_row_in<decltype(f)::value>(src, out); });
}

void Upscaler::finish_band() {
  const Target band{config_.color, config_.out_width, next_out_ - band_begin_, config_.color_stride, config_.format};
  if (overlay_ != nullptr) overlay_->draw(band, band_begin_);
  config_.sink(config_.user, Band{&band, nullptr, band_begin_, next_out_});
  band_begin_ = next_out_;
}

}  // namespace fixel
