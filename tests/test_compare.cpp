// SPDX-License-Identifier: MIT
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
  for (const ColourStats* s : {&r.whole, &r.in_both}) {
    CHECK(s->psnr == kPsnrCap);
    CHECK(s->max_error == 0);
    CHECK(s->mean_abs_error == 0);
    CHECK(s->pixels == 24);
  }
  CHECK(r.coverage_mismatch == 0);
}

TEST_CASE("one pixel off by 3 in a hundred") {
  const Image a = filled(10, 10, {100, 100, 100});
  Image b = a;
  set(b, 4, 7, {103, 100, 100});
  const CompareResult result = compare(a, b);
  const ColourStats& r = result.in_both;
  CHECK(r.pixels == 100);
  CHECK(r.max_error == 3);
  CHECK(r.channel_max_error == std::array<int, 3>{3, 0, 0});
  CHECK(r.share_over_1 == Approx(0.01));
  CHECK(r.share_over_4 == 0);
  CHECK(r.mean_abs_error == Approx(3.0 / 300));  // 300 channel values, one off by 3
  CHECK(r.channel_bias[0] == Approx(3.0 / 100));
  CHECK(r.channel_bias[1] == 0);
  CHECK(r.psnr == Approx(10 * std::log10(255.0 * 255.0 / (9.0 / 300))));  // MSE = 3² / 300
  CHECK(result.whole.psnr == r.psnr);  // every pixel covered in both: the two figures agree
}

TEST_CASE("errors above 4, negative bias, and the largest channel decides the shares") {
  const Image a = filled(5, 4, {50, 50, 50});
  Image b = a;
  set(b, 0, 0, {50, 55, 48});  // largest channel error 5: over 1 and over 4
  set(b, 1, 0, {52, 50, 50});  // 2: over 1 only
  set(b, 2, 0, {50, 50, 49});  // 1: neither
  const ColourStats r = compare(a, b).whole;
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
  CHECK(r.in_both.pixels == 2);              // column 2, rows 1-2
  CHECK(r.coverage_mismatch == 5);           // A's column 1, B's column 3, and (0, 3)
  CHECK(r.coverage_mismatch_share == Approx(5.0 / 16));
  CHECK(r.in_both.max_error == 10);          // over the shared pixels only
  CHECK(r.in_both.share_over_4 == 1);
  CHECK(r.in_both.mean_abs_error == Approx(10.0 / 3));
  // Over the whole frame a pixel covered in one image only counts with its whole difference from the background.
  CHECK(r.whole.pixels == 16);
  CHECK(r.whole.max_error == 190);           // A's (200, 0, 0) against B's background (10, 20, 30)
  CHECK(r.whole.channel_max_error == std::array<int, 3>{190, 20, 30});
  CHECK(r.whole.share_over_4 == Approx(6.0 / 16));  // the two shared pixels and A's and B's columns
  CHECK(r.whole.share_over_1 == Approx(6.0 / 16));  // (0, 3) is one level off: covered, yet not over 1

  REQUIRE(diff.width == 4);
  REQUIRE(diff.rgb.size() == 48);
  CHECK(at(diff, 1, 1) == Rgb{255, 0, 255});  // mismatch
  CHECK(at(diff, 3, 2) == Rgb{255, 0, 255});
  CHECK(at(diff, 2, 1) == Rgb{255, 0, 0});    // error 10
  CHECK(at(diff, 0, 0) == Rgb{0, 0, 0});      // covered in neither

  // The same images against black: everything is covered, nothing mismatches.
  const CompareResult on_black = compare(a, b);
  CHECK(on_black.in_both.pixels == 16);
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
  r.whole.pixels = 100;
  r.whole.psnr = 40;
  r.whole.max_error = 3;
  r.whole.share_over_1 = 0.02;
  r.whole.share_over_4 = 0;
  r.in_both = r.whole;
  r.in_both.pixels = 50;
  r.in_both.psnr = 50;
  r.coverage_mismatch_share = 0.001;
  r.depth_pairs = 80;
  r.depth_disagreements = 2;

  Thresholds limits;
  CHECK_FALSE(limits.any());
  CHECK(failed_thresholds(r, limits).empty());

  // Limits exactly at the values hold.
  limits.whole.min_psnr = 40;
  limits.whole.max_error = 3;
  limits.whole.max_share_over_1 = 0.02;
  limits.whole.max_share_over_4 = 0;
  limits.in_both.min_psnr = 50;
  limits.max_coverage_mismatch = 0.001;
  limits.max_depth_disagreements = 2;
  CHECK(limits.any());
  CHECK(failed_thresholds(r, limits).empty());

  limits.whole.min_psnr = 40.5;
  limits.whole.max_error = 2;
  limits.in_both.min_psnr = 50.5;
  limits.max_depth_disagreements = 1;
  const std::vector<std::string> failed = failed_thresholds(r, limits);
  REQUIRE(failed.size() == 4);
  CHECK(failed[0].rfind("--min-psnr 40.5: psnr (whole frame) is 40 dB", 0) == 0);
  CHECK(failed[1].rfind("--max-error 2:", 0) == 0);
  CHECK(failed[2].rfind("--min-psnr-in-both 50.5: psnr (covered in both) is 50 dB", 0) == 0);
  CHECK(failed[3].rfind("--max-depth-disagreements 1:", 0) == 0);

  Thresholds shares;
  shares.whole.max_share_over_1 = 0.01;
  shares.max_coverage_mismatch = 0.0005;
  const std::vector<std::string> failed_shares = failed_thresholds(r, shares);
  REQUIRE(failed_shares.size() == 2);
  CHECK(failed_shares[0].rfind("--max-share-over-1 ", 0) == 0);
  CHECK(failed_shares[1].rfind("--max-coverage-mismatch ", 0) == 0);
}

TEST_CASE("limits over the pixels covered in both images fail when there are none") {
  CompareResult r;  // nothing covered in both: the in-both figures are those of an empty set
  r.whole.pixels = 100;
  Thresholds limits;
  limits.in_both.min_psnr = 10;
  limits.in_both.max_error = 255;
  limits.in_both.max_share_over_1 = 1;
  limits.in_both.max_share_over_4 = 1;
  limits.max_depth_disagreements = 1000;
  const std::vector<std::string> failed = failed_thresholds(r, limits);
  REQUIRE(failed.size() == 5);
  for (size_t i = 0; i < 4; ++i) CHECK(failed[i].find(": no pixel is covered in both images") != std::string::npos);
  CHECK(failed[4] == "--max-depth-disagreements 1000: no neighbour pair is covered in both images");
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

// What a run of fixel-sim printed and returned.
struct Run {
  int code = 0;
  std::string out, err;  // err: standard error, then the message of the CLI11 error that ended the run
};

// Runs `fixel-sim ARGS` with the render and compare commands, capturing standard output and standard error.
Run fixel_sim(const std::string& args) {
  CLI::App app{"test"};
  app.require_subcommand(1);
  add_render_command(app);
  add_compare_command(app);
  Run run;
  Capture captured(std::cout), errors(std::cerr);
  try {
    app.parse(args, false);
  } catch (const CLI::ParseError& e) {
    run.code = e.get_exit_code();
    run.err = e.what();
  }
  run.out = captured.text();
  run.err = errors.text() + run.err;
  return run;
}

const std::string kScene = FIXEL_SOURCE_DIR "/tests/precision/standard-gouraud.toml";  // rgb565 on black

}  // namespace

TEST_CASE("the compare command: JSON report, heat map and exit code") {
  TempDir temp;
  const std::string& dir = temp.path;
  const std::string a = dir + "/a.png", b = dir + "/b.png", diff = dir + "/diff.png";
  Image image_a = filled(10, 10, kBlack);
  set(image_a, 0, 0, {100, 100, 100});
  Image image_b = image_a;
  set(image_b, 0, 0, {100, 103, 100});
  write_png(a, image_a);
  write_png(b, image_b);

  const Run run = fixel_sim("compare " + a + " " + b + " --json --diff " + diff + " --max-error 3");
  CHECK(run.code == 0);
  const nlohmann::json report = nlohmann::json::parse(run.out);
  CHECK(report["covered_pixels"] == 1);
  CHECK(report["max_error"] == 3);
  CHECK(report["share_over_1"] == 0.01);             // whole frame: one pixel in a hundred
  CHECK(report["in_both"]["share_over_1"] == 1.0);  // covered in both: the one pixel
  CHECK(report["failed_thresholds"].empty());
  const Image heat = read_png(diff);
  CHECK(at(heat, 0, 0)[1] >= 192);
  CHECK(at(heat, 1, 0) == kBlack);

  const Run failing = fixel_sim("compare " + a + " " + b + " --max-error 2 --min-psnr 10");
  CHECK(failing.code == 1);
  CHECK(failing.out.find("max error") != std::string::npos);  // the text report is still printed
  CHECK(fixel_sim("compare " + a + " " + b).code == 0);       // no limits: report only
  CHECK(fixel_sim("compare " + a + " " + b + " --max-depth-disagreements 0 --max-coverage-mismatch 0").code !=
        0);  // needs depth images
  CHECK_THROWS_AS(fixel_sim("compare " + a + " " + dir + "/missing.png"), ToolError);
}

TEST_CASE("compare: a blank image against a render fails every threshold") {
  TempDir temp;
  const std::string ref = temp.file("ref.png"), ref_depth = temp.file("ref-depth.png");
  const std::string blank = temp.file("blank.png"), blank_depth = temp.file("blank-depth.png");
  REQUIRE(fixel_sim("render " + kScene + " -o " + ref + " --depth-out " + ref_depth).code == 0);
  write_png(blank, filled(320, 240, kBlack));  // the scene's background only
  write_depth_png(blank_depth, DepthImage{320, 240, std::vector<uint16_t>(320 * 240, 65535)});

  // The command: it passed with "psnr inf, covered in both 0".
  const Run whole = fixel_sim("compare " + ref + " " + blank +
                              " --min-psnr 40 --max-error 0 --max-share-over-1 0 --max-share-over-4 0");
  CHECK(whole.code == 1);
  for (const char* option : {"--min-psnr 40: psnr (whole frame) is", "--max-error 0: max error (whole frame) is",
                             "--max-share-over-1 0: share over 1 (whole frame)",
                             "--max-share-over-4 0: share over 4 (whole frame)"}) {
    INFO(whole.err);
    CHECK(whole.err.find(std::string("threshold failed: ") + option) != std::string::npos);
  }

  // The covered-in-both limits, however loose, and the depth limit see no pixel: they fail, as does the coverage.
  const Run in_both = fixel_sim("compare " + ref + " " + blank + " --depth-a " + ref_depth + " --depth-b " +
                                blank_depth +
                                " --min-psnr-in-both 0 --max-error-in-both 255 --max-share-over-1-in-both 1"
                                " --max-share-over-4-in-both 1 --max-coverage-mismatch 0.01"
                                " --max-depth-disagreements 1000");
  CHECK(in_both.code == 1);
  for (const char* line : {"--min-psnr-in-both 0: no pixel is covered in both images",
                           "--max-error-in-both 255: no pixel is covered in both images",
                           "--max-share-over-1-in-both 1: no pixel is covered in both images",
                           "--max-share-over-4-in-both 1: no pixel is covered in both images",
                           "--max-coverage-mismatch 0.01: coverage mismatch share is",
                           "--max-depth-disagreements 1000: no neighbour pair is covered in both images"}) {
    INFO(in_both.err);
    CHECK(in_both.err.find(std::string("threshold failed: ") + line) != std::string::npos);
  }
}

TEST_CASE("compare: the covered-in-both figures are printed beside the whole frame's and selectable by name") {
  TempDir temp;
  const std::string ref = temp.file("ref.png"), other = temp.file("other.png");
  REQUIRE(fixel_sim("render " + kScene + " -o " + ref).code == 0);
  Image image = read_png(ref);
  REQUIRE(at(image, 0, 0) == kBlack);  // a corner the object does not cover
  // One covered pixel 3 levels off in red.
  size_t i = 0;
  while (i < image.rgb.size() && image.rgb[i] == 0 && image.rgb[i + 1] == 0 && image.rgb[i + 2] == 0) i += 3;
  REQUIRE(i < image.rgb.size());
  image.rgb[i] = uint8_t(image.rgb[i] > 127 ? image.rgb[i] - 3 : image.rgb[i] + 3);
  set(image, 0, 0, {200, 200, 200});  // covered in one image only: error 200
  write_png(other, image);
  const std::string images = "compare " + ref + " " + other;

  const Run text = fixel_sim(images);
  CHECK(text.out.find("whole frame") != std::string::npos);
  CHECK(text.out.find("covered in both (") != std::string::npos);
  CHECK(text.out.find("max error          200 (r 200, g 200, b 200)") != std::string::npos);
  CHECK(text.out.find("3 (r 3, g 0, b 0)") != std::string::npos);

  const nlohmann::json report = nlohmann::json::parse(fixel_sim(images + " --json").out);
  CHECK(report["max_error"] == 200);
  CHECK(report["in_both"]["max_error"] == 3);
  CHECK(report["coverage_mismatch"] == 1);

  CHECK(fixel_sim(images + " --max-error 3").code == 1);
  CHECK(fixel_sim(images + " --max-error-in-both 3 --max-coverage-mismatch 0.001").code == 0);
  const Run tighter = fixel_sim(images + " --max-error-in-both 2 --max-coverage-mismatch 0.001");
  CHECK(tighter.code == 1);
  CHECK(tighter.err.find("--max-error-in-both 2: max error (covered in both) is 3") != std::string::npos);
  // Alone, a covered-in-both limit would pass a blank image: it needs a coverage limit beside it.
  const Run alone = fixel_sim(images + " --max-error-in-both 3");
  CHECK(alone.code > 1);
  CHECK(alone.err.find("--max-error-in-both requires --max-coverage-mismatch") != std::string::npos);
  CHECK(alone.out.empty());
}

TEST_CASE("compare --background takes colours 0..1 as scene files do, quantized for the pixel format") {
  TempDir temp;
  const std::string ref = temp.file("ref.png"), blank = temp.file("blank.png");
  // 0.2 in rgb565 is red level 6, widened to 49, not round(0.2 · 255) = 51: only the format's quantization finds it.
  REQUIRE(fixel_sim("render " + kScene + " --background 0.2,0.3,0.4 -o " + ref).code == 0);
  const Image image = read_png(ref);
  const Rgb background = at(image, 0, 0);
  REQUIRE(background != kBlack);
  long object = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) object += at(image, x, y) != background;
  REQUIRE(object > 0);
  write_png(blank, filled(image.width, image.height, background));

  const std::string images = "compare " + ref + " " + blank;
  const nlohmann::json report = nlohmann::json::parse(fixel_sim(images + " --json --background 0.2,0.3,0.4").out);
  CHECK(report["covered_pixels"] == 0);
  CHECK(report["coverage_mismatch"] == object);
  // Taken as rgb888 the same colour is another one, and every pixel counts as covered.
  const nlohmann::json as_888 =
      nlohmann::json::parse(fixel_sim(images + " --json --background 0.2,0.3,0.4 --pixel-format rgb888").out);
  CHECK(as_888["covered_pixels"] == image.width * image.height);

  for (const char* levels : {"255,255,255", "0,0,2", "nan,0,0", "0.1,0.2"}) {
    INFO(levels);
    const Run refused = fixel_sim(images + " --background " + levels);
    CHECK(refused.code > 1);
    CHECK(refused.err.find("--background") != std::string::npos);
    CHECK(refused.out.empty());
  }
}

TEST_CASE("compare refuses a threshold that is not a number in its range, naming the option") {
  TempDir temp;
  const std::string a = temp.file("a.png");
  write_png(a, filled(4, 4, {9, 9, 9}));
  const std::string images = "compare " + a + " " + a + " ";
  for (const char* option : {"--min-psnr nan", "--min-psnr inf", "--min-psnr -1", "--max-error -1", "--max-error 256",
                             "--max-share-over-1 nan", "--max-share-over-4 1.5", "--max-coverage-mismatch -0.1",
                             "--max-coverage-mismatch nan", "--min-psnr-in-both nan --max-coverage-mismatch 0"}) {
    INFO(option);
    const Run refused = fixel_sim(images + option);
    CHECK(refused.code > 1);  // a usage error, not a failed threshold (1)
    const std::string name(option, std::string(option).find(' '));
    CHECK(refused.err.find(name + ": \"") != std::string::npos);
    CHECK(refused.err.find("is not a number") != std::string::npos);
    CHECK(refused.out.empty());
  }
}
