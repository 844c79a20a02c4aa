// SPDX-License-Identifier: MIT
// Upscale: a frame rendered below the display's size, resampled to it band by band, before the overlay is drawn.
//
// The renderer draws the frame at the render size (in_width × in_height) into its bands as usual, and hands each
// band to Upscaler::take_band (a BandSink). The upscaler keeps the last four input rows (decoded, with their luma)
// in the caller's memory, and as soon as an output row has every input row it reads, writes it into its own band
// of display rows; a full band gets the frame's overlay, at display resolution, and goes to the caller's sink. So
// no input row is drawn twice, the halo an output band needs is the three input rows kept from the band before,
// and the output is the same for every band height on either side.
//
// Where an output pixel samples: its centre mapped into the input, p = (x + 0.5) · in / out − 0.5 per axis (input
// pixel centres at whole numbers), p = i + f with i whole and f in [0, 1); rows and columns beyond the input are
// its edge ones. The filters:
//   nearest   the input pixel nearest p (f >= 1/2 rounds up)
//   bilinear  the four input pixels around p, weighted by f
//   edge      edge-adaptive, with a, b, c, d the four pixels around p and luma
//             Y = R8 + 2·G8 + B8 (each channel widened to 8 bits by bit replication; 0..1020),
//               1. where a, b, c, d are equal, that colour;
//               2. where their luma range is below upscale_edge_contrast, bilinear (a smooth region: the sharper
//                  kernel adds nothing a display shows there);
//               3. otherwise the cell's gradient, the sum of the central-difference luma gradients at a, b, c, d,
//                  gives the edge's direction, rounded to one of 16 (every 11.25°; upscale_direction());
//                  twelve taps (the 4×4 input pixels around p less its corners) are weighted by windowed
//                  Lanczos-2 of their distance to p, with the distance along the edge divided by upscale_stretch,
//                  the kernel stretched along the edge so that it smooths along it and stays sharp across it;
//                  the weighted mean, each channel clamped to the range of a, b, c, d (no ringing past what is
//                  there), rounded to the nearest level.
// Errors against host_sim's double-precision implementation of the same filter (tests/test_core_upscale.cpp):
// nearest exact, bilinear and edge within one level (positions in Q16, weights in Q14, the Lanczos table's linear
// interpolation).
//
// Allocation-free: all memory is the caller's. Cost per output pixel: tools/bench.sh's upscale640 case.
#pragma once
#include <cstddef>
#include <cstdint>

#include "fixel/numeric.h"
#include "fixel/overlay.h"
#include "fixel/renderer.h"
#include "fixel/target.h"

namespace fixel {

enum class UpscaleFilter : uint8_t { nearest, bilinear, edge };

// Luma range of the four pixels around p (of 0..1020) from which the edge filter leaves bilinear: 48 is 12 levels
// of 255, above the steps of smooth shading between neighbouring pixels and below a silhouette's.
inline constexpr int32_t upscale_edge_contrast = 48;
// Along the edge, distances count upscale_stretch_den / upscale_stretch_num of what they are (the kernel twice as
// long as it is wide): on the precision scenes at 0.5, 2, 2.5 and 3 gain alike over bilinear on average, and 2
// loses least where the edge filter loses to it (fine texture near the horizon).
inline constexpr int32_t upscale_stretch_num = 2, upscale_stretch_den = 1;
inline constexpr int upscale_directions = 16;  // over half a turn: an edge and its reverse are one direction

// The direction bin (0..15, bin k at k · 11.25°, angles taken modulo 180°) of a luma gradient (gx, gy), |gx|, |gy|
// < 2^17, not both zero; ties between two bins cannot occur (the bounds are irrational tangents, compared as
// tan rounded to Q1.30 against exact integer ratios, which differ from them by far more than 2^-30).
int upscale_direction(int32_t gx, int32_t gy);

// The upscaler keeps the last four input rows: decoded pixels (upscale_row_words) and their luma (upscale_luma_entries).
constexpr size_t upscale_row_words(int32_t in_width) { return size_t(in_width) * 4; }
constexpr size_t upscale_luma_entries(int32_t in_width) { return size_t(in_width) * 4; }

struct UpscaleConfig {
  int32_t in_width = 0, in_height = 0;    // the rendered frame, 1..max_target_size
  int32_t out_width = 0, out_height = 0;  // the display frame: in <= out <= 2 · in on each axis (scale 0.5..1)
  PixelFormat format = PixelFormat::rgb565;  // of both
  UpscaleFilter filter = UpscaleFilter::edge;
  uint32_t* rows = nullptr;   // upscale_row_words(in_width) words
  uint16_t* luma = nullptr;   // upscale_luma_entries(in_width) entries
  int32_t band_height = 0;   // output rows per band, 1..out_height
  uint8_t* color = nullptr;  // the output band: band_height rows of color_stride bytes
  int32_t color_stride = 0;  // >= out_width · bytes_per_pixel(format)
  BandSink sink = nullptr;   // gets each output band (Band::depth is nullptr: depth stays at the render size)
  void* user = nullptr;
};

class Upscaler {
 public:
  // bad_config for sizes, scales, strides or memory that cannot work.
  Status init(const UpscaleConfig& config);
  // Each frame: the overlay (or nullptr) drawn over each output band, at display resolution.
  void begin_frame(const Overlay* overlay);
  // A Renderer's BandSink, with the Upscaler as `user`: bands must come in order, top to bottom, and one that does
  // not start where the last ended is ignored (frame_complete() stays false).
  static void take_band(void* upscaler, const Band& band);
  // True once the frame's last input row came and its last output band went to the sink.
  bool frame_complete() const { return next_in_ == config_.in_height && next_out_ == config_.out_height; }

 private:
  void push_row(const Target& band, int32_t y);
  void emit_ready_rows();
  void write_row(int32_t y, int32_t input_row, int32_t fy);  // output row y samples at input row i + fy (Q16)
  void finish_band();

  UpscaleConfig config_{};
  const Overlay* overlay_ = nullptr;
  int32_t next_in_ = 0;   // input rows received this frame
  int32_t next_out_ = 0;  // output rows written this frame
  int32_t band_begin_ = 0;
};

}  // namespace fixel
