#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Regenerates meshes/: every standard procedural mesh (fixel-sim generate --list) as an OBJ file and baked .fxm, the
# headers of the meshes the benchmark compiles in (icosphere-4, and the scene case's quad, cube and torus), every
# standard texture as a PNG file and baked .fxt, the header of the benchmark's textured icosphere and its test card,
# and the table in meshes/README.md.
# Usage: tools/make-meshes.sh   (uses build/bin/fixel-sim; set FIXEL_SIM to use another build)
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
sim=${FIXEL_SIM:-$root/build/bin/fixel-sim}
out=$root/meshes
readme=$out/README.md
begin='<!-- mesh-table:begin -->'
end='<!-- mesh-table:end -->'

die() { echo "make-meshes.sh: $*" >&2; exit 1; }
[[ -x $sim ]] || die "$sim: not built (build fixel-sim first, or set FIXEL_SIM)"
if ! grep -qF "$begin" "$readme" || ! grep -qF "$end" "$readme"; then
  die "$readme: the mesh table markers are missing"
fi

# One line per mesh after the header: name, vertices, triangles, what it tests; then, after a blank line and a
# header of their own, one per texture: name, size, what it is for.
listing=$("$sim" generate --list)
list=$(sed -n '2,/^$/p' <<<"$listing" | sed '/^$/d')
textures=$(sed -n '/^texture /,$p' <<<"$listing" | tail -n +2)

# The meshes the benchmark compiles in as C headers (fixel-bench and the Cortex-M4 bench firmware draw the same
# bytes): the standard icosphere, and the `scene` case's floor, cube and torus.
declare -A header_symbol=([icosphere-4]=icosphere4_mesh [quad]=quad_mesh [cube]=cube_mesh [torus]=torus_mesh)

while read -r name vertices triangles description; do
  echo "$name: $vertices vertices, $triangles triangles"
  "$sim" generate "$name" -o "$out/$name.obj"
  header=()
  if [[ -v header_symbol[$name] ]]; then
    header=(--header "$out/${header_symbol[$name]}.h" --symbol "${header_symbol[$name]}")
  fi
  "$sim" mesh "$out/$name.obj" -o "$out/$name.fxm" "${header[@]}"
done <<<"$list"

while read -r name size description; do
  echo "$name: $size texels"
  "$sim" generate "$name" -o "$out/$name.png"
  "$sim" texture "$out/$name.png" -o "$out/$name.fxt" >/dev/null
done <<<"$textures"

# fixel-bench's `textured` case: icosphere-4 with spherical texture coordinates and the test card (RGB565, mipmaps),
# baked here once, so that every target compiles in the same data and no target's libm moves the seam. The OBJ is
# only the way between the two commands.
echo "icosphere4_textured.h: icosphere-4 with spherical texture coordinates, test-card"
obj=$(mktemp --suffix=.obj)
trap 'rm -f "$obj"' EXIT
"$sim" generate icosphere-4 --spherical-uvs -o "$obj"
"$sim" mesh "$obj" --texture "$out/test-card.png" --header "$out/icosphere4_textured.h" --symbol icosphere4_textured \
  >/dev/null

table=$(
  echo '| mesh | vertices | triangles | what it tests |'
  echo '|---|---:|---:|---|'
  while read -r name vertices triangles description; do
    echo "| \`$name\` | $vertices | $triangles | $description |"
  done <<<"$list"
)

# Replace what lies between the markers, written beside the README and renamed into place.
TABLE=$table awk -v begin="$begin" -v end="$end" '
  $0 == begin { print; print ENVIRON["TABLE"]; skipping = 1; next }
  $0 == end   { skipping = 0 }
  !skipping   { print }
' "$readme" >"$readme.tmp" || { rm -f "$readme.tmp"; die "$readme: cannot rewrite the table"; }
mv "$readme.tmp" "$readme"
echo "meshes/ regenerated"
