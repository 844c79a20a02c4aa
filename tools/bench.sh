#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The performance tables of docs/performance.md: instructions per frame of every fixel-bench case on each target.
#   tools/bench.sh [--target x86-64|aarch64|armhf|cortex-m4|all] [build-dir]      (default: x86-64, build)
# x86-64: build-dir/bin/fixel-bench (built beforehand) timed, and callgrind's count of render_frame() per frame.
# aarch64, armhf: fixel-bench cross-built here (build-bench-arm64, build-bench-armhf; RelWithDebInfo, -O2; aarch64
# with -mcpu=cortex-a53, armhf with Debian's defaults: armv7-a, Thumb-2, hard float), run under qemu-user.
# cortex-m4: the bench firmware (firmware_core/boards/cortex_m4/bench_main.cpp, build-bench-m4) under
# qemu-system-arm -machine mps2-an386. The ARM targets are counted with the project's QEMU plugin
# (tools/qemu-plugin), whole program, (count of 31 frames − count of 1 frame) / 30 so that start-up cancels, with
# the instructions and calls in libgcc's division helpers; each run's frame statistics must equal x86-64's.
set -euo pipefail
cd "$(dirname "$0")/.."
die() { echo "tools/bench.sh: $*" >&2; exit 1; }

target=x86-64
build=build
while [ $# -gt 0 ]; do
  case $1 in
    --target) [ $# -ge 2 ] || die "--target needs a value"; target=$2; shift 2 ;;
    -*) die "unknown option '$1'" ;;
    *) build=$1; shift ;;
  esac
done
case $target in
  x86-64 | aarch64 | armhf | cortex-m4) targets=("$target") ;;
  all) targets=(x86-64 aarch64 armhf cortex-m4) ;;
  *) die "unknown target '$target' (x86-64, aarch64, armhf, cortex-m4 or all)" ;;
esac
host_bin=$build/bin/fixel-bench
[ -x "$host_bin" ] || die "$host_bin not found: build fixel-bench first (cmake --build $build --target fixel-bench)"
mapfile -t cases < <("$host_bin" --list | awk '{print $1}')
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
counted=30  # frames per figure: runs of counted + 1 and of 1 frame

x86_table() {
  echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); $(g++ --version | head -1)"
  echo
  echo "| case | instructions/frame (callgrind) | ms/frame (median) | triangles/s | pixels/s | RAM bytes | triangles rasterized/frame | pixels written/frame |"
  echo "|---|---:|---:|---:|---:|---:|---:|---:|"
  local c line total
  for c in "${cases[@]}"; do
    line=$("$host_bin" --only "$c" --frames 300 | awk -v c="$c" '$1 == c')
    valgrind --tool=callgrind --callgrind-out-file="$work/callgrind" --toggle-collect='*render_frame*' \
      "$host_bin" --only "$c" --frames "$counted" >/dev/null 2>&1
    total=$(callgrind_annotate "$work/callgrind" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",", "", $1); print $1}')
    echo $((total / counted)) > "$work/x86-64.$c"
    echo "$line" | awk -v c="$c" -v per=$((total / counted)) '{
      match($0, /rasterized [0-9]+/); r = substr($0, RSTART + 11, RLENGTH - 11);
      match($0, /written [0-9]+/); w = substr($0, RSTART + 8, RLENGTH - 8);
      printf "| %s | %\047d | %s | %\047d | %\047d | %\047d | %s | %s |\n", c, per, $2, $4, $5, $6, r, w }'
  done
}

# fixel-bench for ARCH (arm64|armhf) in build-bench-ARCH (CXXFLAGS and LDFLAGS count when the folder is first
# configured). Linked at a fixed address (-no-pie), so that nm's addresses are the run's, and with libgcc's helpers
# in the program (-static-libgcc) rather than called through the PLT from libgcc_s.so, as in a static build; the
# code is compiled as Debian's default PIE build compiles it.
cross_build() {
  local arch=$1 flags=$2
  tools/cross/sysroot.sh "$arch" "build-sysroot/$arch" >/dev/null || die "tools/cross/sysroot.sh $arch failed"
  CXXFLAGS=$flags LDFLAGS="-no-pie -static-libgcc" cmake -S . -B "build-bench-$arch" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_TOOLCHAIN_FILE="$PWD/cmake/toolchains/$arch.cmake" -DFIXEL_SYSROOT="$PWD/build-sysroot/$arch" >/dev/null
  cmake --build "build-bench-$arch" -j"$(nproc)" --target fixel-bench >/dev/null || die "fixel-bench for $arch failed to build"
}

m4_build() {
  cmake -S firmware_core/boards/cortex_m4 -B build-bench-m4 \
    -DCMAKE_TOOLCHAIN_FILE="$PWD/cmake/toolchains/cortex-m4.cmake" >/dev/null
  cmake --build build-bench-m4 -j"$(nproc)" --target bench >/dev/null || die "the Cortex-M4 bench firmware failed to build"
}

# The libgcc division helpers in ELF as "GROUP NAME START END" lines (hexadecimal, [START, END)); GROUP is div64 or
# div32, and NAME is starred when its entries are calls (the __aeabi_ entry points; the others are their workers).
# A symbol without a size ends where the next symbol starts; Thumb addresses lose their mode bit.
division_ranges() {
  local nm=$1 elf=$2
  "$nm" -n -S --defined-only "$elf" | awk '
    NF == 3 { addr = $1; size = ""; type = $2; name = $3 }
    NF == 4 { addr = $1; size = $2; type = $3; name = $4 }
    type !~ /^[TtWw]$/ || name ~ /^[$.]/ { next }
    { a = hex(addr); a -= a % 2
      if (pending != "" && a > pstart) { print pending, sprintf("%x", a); pending = "" } }
    name ~ /^__aeabi_u?ldivmod$/ { group = "div64*" }
    name ~ /^__(u?divmoddi4|gnu_u?ldivmod_helper|u?divdi3|u?moddi3)$/ { group = "div64" }
    name ~ /^__aeabi_u?idiv(mod)?$/ { group = "div32*" }
    name ~ /^__u?divsi3$/ { group = "div32" }
    group != "" && size != "" { print group, name, sprintf("%x", a), sprintf("%x", a + hex(size)) }
    group != "" && size == "" { pending = group " " name " " sprintf("%x", a); pstart = a }
    { group = "" }
    function hex(s,   v, i) { v = 0; s = tolower(s)
      for (i = 1; i <= length(s); ++i) v = v * 16 + index("0123456789abcdef", substr(s, i, 1)) - 1
      return v }' |
    awk '!($3 in seen) || $1 ~ /[*]/ { seen[$3] = $0 } END { for (a in seen) print seen[a] }'  # aliases: one range
}

# One run of CASE for FRAMES frames on TARGET, counted by the plugin (PLUGIN-ARGUMENT); the plugin's report goes to
# LOG, the program's output to stdout.
run_counted() {
  local target=$1 c=$2 frames=$3 plugin=$4 log=$5
  local count=(-d plugin -D "$log" -plugin "$plugin")
  case $target in
    aarch64 | armhf)
      local arch=arm64 qemu=qemu-aarch64 cpu=cortex-a53 triple=aarch64-linux-gnu
      [ "$target" = armhf ] && arch=armhf qemu=qemu-arm cpu=cortex-a7 triple=arm-linux-gnueabihf
      local libs=$PWD/build-sysroot/$arch/usr/lib/$triple:$PWD/build-sysroot/$arch/lib/$triple
      env -i "$qemu" -cpu $cpu -L /usr/$triple -E LD_LIBRARY_PATH="$libs" "${count[@]}" \
        "build-bench-$arch/bin/fixel-bench" --only "$c" --frames "$frames" ;;
    cortex-m4)
      env -i qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic -monitor none -serial null \
        -semihosting-config enable=on,target=native,arg="$c",arg="$frames" "${count[@]}" \
        -kernel build-bench-m4/bench.elf 2>&1 ;;
  esac
}

# Per-frame figures of CASE on TARGET into $work/TARGET.CASE: "instructions div64-instructions div64-calls
# div32-instructions div32-calls" ("-" where the binary has no such helper).
count_case() {
  local target=$1 c=$2 ranges=$3 plugin=$4 frames out
  local expected
  expected=$("$host_bin" --only "$c" --frames $((counted + 1)) | grep -o 'tri .*')
  for frames in 1 $((counted + 1)); do
    out=$(run_counted "$target" "$c" "$frames" "$plugin" "$work/log.$frames") || die "$target $c: the run failed: $out"
    [ "$frames" = 1 ] || [ "$(echo "$out" | grep -o 'tri .*')" = "$expected" ] ||
      die "$target $c: frame statistics differ from x86-64's: $(echo "$out" | grep -o 'tri .*')"
  done
  awk -v n="$counted" -v ranges="$ranges" '
    BEGIN { while ((getline line < ranges) > 0) { split(line, f, " "); kind[f[3]] = f[1] } }
    $1 == "insns" { total[FILENAME] = $2 }
    $1 == "range" { split($2, r, "-"); k = kind[substr(r[1], 3)]; g = substr(k, 1, 5); seen[g] = 1
                    insns[g, FILENAME] += $4; if (k ~ /[*]/) calls[g, FILENAME] += $6 }
    END { a = ARGV[1]; b = ARGV[2]
      printf "%d", (total[b] - total[a]) / n
      for (i = 0; i < 2; ++i) { g = i ? "div32" : "div64"
        if (g in seen) printf " %d %d", (insns[g, b] - insns[g, a]) / n, (calls[g, b] - calls[g, a]) / n
        else printf " - -" }
      print "" }' "$work/log.1" "$work/log.$((counted + 1))" > "$work/$target.$c"
}

count_target() {
  local target=$1 elf nm c
  case $target in
    aarch64) cross_build arm64 -mcpu=cortex-a53; elf="build-bench-arm64/bin/fixel-bench" nm="aarch64-linux-gnu-nm" ;;
    armhf) cross_build armhf ""; elf="build-bench-armhf/bin/fixel-bench" nm="arm-linux-gnueabihf-nm" ;;
    cortex-m4) m4_build; elf="build-bench-m4/bench.elf" nm="arm-none-eabi-nm" ;;
  esac
  division_ranges "$nm" "$elf" > "$work/ranges.$target"
  local plugin
  plugin=$PWD/build-qemu-plugin/libcount.so$(awk '{ printf ",range=%s-%s", $3, $4 }' "$work/ranges.$target")
  for c in "${cases[@]}"; do
    # The 20,000-triangle torus is generated and baked by host code: the firmware has the meshes of meshes/*_mesh.h
    # and icosphere4_textured.h (bench_main.cpp).
    [ "$target" = cortex-m4 ] && [[ $c == mesh20k* ]] && {
      echo "- - - - -" > "$work/$target.$c"
      continue
    }
    count_case "$target" "$c" "$work/ranges.$target" "$plugin"
  done
}

# The side-by-side tables from $work/TARGET.CASE.
summary() {
  local t c header="| case |" rule="|---|"
  for t in "${targets[@]}"; do header+=" $t |"; rule+="---:|"; done
  echo "instructions per frame ((31 − 1 frames) / 30 under QEMU; x86-64: callgrind, render_frame() only)"
  echo
  echo "$header"
  echo "$rule"
  for c in "${cases[@]}"; do
    local row="| $c |"
    for t in "${targets[@]}"; do row+=" $(cut -d' ' -f1 "$work/$t.$c") |"; done
    echo "$row"
  done
  local arm=() div_header="| case |" div_rule="|---|"
  for t in "${targets[@]}"; do
    [ -s "$work/ranges.$t" ] || continue  # x86-64, aarch64: division is an instruction
    arm+=("$t")
    div_header+=" $t 64-bit | calls | $t 32-bit | calls |"
    div_rule+="---:|---:|---:|---:|"
  done
  [ ${#arm[@]} -gt 0 ] || return 0
  echo
  echo "instructions per frame in libgcc's division helpers (64-bit: __aeabi_ldivmod, __aeabi_uldivmod and their"
  echo "workers; 32-bit: __aeabi_idiv(mod), __aeabi_uidiv(mod)) and calls per frame (- : no such helper in the binary)"
  echo
  echo "$div_header"
  echo "$div_rule"
  for c in "${cases[@]}"; do
    local row="| $c |"
    for t in "${arm[@]}"; do row+=" $(cut -d' ' -f2- "$work/$t.$c" | sed 's/ / | /g') |"; done
    echo "$row"
  done
}

start=$(date +%s)
if [ "${targets[*]}" != x86-64 ]; then
  tools/qemu-plugin/build.sh build-qemu-plugin >/dev/null || die "the QEMU plugin failed to build"
fi
for t in "${targets[@]}"; do
  if [ "$t" = x86-64 ]; then
    x86_table
    [ ${#targets[@]} -eq 1 ] || echo
  else
    count_target "$t"
  fi
done
[ ${#targets[@]} -eq 1 ] && [ "${targets[0]}" = x86-64 ] && exit 0
summary
echo
echo "wall time: $(($(date +%s) - start)) s"
