// compare_images metrics on hand-built image pairs, the pass/fail limits, and the `compare` command end to end.
#include <catch2/catch.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "compare.h"
#include "temp_dir.h"
#include "tool_error.h"

using namespace fixel::host;
using Rgb = std::array<uint8_t, 3>;
using fixel::test::TempDir;

namespace {

constexpr Rgb kBlack{0, 0, 0};

Image filled(int width, int height, Rgb colour) {
  Image image{width, height, {}};
  for (int i = 0; i < width * height; ++i) image.rgb.insert(image.rgb.end(), colour.begin(), colour.end());
  return image;
}

void set(Image& image, int x, int y, Rgb colour) {
  std::copy(colour.begin(), colour.end(), image.rgb.begin() + 3 * (y * image.width + x));
}

Rgb at(const Image& image, int x, int y) {
  const size_t i = 3 * size_t(y * image.width + x);
  return {image.rgb[i], image.rgb[i + 1], image.rgb[i + 2]};
}

CompareResult compare(const Image& a, const Image& b, Rgb background = kBlack) {
  return compare_images(a, b, background, nullptr, nullptr, nullptr);
}

}  // namespace

TEST_CASE("identical images: no error and the PSNR cap") {
  const Image a = filled(6, 4, {10, 200, 30});
  const CompareResult r = compare(a, a);
  CHECK(r.psnr == kPsnrCap);
  CHECK(r.max_error == 0);
  CHECK(r.mean_abs_error == 0);
  CHECK(r.covered_pixels == 24);
  CHECK(r.coverage_mismatch == 0);
}

TEST_CASE("one pixel off by 3 in a hundred") {
  const Image a = filled(10, 10, {100, 100, 100});
  Image b = a;
  set(b, 4, 7, {103, 100, 100});
  const CompareResult r = compare(a, b);
  CHECK(r.covered_pixels == 100);
  CHECK(r.max_error == 3);
  CHECK(r.channel_max_error == std::array<int, 3>{3, 0, 0});
  CHECK(r.share_over_1 == Approx(0.01));
  CHECK(r.share_over_4 == 0);
  CHECK(r.mean_abs_error == Approx(3.0 / 300));  // 300 channel values, one off by 3
  CHECK(r.channel_bias[0] == Approx(3.0 / 100));
  CHECK(r.channel_bias[1] == 0);
  CHECK(r.psnr == Approx(10 * std::log10(255.0 * 255.0 / (9.0 / 300))));  // MSE = 3² / 300
}

TEST_CASE("errors above 4, negative bias, and the largest channel decides the shares") {
  const Image a = filled(5, 4, {50, 50, 50});
  Image b = a;
  set(b, 0, 0, {50, 55, 48});  // largest channel error 5: over 1 and over 4
  set(b, 1, 0, {52, 50, 50});  // 2: over 1 only
  set(b, 2, 0, {50, 50, 49});  // 1: neither
  const CompareResult r = compare(a, b);
  CHECK(r.max_error == 5);
  CHECK(r.channel_max_error == std::array<int, 3>{2, 5, 2});
  CHECK(r.share_over_1 == Approx(2.0 / 20));
  CHECK(r.share_over_4 == Approx(1.0 / 20));
  CHECK(r.channel_bias[2] == Approx(-3.0 / 20));
  CHECK(r.mean_abs_error == Approx((5.0 + 2 + 2 + 1) / 60));
  CHECK(r.psnr == Approx(10 * std::log10(255.0 * 255.0 / ((25.0 + 4 + 4 + 1) / 60))));
}

TEST_CASE("coverage against a background colour") {
  const Rgb background{10, 20, 30};
  Image a = filled(4, 4, background), b = a;
  // A covers columns 1-2 of rows 1-2; B the same block one column to the right.
  for (int y = 1; y <= 2; ++y)
    for (int x = 1; x <= 2; ++x) {
      set(a, x, y, {200, 0, 0});
      set(b, x + 1, y, {190, 0, 0});
    }
  set(b, 0, 3, {10, 20, 31});  // one level off the background is covered
  Image diff;
  const CompareResult r = compare_images(a, b, background, nullptr, nullptr, &diff);
  CHECK(r.covered_pixels == 2);              // column 2, rows 1-2
  CHECK(r.coverage_mismatch == 5);           // A's column 1, B's column 3, and (0, 3)
  CHECK(r.coverage_mismatch_share == Approx(5.0 / 16));
  CHECK(r.max_error == 10);                  // over the shared pixels only
  CHECK(r.share_over_4 == 1);
  CHECK(r.mean_abs_error == Approx(10.0 / 3));

  REQUIRE(diff.width == 4);
  REQUIRE(diff.rgb.size() == 48);
  CHECK(at(diff, 1, 1) == Rgb{255, 0, 255});  // mismatch
  CHECK(at(diff, 3, 2) == Rgb{255, 0, 255});
  CHECK(at(diff, 2, 1) == Rgb{255, 0, 0});    // error 10
  CHECK(at(diff, 0, 0) == Rgb{0, 0, 0});      // covered in neither

  // The same images against black: everything is covered, nothing mismatches.
  const CompareResult on_black = compare(a, b);
  CHECK(on_black.covered_pixels == 16);
  CHECK(on_black.coverage_mismatch == 0);
}

TEST_CASE("heat map colours follow the error ramp") {
  const Image a = filled(6, 1, {100, 100, 100});
  Image b = a;
  for (int x = 1; x < 6; ++x) set(b, x, 0, {100, uint8_t(100 + x), 100});  // errors 0..5
  Image diff;
  compare_images(a, b, kBlack, nullptr, nullptr, &diff);
  CHECK(at(diff, 0, 0) == Rgb{0, 0, 0});
  CHECK(at(diff, 1, 0) == Rgb{0, 0, 128});
  for (int x = 2; x <= 4; ++x) {
    const Rgb c = at(diff, x, 0);
    CHECK(c[1] >= 192);  // green to yellow
    CHECK(c[2] == 0);
  }
  CHECK(at(diff, 5, 0) == Rgb{255, 0, 0});
}

TEST_CASE("depth order disagreements between neighbours") {
  // 3x2, all covered except (2, 1) in B.
  const Image a = filled(3, 2, {9, 9, 9});
  Image b = a;
  set(b, 2, 1, kBlack);
  DepthImage da{3, 2, {10, 20, 30,    //
                       15, 20, 5}};
  DepthImage db{3, 2, {10, 40, 35,    // (1,0)-(2,0): A 20 < 30, B 40 > 35: disagreement
                       15, 40, 0}};   // (1,0)-(1,1): A equal, B not: no disagreement
  // (0,0)-(0,1): A 10 < 15, B 10 < 15; (0,1)-(1,1): A 15 < 20, B 15 < 40; (0,0)-(1,0) agrees too.
  // (2,0)-(2,1) and (1,1)-(2,1) involve the uncovered pixel and are not examined.
  const CompareResult r = compare_images(a, b, kBlack, &da, &db, nullptr);
  CHECK(r.depth_pairs == 5);
  CHECK(r.depth_disagreements == 1);

  db.depth[0] = 45;  // now farther than both its neighbours in B, nearer in A: two more flips
  CHECK(compare_images(a, b, kBlack, &da, &db, nullptr).depth_disagreements == 3);

  const CompareResult without_depth = compare_images(a, b, kBlack, &da, nullptr, nullptr);
  CHECK(without_depth.depth_pairs == 0);
}

TEST_CASE("sizes must match") {
  const Image a = filled(3, 2, kBlack), b = filled(2, 3, kBlack);
  CHECK_THROWS_AS(compare(a, b), ToolError);
  const DepthImage small{1, 1, {0}};
  CHECK_THROWS_AS(compare_images(a, a, kBlack, &small, &small, nullptr), ToolError);
}

TEST_CASE("failed_thresholds names each limit that does not hold") {
  CompareResult r;
  r.psnr = 40;
  r.max_error = 3;
  r.share_over_1 = 0.02;
  r.share_over_4 = 0;
  r.coverage_mismatch_share = 0.001;
  r.depth_disagreements = 2;

  Thresholds limits;
  CHECK_FALSE(limits.any());
  CHECK(failed_thresholds(r, limits).empty());

  // Limits exactly at the values hold.
  limits.min_psnr = 40;
  limits.max_error = 3;
  limits.max_share_over_1 = 0.02;
  limits.max_share_over_4 = 0;
  limits.max_coverage_mismatch = 0.001;
  limits.max_depth_disagreements = 2;
  CHECK(limits.any());
  CHECK(failed_thresholds(r, limits).empty());

  limits.min_psnr = 40.5;
  limits.max_error = 2;
  limits.max_depth_disagreements = 1;
  const std::vector<std::string> failed = failed_thresholds(r, limits);
  REQUIRE(failed.size() == 3);
  CHECK(failed[0].rfind("--min-psnr 40.5:", 0) == 0);
  CHECK(failed[1].rfind("--max-error 2:", 0) == 0);
  CHECK(failed[2].rfind("--max-depth-disagreements 1:", 0) == 0);

  Thresholds shares;
  shares.max_share_over_1 = 0.01;
  shares.max_coverage_mismatch = 0.0005;
  const std::vector<std::string> failed_shares = failed_thresholds(r, shares);
  REQUIRE(failed_shares.size() == 2);
  CHECK(failed_shares[0].rfind("--max-share-over-1 ", 0) == 0);
  CHECK(failed_shares[1].rfind("--max-coverage-mismatch ", 0) == 0);
}

namespace {

// Points a stream at a string buffer for the lifetime of the capture.
class Capture {
 public:
  explicit Capture(std::ostream& stream) : stream_(stream), old_(stream.rdbuf(text_.rdbuf())) {}
  ~Capture() { stream_.rdbuf(old_); }
  std::string text() const { return text_.str(); }

 private:
  std::ostream& stream_;
  std::ostringstream text_;
  std::streambuf* old_;
};

// Runs `fixel-sim compare ARGS`, capturing standard output; returns the exit code.
int run_compare(const std::string& args, std::string& out) {
  CLI::App app{"test"};
  app.require_subcommand(1);
  add_compare_command(app);
  Capture captured(std::cout), errors(std::cerr);
  int code = 0;
  try {
    app.parse("compare " + args, false);
  } catch (const CLI::ParseError& e) {
    code = e.get_exit_code();
  }
  out = captured.text();
  return code;
}

}  // namespace

TEST_CASE("the compare command: JSON report, heat map and exit code") {
  TempDir temp;
  const std::string& dir = temp.path;
  const std::string a = dir + "/a.png", b = dir + "/b.png", diff = dir + "/diff.png";
  Image image_a = filled(10, 10, {1, 2, 3});
  set(image_a, 0, 0, {100, 100, 100});
  Image image_b = image_a;
  set(image_b, 0, 0, {100, 103, 100});
  write_png(a, image_a);
  write_png(b, image_b);

  std::string out;
  CHECK(run_compare(a + " " + b + " --json --background 1,2,3 --diff " + diff + " --max-error 3", out) == 0);
  const nlohmann::json report = nlohmann::json::parse(out);
  CHECK(report["covered_pixels"] == 1);
  CHECK(report["max_error"] == 3);
  CHECK(report["share_over_1"] == 1.0);
  CHECK(report["failed_thresholds"].empty());
  const Image heat = read_png(diff);
  CHECK(at(heat, 0, 0)[1] >= 192);
  CHECK(at(heat, 1, 0) == kBlack);

  CHECK(run_compare(a + " " + b + " --max-error 2 --min-psnr 10", out) == 1);
  CHECK(out.find("max error") != std::string::npos);  // the text report is still printed
  CHECK(run_compare(a + " " + b, out) == 0);          // no limits: report only
  CHECK(run_compare(a + " " + b + " --max-depth-disagreements 0", out) != 0);  // needs depth images
  CHECK_THROWS_AS(run_compare(a + " " + dir + "/missing.png", out), ToolError);
}
