// Image comparison behind `fixel-sim compare`: colour error, coverage and depth-order agreement of two renders.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "image.h"

namespace fixel::host {

// PSNR reported for identical colours (infinite) or when no pixel is covered in both images.
inline constexpr double kPsnrCap = 999.0;

// Errors are per channel, in 8-bit levels. A pixel is "covered" in an image when its colour differs from the
// background; colour statistics are over the pixels covered in both images ("shared" pixels).
struct CompareResult {
  int width = 0, height = 0;
  double psnr = kPsnrCap;                    // 10·log10(255² / MSE) over all channels of the shared pixels, capped
  int max_error = 0;                         // largest channel difference of a shared pixel
  double mean_abs_error = 0;                 // mean channel difference over the shared pixels
  double share_over_1 = 0, share_over_4 = 0; // shares of shared pixels whose largest channel difference is > 1, > 4
  std::array<int, 3> channel_max_error{};    // r, g, b
  std::array<double, 3> channel_bias{};      // mean signed difference B − A over the shared pixels, r, g, b
  long covered_pixels = 0;                   // shared pixels
  long coverage_mismatch = 0;                // pixels covered in exactly one image
  double coverage_mismatch_share = 0;        // ... relative to all pixels
  long depth_pairs = 0;           // 4-neighbour pixel pairs shared in both images, when depth images are given
  long depth_disagreements = 0;   // ... that A orders strictly one way and B strictly the other
};

// Sizes must all match (ToolError otherwise). Depth is compared only when both da and db are given. With diff_out,
// also draws a heat map of each pixel's largest channel difference: 0 black, 1 dark blue, 2–4 green to yellow,
// more than 4 red; coverage mismatch magenta.
CompareResult compare_images(const Image& a, const Image& b, std::array<uint8_t, 3> background,
                             const DepthImage* da, const DepthImage* db, Image* diff_out);

// Pass/fail limits of `compare`; an unset limit is not checked.
struct Thresholds {
  std::optional<double> min_psnr;
  std::optional<int> max_error;
  std::optional<double> max_share_over_1, max_share_over_4;
  std::optional<double> max_coverage_mismatch;  // a share of all pixels
  std::optional<long> max_depth_disagreements;
  bool any() const;
};

// One line per limit that does not hold, naming its option; empty when all hold.
std::vector<std::string> failed_thresholds(const CompareResult& result, const Thresholds& limits);

}  // namespace fixel::host
