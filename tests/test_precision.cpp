// SPDX-License-Identifier: MIT
// The precision regression suite (tests/precision): every scene against its recorded thresholds and golden checksum,
// the standard scenes against the absolute targets, and the suite's own checks, slack and files.
#include <catch2/catch.hpp>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "bake.h"
#include "commands.h"
#include "mesh_gen.h"
#include "scene_fixture.h"
#include "precision.h"
#include "temp_dir.h"
#include "tool_error.h"
#include "vertex_snap.h"

using namespace fixel::host;
using fixel::platform::Shading;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;
using fixel::test::TempDir;

namespace {

const std::string kSuiteDir = FIXEL_SOURCE_DIR "/tests/precision";

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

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
  c.whole.pixels = 320 * 240;
  c.whole.psnr = 55.0;
  c.whole.max_error = 120;
  c.whole.share_over_1 = 0.0002;
  c.whole.share_over_4 = 0.0001;
  c.in_both.pixels = 10000;
  c.in_both.psnr = 60.0;
  c.in_both.max_error = 9;
  c.in_both.share_over_1 = 0.001;
  c.in_both.share_over_4 = 0.0005;
  c.coverage_mismatch = 3;
  c.coverage_mismatch_share = 3.0 / (320.0 * 240.0);
  c.depth_pairs = 19000;
  c.depth_disagreements = 1;
  return r;
}

PrecisionBaseline baseline_of(const PrecisionResult& r) {
  PrecisionBaseline b;
  b.limits[r.scene] = derive_limits(r.compare);
  b.golden[r.scene] = r.checksum;
  b.measured[r.scene] = {r.compare.whole.psnr, r.compare.in_both.psnr};
  return b;
}

// Floors that any PSNR meets, for the cases about other targets.
std::map<std::string, PsnrPair> no_floor(const PrecisionResult& r) { return {{r.scene, PsnrPair{0, 0}}}; }

}  // namespace

TEST_CASE("every precision scene meets its thresholds and golden checksum, standard scenes the absolute targets") {
  const std::vector<std::string> paths = precision_scene_paths(kSuiteDir);
  REQUIRE(paths.size() >= 26);
  const PrecisionBaseline baseline = read_precision_baseline(kSuiteDir);
  const std::map<std::string, PsnrPair> floors = read_precision_floors(kSuiteDir);
  for (const std::string& path : paths) {
    const std::string name = fs::path(path).filename().string();
    DYNAMIC_SECTION(name) {
      const PrecisionResult r = evaluate_precision_scene(path);
      std::vector<std::string> failures = baseline_failures(r, baseline);
      const std::vector<std::string> targets = target_failures(r, floors);
      failures.insert(failures.end(), targets.begin(), targets.end());
      INFO(joined(failures));
      CHECK(failures.empty());
      CHECK(r.compare.in_both.pixels > 0);  // a scene that draws nothing measures nothing
    }
  }
}

TEST_CASE("every row of the precision baseline and floors names a scene that exists") {
  const std::vector<std::string> paths = precision_scene_paths(kSuiteDir);
  std::vector<PrecisionResult> present(paths.size());
  for (size_t i = 0; i < paths.size(); ++i) present[i].scene = fs::path(paths[i]).filename().string();
  const std::vector<std::string> stale =
      stale_baseline_scenes(read_precision_baseline(kSuiteDir), read_precision_floors(kSuiteDir), present);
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

TEST_CASE("a result within its own derived limits passes, and each kind of regression is named") {
  const PrecisionResult base = measured("s.toml");
  const PrecisionBaseline baseline = baseline_of(base);
  CHECK(baseline_failures(base, baseline).empty());
  CHECK(target_failures(base, no_floor(base)).empty());  // not standard: no absolute targets

  SECTION("PSNR covered in both more than 0.3 dB lower") {
    PrecisionResult r = base;
    r.compare.in_both.psnr -= 0.31;
    CHECK(any_contains(baseline_failures(r, baseline), "s.toml: threshold --min-psnr-in-both"));
    r.compare.in_both.psnr = base.compare.in_both.psnr - 0.29;
    CHECK(baseline_failures(r, baseline).empty());
  }
  SECTION("PSNR over the whole frame more than 0.3 dB lower") {
    PrecisionResult r = base;
    r.compare.whole.psnr -= 0.31;
    CHECK(any_contains(baseline_failures(r, baseline), "s.toml: threshold --min-psnr 54.7: psnr (whole frame)"));
  }
  SECTION("max error covered in both 2 higher") {
    PrecisionResult r = base;
    r.compare.in_both.max_error += 2;
    CHECK(any_contains(baseline_failures(r, baseline), "--max-error-in-both"));
  }
  SECTION("shares covered in both beyond × 1.1 + 2 pixels") {
    PrecisionResult r = base;
    r.compare.in_both.share_over_1 = base.compare.in_both.share_over_1 * 1.1 + 3.0 / 10000;
    r.compare.in_both.share_over_4 = base.compare.in_both.share_over_4 * 1.1 + 3.0 / 10000;
    const std::vector<std::string> failures = baseline_failures(r, baseline);
    CHECK(any_contains(failures, "--max-share-over-1-in-both"));
    CHECK(any_contains(failures, "--max-share-over-4-in-both"));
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
    CHECK(stale_baseline_scenes(baseline, {}, {r}) == std::vector<std::string>{"s.toml"});
    CHECK(stale_baseline_scenes({}, no_floor(base), {r}) == std::vector<std::string>{"s.toml"});
  }
  SECTION("backgrounds that differ") {
    PrecisionResult r = base;
    r.background_agrees = false;
    CHECK(any_contains(target_failures(r, no_floor(r)), "s.toml: the reference's background is not firmware_core's"));
  }
}

TEST_CASE("every scene has PSNR floors, whatever --update recorded") {
  const PrecisionResult r = measured("s.toml");
  const std::map<std::string, PsnrPair> floors{{"s.toml", PsnrPair{55.0, 60.0}}};
  CHECK(target_failures(r, floors).empty());  // exactly at the floors

  PrecisionResult lower = r;
  lower.compare.whole.psnr = 54.9;
  lower.compare.in_both.psnr = 59.9;
  const std::vector<std::string> failures = target_failures(lower, floors);
  INFO(joined(failures));
  REQUIRE(failures.size() == 2);
  CHECK(failures[0].rfind("s.toml: floor --min-psnr 55: psnr (whole frame) is 54.9 dB", 0) == 0);
  CHECK(failures[1].rfind("s.toml: floor --min-psnr-in-both 60: psnr (covered in both) is 59.9 dB", 0) == 0);

  CHECK(any_contains(target_failures(r, {}), "s.toml: no row in floors.tsv"));
}

TEST_CASE("psnr_drops names each PSNR that fell by more than 0.5 dB since the recorded measurement") {
  PrecisionResult r = measured("s.toml");
  const std::map<std::string, PsnrPair> recorded{{"s.toml", PsnrPair{55.5, 60.5}}};
  CHECK(psnr_drops({r}, recorded).empty());  // exactly 0.5 dB lower: recorded without a word
  r.compare.whole.psnr = 54.9;
  r.compare.in_both.psnr = 59.4;
  const std::multimap<std::string, std::string> drops = psnr_drops({r}, recorded);
  REQUIRE(drops.size() == 2);
  CHECK(drops.count("s.toml") == 2);
  std::vector<std::string> lines;
  for (const auto& entry : drops) lines.push_back(entry.second);
  CHECK(any_contains(lines, "s.toml: PSNR over the whole frame 55.50 -> 54.90 dB, a drop of 0.60 dB"));
  CHECK(any_contains(lines, "s.toml: PSNR covered in both 60.50 -> 59.40 dB, a drop of 1.10 dB"));
  CHECK(psnr_drops({measured("new.toml")}, recorded).empty());  // nothing recorded to fall from
}

TEST_CASE("the absolute targets of the standard scenes") {
  PrecisionResult r = measured("standard-x.toml");
  r.standard = true;
  const std::map<std::string, PsnrPair> floors = no_floor(r);
  CHECK(target_failures(r, floors).empty());

  SECTION("more than 1% of the pixels covered in both off by more than one level") {
    r.compare.in_both.share_over_1 = 0.0101;
    CHECK(any_contains(target_failures(r, floors), "standard target --max-share-over-1-in-both"));
  }
  SECTION("coverage mismatch over 0.1% of the pixels") {
    r.compare.coverage_mismatch = 77;
    r.compare.coverage_mismatch_share = 77.0 / (320.0 * 240.0);
    CHECK(any_contains(target_failures(r, floors), "standard target --max-coverage-mismatch"));
  }
  SECTION("PSNR covered in both below 45 dB fails Gouraud and Phong, not flat") {
    r.compare.in_both.psnr = 44.9;
    r.shading = Shading::gouraud;
    CHECK(any_contains(target_failures(r, floors), "standard target --min-psnr-in-both"));
    r.shading = Shading::phong;
    CHECK(any_contains(target_failures(r, floors), "standard target --min-psnr-in-both"));
    r.shading = Shading::flat;
    CHECK(target_failures(r, floors).empty());
  }
  SECTION("a scene not tagged standard has no absolute targets") {
    r.standard = false;
    r.compare.in_both.psnr = 20;
    r.compare.in_both.share_over_1 = 0.5;
    CHECK(target_failures(r, floors).empty());
  }
}

TEST_CASE("derive_limits adds the documented slack") {
  const PrecisionLimits l = derive_limits(measured("s.toml").compare);
  CHECK(l.min_psnr_whole_frame == Approx(54.7));
  CHECK(l.min_psnr_in_both == Approx(59.7));
  CompareResult exact = measured("s.toml").compare;
  exact.whole.psnr = exact.in_both.psnr = kPsnrCap;  // identical: later runs may still lose a pixel or two
  CHECK(derive_limits(exact).min_psnr_whole_frame == Approx(90));
  CHECK(derive_limits(exact).min_psnr_in_both == Approx(90));
  CHECK(l.max_error_in_both == 10);
  CHECK(l.max_share_over_1_in_both == Approx(0.001 * 1.1 + 2.0 / 10000));
  CHECK(l.max_share_over_4_in_both == Approx(0.0005 * 1.1 + 2.0 / 10000));
  CHECK(l.max_coverage_mismatch == 5);
  CHECK(l.max_depth_disagreements == 3);
}

TEST_CASE("the baseline files are written atomically, read back, and refused when malformed") {
  TempDir temp;
  const std::string& dir = temp.path;
  PrecisionResult a = measured("a.toml"), b = measured("b.toml");
  b.checksum = 0xfedcba9876543210u;
  b.compare.in_both.psnr = kPsnrCap;
  write_precision_baseline(dir, {a, b});
  for (const char* file : {"measured.tsv", "thresholds.tsv", "golden.tsv"}) CHECK(fs::exists(dir + "/" + file));
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 3);  // no temporary left behind

  const PrecisionBaseline read = read_precision_baseline(dir);
  REQUIRE(read.limits.size() == 2);
  const PrecisionLimits expected = derive_limits(a.compare), got = read.limits.at("a.toml");
  CHECK(got.min_psnr_whole_frame == Approx(expected.min_psnr_whole_frame).margin(0.001));
  CHECK(got.min_psnr_in_both == Approx(expected.min_psnr_in_both).margin(0.001));
  CHECK(got.max_error_in_both == expected.max_error_in_both);
  CHECK(got.max_share_over_1_in_both == Approx(expected.max_share_over_1_in_both));
  CHECK(got.max_share_over_4_in_both == Approx(expected.max_share_over_4_in_both));
  CHECK(got.max_coverage_mismatch == expected.max_coverage_mismatch);
  CHECK(got.max_depth_disagreements == expected.max_depth_disagreements);
  CHECK(read.golden.at("a.toml") == a.checksum);
  CHECK(read.golden.at("b.toml") == b.checksum);
  CHECK(read.measured.at("a.toml").whole_frame == Approx(55.0));
  CHECK(read.measured.at("b.toml").in_both == Approx(kPsnrCap));
  CHECK(baseline_failures(a, read).empty());
  CHECK(baseline_failures(b, read).empty());

  const std::string thresholds = dir + "/thresholds.tsv";
  // Each column names the figure it holds.
  const std::string header =
      "scene\tmin_psnr_whole_frame\tmin_psnr_in_both\tmax_error_in_both\tmax_share_over_1_in_both\t"
      "max_share_over_4_in_both\tmax_coverage_mismatch\tmax_depth_disagreements\n";
  CHECK(read_text(thresholds).rfind(header, 0) == 0);
  SECTION("another header") {
    write_text(thresholds, "scene\tpsnr\n");
    CHECK_THROWS_WITH(read_precision_baseline(dir), Contains("thresholds.tsv: line 1: not the header"));
  }
  SECTION("a cell that is not a number") {
    write_text(thresholds, header + "a.toml\t54.7\t59.7\tten\t0.1\t0.1\t5\t3\n");
    CHECK_THROWS_WITH(read_precision_baseline(dir),
                      Contains("thresholds.tsv: line 2: max_error_in_both \"ten\" is not a number"));
  }
  SECTION("a row with a cell missing") {
    write_text(thresholds, header + "a.toml\t54.7\t59.7\t10\t0.1\t0.1\t5\n");
    CHECK_THROWS_WITH(read_precision_baseline(dir), Contains("line 2: 7 cells, expected 8"));
  }
  SECTION("a scene twice") {
    const std::string row = "a.toml\t54.7\t59.7\t10\t0.1\t0.1\t5\t3\n";
    write_text(thresholds, header + row + row);
    CHECK_THROWS_WITH(read_precision_baseline(dir), Contains("line 3: scene a.toml listed twice"));
  }
  SECTION("a measured.tsv of the old layout, which named no figure") {
    write_text(dir + "/measured.tsv", "scene\tpsnr\tmax_error\n");
    CHECK_THROWS_WITH(read_precision_baseline(dir), Contains("measured.tsv: line 1: not the header"));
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

namespace {

// Runs `fixel-sim precision ARGS`; returns the exit code and appends standard error (and CLI11's message) to err.
int run_precision(const std::string& args, std::string& err) {
  CLI::App app{"test"};
  app.require_subcommand(1);
  add_precision_command(app);
  std::ostringstream out, errors;
  std::streambuf* old_out = std::cout.rdbuf(out.rdbuf());
  std::streambuf* old_err = std::cerr.rdbuf(errors.rdbuf());
  int code = 0;
  try {
    app.parse("precision " + args, false);
  } catch (const CLI::ParseError& e) {
    code = e.get_exit_code();
    errors << e.what();
  }
  std::cout.rdbuf(old_out);
  std::cerr.rdbuf(old_err);
  err = errors.str();
  return code;
}

}  // namespace

TEST_CASE("precision --update refuses a PSNR drop of more than 0.5 dB unless the scene is named with --accept-drop") {
  TempDir temp;
  const std::string& dir = temp.path;
  write_text(dir + "/s.toml", "mesh = \"" FIXEL_SOURCE_DIR "/meshes/icosphere-2.fxm\"\nwidth = 80\nheight = 64\n"
                              "[model]\ntranslate = [0, 0, -3]\n");
  write_text(dir + "/floors.tsv", "scene\tmin_psnr_whole_frame\tmin_psnr_in_both\ns.toml\t0\t0\n");
  std::string err;
  REQUIRE(run_precision(dir + " --update", err) == 0);
  INFO(err);

  // Record a PSNR covered in both 1 dB higher than the scene draws: the next --update sees a 1 dB drop.
  const std::string measured_path = dir + "/measured.tsv";
  std::istringstream lines(read_text(measured_path));
  std::string header, row;
  std::getline(lines, header);
  std::getline(lines, row);
  std::vector<std::string> cells;
  std::stringstream split(row);
  for (std::string cell; std::getline(split, cell, '\t');) cells.push_back(cell);
  REQUIRE(cells.size() > 5);
  const double psnr = std::stod(cells[5]);
  cells[5] = std::to_string(psnr + 1.0);
  std::string raised = header + "\n";
  for (size_t i = 0; i < cells.size(); ++i) raised += cells[i] + (i + 1 < cells.size() ? "\t" : "\n");
  write_text(measured_path, raised);
  const std::string thresholds = read_text(dir + "/thresholds.tsv"), golden = read_text(dir + "/golden.tsv");

  CHECK(run_precision(dir + " --update", err) == 1);
  CHECK_THAT(err, Contains("refused: s.toml: PSNR covered in both"));
  CHECK_THAT(err, Contains("a drop of 1.00 dB"));
  CHECK_THAT(err, Contains("nothing written"));
  CHECK(read_text(measured_path) == raised);  // no table rewritten
  CHECK(read_text(dir + "/thresholds.tsv") == thresholds);
  CHECK(read_text(dir + "/golden.tsv") == golden);

  CHECK(run_precision(dir + " --update --accept-drop nosuch.toml", err) > 1);
  CHECK_THAT(err, Contains("--accept-drop: nosuch.toml is not a scene of"));
  CHECK(run_precision(dir + " --accept-drop s.toml", err) > 1);  // only with --update
  CHECK(read_text(measured_path) == raised);

  CHECK(run_precision(dir + " --update --accept-drop s.toml", err) == 0);
  CHECK_THAT(err, Contains("accepted (--accept-drop): s.toml: PSNR covered in both"));
  CHECK(read_text(measured_path) != raised);
  CHECK(run_precision(dir, err) == 0);  // what was recorded now holds
}

TEST_CASE("the precision tables name the figure each column holds") {
  // Every colour column ends in _whole_frame or _in_both; coverage and depth are their own figures.
  for (const char* file : {"measured.tsv", "thresholds.tsv", "floors.tsv"}) {
    std::istringstream header(read_text(kSuiteDir + "/" + file).substr(0, 1000));
    std::string line;
    std::getline(header, line);
    std::stringstream cells(line);
    std::string cell;
    std::getline(cells, cell, '\t');
    CHECK(cell == "scene");
    while (std::getline(cells, cell, '\t')) {
      INFO(file << ": " << cell);
      const bool figure = cell.find("_whole_frame") != std::string::npos || cell.find("_in_both") != std::string::npos;
      const bool own = cell.find("coverage_mismatch") != std::string::npos ||
                       cell.find("depth_") != std::string::npos || cell == "checksum";
      CHECK((figure || own));
    }
  }
}

TEST_CASE("the standard scene's 30 frames snap at least 98% of vertex coordinates as exact arithmetic does") {
  // The measure (vertex_snap.h): every frame of the spinning icosphere, the precision scenes being checked
  // by the suite's absolute targets above. Measured: 82,960 of 82,962 coordinates (99.998%).
  const fixel::platform::Scene scene = fixel::test::standard_scene();
  const fixel::platform::BakedMeshFile mesh = fixel::test::baked(make_icosphere(4, 1.0));
  fixel::platform::SceneRenderer renderer(scene, mesh.view(), "standard");
  fixel::platform::FrameImage frame;
  SnapCount total;
  for (int f = 0; f < 30; ++f) {
    REQUIRE(renderer.render(f, frame) == fixel::Status::ok);
    const SnapCount count = count_exact_snaps(scene, 0, mesh.view(), renderer, f);
    REQUIRE(count.coordinates > 2000);
    total += count;
  }
  WARN(total.exact << " of " << total.coordinates << " coordinates on exact arithmetic's step");
  REQUIRE(total.share() >= kMinExactSnapShare);
}

TEST_CASE("the vertex snap measure sees an error of a fraction of a step") {
  // Exact arithmetic from a model moved sideways by 2^-16 units, one step of Q15.16 (a quarter of a 1/256-pixel step
  // at about 70 pixels a unit): a renderer that far off would snap about a quarter of its x coordinates elsewhere.
  fixel::platform::Scene scene = fixel::test::standard_scene();
  const fixel::platform::BakedMeshFile mesh = fixel::test::baked(make_icosphere(4, 1.0));
  fixel::platform::SceneRenderer renderer(scene, mesh.view(), "standard");
  fixel::platform::FrameImage frame;
  REQUIRE(renderer.render(0, frame) == fixel::Status::ok);
  REQUIRE(count_exact_snaps(scene, 0, mesh.view(), renderer, 0).share() >= kMinExactSnapShare);
  scene.objects[0].model.translate[0] += 1.0 / 65536;
  const SnapCount off = count_exact_snaps(scene, 0, mesh.view(), renderer, 0);
  WARN("moved by 2^-16 units: " << off.exact << " of " << off.coordinates);
  REQUIRE(off.share() < 0.95);  // measured 0.83
}
