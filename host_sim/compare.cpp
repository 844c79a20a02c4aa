// `fixel-sim compare`: the metrics of compare.h, the heat map, the report (text or JSON) and the pass/fail limits.
#include "compare.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.h"
#include "tool_error.h"

namespace fixel::host {
namespace {

using Rgb = std::array<uint8_t, 3>;

Rgb pixel(const Image& image, size_t i) { return {image.rgb[3 * i], image.rgb[3 * i + 1], image.rgb[3 * i + 2]}; }

// Heat-map colour of a shared pixel's largest channel difference.
Rgb heat(int error) {
  switch (error) {
    case 0: return {0, 0, 0};
    case 1: return {0, 0, 128};
    case 2: return {0, 192, 0};
    case 3: return {160, 224, 0};
    case 4: return {255, 255, 0};
    default: return {255, 0, 0};
  }
}
constexpr Rgb kMismatchColour{255, 0, 255};

std::string size_text(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

// -1, 0 or 1 as p is nearer than, level with or farther than q.
int order(uint16_t p, uint16_t q) { return (p > q) - (p < q); }

}  // namespace

CompareResult compare_images(const Image& a, const Image& b, std::array<uint8_t, 3> background,
                             const DepthImage* da, const DepthImage* db, Image* diff_out) {
  auto check_size = [&a](int width, int height) {
    if (width != a.width || height != a.height)
      throw ToolError("compare: sizes differ (" + size_text(a.width, a.height) + " and " + size_text(width, height) +
                      ")");
  };
  check_size(b.width, b.height);
  const bool with_depth = da && db;
  if (with_depth) {
    check_size(da->width, da->height);
    check_size(db->width, db->height);
  }

  CompareResult result;
  result.width = a.width;
  result.height = a.height;
  const size_t pixels = static_cast<size_t>(a.width) * static_cast<size_t>(a.height);
  if (diff_out) *diff_out = Image{a.width, a.height, std::vector<uint8_t>(3 * pixels)};

  std::vector<bool> shared(pixels);
  int64_t squared_sum = 0, abs_sum = 0;
  std::array<int64_t, 3> signed_sum{};
  long over_1 = 0, over_4 = 0;
  for (size_t i = 0; i < pixels; ++i) {
    const Rgb pa = pixel(a, i), pb = pixel(b, i);
    const bool covered_a = pa != background, covered_b = pb != background;
    Rgb colour{};
    if (covered_a && covered_b) {
      shared[i] = true;
      ++result.covered_pixels;
      int worst = 0;
      for (size_t c = 0; c < 3; ++c) {
        const int difference = pb[c] - pa[c], error = std::abs(difference);
        signed_sum[c] += difference;
        abs_sum += error;
        squared_sum += error * error;
        result.channel_max_error[c] = std::max(result.channel_max_error[c], error);
        worst = std::max(worst, error);
      }
      over_1 += worst > 1;
      over_4 += worst > 4;
      colour = heat(worst);
    } else if (covered_a != covered_b) {
      ++result.coverage_mismatch;
      colour = kMismatchColour;
    }
    if (diff_out) std::copy(colour.begin(), colour.end(), diff_out->rgb.begin() + static_cast<std::ptrdiff_t>(3 * i));
  }

  result.max_error = *std::max_element(result.channel_max_error.begin(), result.channel_max_error.end());
  if (result.covered_pixels > 0) {
    const double shared_count = static_cast<double>(result.covered_pixels);
    result.mean_abs_error = static_cast<double>(abs_sum) / (3 * shared_count);
    result.share_over_1 = static_cast<double>(over_1) / shared_count;
    result.share_over_4 = static_cast<double>(over_4) / shared_count;
    for (size_t c = 0; c < 3; ++c) result.channel_bias[c] = static_cast<double>(signed_sum[c]) / shared_count;
    const double mse = static_cast<double>(squared_sum) / (3 * shared_count);
    if (mse > 0) result.psnr = std::min(kPsnrCap, 10 * std::log10(255.0 * 255.0 / mse));
  }
  if (pixels > 0)
    result.coverage_mismatch_share = static_cast<double>(result.coverage_mismatch) / static_cast<double>(pixels);

  if (with_depth) {
    // Each shared pixel with its right and lower neighbour.
    auto examine = [&](size_t i, size_t j) {
      if (!shared[j]) return;
      ++result.depth_pairs;
      if (order(da->depth[i], da->depth[j]) * order(db->depth[i], db->depth[j]) < 0) ++result.depth_disagreements;
    };
    const size_t width = static_cast<size_t>(a.width);
    for (size_t i = 0; i < pixels; ++i) {
      if (!shared[i]) continue;
      if (i % width + 1 < width) examine(i, i + 1);
      if (i + width < pixels) examine(i, i + width);
    }
  }
  return result;
}

bool Thresholds::any() const {
  return min_psnr || max_error || max_share_over_1 || max_share_over_4 || max_coverage_mismatch ||
         max_depth_disagreements;
}

std::vector<std::string> failed_thresholds(const CompareResult& r, const Thresholds& limits) {
  std::vector<std::string> failed;
  auto check = [&failed](bool holds, const char* option, double limit, const std::string& actual) {
    if (!holds) failed.push_back(std::string(option) + " " + number(limit) + ": " + actual);
  };
  if (limits.min_psnr)
    check(r.psnr >= *limits.min_psnr, "--min-psnr", *limits.min_psnr, "psnr is " + number(r.psnr) + " dB");
  if (limits.max_error)
    check(r.max_error <= *limits.max_error, "--max-error", *limits.max_error,
          "max error is " + std::to_string(r.max_error));
  if (limits.max_share_over_1)
    check(r.share_over_1 <= *limits.max_share_over_1, "--max-share-over-1", *limits.max_share_over_1,
          "share over 1 is " + number(r.share_over_1));
  if (limits.max_share_over_4)
    check(r.share_over_4 <= *limits.max_share_over_4, "--max-share-over-4", *limits.max_share_over_4,
          "share over 4 is " + number(r.share_over_4));
  if (limits.max_coverage_mismatch)
    check(r.coverage_mismatch_share <= *limits.max_coverage_mismatch, "--max-coverage-mismatch",
          *limits.max_coverage_mismatch, "coverage mismatch share is " + number(r.coverage_mismatch_share));
  if (limits.max_depth_disagreements)
    check(r.depth_disagreements <= *limits.max_depth_disagreements, "--max-depth-disagreements",
          static_cast<double>(*limits.max_depth_disagreements),
          std::to_string(r.depth_disagreements) + " depth disagreements");
  return failed;
}

namespace {

struct CompareOptions {
  std::string a, b, depth_a, depth_b, diff;
  std::vector<int> background{0, 0, 0};
  bool json = false;
  Thresholds limits;
};

template <class Picture>
void require_size_of(const std::string& path, const Picture& picture, const std::string& a_path, const Image& a) {
  if (picture.width != a.width || picture.height != a.height)
    fail(path, "size " + size_text(picture.width, picture.height) + " differs from " + a_path + "'s " +
                   size_text(a.width, a.height));
}

void print_text(const CompareOptions& o, const CompareResult& r, bool with_depth) {
  std::cout << "compare " << o.a << " " << o.b << " (" << size_text(r.width, r.height) << ")\n"
            << "  psnr               "
            << (r.psnr == kPsnrCap ? "inf (" + number(kPsnrCap) + " in JSON)" : number(r.psnr) + " dB") << "\n"
            << "  max error          " << r.max_error << " (r " << r.channel_max_error[0] << ", g "
            << r.channel_max_error[1] << ", b " << r.channel_max_error[2] << ")\n"
            << "  mean abs error     " << number(r.mean_abs_error) << "\n"
            << "  bias B-A           r " << number(r.channel_bias[0]) << ", g " << number(r.channel_bias[1]) << ", b "
            << number(r.channel_bias[2]) << "\n"
            << "  share over 1       " << number(r.share_over_1) << "\n"
            << "  share over 4       " << number(r.share_over_4) << "\n"
            << "  covered in both    " << r.covered_pixels << " of " << long(r.width) * r.height << " pixels\n"
            << "  coverage mismatch  " << r.coverage_mismatch << " (share " << number(r.coverage_mismatch_share)
            << ")\n";
  if (with_depth)
    std::cout << "  depth disagreements " << r.depth_disagreements << " of " << r.depth_pairs << " neighbour pairs\n";
}

void print_json(const CompareOptions& o, const CompareResult& r, bool with_depth,
                const std::vector<std::string>& failed) {
  nlohmann::json out = {{"a", o.a},
                        {"b", o.b},
                        {"width", r.width},
                        {"height", r.height},
                        {"psnr", r.psnr},
                        {"max_error", r.max_error},
                        {"mean_abs_error", r.mean_abs_error},
                        {"share_over_1", r.share_over_1},
                        {"share_over_4", r.share_over_4},
                        {"channel_max_error", r.channel_max_error},
                        {"channel_bias", r.channel_bias},
                        {"covered_pixels", r.covered_pixels},
                        {"coverage_mismatch", r.coverage_mismatch},
                        {"coverage_mismatch_share", r.coverage_mismatch_share}};
  if (with_depth) {
    out["depth_pairs"] = r.depth_pairs;
    out["depth_disagreements"] = r.depth_disagreements;
  }
  if (o.limits.any()) out["failed_thresholds"] = failed;
  std::cout << out.dump(2) << "\n";
}

void run_compare(const CompareOptions& o) {
  const Image a = read_png(o.a), b = read_png(o.b);
  require_size_of(o.b, b, o.a, a);
  const bool with_depth = !o.depth_a.empty();  // the options require each other
  DepthImage da, db;
  if (with_depth) {
    da = read_depth_png(o.depth_a);
    db = read_depth_png(o.depth_b);
    require_size_of(o.depth_a, da, o.a, a);
    require_size_of(o.depth_b, db, o.a, a);
  }
  const Rgb background{static_cast<uint8_t>(o.background[0]), static_cast<uint8_t>(o.background[1]),
                       static_cast<uint8_t>(o.background[2])};
  Image diff;
  const CompareResult result = compare_images(a, b, background, with_depth ? &da : nullptr,
                                              with_depth ? &db : nullptr, o.diff.empty() ? nullptr : &diff);
  if (!o.diff.empty()) write_png(o.diff, diff);

  const std::vector<std::string> failed = failed_thresholds(result, o.limits);
  if (o.json)
    print_json(o, result, with_depth, failed);
  else
    print_text(o, result, with_depth);
  std::cout.flush();
  for (const std::string& line : failed) std::cerr << "fixel-sim compare: threshold failed: " << line << "\n";
  if (!failed.empty()) throw CLI::RuntimeError(1);
}

}  // namespace

void add_compare_command(CLI::App& app) {
  auto o = std::make_shared<CompareOptions>();
  CLI::App* sub = app.add_subcommand("compare", "Compare two renders: colour error, coverage and depth order");
  sub->add_option("A", o->a, "first image (the reference)")->required();
  sub->add_option("B", o->b, "second image; signed errors are B - A")->required();
  CLI::Option* depth_a = sub->add_option("--depth-a", o->depth_a, "16-bit depth PNG of A");
  CLI::Option* depth_b = sub->add_option("--depth-b", o->depth_b, "16-bit depth PNG of B");
  depth_a->needs(depth_b);
  depth_b->needs(depth_a);
  sub->add_option("--background", o->background, "background colour R,G,B in 8-bit levels (default 0,0,0)")
      ->delimiter(',')
      ->expected(3)
      ->check(CLI::Range(0, 255));
  sub->add_flag("--json", o->json, "print one JSON object instead of the text report");
  sub->add_option("--diff", o->diff, "write a heat map of the differences to this PNG");
  sub->add_option("--min-psnr", o->limits.min_psnr, "fail when the PSNR (dB) is lower");
  sub->add_option("--max-error", o->limits.max_error, "fail when a channel differs by more levels");
  sub->add_option("--max-share-over-1", o->limits.max_share_over_1, "fail when a larger share is off by more than 1");
  sub->add_option("--max-share-over-4", o->limits.max_share_over_4, "fail when a larger share is off by more than 4");
  sub->add_option("--max-coverage-mismatch", o->limits.max_coverage_mismatch,
                  "fail when a larger share of all pixels is covered in only one image");
  sub->add_option("--max-depth-disagreements", o->limits.max_depth_disagreements,
                  "fail when more neighbour pairs are depth-ordered oppositely")
      ->needs(depth_a);
  sub->callback([o] { run_compare(*o); });
}

}  // namespace fixel::host
