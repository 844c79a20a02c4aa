// SPDX-License-Identifier: MIT
// `fixel-sim compare`: the metrics of compare.h, the heat map, the report (text or JSON) and the pass/fail limits.
#include "compare.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>

#include "commands.h"
#include "frame_image.h"
#include "scene_file.h"
#include "scene_setup.h"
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

namespace {

// The sums behind one ColourStats.
struct ColourSums {
  long pixels = 0, over_1 = 0, over_4 = 0;
  int64_t squared = 0, absolute = 0;
  std::array<int64_t, 3> signed_sum{};
  std::array<int, 3> channel_max{};

  // Adds one pixel; returns its largest channel difference.
  int add(const Rgb& pa, const Rgb& pb) {
    ++pixels;
    int worst = 0;
    for (size_t c = 0; c < 3; ++c) {
      const int difference = pb[c] - pa[c], error = std::abs(difference);
      signed_sum[c] += difference;
      absolute += error;
      squared += error * error;
      channel_max[c] = std::max(channel_max[c], error);
      worst = std::max(worst, error);
    }
    over_1 += worst > 1;
    over_4 += worst > 4;
    return worst;
  }

  ColourStats stats() const {
    ColourStats s;
    s.pixels = pixels;
    s.channel_max_error = channel_max;
    s.max_error = *std::max_element(channel_max.begin(), channel_max.end());
    if (pixels == 0) return s;
    const double count = static_cast<double>(pixels);
    s.mean_abs_error = static_cast<double>(absolute) / (3 * count);
    s.share_over_1 = static_cast<double>(over_1) / count;
    s.share_over_4 = static_cast<double>(over_4) / count;
    for (size_t c = 0; c < 3; ++c) s.channel_bias[c] = static_cast<double>(signed_sum[c]) / count;
    const double mse = static_cast<double>(squared) / (3 * count);
    if (mse > 0) s.psnr = std::min(kPsnrCap, 10 * std::log10(255.0 * 255.0 / mse));
    return s;
  }
};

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
  ColourSums whole, in_both;
  for (size_t i = 0; i < pixels; ++i) {
    const Rgb pa = pixel(a, i), pb = pixel(b, i);
    const bool covered_a = pa != background, covered_b = pb != background;
    const int worst = whole.add(pa, pb);
    shared[i] = covered_a && covered_b;
    if (shared[i]) in_both.add(pa, pb);
    result.coverage_mismatch += covered_a != covered_b;
    const Rgb colour = covered_a != covered_b ? kMismatchColour : heat(worst);
    if (diff_out) std::copy(colour.begin(), colour.end(), diff_out->rgb.begin() + static_cast<std::ptrdiff_t>(3 * i));
  }
  result.whole = whole.stats();
  result.in_both = in_both.stats();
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

bool ColourLimits::any() const { return min_psnr || max_error || max_share_over_1 || max_share_over_4; }

bool Thresholds::any() const {
  return whole.any() || in_both.any() || max_coverage_mismatch || max_depth_disagreements;
}

namespace {

// The failures of one set of colour limits; `suffix` ends the options' names, `figure` names the figure and `none`
// says that it has no pixel.
void check_colour(const ColourStats& s, const ColourLimits& l, const std::string& suffix, const std::string& figure,
                  const char* none, std::vector<std::string>& failed) {
  auto check = [&](bool holds, const char* option, double limit, const std::string& name, const std::string& actual) {
    if (holds && s.pixels > 0) return;
    failed.push_back(option + suffix + " " + number(limit) + ": " +
                     (s.pixels > 0 ? name + " (" + figure + ") is " + actual : none));
  };
  if (l.min_psnr) check(s.psnr >= *l.min_psnr, "--min-psnr", *l.min_psnr, "psnr", number(s.psnr) + " dB");
  if (l.max_error)
    check(s.max_error <= *l.max_error, "--max-error", *l.max_error, "max error", std::to_string(s.max_error));
  if (l.max_share_over_1)
    check(s.share_over_1 <= *l.max_share_over_1, "--max-share-over-1", *l.max_share_over_1, "share over 1",
          number(s.share_over_1));
  if (l.max_share_over_4)
    check(s.share_over_4 <= *l.max_share_over_4, "--max-share-over-4", *l.max_share_over_4, "share over 4",
          number(s.share_over_4));
}

}  // namespace

std::vector<std::string> failed_thresholds(const CompareResult& r, const Thresholds& limits) {
  std::vector<std::string> failed;
  check_colour(r.whole, limits.whole, "", "whole frame", "the frame has no pixel", failed);
  check_colour(r.in_both, limits.in_both, "-in-both", "covered in both", "no pixel is covered in both images", failed);
  if (limits.max_coverage_mismatch && !(r.coverage_mismatch_share <= *limits.max_coverage_mismatch))
    failed.push_back("--max-coverage-mismatch " + number(*limits.max_coverage_mismatch) +
                     ": coverage mismatch share is " + number(r.coverage_mismatch_share));
  if (limits.max_depth_disagreements &&
      (r.depth_pairs == 0 || r.depth_disagreements > *limits.max_depth_disagreements))
    failed.push_back("--max-depth-disagreements " + std::to_string(*limits.max_depth_disagreements) + ": " +
                     (r.depth_pairs == 0 ? std::string("no neighbour pair is covered in both images")
                                         : std::to_string(r.depth_disagreements) + " depth disagreements"));
  return failed;
}

namespace {

struct CompareOptions {
  std::string a, b, depth_a, depth_b, diff;
  std::vector<double> background{0, 0, 0};
  std::string pixel_format = platform::Scene{}.pixel_format;
  bool json = false;
  Thresholds limits;
};

template <class Picture>
void require_size_of(const std::string& path, const Picture& picture, const std::string& a_path, const Image& a) {
  if (picture.width != a.width || picture.height != a.height)
    fail(path, "size " + size_text(picture.width, picture.height) + " differs from " + a_path + "'s " +
                   size_text(a.width, a.height));
}

// The background as the renders hold it: firmware_core's own quantization for the pixel format, widened to RGB8
// (the reference quantizes it the same way).
Rgb quantized_background(const CompareOptions& o) {
  platform::Scene scene;
  scene.background = {o.background[0], o.background[1], o.background[2]};
  scene.pixel_format = o.pixel_format;
  return firmware_background(platform::make_scene_setup(scene, "--background"), "--background");
}

std::string psnr_text(const ColourStats& s) {
  return s.psnr == kPsnrCap ? "inf (" + number(kPsnrCap) + " in JSON)" : number(s.psnr) + " dB";
}

std::string max_error_text(const ColourStats& s) {
  const auto& c = s.channel_max_error;
  return std::to_string(s.max_error) + " (r " + std::to_string(c[0]) + ", g " + std::to_string(c[1]) + ", b " +
         std::to_string(c[2]) + ")";
}

std::string bias_text(const ColourStats& s) {
  const auto& c = s.channel_bias;
  return "r " + number(c[0]) + ", g " + number(c[1]) + ", b " + number(c[2]);
}

void print_text(const CompareOptions& o, const CompareResult& r, bool with_depth) {
  const bool none_shared = r.in_both.pixels == 0;
  // One figure per line, whole frame then covered in both side by side.
  auto row = [none_shared](const char* label, const ColourStats& whole, const ColourStats& in_both,
                           std::string (*text)(const ColourStats&)) {
    std::string line = std::string("  ") + label;
    line.resize(21, ' ');
    line += text(whole);
    line.resize(std::max<size_t>(line.size() + 2, 54), ' ');
    return line + (none_shared ? "none" : text(in_both)) + "\n";
  };
  const long pixels = long(r.width) * r.height;
  std::cout << "compare " << o.a << " " << o.b << " (" << size_text(r.width, r.height) << ")\n"
            << "                     whole frame                      covered in both (" << r.in_both.pixels
            << " of " << pixels << " pixels)\n"
            << row("psnr", r.whole, r.in_both, psnr_text) << row("max error", r.whole, r.in_both, max_error_text)
            << row("mean abs error", r.whole, r.in_both, [](const ColourStats& s) { return number(s.mean_abs_error); })
            << row("bias B-A", r.whole, r.in_both, bias_text)
            << row("share over 1", r.whole, r.in_both, [](const ColourStats& s) { return number(s.share_over_1); })
            << row("share over 4", r.whole, r.in_both, [](const ColourStats& s) { return number(s.share_over_4); })
            << "  coverage mismatch  " << r.coverage_mismatch << " (share " << number(r.coverage_mismatch_share)
            << ")\n";
  if (with_depth)
    std::cout << "  depth disagreements " << r.depth_disagreements << " of " << r.depth_pairs << " neighbour pairs\n";
}

nlohmann::json stats_json(const ColourStats& s) {
  return {{"psnr", s.psnr},
          {"max_error", s.max_error},
          {"mean_abs_error", s.mean_abs_error},
          {"share_over_1", s.share_over_1},
          {"share_over_4", s.share_over_4},
          {"channel_max_error", s.channel_max_error},
          {"channel_bias", s.channel_bias}};
}

// The whole-frame figures at the top level, the covered-in-both ones under "in_both" (null when no pixel is).
void print_json(const CompareOptions& o, const CompareResult& r, bool with_depth,
                const std::vector<std::string>& failed) {
  nlohmann::json out = stats_json(r.whole);
  out.update({{"a", o.a},
              {"b", o.b},
              {"width", r.width},
              {"height", r.height},
              {"in_both", r.in_both.pixels > 0 ? stats_json(r.in_both) : nlohmann::json()},
              {"covered_pixels", r.in_both.pixels},
              {"coverage_mismatch", r.coverage_mismatch},
              {"coverage_mismatch_share", r.coverage_mismatch_share}});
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
  Image diff;
  const CompareResult result = compare_images(a, b, quantized_background(o), with_depth ? &da : nullptr,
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

// A number option's range. CLI::Range only compares, so it lets "nan" through; this refuses it and infinities too.
CLI::Validator finite_in(double lo, double hi, const std::string& range) {
  return {[lo, hi, range](std::string& text) {
            double value = 0;
            const bool holds = CLI::detail::lexical_cast(text, value) && value >= lo && value <= hi;
            return holds ? std::string() : "\"" + text + "\" is not a number " + range;
          },
          "NUMBER " + range};
}
constexpr double kUnbounded = std::numeric_limits<double>::max();

// The four colour limits of one figure: `suffix` ends the option names, `figure` the help texts.
std::vector<CLI::Option*> add_colour_limits(CLI::App& sub, ColourLimits& l, const std::string& suffix,
                                            const std::string& figure) {
  return {sub.add_option("--min-psnr" + suffix, l.min_psnr, "fail when the PSNR (dB) " + figure + " is lower")
              ->check(finite_in(0, kUnbounded, "of at least 0")),
          sub.add_option("--max-error" + suffix, l.max_error,
                         "fail when a channel " + figure + " differs by more levels")
              ->check(finite_in(0, 255, "in 0..255")),
          sub.add_option("--max-share-over-1" + suffix, l.max_share_over_1,
                         "fail when a larger share of the pixels " + figure + " is off by more than 1")
              ->check(finite_in(0, 1, "in 0..1")),
          sub.add_option("--max-share-over-4" + suffix, l.max_share_over_4,
                         "fail when a larger share of the pixels " + figure + " is off by more than 4")
              ->check(finite_in(0, 1, "in 0..1"))};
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
  sub->add_option("--background", o->background,
                  "background colour R,G,B, linear 0..1 per channel as in scene files (default 0,0,0)")
      ->delimiter(',')
      ->expected(3)
      ->check(finite_in(0, 1, "in 0..1 (colours are linear 0..1, as in scene files)"));
  sub->add_option("--pixel-format", o->pixel_format,
                  "the renders' pixel format, which quantizes the background (default " + o->pixel_format + ")")
      ->check(CLI::IsMember(std::vector<std::string>(platform::pixel_format_names.begin(),
                                                     platform::pixel_format_names.end())));
  sub->add_flag("--json", o->json, "print one JSON object instead of the text report");
  sub->add_option("--diff", o->diff, "write a heat map of the differences to this PNG");
  add_colour_limits(*sub, o->limits.whole, "", "over the whole frame");
  CLI::Option* coverage =
      sub->add_option("--max-coverage-mismatch", o->limits.max_coverage_mismatch,
                      "fail when a larger share of all pixels is covered in only one image")
          ->check(finite_in(0, 1, "in 0..1"));
  // The pixels covered in both images say nothing of the others: their limits are taken only with a coverage limit.
  for (CLI::Option* in_both : add_colour_limits(*sub, o->limits.in_both, "-in-both", "covered in both images"))
    in_both->needs(coverage);
  sub->add_option("--max-depth-disagreements", o->limits.max_depth_disagreements,
                  "fail when more neighbour pairs (covered in both images) are depth-ordered oppositely")
      ->check(finite_in(0, kUnbounded, "of at least 0"))
      ->needs(depth_a)
      ->needs(coverage);
  sub->callback([o] { run_compare(*o); });
}

}  // namespace fixel::host
