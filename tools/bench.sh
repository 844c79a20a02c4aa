#!/usr/bin/env bash
# The README's performance table: fixel-bench's timings and, per case, callgrind's instruction count per frame of
# render_frame() (repeatable, unlike times). Usage: tools/bench.sh [build-dir]  (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build}/bin/fixel-bench
frames=30
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); $(g++ --version | head -1)"
echo
echo "| case | instructions/frame (callgrind) | ms/frame (median) | triangles/s | pixels/s | RAM bytes | triangles rasterized/frame | pixels written/frame |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|"
for c in $("$bin" --list | awk '{print $1}'); do
  line=$("$bin" --only "$c" --frames 300 | awk -v c="$c" '$1 == c')
  out=$(mktemp)
  valgrind --tool=callgrind --callgrind-out-file="$out" --toggle-collect='*render_frame*' \
    "$bin" --only "$c" --frames "$frames" >/dev/null 2>&1
  total=$(callgrind_annotate "$out" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",", "", $1); print $1}')
  rm -f "$out"
  echo "$line" | awk -v c="$c" -v per=$((total / frames)) '{
    match($0, /rasterized [0-9]+/); r = substr($0, RSTART + 11, RLENGTH - 11);
    match($0, /written [0-9]+/); w = substr($0, RSTART + 8, RLENGTH - 8);
    printf "| %s | %\047d | %s | %\047d | %\047d | %\047d | %s | %s |\n", c, per, $2, $4, $5, $6, r, w }'
done
