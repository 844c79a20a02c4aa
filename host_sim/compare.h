// SPDX-License-Identifier: MIT
// Image comparison behind `fixel-sim compare`: colour error, coverage and depth-order agreement of two renders.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "image.h"

namespace fixel::host {

// PSNR reported for identical colours (infinite).
inline constexpr double kPsnrCap = 999.0;

// Colour error over a set of pixels, per channel, in 8-bit levels.
struct ColourStats {
  long pixels = 0;                           // how many pixels the figures are over
  double psnr = kPsnrCap;                    // 10·log10(255² / MSE) over all channels, capped
  int max_error = 0;                         // largest channel difference
  double mean_abs_error = 0;                 // mean channel difference
  double share_over_1 = 0, share_over_4 = 0; // shares of the pixels whose largest channel difference is > 1, > 4
  std::array<int, 3> channel_max_error{};    // r, g, b
  std::array<double, 3> channel_bias{};      // mean signed difference B − A, r, g, b
};

// A pixel is "covered" in an image when its colour differs from the background. The colour figures come twice:
// over the whole frame (a pixel covered in one image only counts with its whole colour difference, so an empty image
// cannot match a render), and over the pixels covered in both images, which measure shading alone but see nothing of
// the rest: they are only meaningful beside the coverage mismatch.
struct CompareResult {
  int width = 0, height = 0;
  ColourStats whole;                   // every pixel
  ColourStats in_both;                 // the pixels covered in both images; in_both.pixels may be 0
  long coverage_mismatch = 0;          // pixels covered in exactly one image
  double coverage_mismatch_share = 0;  // ... relative to all pixels
  long depth_pairs = 0;           // 4-neighbour pixel pairs covered in both images, when depth images are given
  long depth_disagreements = 0;   // ... that A orders strictly one way and B strictly the other
};

// Sizes must all match (ToolError otherwise). Depth is compared only when both da and db are given. With diff_out,
// also draws a heat map of each pixel's largest channel difference: 0 black, 1 dark blue, 2–4 green to yellow,
// more than 4 red; coverage mismatch magenta.
CompareResult compare_images(const Image& a, const Image& b, std::array<uint8_t, 3> background,
                             const DepthImage* da, const DepthImage* db, Image* diff_out);

// Limits on one set of colour figures.
struct ColourLimits {
  std::optional<double> min_psnr;
  std::optional<int> max_error;
  std::optional<double> max_share_over_1, max_share_over_4;
  bool any() const;
};

// Pass/fail limits of `compare`; an unset limit is not checked. A limit over the pixels covered in both images
// (in_both, depth disagreements) fails when there is no such pixel (pair): an empty image must not pass it.
struct Thresholds {
  ColourLimits whole;    // --min-psnr, --max-error, --max-share-over-1, --max-share-over-4
  ColourLimits in_both;  // the same options ending in -in-both
  std::optional<double> max_coverage_mismatch;  // a share of all pixels
  std::optional<long> max_depth_disagreements;
  bool any() const;
};

// One line per limit that does not hold, naming its option; empty when all hold.
std::vector<std::string> failed_thresholds(const CompareResult& result, const Thresholds& limits);

}  // namespace fixel::host
