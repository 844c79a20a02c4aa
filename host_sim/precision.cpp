// SPDX-License-Identifier: MIT
// `fixel-sim precision`: the precision regression suite of precision.h, its .tsv files and its tables.
#include "precision.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>

#include <fixel/depth.h>

#include "commands.h"
#include "frame_image.h"
#include "output_files.h"
#include "reference.h"
#include "scene_command.h"
#include "scene_file.h"
#include "tool_error.h"

namespace fixel::host {

namespace fs = std::filesystem;

namespace {

using Rgb8 = std::array<uint8_t, 3>;

// The highest PSNR limit derived: an exact match (PSNR capped at 999) may still lose a pixel or two later, as the
// other limits allow; two pixels one level off on 76,800 covered pixels is about 99 dB.
constexpr double kMaxMinPsnr = 90.0;

// The .tsv files are small; anything larger is not one of ours.
constexpr std::uintmax_t kMaxTsvBytes = std::uintmax_t{1} << 20;

const std::vector<std::string> kMeasuredHeader{"scene",
                                               "psnr_whole_frame",
                                               "max_error_whole_frame",
                                               "share_over_1_whole_frame",
                                               "share_over_4_whole_frame",
                                               "psnr_in_both",
                                               "max_error_in_both",
                                               "share_over_1_in_both",
                                               "share_over_4_in_both",
                                               "covered_in_both",
                                               "coverage_mismatch",
                                               "coverage_mismatch_share",
                                               "depth_disagreements",
                                               "depth_pairs",
                                               "checksum"};
constexpr size_t kMeasuredPsnrWhole = 1, kMeasuredPsnrInBoth = 5;  // the columns psnr_drops compares
const std::vector<std::string> kThresholdsHeader{"scene",
                                                 "min_psnr_whole_frame",
                                                 "min_psnr_in_both",
                                                 "max_error_in_both",
                                                 "max_share_over_1_in_both",
                                                 "max_share_over_4_in_both",
                                                 "max_coverage_mismatch",
                                                 "max_depth_disagreements"};
const std::vector<std::string> kGoldenHeader{"scene", "checksum"};
const std::vector<std::string> kFloorsHeader{"scene", "min_psnr_whole_frame", "min_psnr_in_both"};

std::string format(const char* pattern, double value) {
  char text[64];
  std::snprintf(text, sizeof text, pattern, value);
  return text;
}

std::string hex(uint64_t value) {
  char text[24];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(value));
  return text;
}

Rgb8 rgb_at(const Image& image, size_t i) { return {image.rgb[3 * i], image.rgb[3 * i + 1], image.rgb[3 * i + 2]}; }

// Coverage is told by colour (compare.h), so it is only measurable when no covered pixel has the background's colour.
void require_background_unused(const std::string& path, const Image& image, const std::vector<bool>& covered,
                               const Rgb8& background, const char* renderer) {
  for (size_t i = 0; i < covered.size(); ++i)
    if (covered[i] && rgb_at(image, i) == background)
      fail(path, std::string(renderer) + " draws pixel (" + std::to_string(i % size_t(image.width)) + ", " +
                     std::to_string(i / size_t(image.width)) +
                     ") in the background's colour, so coverage cannot be told; choose another background");
}

Thresholds as_thresholds(const PrecisionLimits& l, const CompareResult& measured) {
  Thresholds t;
  t.whole.min_psnr = l.min_psnr_whole_frame;
  t.in_both.min_psnr = l.min_psnr_in_both;
  t.in_both.max_error = l.max_error_in_both;
  t.in_both.max_share_over_1 = l.max_share_over_1_in_both;
  t.in_both.max_share_over_4 = l.max_share_over_4_in_both;
  // The same division compare_images makes, so a count at the limit compares equal.
  const size_t pixels = size_t(measured.width) * size_t(measured.height);
  t.max_coverage_mismatch = static_cast<double>(l.max_coverage_mismatch) / static_cast<double>(pixels);
  t.max_depth_disagreements = l.max_depth_disagreements;
  return t;
}

// ---- .tsv files

std::string tsv_line(const std::vector<std::string>& cells) {
  std::string line;
  for (const std::string& cell : cells) line.append(line.empty() ? "" : "\t").append(cell);
  return line + "\n";
}

struct TsvRow {
  int line = 0;
  std::vector<std::string> cells;
};

// The rows after the header line, which must be `header`; every row has as many cells.
std::vector<TsvRow> read_tsv(const std::string& path, const std::vector<std::string>& header) {
  std::error_code error;
  const std::uintmax_t size = fs::file_size(path, error);
  if (error) fail(path, "cannot read (" + error.message() + "); run fixel-sim precision DIR --update");
  if (size > kMaxTsvBytes) fail(path, "larger than " + std::to_string(kMaxTsvBytes) + " bytes");
  std::ifstream in(path);
  if (!in) fail(path, "cannot open");
  std::vector<TsvRow> rows;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    TsvRow row{number, {}};
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, '\t');) row.cells.push_back(cell);
    if (number == 1) {
      if (row.cells != header) fail(path, "line 1: not the header \"" + tsv_line(header).substr(0, 40) + "...\"");
      continue;
    }
    if (row.cells.size() != header.size())
      fail(path, "line " + std::to_string(number) + ": " + std::to_string(row.cells.size()) + " cells, expected " +
                     std::to_string(header.size()));
    rows.push_back(std::move(row));
  }
  if (in.bad()) fail(path, "read error");
  return rows;
}

// A whole cell as a number; ToolError naming the file, line and column otherwise.
template <class Number>
Number parse_cell(const std::string& path, const TsvRow& row, size_t column, const std::vector<std::string>& header,
                  int base = 10) {
  const std::string& text = row.cells[column];
  Number value{};
  std::from_chars_result r{};
  if constexpr (std::is_floating_point_v<Number>)
    r = std::from_chars(text.data(), text.data() + text.size(), value);
  else
    r = std::from_chars(text.data(), text.data() + text.size(), value, base);
  if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size())
    fail(path, "line " + std::to_string(row.line) + ": " + header[column] + " \"" + platform::printable(text) +
                   "\" is not a number");
  return value;
}

void require_new_scene(const std::string& path, const TsvRow& row, bool inserted) {
  if (!inserted) fail(path, "line " + std::to_string(row.line) + ": scene " + row.cells[0] + " listed twice");
}

// ---- tables

std::string psnr_cell(double psnr) { return psnr >= kPsnrCap ? "inf" : format("%.2f", psnr); }

// One table row as cells: scene, standard, PSNR whole frame, then in both with max error, > 1, > 4, mismatch, its
// share, depth, checksum.
std::vector<std::string> table_cells(const PrecisionResult& r) {
  const CompareResult& c = r.compare;
  return {r.scene,
          r.standard ? "yes" : "",
          psnr_cell(c.whole.psnr),
          psnr_cell(c.in_both.psnr),
          std::to_string(c.in_both.max_error),
          format("%.3f%%", 100 * c.in_both.share_over_1),
          format("%.3f%%", 100 * c.in_both.share_over_4),
          std::to_string(c.coverage_mismatch),
          format("%.3f%%", 100 * c.coverage_mismatch_share),
          std::to_string(c.depth_disagreements),
          format("%.2f%%", 100 * r.snaps.share()) + " of " + std::to_string(r.snaps.coordinates),
          hex(r.checksum)};
}
const std::vector<std::string> kTableHeader{"scene",
                                            "standard",
                                            "PSNR dB whole frame",
                                            "PSNR dB in both",
                                            "max error in both",
                                            "> 1 level in both",
                                            "> 4 levels in both",
                                            "coverage mismatch",
                                            "mismatch share",
                                            "depth disagreements",
                                            "vertices snapped as exact",
                                            "checksum"};

}  // namespace

std::vector<std::string> precision_scene_paths(const std::string& dir) {
  std::error_code error;
  std::vector<std::string> paths;
  for (fs::directory_iterator it(dir, error), end; !error && it != end; it.increment(error))
    if (it->path().extension() == ".toml" && it->is_regular_file(error)) paths.push_back(it->path().string());
  if (error) fail(dir, "cannot list (" + error.message() + ")");
  if (paths.empty()) fail(dir, "no *.toml scene");
  std::sort(paths.begin(), paths.end());
  return paths;
}

bool is_standard_scene(const std::string& path) {
  std::error_code error;
  const std::uintmax_t size = fs::file_size(path, error);
  if (error) fail(path, "cannot read (" + error.message() + ")");
  if (size > platform::scene_max_file_bytes) fail(path, "larger than a scene file may be");
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
    if (line == kStandardSceneTag) return true;
  }
  return false;
}

PrecisionResult evaluate_precision_scene(const std::string& path, PrecisionImages* images) {
  const platform::Scene scene = platform::load_scene(path);
  const std::vector<SceneMesh> meshes = load_scene_meshes(scene);
  const std::vector<MeshView> views = baked_views(meshes);
  const std::vector<SceneTexture> textures = load_scene_textures(scene, meshes, path);
  platform::SceneRenderer renderer(scene, views, texture_views(textures), path);
  platform::FrameImage frame;
  const Status status = renderer.render(0, frame);
  if (status != Status::ok) fail(path, std::string("frame 0: ") + status_text(status));
  const ReferenceFrame reference = render_reference(scene, exact_meshes(meshes), 0, texture_views(textures));

  PrecisionResult r;
  r.scene = fs::path(path).filename().string();
  r.standard = is_standard_scene(path);
  r.shading = scene.objects[0].shading;  // a standard scene's targets (standard_targets) are its first object's
  r.background = firmware_background(renderer.setup(), path);
  r.checksum = frame_checksum(frame);
  r.snaps = count_exact_snaps(scene, views, renderer, 0);

  const Image firmware = to_image(frame);
  const Image reference_image{reference.width, reference.height, reference.rgb};
  const size_t pixels = frame.depth.size();
  // firmware_core writes a pixel only when it passes LESS against the clear value, so it covered what is not clear.
  std::vector<bool> firmware_covered(pixels), reference_covered(pixels);
  for (size_t i = 0; i < pixels; ++i) {
    firmware_covered[i] = frame.depth[i] != depth_clear;
    reference_covered[i] = reference.covered[i] != 0;
    // Text is drawn over the background too: its pixels are neither.
    const bool background = !reference_covered[i] && reference.overlaid[i] == 0;
    if (background && rgb_at(reference_image, i) != r.background) r.background_agrees = false;
  }
  require_background_unused(path, firmware, firmware_covered, r.background, "firmware_core");
  require_background_unused(path, reference_image, reference_covered, r.background, "the reference");

  const DepthImage reference_depth{reference.width, reference.height, reference.depth_code};
  const DepthImage firmware_depth{frame.width, frame.height, frame.depth};
  r.compare = compare_images(reference_image, firmware, r.background, &reference_depth, &firmware_depth,
                             images ? &images->diff : nullptr);
  if (images) {
    images->reference = reference_image;
    images->firmware = firmware;
  }
  return r;
}

uint64_t frame_checksum(const platform::FrameImage& frame) {
  uint64_t hash = 0xcbf29ce484222325u;
  auto add = [&hash](uint8_t byte) {
    hash ^= byte;
    hash *= 0x100000001b3u;
  };
  const size_t row_bytes = size_t(frame.width) * size_t(bytes_per_pixel(frame.format));
  for (int32_t y = 0; y < frame.height; ++y)
    for (size_t i = 0; i < row_bytes; ++i) add(frame.pixels[size_t(y) * size_t(frame.stride) + i]);
  for (const uint16_t code : frame.depth) {
    add(uint8_t(code & 0xFFu));
    add(uint8_t(code >> 8));
  }
  return hash;
}

PrecisionLimits derive_limits(const CompareResult& m) {
  const ColourStats& in_both = m.in_both;
  const double two_pixels = 2.0 / static_cast<double>(std::max(in_both.pixels, 1L));
  PrecisionLimits l;
  l.min_psnr_whole_frame = std::min(m.whole.psnr - 0.3, kMaxMinPsnr);
  l.min_psnr_in_both = std::min(in_both.psnr - 0.3, kMaxMinPsnr);
  l.max_error_in_both = in_both.max_error + 1;
  l.max_share_over_1_in_both = in_both.share_over_1 * 1.1 + two_pixels;
  l.max_share_over_4_in_both = in_both.share_over_4 * 1.1 + two_pixels;
  l.max_coverage_mismatch = m.coverage_mismatch + 2;
  l.max_depth_disagreements = m.depth_disagreements + 2;
  return l;
}

Thresholds standard_targets(platform::Shading shading) {
  Thresholds t;
  t.max_coverage_mismatch = 0.001;
  t.in_both.max_share_over_1 = 0.01;
  if (shading != platform::Shading::flat) t.in_both.min_psnr = 45.0;
  return t;
}

// The two PSNR columns of a file's rows, by scene.
std::map<std::string, PsnrPair> read_psnr_pairs(const std::string& path, const std::vector<std::string>& header,
                                                size_t whole_frame, size_t in_both) {
  std::map<std::string, PsnrPair> pairs;
  for (const TsvRow& row : read_tsv(path, header)) {
    const PsnrPair p{parse_cell<double>(path, row, whole_frame, header),
                     parse_cell<double>(path, row, in_both, header)};
    require_new_scene(path, row, pairs.emplace(row.cells[0], p).second);
  }
  return pairs;
}

PrecisionBaseline read_precision_baseline(const std::string& dir) {
  PrecisionBaseline b;
  const std::string thresholds = dir + "/thresholds.tsv", golden = dir + "/golden.tsv";
  for (const TsvRow& row : read_tsv(thresholds, kThresholdsHeader)) {
    const auto& h = kThresholdsHeader;
    PrecisionLimits l;
    l.min_psnr_whole_frame = parse_cell<double>(thresholds, row, 1, h);
    l.min_psnr_in_both = parse_cell<double>(thresholds, row, 2, h);
    l.max_error_in_both = parse_cell<int>(thresholds, row, 3, h);
    l.max_share_over_1_in_both = parse_cell<double>(thresholds, row, 4, h);
    l.max_share_over_4_in_both = parse_cell<double>(thresholds, row, 5, h);
    l.max_coverage_mismatch = parse_cell<long>(thresholds, row, 6, h);
    l.max_depth_disagreements = parse_cell<long>(thresholds, row, 7, h);
    require_new_scene(thresholds, row, b.limits.emplace(row.cells[0], l).second);
  }
  for (const TsvRow& row : read_tsv(golden, kGoldenHeader)) {
    const auto checksum = parse_cell<uint64_t>(golden, row, 1, kGoldenHeader, 16);
    require_new_scene(golden, row, b.golden.emplace(row.cells[0], checksum).second);
  }
  b.measured = read_psnr_pairs(dir + "/measured.tsv", kMeasuredHeader, kMeasuredPsnrWhole, kMeasuredPsnrInBoth);
  return b;
}

std::map<std::string, PsnrPair> read_precision_floors(const std::string& dir) {
  return read_psnr_pairs(dir + "/floors.tsv", kFloorsHeader, 1, 2);
}

std::multimap<std::string, std::string> psnr_drops(const std::vector<PrecisionResult>& results,
                                                   const std::map<std::string, PsnrPair>& measured) {
  std::multimap<std::string, std::string> drops;
  for (const PrecisionResult& r : results) {
    const auto before = measured.find(r.scene);
    if (before == measured.end()) continue;
    auto compare = [&](const char* figure, double was, double is) {
      if (was - is > kMaxUnnamedPsnrDrop)
        drops.emplace(r.scene, r.scene + ": PSNR " + figure + " " + format("%.2f", was) + " -> " +
                                   format("%.2f", is) + " dB, a drop of " + format("%.2f", was - is) + " dB");
    };
    compare("over the whole frame", before->second.whole_frame, r.compare.whole.psnr);
    compare("covered in both", before->second.in_both, r.compare.in_both.psnr);
  }
  return drops;
}

void write_precision_baseline(const std::string& dir, const std::vector<PrecisionResult>& results) {
  std::string measured = tsv_line(kMeasuredHeader), thresholds = tsv_line(kThresholdsHeader),
              golden = tsv_line(kGoldenHeader);
  auto figures = [](const ColourStats& s) {
    return std::vector<std::string>{format("%.4f", s.psnr), std::to_string(s.max_error), format("%.6g", s.share_over_1),
                                    format("%.6g", s.share_over_4)};
  };
  for (const PrecisionResult& r : results) {
    const CompareResult& c = r.compare;
    std::vector<std::string> row{r.scene};
    for (const ColourStats* s : {&c.whole, &c.in_both}) {
      const std::vector<std::string> cells = figures(*s);
      row.insert(row.end(), cells.begin(), cells.end());
    }
    row.insert(row.end(), {std::to_string(c.in_both.pixels), std::to_string(c.coverage_mismatch),
                           format("%.6g", c.coverage_mismatch_share), std::to_string(c.depth_disagreements),
                           std::to_string(c.depth_pairs), hex(r.checksum)});
    measured += tsv_line(row);
    const PrecisionLimits l = derive_limits(c);
    thresholds += tsv_line({r.scene, format("%.3f", l.min_psnr_whole_frame), format("%.3f", l.min_psnr_in_both),
                            std::to_string(l.max_error_in_both), format("%.6g", l.max_share_over_1_in_both),
                            format("%.6g", l.max_share_over_4_in_both), std::to_string(l.max_coverage_mismatch),
                            std::to_string(l.max_depth_disagreements)});
    golden += tsv_line({r.scene, hex(r.checksum)});
  }
  OutputSet tables;  // the three tables describe one run: all or none replaced
  tables.stage(dir + "/measured.tsv", measured);
  tables.stage(dir + "/thresholds.tsv", thresholds);
  tables.stage(dir + "/golden.tsv", golden);
  tables.commit();
}

std::vector<std::string> baseline_failures(const PrecisionResult& r, const PrecisionBaseline& baseline) {
  std::vector<std::string> failures;
  const std::string name = r.scene + ": ";
  const auto limits = baseline.limits.find(r.scene);
  if (limits == baseline.limits.end())
    failures.push_back(name + "no row in thresholds.tsv (run fixel-sim precision DIR --update)");
  else
    for (const std::string& line : failed_thresholds(r.compare, as_thresholds(limits->second, r.compare)))
      failures.push_back(name + "threshold " += line);
  const auto golden = baseline.golden.find(r.scene);
  if (golden == baseline.golden.end())
    failures.push_back(name + "no row in golden.tsv (run fixel-sim precision DIR --update)");
  else if (golden->second != r.checksum)
    failures.push_back(name + "checksum " + hex(r.checksum) + " differs from golden " + hex(golden->second));
  return failures;
}

std::vector<std::string> target_failures(const PrecisionResult& r, const std::map<std::string, PsnrPair>& floors) {
  std::vector<std::string> failures;
  const std::string name = r.scene + ": ";
  if (!r.background_agrees)
    failures.push_back(name + "the reference's background is not firmware_core's (" + std::to_string(r.background[0]) +
                       ", " + std::to_string(r.background[1]) + ", " + std::to_string(r.background[2]) + ")");
  const auto floor = floors.find(r.scene);
  if (floor == floors.end()) {
    failures.push_back(name + "no row in floors.tsv (choose its floors by hand, see tests/precision/README.md)");
  } else {
    Thresholds t;
    t.whole.min_psnr = floor->second.whole_frame;
    t.in_both.min_psnr = floor->second.in_both;
    for (const std::string& line : failed_thresholds(r.compare, t)) failures.push_back(name + "floor " += line);
  }
  if (r.snaps.share() < kMinExactSnapShare)
    failures.push_back(name + "vertex snap: " + format("%.2f", 100 * r.snaps.share()) +
                       "% of the projected vertices' coordinates are on exact arithmetic's 1/256-pixel step, below " +
                       format("%.0f%%", 100 * kMinExactSnapShare));
  if (r.standard)
    for (const std::string& line : failed_thresholds(r.compare, standard_targets(r.shading)))
      failures.push_back(name + "standard target " += line);
  return failures;
}

std::vector<std::string> stale_baseline_scenes(const PrecisionBaseline& baseline,
                                               const std::map<std::string, PsnrPair>& floors,
                                               const std::vector<PrecisionResult>& results) {
  std::set<std::string> listed;
  for (const auto& entry : baseline.limits) listed.insert(entry.first);
  for (const auto& entry : baseline.golden) listed.insert(entry.first);
  for (const auto& entry : baseline.measured) listed.insert(entry.first);
  for (const auto& entry : floors) listed.insert(entry.first);
  for (const PrecisionResult& r : results) listed.erase(r.scene);
  return {listed.begin(), listed.end()};
}

std::string precision_table_text(const std::vector<PrecisionResult>& results) {
  std::vector<std::vector<std::string>> rows{kTableHeader};
  for (const PrecisionResult& r : results) rows.push_back(table_cells(r));
  std::vector<size_t> width(kTableHeader.size());
  for (const auto& row : rows)
    for (size_t i = 0; i < row.size(); ++i) width[i] = std::max(width[i], row[i].size());
  std::string out;
  for (const auto& row : rows) {
    std::string line;
    for (size_t i = 0; i < row.size(); ++i) {
      // The scene name left-aligned, the numbers right-aligned.
      const std::string pad(width[i] - row[i].size(), ' ');
      line += i == 0 ? row[i] + pad : "  " + pad + row[i];
    }
    out += line + "\n";
  }
  return out;
}

std::string precision_table_markdown(const std::vector<PrecisionResult>& results) {
  auto line = [](const std::vector<std::string>& cells) {
    std::string out = "|";
    for (const std::string& cell : cells) out += " " + cell + " |";
    return out + "\n";
  };
  std::string out = line(kTableHeader) + "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const PrecisionResult& r : results) {
    std::vector<std::string> cells = table_cells(r);
    cells.front() = "`" + cells.front() + "`";
    cells.back() = "`" + cells.back() + "`";
    out += line(cells);
  }
  return out;
}

namespace {

struct PrecisionOptions {
  std::string dir;
  bool update = false;
  std::vector<std::string> accept_drop;  // scene names
  std::string images;
};

void write_images(const std::string& dir, const std::string& scene, const PrecisionImages& images) {
  const std::string stem = dir + "/" + fs::path(scene).stem().string();
  write_png(stem + "-reference.png", images.reference);
  write_png(stem + "-firmware.png", images.firmware);
  write_png(stem + "-diff.png", images.diff);
}

// Every --accept-drop must name a scene of the folder (a misspelt name would accept nothing).
void require_scenes(const std::vector<std::string>& names, const std::vector<std::string>& paths,
                    const std::string& dir) {
  for (const std::string& name : names)
    if (std::none_of(paths.begin(), paths.end(),
                     [&name](const std::string& path) { return fs::path(path).filename() == name; }))
      throw CLI::ValidationError("--accept-drop", std::string(name).append(" is not a scene of ").append(dir));
}

// --update: refuses PSNR drops not accepted by name, notes what the previous files would have failed, then writes.
void record(const PrecisionOptions& o, const std::vector<PrecisionResult>& results) {
  if (fs::exists(o.dir + "/measured.tsv")) {
    const PrecisionBaseline previous = read_precision_baseline(o.dir);
    for (const PrecisionResult& r : results)
      for (const std::string& line : baseline_failures(r, previous))
        std::cerr << "fixel-sim precision: note: " << line << " (previous baseline)\n";
    bool refused = false;
    for (const auto& [scene, line] : psnr_drops(results, previous.measured)) {
      const bool accepted = std::count(o.accept_drop.begin(), o.accept_drop.end(), scene) > 0;
      std::cerr << "fixel-sim precision: " << (accepted ? "accepted (--accept-drop): " : "refused: ") << line << "\n";
      refused = refused || !accepted;
    }
    if (refused) {
      std::cerr << "fixel-sim precision: nothing written: a PSNR fell by more than " << kMaxUnnamedPsnrDrop
                << " dB; pass --accept-drop SCENE for each drop to record\n";
      throw CLI::RuntimeError(1);
    }
  }
  write_precision_baseline(o.dir, results);
  std::cout << "\nwrote " << o.dir << "/measured.tsv, thresholds.tsv and golden.tsv\n\n"
            << precision_table_markdown(results);
}

// The failures against the recorded files.
std::vector<std::string> check(const PrecisionOptions& o, const std::vector<PrecisionResult>& results,
                               const std::map<std::string, PsnrPair>& floors) {
  std::vector<std::string> failures;
  const PrecisionBaseline baseline = read_precision_baseline(o.dir);
  for (const PrecisionResult& r : results) {
    const std::vector<std::string> lines = baseline_failures(r, baseline);
    failures.insert(failures.end(), lines.begin(), lines.end());
  }
  for (const std::string& scene : stale_baseline_scenes(baseline, floors, results))
    failures.push_back(scene + ": in the baseline but not a scene of " + o.dir + " (run --update)");
  return failures;
}

void run_precision(const PrecisionOptions& o) {
  const std::vector<std::string> paths = precision_scene_paths(o.dir);
  require_scenes(o.accept_drop, paths, o.dir);
  const std::map<std::string, PsnrPair> floors = read_precision_floors(o.dir);
  std::vector<PrecisionResult> results;
  for (const std::string& path : paths) {
    PrecisionImages images;
    results.push_back(evaluate_precision_scene(path, o.images.empty() ? nullptr : &images));
    if (!o.images.empty()) write_images(o.images, results.back().scene, images);
  }
  std::cout << precision_table_text(results);

  std::vector<std::string> failures;
  if (o.update)
    record(o, results);
  else
    failures = check(o, results, floors);
  for (const PrecisionResult& r : results) {
    const std::vector<std::string> lines = target_failures(r, floors);
    failures.insert(failures.end(), lines.begin(), lines.end());
  }
  std::cout.flush();
  for (const std::string& line : failures) std::cerr << "fixel-sim precision: FAIL " << line << "\n";
  if (!failures.empty()) throw CLI::RuntimeError(1);
}

}  // namespace

void add_precision_command(CLI::App& app) {
  auto o = std::make_shared<PrecisionOptions>();
  CLI::App* sub = app.add_subcommand(
      "precision", "Precision regression suite: every DIR/*.toml drawn by firmware_core and the reference, compared");
  sub->add_option("dir", o->dir, "folder of scenes and their .tsv files (tests/precision)")
      ->required()
      ->check(CLI::ExistingDirectory);
  CLI::Option* update = sub->add_flag(
      "--update", o->update,
      "record this run: write measured.tsv, thresholds.tsv and golden.tsv, print the Markdown table; refused when a "
      "PSNR fell by more than " + format("%g", kMaxUnnamedPsnrDrop) +
          " dB since measured.tsv, unless --accept-drop names the scene");
  sub->add_option("--accept-drop", o->accept_drop, "let --update record this scene's PSNR drop (repeatable)")
      ->type_name("SCENE")
      ->needs(update);
  sub->add_option("--images", o->images, "also write NAME-reference.png, NAME-firmware.png, NAME-diff.png here")
      ->check(CLI::ExistingDirectory);
  sub->callback([o] { run_precision(*o); });
}

}  // namespace fixel::host
