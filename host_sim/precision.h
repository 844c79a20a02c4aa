// SPDX-License-Identifier: MIT
// The precision regression suite: every scene of a folder drawn by firmware_core and by the double-precision
// reference, compared, and checked against recorded thresholds and golden checksums. `fixel-sim precision` and
// tests/test_precision.cpp both run it through these functions.
//
// The folder (tests/precision/):
//   *.toml          the scenes; a line "# precision: standard" marks one of the standard 320×240 scenes, which must
//                   also meet the absolute targets (standard_targets)
//   measured.tsv    the table the last `--update` measured
//   thresholds.tsv  per scene, the limits derived from that measurement with a small slack (derive_limits)
//   golden.tsv      per scene, the checksum of firmware_core's frame (frame_checksum)
//   floors.tsv      per scene, the PSNRs it must keep whatever was measured; written by hand, never by --update
// Every column names the figure it holds: _whole_frame (every pixel, compare.h) or _in_both (the pixels covered in
// both images, which the coverage mismatch columns complete).
#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "compare.h"
#include "image.h"
#include "scene.h"
#include "scene_renderer.h"
#include "vertex_snap.h"

namespace fixel::host {

inline constexpr const char* kStandardSceneTag = "# precision: standard";

// One scene measured: frame 0 of the reference (A) against frame 0 of firmware_core (B), colours widened to RGB8,
// depth codes compared for order, coverage told by the background colour.
struct PrecisionResult {
  std::string scene;  // the file's name, e.g. "standard-gouraud.toml": the key of the .tsv files
  bool standard = false;
  platform::Shading shading = platform::Shading::gouraud;
  CompareResult compare;
  std::array<uint8_t, 3> background{};  // as firmware_core quantizes it, widened to RGB8
  bool background_agrees = true;        // every pixel the reference left uncovered has that same colour
  uint64_t checksum = 0;                // frame_checksum of firmware_core's frame
  SnapCount snaps;                      // its vertices snapped as exact arithmetic snaps them (vertex_snap.h)
};

// The images behind a result, for looking at (fixel-sim precision --images).
struct PrecisionImages {
  Image reference, firmware, diff;  // diff: compare_images' heat map
};

// DIR/*.toml, sorted by name. ToolError when DIR cannot be read or holds no scene.
std::vector<std::string> precision_scene_paths(const std::string& dir);

// Whether the scene file has a line kStandardSceneTag (the scene parser reads it as a comment). ToolError when the
// file cannot be read or is larger than a scene file may be.
bool is_standard_scene(const std::string& path);

// Renders and compares the scene file at `path`. Throws ToolError (or SceneError) when the scene cannot be drawn, or
// when a covered pixel has the background's colour, which would make coverage unmeasurable.
PrecisionResult evaluate_precision_scene(const std::string& path, PrecisionImages* images = nullptr);

// FNV-1a 64 of the frame's pixel bytes as they are in memory, row after row, then of its depth codes, each as two
// bytes little-endian.
uint64_t frame_checksum(const platform::FrameImage& frame);

// One row of thresholds.tsv.
struct PrecisionLimits {
  double min_psnr_whole_frame = 0;
  double min_psnr_in_both = 0;
  int max_error_in_both = 0;
  double max_share_over_1_in_both = 0, max_share_over_4_in_both = 0;
  long max_coverage_mismatch = 0;  // pixels
  long max_depth_disagreements = 0;
};

// The limits a measurement sets for later runs, with the slack firmware_core's changes may use without counting as
// a regression: each PSNR − 0.3 dB (at most 90 dB, so that an exact match may lose a pixel or two as the other limits
// allow), max error + 1, each share × 1.1 + 2 pixels' worth, coverage mismatch + 2 pixels, depth disagreements + 2.
PrecisionLimits derive_limits(const CompareResult& measured);

// The absolute targets every standard scene must meet whatever was measured before: coverage mismatch at most 0.1%
// of all pixels, and over the pixels covered in both images at least 99% within ±1 (8-bit) level in every channel
// and, for Gouraud and Phong, a PSNR of at least 45 dB.
Thresholds standard_targets(platform::Shading shading);

// A scene's two PSNRs, as measured.tsv and floors.tsv hold them.
struct PsnrPair {
  double whole_frame = 0, in_both = 0;
};

// What was recorded by the last --update.
struct PrecisionBaseline {
  std::map<std::string, PrecisionLimits> limits;  // thresholds.tsv
  std::map<std::string, uint64_t> golden;         // golden.tsv
  std::map<std::string, PsnrPair> measured;       // measured.tsv, its PSNRs
};

// Reads DIR/thresholds.tsv, DIR/golden.tsv and DIR/measured.tsv; ToolError "FILE: problem" when one is missing or
// malformed.
PrecisionBaseline read_precision_baseline(const std::string& dir);

// DIR/floors.tsv: per scene, the lowest PSNRs allowed (min_psnr_whole_frame, min_psnr_in_both). ToolError as above.
std::map<std::string, PsnrPair> read_precision_floors(const std::string& dir);

// The largest fall of a PSNR that --update records without being told to (--accept-drop SCENE).
inline constexpr double kMaxUnnamedPsnrDrop = 0.5;

// One line per PSNR of a result that fell by more than kMaxUnnamedPsnrDrop from the measurement recorded for its
// scene, keyed by the scene's name; scenes without a recorded measurement are not compared.
std::multimap<std::string, std::string> psnr_drops(const std::vector<PrecisionResult>& results,
                                                   const std::map<std::string, PsnrPair>& measured);

// Writes DIR/measured.tsv, DIR/thresholds.tsv (derive_limits) and DIR/golden.tsv, all three or none.
void write_precision_baseline(const std::string& dir, const std::vector<PrecisionResult>& results);

// The ways the result falls short of what the last --update recorded, one line each starting with the scene's name:
// a threshold of its row (or no row), the golden checksum (or none). Empty when it matches.
std::vector<std::string> baseline_failures(const PrecisionResult& result, const PrecisionBaseline& baseline);

// The ways the result falls short whatever was recorded: the two renderers' backgrounds differ, a PSNR is below
// the scene's floor (or it has none), or a standard scene misses an absolute target (standard_targets). Empty when
// it passes.
std::vector<std::string> target_failures(const PrecisionResult& result, const std::map<std::string, PsnrPair>& floors);

// Names the baseline or the floors hold that are none of the results' scenes (left over from a removed or renamed
// scene), sorted.
std::vector<std::string> stale_baseline_scenes(const PrecisionBaseline& baseline,
                                               const std::map<std::string, PsnrPair>& floors,
                                               const std::vector<PrecisionResult>& results);

// The results as a table: aligned text for the terminal, or Markdown for docs/precision.md.
std::string precision_table_text(const std::vector<PrecisionResult>& results);
std::string precision_table_markdown(const std::vector<PrecisionResult>& results);

}  // namespace fixel::host
