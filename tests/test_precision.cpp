// The precision regression suite (tests/precision): every scene against its recorded thresholds and golden checksum,
// the standard scenes against the absolute targets, and the suite's own checks, slack and files.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "precision.h"
#include "temp_dir.h"
#include "tool_error.h"

using namespace fixel::host;
using fixel::platform::Shading;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;
using fixel::test::TempDir;

namespace {

const std::string kSuiteDir = FIXEL_SOURCE_DIR "/tests/precision";

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// All failure lines joined, for INFO.
std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& line : lines) out += line + "\n";
  return out;
}

bool any_contains(const std::vector<std::string>& lines, const std::string& text) {
  for (const std::string& line : lines)
    if (line.find(text) != std::string::npos) return true;
  return false;
}

// A measurement as compare_images would report it, on a 320×240 frame with 10,000 pixels covered in both images.
PrecisionResult measured(const std::string& scene) {
  PrecisionResult r;
  r.scene = scene;
  r.checksum = 0x0123456789abcdefu;
  CompareResult& c = r.compare;
  c.width = 320;
  c.height = 240;
  c.psnr = 60.0;
  c.max_error = 9;
  c.share_over_1 = 0.001;
  c.share_over_4 = 0.0005;
  c.covered_pixels = 10000;
  c.coverage_mismatch = 3;
  c.coverage_mismatch_share = 3.0 / (320.0 * 240.0);
  c.depth_disagreements = 1;
  return r;
}

PrecisionBaseline baseline_of(const PrecisionResult& r) {
  PrecisionBaseline b;
  b.limits[r.scene] = derive_limits(r.compare);
  b.golden[r.scene] = r.checksum;
  return b;
}

}  // namespace

TEST_CASE("every precision scene meets its thresholds and golden checksum, standard scenes the absolute targets") {
  const std::vector<std::string> paths = precision_scene_paths(kSuiteDir);
  REQUIRE(paths.size() >= 26);
  const PrecisionBaseline baseline = read_precision_baseline(kSuiteDir);
  for (const std::string& path : paths) {
    const std::string name = fs::path(path).filename().string();
    DYNAMIC_SECTION(name) {
      const PrecisionResult r = evaluate_precision_scene(path);
      std::vector<std::string> failures = baseline_failures(r, baseline);
      const std::vector<std::string> targets = target_failures(r);
      failures.insert(failures.end(), targets.begin(), targets.end());
      INFO(joined(failures));
      CHECK(failures.empty());
      CHECK(r.compare.covered_pixels > 0);  // a scene that draws nothing measures nothing
    }
  }
}

TEST_CASE("every row of the precision baseline names a scene that exists") {
  const std::vector<std::string> paths = precision_scene_paths(kSuiteDir);
  std::vector<PrecisionResult> present(paths.size());
  for (size_t i = 0; i < paths.size(); ++i) present[i].scene = fs::path(paths[i]).filename().string();
  const std::vector<std::string> stale = stale_baseline_scenes(read_precision_baseline(kSuiteDir), present);
  INFO(joined(stale));
  CHECK(stale.empty());
}

TEST_CASE("the standard scenes are tagged, the others are not") {
  int standard = 0;
  for (const std::string& path : precision_scene_paths(kSuiteDir)) {
    const std::string name = fs::path(path).filename().string();
    INFO(name);
    CHECK(is_standard_scene(path) == (name.rfind("standard-", 0) == 0));
    standard += is_standard_scene(path);
  }
  CHECK(standard >= 6);  // the standard scene and its shading, format and band variants
}

TEST_CASE("a result within its own derived limits passes; each kind of regression is named") {
  const PrecisionResult base = measured("s.toml");
  const PrecisionBaseline baseline = baseline_of(base);
  CHECK(baseline_failures(base, baseline).empty());
  CHECK(target_failures(base).empty());  // not standard: no absolute targets

  SECTION("PSNR more than 0.3 dB lower") {
    PrecisionResult r = base;
    r.compare.psnr -= 0.31;
    CHECK(any_contains(baseline_failures(r, baseline), "s.toml: threshold --min-psnr"));
    r.compare.psnr = base.compare.psnr - 0.29;
    CHECK(baseline_failures(r, baseline).empty());
  }
  SECTION("max error 2 higher") {
    PrecisionResult r = base;
    r.compare.max_error += 2;
    CHECK(any_contains(baseline_failures(r, baseline), "--max-error"));
  }
  SECTION("shares beyond × 1.1 + 2 pixels") {
    PrecisionResult r = base;
    r.compare.share_over_1 = base.compare.share_over_1 * 1.1 + 3.0 / 10000;
    r.compare.share_over_4 = base.compare.share_over_4 * 1.1 + 3.0 / 10000;
    const std::vector<std::string> failures = baseline_failures(r, baseline);
    CHECK(any_contains(failures, "--max-share-over-1"));
    CHECK(any_contains(failures, "--max-share-over-4"));
  }
  SECTION("coverage mismatch: 2 pixels more pass, 3 do not") {
    PrecisionResult r = base;
    for (long extra : {2L, 3L}) {
      r.compare.coverage_mismatch = base.compare.coverage_mismatch + extra;
      r.compare.coverage_mismatch_share = static_cast<double>(r.compare.coverage_mismatch) / (320.0 * 240.0);
      CHECK(any_contains(baseline_failures(r, baseline), "--max-coverage-mismatch") == (extra == 3));
    }
  }
  SECTION("depth disagreements 3 more") {
    PrecisionResult r = base;
    r.compare.depth_disagreements += 3;
    CHECK(any_contains(baseline_failures(r, baseline), "--max-depth-disagreements"));
  }
  SECTION("another checksum, or no row at all") {
    PrecisionResult r = base;
    r.checksum ^= 1;
    CHECK(any_contains(baseline_failures(r, baseline), "s.toml: checksum 0123456789abcdee differs from golden"));
    r.scene = "new.toml";
    const std::vector<std::string> failures = baseline_failures(r, baseline);
    CHECK(any_contains(failures, "new.toml: no row in thresholds.tsv"));
    CHECK(any_contains(failures, "new.toml: no row in golden.tsv"));
    CHECK(stale_baseline_scenes(baseline, {r}) == std::vector<std::string>{"s.toml"});
  }
  SECTION("backgrounds that differ") {
    PrecisionResult r = base;
    r.background_agrees = false;
    CHECK(any_contains(target_failures(r), "s.toml: the reference's background is not firmware_core's"));
  }
}

TEST_CASE("the absolute targets of the standard scenes") {
  PrecisionResult r = measured("standard-x.toml");
  r.standard = true;
  CHECK(target_failures(r).empty());

  SECTION("more than 1% of the covered pixels off by more than one level") {
    r.compare.share_over_1 = 0.0101;
    CHECK(any_contains(target_failures(r), "standard target --max-share-over-1"));
  }
  SECTION("coverage mismatch over 0.1% of the pixels") {
    r.compare.coverage_mismatch = 77;
    r.compare.coverage_mismatch_share = 77.0 / (320.0 * 240.0);
    CHECK(any_contains(target_failures(r), "standard target --max-coverage-mismatch"));
  }
  SECTION("PSNR below 45 dB fails Gouraud and Phong, not flat") {
    r.compare.psnr = 44.9;
    r.shading = Shading::gouraud;
    CHECK(any_contains(target_failures(r), "standard target --min-psnr"));
    r.shading = Shading::phong;
    CHECK(any_contains(target_failures(r), "standard target --min-psnr"));
    r.shading = Shading::flat;
    CHECK(target_failures(r).empty());
  }
  SECTION("a scene not tagged standard has no absolute targets") {
    r.standard = false;
    r.compare.psnr = 20;
    r.compare.share_over_1 = 0.5;
    CHECK(target_failures(r).empty());
  }
}

TEST_CASE("derive_limits adds the documented slack") {
  const PrecisionLimits l = derive_limits(measured("s.toml").compare);
  CHECK(l.min_psnr == Approx(59.7));
  CompareResult exact = measured("s.toml").compare;
  exact.psnr = kPsnrCap;  // identical colours: later runs may still lose a pixel or two, as the shares allow
  CHECK(derive_limits(exact).min_psnr == Approx(90));
  CHECK(l.max_error == 10);
  CHECK(l.max_share_over_1 == Approx(0.001 * 1.1 + 2.0 / 10000));
  CHECK(l.max_share_over_4 == Approx(0.0005 * 1.1 + 2.0 / 10000));
  CHECK(l.max_coverage_mismatch == 5);
  CHECK(l.max_depth_disagreements == 3);
}

TEST_CASE("the baseline files are written atomically, read back, and refused when malformed") {
  TempDir temp;
  const std::string& dir = temp.path;
  PrecisionResult a = measured("a.toml"), b = measured("b.toml");
  b.checksum = 0xfedcba9876543210u;
  b.compare.psnr = kPsnrCap;
  write_precision_baseline(dir, {a, b});
  for (const char* file : {"measured.tsv", "thresholds.tsv", "golden.tsv"}) CHECK(fs::exists(dir + "/" + file));
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 3);  // no temporary left behind

  const PrecisionBaseline read = read_precision_baseline(dir);
  REQUIRE(read.limits.size() == 2);
  const PrecisionLimits expected = derive_limits(a.compare), got = read.limits.at("a.toml");
  CHECK(got.min_psnr == Approx(expected.min_psnr).margin(0.001));
  CHECK(got.max_error == expected.max_error);
  CHECK(got.max_share_over_1 == Approx(expected.max_share_over_1));
  CHECK(got.max_share_over_4 == Approx(expected.max_share_over_4));
  CHECK(got.max_coverage_mismatch == expected.max_coverage_mismatch);
  CHECK(got.max_depth_disagreements == expected.max_depth_disagreements);
  CHECK(read.golden.at("a.toml") == a.checksum);
  CHECK(read.golden.at("b.toml") == b.checksum);
  CHECK(baseline_failures(a, read).empty());
  CHECK(baseline_failures(b, read).empty());

  const std::string thresholds = dir + "/thresholds.tsv";
  const std::string header =
      "scene\tmin_psnr\tmax_error\tmax_share_over_1\tmax_share_over_4\tmax_coverage_mismatch\t"
      "max_depth_disagreements\n";
  SECTION("another header") {
    write_text(thresholds, "scene\tpsnr\n");
    CHECK_THROWS_WITH(read_precision_baseline(dir), Contains("thresholds.tsv: line 1: not the header"));
  }
  SECTION("a cell that is not a number") {
    write_text(thresholds, header + "a.toml\t59.7\tten\t0.1\t0.1\t5\t3\n");
    CHECK_THROWS_WITH(read_precision_baseline(dir),
                      Contains("thresholds.tsv: line 2: max_error \"ten\" is not a number"));
  }
  SECTION("a row with a cell missing") {
    write_text(thresholds, header + "a.toml\t59.7\t10\t0.1\t0.1\t5\n");
    CHECK_THROWS_WITH(read_precision_baseline(dir), Contains("line 2: 6 cells, expected 7"));
  }
  SECTION("a scene twice") {
    write_text(thresholds, header + "a.toml\t59.7\t10\t0.1\t0.1\t5\t3\na.toml\t59.7\t10\t0.1\t0.1\t5\t3\n");
    CHECK_THROWS_WITH(read_precision_baseline(dir), Contains("line 3: scene a.toml listed twice"));
  }
  SECTION("a missing file") {
    fs::remove(dir + "/golden.tsv");
    CHECK_THROWS_WITH(read_precision_baseline(dir), Contains("golden.tsv: cannot read"));
  }
}

TEST_CASE("frame_checksum is FNV-1a 64 of the pixel bytes, then the depth codes little-endian") {
  // One xrgb8888 pixel holding "foob" and one depth code whose bytes are "ar": FNV-1a 64 of "foobar".
  fixel::platform::FrameImage frame;
  frame.width = frame.height = 1;
  frame.stride = 4;
  frame.format = fixel::PixelFormat::xrgb8888;
  frame.pixels = {'f', 'o', 'o', 'b'};
  frame.depth = {uint16_t('a' | ('r' << 8))};
  CHECK(frame_checksum(frame) == 0x85944171f73967e8u);
  frame.depth[0] = uint16_t('r' | ('a' << 8));
  CHECK(frame_checksum(frame) != 0x85944171f73967e8u);
}

TEST_CASE("the suite refuses a folder without scenes and a scene drawn in its background's colour") {
  TempDir temp;
  CHECK_THROWS_WITH(precision_scene_paths(temp.path), Contains("no *.toml scene"));
  // A white background behind a white, fully lit quad filling the view: coverage cannot be told by colour.
  const std::string scene = temp.path + "/white.toml";
  write_text(scene, "mesh = \"" FIXEL_SOURCE_DIR "/meshes/quad.fxm\"\nbackground = [1, 1, 1]\n"
                    "[model]\nrotate = [90, 0, 0]\ntranslate = [0, 0, -2]\n"
                    "[[light]]\nambient = [1, 1, 1]\n");
  CHECK_THROWS_WITH(evaluate_precision_scene(scene), Contains("in the background's colour"));
}
