#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Where a case's frame goes, per unit of work, on x86-64: instructions per transformed vertex, per lit vertex, per
# submitted triangle (cull, light calls, record), per rasterizer set-up, per row and per pixel, and what is left
# (frame set-up, binning, band clears), from callgrind's per-line counts of fixel-bench's render_frame() (inlined
# code is counted at its own source line, in the function it was inlined into). Prints one markdown table row.
#   tools/bench-stages.sh [build-dir] [case]        (default: build standard)
# The rasterizer's lines are split by the code they are in (firmware_core/src/raster.cpp): the span loops (from
# `struct ColorSpan {` to the attribute map after them) and depth.h / target.h are per pixel; the row loop (from
# `for (int32_t row = row_begin` to the end of walk_rows) and the per-row methods (EdgeWalk::next_row, the planes'
# span_start and next_row) per row; the rest of the rasterizer's functions is set-up. Lighting
# is per lit vertex where light_vertex calls it (Gouraud, Phong's normals); Phong's per-pixel lighting counts as
# pixel work and flat's per-face lighting as triangle work; Phong's per-vertex p/w as vertex work.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
case=${2:-standard}
bin=$build/bin/fixel-bench
[ -x "$bin" ] || { echo "tools/bench-stages.sh: $bin not found: build fixel-bench first" >&2; exit 1; }
frames=30
out=$(mktemp)
trap 'rm -f "$out"' EXIT
valgrind --tool=callgrind --callgrind-out-file="$out" --toggle-collect='*render_frame*' --compress-pos=no \
  --compress-strings=no "$bin" --only "$case" --frames "$frames" >/dev/null 2>&1

# The units, per frame, from fixel-bench's statistics line; set-ups are the rasterizer's calls.
stats=$("$bin" --only "$case" --frames "$frames" | awk -v c="$case" '$1 == c')
unit() { echo "$stats" | sed -n "s/.*$1 \([0-9]*\).*/\1/p"; }
setups=$(callgrind_annotate --tree=calling "$out" 2>/dev/null | grep -F '=> ' | grep -F 'rasterize<' |
  sed -n 's/.*(\([0-9,]*\)x).*/\1/p' | tr -d , | awk '{ s += $1 } END { print int(s / '"$frames"') }')

raster=firmware_core/src/raster.cpp
line_of() {  # the first line holding $1; a marker gone from the source is an error, not an empty range
  local n
  n=$(grep -n -m1 -F "$1" "$raster" | cut -d: -f1)
  [ -n "$n" ] || { echo "tools/bench-stages.sh: '$1' not found in $raster: update the marker" >&2; exit 1; }
  echo "$n"
}
pixel_begin=$(line_of 'struct ColorSpan {')
pixel_end=$(line_of '// A triangle sorted by y')
row_begin=$(line_of 'for (int32_t row = row_begin; row < row_end;)')
row_end=$(awk -v from="$row_begin" 'NR > from && /^}/ { print NR; exit }' "$raster")
# The per-row methods (EdgeWalk::next_row, each planes' span_start and next_row): "first-last" line ranges.
per_row=$(awk '/void (next_row\(\)|span_start\()/ { from = NR } from && NR > from && /^  }/ { printf "%d-%d ", from, NR; from = 0 }' "$raster")

# Self cost by stage. In callgrind's uncompressed format a cost line is "LINE COST"; fl= names the function's file,
# fi=/fe= the file of inlined code, fn= the function; the line after calls= is a callee's inclusive cost: skipped.
# transform_vertex is inlined into the triangle stage: its lines in renderer.cpp, and what it inlines from
# transform.h, divide.h and fixed.h there, are vertex work.
vertex_begin=$(grep -n -m1 'inline void Renderer::transform_vertex' firmware_core/src/renderer.cpp | cut -d: -f1)
vertex_end=$(awk -v from="$vertex_begin" 'NR > from && /^}/ { print NR; exit }' firmware_core/src/renderer.cpp)
costs=$(awk -v pb="$pixel_begin" -v pe="$pixel_end" -v rb="$row_begin" -v re="$row_end" -v vb="$vertex_begin" -v ve="$vertex_end" \
            -v per_row="$per_row" '
  function in_ranges(line, ranges,    n, r, i, b) {
    n = split(ranges, r, " ")
    for (i = 1; i <= n; ++i) { split(r[i], b, "-"); if (line >= b[1] + 0 && line <= b[2] + 0) return 1 }
    return 0
  }
  function stage_of(line) {
    if (fn ~ /rasterize<|walk_rows<|Span<.*::fill|Planes</) {
      if (current ~ /(depth|target)\.h$/) return "pixel"
      if (current ~ /raster\.cpp$/ && line >= pb && line < pe) return "pixel"
      if (current ~ /raster\.cpp$/ && ((line >= rb && line <= re) || in_ranges(line, per_row))) return "row"
      return "setup"
    }
    if (fn ~ /triangle_stage/ && (current ~ /(transform|divide|fixed)\.h$/ ||
                                  (current ~ /renderer\.cpp$/ && line >= vb && line <= ve))) return "vertex"
    if (fn ~ /transform_vertex|project_phong/) return "vertex"
    if (fn ~ /light_vertex|fixel::shade\(|normalize/) return "light"
    if (fn ~ /triangle_stage|add_triangle|flat_color|Renderer::draw\(/) return "triangle"
    return "other"
  }
  /^fl=/ { file = substr($0, 4); current = file; next }
  /^(fi|fe)=/ { current = substr($0, 4); next }
  /^fn=/ { fn = substr($0, 4); current = file; next }
  /^cfn=/ { callee = substr($0, 5); next }
  /^calls=/ { call = 1; next }
  /^[0-9]+ [0-9]+$/ {
    if (call) {  # a callee inclusive cost: lighting called per pixel (Phong) or per face (flat) is its caller stage
      call = 0
      s = stage_of($1)
      if (callee ~ /fixel::shade\(|normalize/ && s != "light") { total[s] += $2; total["light"] -= $2 }
      next
    }
    total[stage_of($1)] += $2
  }
  END { for (s in total) print s, total[s] }' "$out")
cost() { echo "$costs" | awk -v s="$1" -v f="$frames" '$1 == s { printf "%.0f", $2 / f }'; }
per() { awk -v a="$(cost "$1")" -v b="$2" 'BEGIN { if (b > 0) printf "%.1f", a / b; else printf "-" }'; }
printf '| %s | %s | %s | %s | %s | %s | %s | %s |\n' "$case" "$(per vertex "$(unit vertices)")" \
  "$(per light "$(unit lit)")" "$(per triangle "$(echo "$stats" | sed -n 's/.*tri \([0-9]*\)\/frame.*/\1/p')")" \
  "$(per setup "$setups")" "$(per row "$(unit rows)")" "$(per pixel "$(unit tested)")" "$(cost other)"
