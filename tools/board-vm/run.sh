#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The emulated arm64 board, end to end: a Debian arm64 kernel booted in qemu-system-aarch64 (virt, TCG) with a
# virtio-gpu display, the cross-built `fixel` package installed with dpkg, its fixel-run drawing a scene on /dev/fb0
# through the kernel's DRM fbdev emulation, a screendump through the QEMU monitor compared pixel for pixel with
# fixel-sim's render of the same frame, and a second run stopped with SIGTERM after which the console must be back
# in text mode, and so must it after the installed fixel-run.service's command; then fixel-run --drm on the same
# card through KMS: its screendump equal to fixel-sim's frame of the scene made still, a page flip a frame, the
# console's screen back after SIGTERM, and the refusals of a real kernel; then an SPI panel on simulated
# wires (board_sim.c, a kernel module built here against Debian's headers for that kernel) through the kernel's own
# spidev and GPIO character device: the recorded bytes replayed into the panel emulator must show fixel-sim's frame,
# busy lines and refused SPI settings must give fixel-run's messages (init.sh says what the guest does).
#
#   tools/board-vm/run.sh [--frames N] [--lib-path DIR:DIR...] [--timeout S] FIXEL_DEB SCENE WORK_DIR \
#       -- SIM... -- REPLAY...
#
# FIXEL_DEB  the arm64 `fixel` package (cpack, cmake/packaging.cmake), installed in the guest by busybox's dpkg;
#            the shared libraries and loader of its fixel-run are copied into the guest from --lib-path
#            (default /usr/aarch64-linux-gnu/lib; add the sysroot's lib folders for libtomlplusplus and the like)
# SCENE      the scene file; the guest holds it with every file it names (each object's mesh and texture) under
#            /board, at the same paths relative to one another, and fixel-run draws it as it is
# WORK_DIR   downloads and unpacked packages are kept here, so a second run downloads nothing; run/ is redone
# SIM...     the command that runs fixel-sim: a native build/bin/fixel-sim, or the arm64 one behind qemu-aarch64
# REPLAY...  the command that runs panel-replay (tests/panel_replay.cpp), likewise
#
# fixel-run draws frames 0..N-1 (--frames, default 3) and the screen must equal fixel-sim's frame N-1 exactly, and
# differ from frame N-2; so must the panel's glass after its N frames. Needs apt with arm64 known to dpkg (for
# `apt-get download`), qemu-system-aarch64, kmod, cpio, make and aarch64-linux-gnu-gcc. Every wait has a deadline;
# --timeout (default 300 s) bounds the whole boot.
set -euo pipefail
trap 'echo "board-vm: unexpected failure at line $LINENO of $0" >&2' ERR
export PATH="$PATH:/usr/sbin:/sbin"  # depmod and modprobe, for users whose PATH lacks them

say() { echo "board-vm: $*"; }
die() {
  echo "board-vm: $*" >&2
  exit 1
}
usage() {
  die "usage: run.sh [--frames N] [--lib-path DIRS] [--timeout S] FIXEL_DEB SCENE WORK_DIR -- SIM... -- REPLAY..."
}
now() { echo "$EPOCHREALTIME"; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }

frames=3
lib_path=/usr/aarch64-linux-gnu/lib
timeout_s=300
while [ $# -gt 0 ]; do
  case $1 in
    --frames) frames=${2:?}; shift 2 ;;
    --lib-path) lib_path=${2:?}; shift 2 ;;
    --timeout) timeout_s=${2:?}; shift 2 ;;
    --) usage ;;
    -*) usage ;;
    *) break ;;
  esac
done
[ $# -ge 5 ] && [ "$4" = "--" ] || usage
fixel_deb=$(realpath "$1") scene=$(realpath "$2") work=$(realpath -m "$3")
shift 4
sim=() replay=()
while [ $# -gt 0 ] && [ "$1" != -- ]; do sim+=("$1"); shift; done
[ $# -ge 2 ] && [ ${#sim[@]} -gt 0 ] || usage
shift
replay=("$@")
case $frames in '' | *[!0-9]* | 0) die "--frames must be a positive whole number, not '$frames'" ;; esac
for f in "$fixel_deb" "$scene"; do [ -f "$f" ] || die "$f: no such file"; done
# The files the scene names: the strings of its `mesh` and `file` keys, the format's only keys that name files
# (platform/scene_file.h), read line by line as the scene files here write them (`key = "path"`, a comment after
# it or none). A file missed by that would be missed in the guest too, and fixel-run's message there names it.
scene_files=()
while IFS= read -r name; do
  [[ $name != /* ]] || die "$scene names $name: the guest holds files at their paths relative to the scene, so" \
    "they must be relative"
  path=$(realpath -e "$(dirname "$scene")/$name" 2>/dev/null) || die "$scene names $name, which does not exist"
  scene_files+=("$path")
done < <(sed -n -E 's/^[[:space:]]*(mesh|file)[[:space:]]*=[[:space:]]*"([^"]*)".*/\2/p' "$scene")
[ ${#scene_files[@]} -gt 0 ] || die "$scene names no mesh (no line 'mesh = \"...\"')"
# Their common folder on the host becomes the guest's /board: ../meshes/floor.fxm from scenes/demo.toml stays there.
top=$(dirname "$scene")
for path in "${scene_files[@]}"; do
  while [[ $path != "${top%/}/"* ]]; do top=$(dirname "$top"); done
done
guest_path() { echo "/board/${1#"${top%/}/"}"; }  # HOST-PATH -> its path in the guest
guest_scene=$(guest_path "$scene")
[[ $guest_scene != *[[:space:]]* ]] || die "$scene: the guest's shell commands need a path without spaces"
cross=aarch64-linux-gnu-
for tool in qemu-system-aarch64 ${cross}gcc ${cross}gcc-12 ${cross}readelf ${cross}strip apt-get apt-cache dpkg-deb \
  depmod modprobe cpio make timeout; do
  command -v "$tool" >/dev/null ||
    die "$tool not found (apt-get install qemu-system-arm crossbuild-essential-arm64 kmod cpio make)"
done
here=$(cd "$(dirname "$0")" && pwd)
started=$(now)
# The display the guest gets, and so the size fixel-sim renders at: fixel-run takes the framebuffer's size and format.
width=1280 height=800
# The SPI panel: an ILI9341 turned to landscape (320x240), its lines 0, 1, 2 of the simulated chip (board_sim.c).
panel=ili9341 rotate=90 panel_width=320 panel_height=240 spi_hz=62500000

# --- Guest packages, downloaded once into WORK_DIR/downloads and unpacked once into WORK_DIR/unpacked.
downloads=$work/downloads
mkdir -p "$downloads" "$work/unpacked"
newest() { ls -v "$@" 2>/dev/null | tail -n 1 || true; }  # FILES... -> the one of highest version, or nothing
fetch() {  # PACKAGE [ARCH [VERSION]]: sets `deb` to the path of its .deb (ARCH default arm64, VERSION the newest)
  local arch=${2:-arm64} version=${3:-*}  # unquoted below: * is a pattern, a version is itself
  deb=$(newest "$downloads/$1_"$version"_$arch.deb")
  if [ -z "$deb" ]; then
    (cd "$downloads" && timeout 600 apt-get download -q -o APT::Sandbox::User=root "$1:$arch${3:+=$3}" >&2) ||
      die "cannot download $1:$arch${3:+ $3} (is arm64 added with dpkg --add-architecture arm64, and" \
        "apt-get update run? A kernel whose headers left the archive: empty $downloads)"
    deb=$(newest "$downloads/$1_"$version"_$arch.deb")
  fi
}
unpack() {  # DEB: sets `unpacked` to the folder it is unpacked in
  unpacked=$work/unpacked/$(basename "$1" .deb)
  if [ ! -f "$unpacked/.complete" ]; then
    rm -rf "$unpacked"
    dpkg-deb -x "$1" "$unpacked" || die "$1: cannot unpack"
    touch "$unpacked/.complete"
  fi
}
# The kernel: the one already downloaded, else the one the linux-image-arm64 metapackage names now (new kernels
# replace old ones in the archive). A warm run asks apt nothing; empty WORK_DIR/downloads to move to a newer kernel.
kernel_pkg=$(basename "$(newest "$downloads"/linux-image-*_arm64.deb)" | sed 's/_.*//')
if [ -z "$kernel_pkg" ]; then
  kernel_pkg=$(apt-cache depends linux-image-arm64:arm64 2>/dev/null |
    sed -n 's/^ *Depends: \(linux-image-[^:]*\).*/\1/p' | head -n 1) || true
  [ -n "$kernel_pkg" ] || die "apt knows no linux-image-arm64:arm64 (dpkg --add-architecture arm64; apt-get update)"
fi
fetch "$kernel_pkg"
kernel_version=$(basename "$deb" | cut -d_ -f2)
unpack "$deb"
kernel=$unpacked
fetch busybox-static
unpack "$deb"
busybox=$unpacked
kver=$(ls "$kernel/lib/modules" | head -n 1)
[ -f "$kernel/boot/vmlinuz-$kver" ] || die "$kernel_pkg holds no boot/vmlinuz-$kver"
[ -f "$kernel/lib/modules/$kver/modules.dep" ] || depmod -b "$kernel" "$kver" || die "depmod failed on $kernel"

# The headers of that kernel and the host's kbuild tools, unpacked into one tree (their links are relative to it).
kbuild_root=$work/unpacked/kbuild-$kver
if [ ! -f "$kbuild_root/.complete" ]; then
  rm -rf "$kbuild_root"
  for package in "linux-headers-$kver arm64" "linux-headers-${kver%-arm64}-common all" \
    "linux-kbuild-$(echo "$kver" | cut -d. -f1,2) $(dpkg --print-architecture)"; do
    fetch $package "$kernel_version"  # NAME ARCH, split
    dpkg-deb -x "$deb" "$kbuild_root" || die "$deb: cannot unpack"
  done
  # The headers' Makefile names the common half by its installed path: point it into this tree.
  sed -i "s|^include /usr/src/|include $kbuild_root/usr/src/|" "$kbuild_root/usr/src/linux-headers-$kver/Makefile"
  touch "$kbuild_root/.complete"
fi
downloaded=$(since "$started")

# --- The initramfs: busybox, init.sh, kdmode, the package with fixel-run's libraries and loader, the scene with
# its files, the modules. The package's fixel-run, unpacked here, says which libraries.
run=$work/run
rm -rf "$run"
root=$run/root
mkdir -p "$root"/{bin,dev,proc,sys,tmp,modules,lib/aarch64-linux-gnu}
cp "$busybox/bin/busybox" "$root/bin/"
ln -s busybox "$root/bin/sh"  # for /init's #!; init.sh installs the other applets
cp "$here/init.sh" "$root/init"
chmod 755 "$root/init"
# The still scene beside it: every spin_y 0, so that each frame of an endless run is frame 0 (KMS's screendump).
guest_still=${guest_scene%.*}-still.toml
printf 'FRAMES=%s\nACK_TIMEOUT=120\nPANEL=%s\nROTATE=%s\nSPI_HZ=%s\nSCENE=%s\nSTILL=%s\n' "$frames" $panel $rotate \
  $spi_hz "$guest_scene" "$guest_still" >"$root/board-vm.conf"
${cross}gcc -static -O2 -Wall -Wextra -Werror -o "$root/bin/kdmode" "$here/kdmode.c" || die "cannot build kdmode.c"
cp "$fixel_deb" "$root/fixel.deb"
dpkg-deb -x "$fixel_deb" "$run/package" || die "$fixel_deb: not a Debian package"
fixel_run=$run/package/usr/bin/fixel-run
[ -f "$fixel_run" ] || die "$fixel_deb holds no /usr/bin/fixel-run"
[[ $(${cross}readelf -h "$fixel_run") == *AArch64* ]] || die "$fixel_deb: its fixel-run is not an arm64 executable"
for path in "$scene" "${scene_files[@]}"; do
  mkdir -p "$(dirname "$root$(guest_path "$path")")"
  cp "$path" "$root$(guest_path "$path")"
done

sed -E 's/^([[:space:]]*spin_y[[:space:]]*=)[^#]*/\1 0.0 /' "$root$guest_scene" >"$root$guest_still"

find_lib() {  # NAME -> its path in the first --lib-path folder that has it
  local dir
  local IFS=:
  for dir in $lib_path; do
    [ -e "$dir/$1" ] && { echo "$dir/$1"; return 0; }
  done
  return 1
}
copy_needed() {  # ELF: copies the libraries it needs, and theirs, into the guest's /lib/aarch64-linux-gnu
  local lib path
  for lib in $(${cross}readelf -d "$1" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
    [ -e "$root/lib/aarch64-linux-gnu/$lib" ] && continue
    path=$(find_lib "$lib") || die "fixel-run needs $lib, which is in none of $lib_path (see --lib-path)"
    cp -L "$path" "$root/lib/aarch64-linux-gnu/$lib"
    copy_needed "$path"
  done
}
copy_needed "$fixel_run"
interpreter=$(${cross}readelf -l "$fixel_run" | sed -n 's/.*Requesting program interpreter: \(.*\)]/\1/p')
if [ -n "$interpreter" ]; then
  path=$(find_lib "$(basename "$interpreter")") || die "the loader $interpreter is in none of $lib_path"
  mkdir -p "$root$(dirname "$interpreter")"
  cp -L "$path" "$root$interpreter"
fi

# virtio-gpu, virtio-blk (the disk the panel's record comes out on) and the PCI transport, with what they need, in
# load order; built-in ones are left out.
modprobe -d "$kernel" -S "$kver" -a --show-depends virtio_pci virtio-gpu virtio_blk |
  sed -n 's/^insmod \([^ ]*\).*/\1/p' | awk '!seen[$0]++' >"$run/modules.txt"
[ -s "$run/modules.txt" ] || die "modprobe found no virtio-gpu module in $kernel"
while read -r ko; do
  cp "$ko" "$root/modules/"
  basename "$ko" >>"$root/modules/order"
done <"$run/modules.txt"
# The simulated wires, built against the headers of the kernel it goes into (CC is the kernel's own gcc-12).
mkdir -p "$run/board_sim"
cp "$here/board_sim.c" "$run/board_sim/fixel_board_sim.c"
echo 'obj-m := fixel_board_sim.o' >"$run/board_sim/Kbuild"
make -s -C "$kbuild_root/usr/src/linux-headers-$kver" M="$run/board_sim" ARCH=arm64 CROSS_COMPILE=$cross W=1 \
  KCFLAGS=-Werror modules >"$run/board_sim/build.log" 2>&1 ||
  die "cannot build board_sim.c against linux-headers-$kver: $(tail -n 5 "$run/board_sim/build.log")"
cp "$run/board_sim/fixel_board_sim.ko" "$root/modules/"
echo fixel_board_sim.ko >>"$root/modules/order"
(cd "$root" && find . | cpio -o -H newc -R 0:0 --quiet) >"$run/initramfs.cpio" || die "cpio failed"
image_mb=$(du -m "$run/initramfs.cpio" | cut -f1)

# --- fixel-sim's frames, rendered while the guest boots (qemu's TCG thread takes one core, this the other), from
# the guest's own copy of the scene and its files.
{
  "${sim[@]}" render "$root$guest_scene" --width $width --height $height --pixel-format xrgb8888 \
    --frames "$frames" -o "$run/ref.png" &&
    "${sim[@]}" render "$root$guest_scene" --width $panel_width --height $panel_height --pixel-format rgb565 \
      --frames "$frames" -o "$run/panel-ref.png" &&
    "${sim[@]}" render "$root$guest_still" --width $width --height $height --pixel-format xrgb8888 --frames 1 \
      -o "$run/still-ref.png"
} >"$run/sim.log" 2>&1 &
sim_pid=$!
frame_png() {  # NAME FRAME: fixel-sim's output file of that frame
  if [ "$frames" -gt 1 ]; then printf '%s/%s-%04d.png' "$run" "$1" "$2"; else echo "$run/$1.png"; fi
}

# --- Boot. Serial console and monitor are FIFO pairs (NAME.in, NAME.out): the host writes to the guest's console
# (to let it go on after the screendump) and to the monitor with nothing but the shell.
for name in serial monitor; do mkfifo "$run/$name.in" "$run/$name.out"; done
cat "$run/serial.out" >"$run/serial.log" &
serial_cat=$!
cat "$run/monitor.out" >"$run/monitor.log" &
monitor_cat=$!
exec 7<>"$run/serial.in" 8<>"$run/monitor.in"  # read-write opens of a FIFO never block
qemu_pid=
cleanup() {
  for pid in $qemu_pid $sim_pid $serial_cat $monitor_cat; do kill "$pid" 2>/dev/null || true; done
}
trap cleanup EXIT
truncate -s 64M "$run/wire.img"  # the raw disk the guest writes the panel's record to
boot_start=$(now)
timeout "$timeout_s" qemu-system-aarch64 -machine virt -cpu cortex-a53 -smp 1 -m 256 -accel tcg \
  -kernel "$kernel/boot/vmlinuz-$kver" -initrd "$run/initramfs.cpio" \
  -append "console=ttyAMA0 rdinit=/init panic=-1 loglevel=4 vt.global_cursor_default=0" \
  -device virtio-gpu-pci,romfile=,xres=$width,yres=$height -display none -nic none -no-reboot \
  -drive file="$run/wire.img",format=raw,if=none,id=wire -device virtio-blk-pci,drive=wire,romfile= \
  -serial pipe:"$run/serial" -monitor pipe:"$run/monitor" </dev/null 2>"$run/qemu.log" &
qemu_pid=$!

# The serial log's complete lines: the guest may be half way through writing the last one ("BOARD_VM mode TE").
serial() {
  local raw
  raw=$(tr -d '\r' <"$run/serial.log"; printf x)
  raw=${raw%x}
  printf '%s' "${raw%"${raw##*$'\n'}"}"
}
# Waits for a serial line "BOARD_VM WHAT..." and sets `found` to the rest of that line; dies on FAIL, panic, qemu's
# exit or the deadline. One fork a poll: the checks are the shell's own.
wait_for() {  # WHAT SECONDS
  local deadline=$((SECONDS + $2)) log nl=$'\n'
  while :; do
    log=$nl$(serial)$nl  # every line complete: $(...) drops the last newline, put back here
    if [[ $log == *"${nl}BOARD_VM $1 "* || $log == *"${nl}BOARD_VM $1${nl}"* ]]; then
      found=$(echo "$log" | sed -n "s/^BOARD_VM $1\( \|\$\)//p" | head -n 1)
      return 0
    fi
    [[ $log != *"${nl}BOARD_VM FAIL "* ]] || die "the guest failed: $(echo "$log" | sed -n 's/^BOARD_VM FAIL //p')"
    [[ $log != *"Kernel panic"* ]] || die "the guest kernel panicked:
$(echo "$log" | grep -A 2 -B 3 'Kernel panic' | head -n 8)"
    kill -0 "$qemu_pid" 2>/dev/null || die "qemu stopped before '$1': $(tail -n 3 "$run/qemu.log")
--- serial log:
$(echo "$log" | tail -n 20)"
    [ $SECONDS -lt $deadline ] || die "no '$1' from the guest within $2 s; serial log:
$(echo "$log" | tail -n 20)"
    sleep 0.05
  done
}
wait_for init 60
t_init=$(since "$boot_start")
wait_for fb 30
fb=$found
case $fb in
  *" $width,$height 32 bpp "*) ;;
  *) die "the guest's framebuffer is '$fb', not ${width}x$height at 32 bpp" ;;
esac
wait_for "run1 start" 30
t_run1=$(since "$boot_start")
wait_for "run1 exit" 300
status=$found
t_exit1=$(since "$boot_start")
run1_log=$(serial | sed -n 's/^BOARD_VM run1: //p')
[ "$status" = 0 ] || die "fixel-run --frames $frames exited with status $status: $run1_log"
wait_for frame_shown 30

# --- A screendump, once the monitor has answered the command after it (commands run in order); then the guest
# is told, and goes on.
screendump() {  # FILE
  local answers
  answers=$(grep -c 'VM status' "$run/monitor.log") || true
  printf 'screendump %s -f png\ninfo status\n' "$1" >&8
  deadline=$((SECONDS + 30))
  until [ "$(grep -c 'VM status' "$run/monitor.log")" -gt "$answers" ]; do
    [ $SECONDS -lt $deadline ] || die "the monitor did not answer within 30 s: $(tail -c 300 "$run/monitor.log")"
    sleep 0.05
  done
  [ -s "$1" ] || die "screendump wrote nothing: $(tail -c 300 "$run/monitor.log")"
  printf 'screendump taken\n' >&7
}
screendump "$run/screen.png"

# --- Runs stopped by SIGTERM (in the guest meanwhile, init.sh's sigterm_run): fixel-run, then the installed unit's
# command as its user. The console in text mode before, in graphics mode while drawing, back in text mode after;
# exit status 0 and a summary. Sets `summary` and `report` (its last once-a-second line) from its log.
check_sigterm_run() {  # NAME WHAT
  local before during status after log
  wait_for "$1 mode_before" 30
  before=$found
  wait_for "$1 mode_during" 90
  during=$found
  wait_for "$1 exit" 30
  status=$found
  wait_for "$1 mode_after" 30
  after=$found
  log=$(serial | sed -n "s/^BOARD_VM $1: //p")
  summary=$(echo "$log" | grep ' frames in ' | tail -n 1) || true
  report=$(echo "$log" | grep ' fps, ' | tail -n 1) || true
  [ "$before" = TEXT ] || die "the console was in mode $before before $2, not TEXT"
  [ "$during" = GRAPHICS ] || die "$2 left the console in mode $during while drawing, not GRAPHICS"
  [ "$status" = 0 ] || die "$2 exited with status $status after SIGTERM: $log"
  [ -n "$summary" ] || die "$2 printed no summary after SIGTERM: $log"
  [ "$after" = TEXT ] || die "the console is in mode $after after $2's SIGTERM exit, not TEXT"
  sigterm_modes="$before -> $during -> $after"
}
check_sigterm_run run2 "fixel-run"
summary2=$summary report2=$report modes2=$sigterm_modes
wait_for "service command" 30
service_command=$found
check_sigterm_run service "fixel-run.service's command ($service_command) as user fixel"
summary_service=$summary modes_service=$sigterm_modes

# --- KMS (in the guest meanwhile): the refusals, the console's screen, fixel-run --drm's, the console's again.
declare -A drm_refused
for name in missing not_drm render_node no_connector no_mode; do
  wait_for "drm_refuse $name" 120
  drm_refused[$name]=$found
done
wait_for drm_before 30
screendump "$run/drm-before.png"
wait_for "drm_refuse master_held" 120
drm_refused[master_held]=$found
wait_for drm_shown 30
screendump "$run/drm-screen.png"
wait_for "drm exit" 60
drm_status=$found
wait_for drm_after 30
screendump "$run/drm-after.png"
drm_summary=$(serial | sed -n 's/^BOARD_VM drm: //p' | grep ' frames in ' | tail -n 1) || true

# --- The panel (in the guest meanwhile): the recorded run, the busy lines and SIGTERM, the refusals.
wait_for panel 30
panel_wiring=$found
wait_for "run3 exit" 300
status3=$found
wait_for "run3 lines" 10
lines3=$found
wait_for "run3 wire" 60
wire3=$found
wait_for "run4 held_during" 120
held4=$found
wait_for "refuse busy" 60
busy=$found
wait_for "run4 exit" 30
status4=$found
wait_for "run4 lines_after" 10
lines4=$found
refusals="mode clock no_spidev no_chip no_line"
declare -A refused refused_wire
for name in $refusals; do
  wait_for "refuse $name" 60
  refused[$name]=$found
  wait_for "refuse_wire $name" 10
  refused_wire[$name]=$found
done
declare -A user
for name in no_groups spi_only spi_gpio; do
  wait_for "user $name" 60
  user[$name]=$found
done
wait_for done 10
deadline=$((SECONDS + 20))
while kill -0 "$qemu_pid" 2>/dev/null; do  # poweroff -f: qemu exits (-no-reboot)
  [ $SECONDS -lt $deadline ] || die "qemu did not exit 20 s after the guest powered off"
  sleep 0.1
done
t_boot_total=$(since "$boot_start")

# --- The comparison, by fixel-sim's own compare: every channel of every pixel equal (--max-error 0). The frame
# before must differ, or the check could not tell which frame is on the screen.
wait "$sim_pid" || die "fixel-sim render failed: $(tail -n 3 "$run/sim.log")"
sim_pid=
check_frame() {  # NAME IMAGE WHAT PIXELS: IMAGE against fixel-sim's NAME frames; sets `shown` to what was found
  local last previous
  last=$(frame_png "$1" $((frames - 1)))
  "${sim[@]}" compare "$last" "$2" --max-error 0 >"$2.compare.txt" 2>&1 ||
    die "$3 ($2) differs from fixel-sim's frame $((frames - 1)) ($last):
$(cat "$2.compare.txt")"
  shown="$3 equals fixel-sim's frame $((frames - 1)) in all $4 pixels"
  [ "$frames" -gt 1 ] || return 0
  previous=$(frame_png "$1" $((frames - 2)))
  if cmp -s "$previous" "$last"; then
    shown="$shown (the scene does not move: frame $((frames - 2)) is the same)"
  elif "${sim[@]}" compare "$previous" "$2" --max-error 0 >/dev/null 2>&1; then
    die "$3 also passes as frame $((frames - 2)), which differs from frame $((frames - 1)): compare is broken"
  else
    shown="$shown and differs from frame $((frames - 2))"
  fi
}
check_frame ref "$run/screen.png" "the screendump" $((width * height))
match=$shown

# --- The panel's frames: the record replayed into the emulator must show fixel-sim's frame N-1, not N-2.
run3_log=$(serial | sed -n 's/^BOARD_VM run3: //p')
[ "$status3" = 0 ] || die "fixel-run --panel --frames $frames exited with status $status3: $run3_log"
case $wire3 in
  *" bytes, 0 dropped") wire_bytes=${wire3%% *} ;;
  *) die "the panel's record is incomplete: $wire3 (board_sim.c's wire_bytes is too small)" ;;
esac
head -c "$wire_bytes" "$run/wire.img" >"$run/panel.wire"
"${replay[@]}" "$run/panel.wire" --panel $panel --rotate $rotate --dc 0 --reset 1 --backlight 2 --spi-hz $spi_hz \
  --showing -o "$run/glass.png" >"$run/replay.txt" 2>&1 || die "the panel's record does not replay cleanly:
$(cat "$run/replay.txt")"
check_frame panel-ref "$run/glass.png" "the panel's glass" $((panel_width * panel_height))
panel_match=$shown
# Lines: D/C, reset, backlight, spare. After a run without --blank-on-exit reset and backlight stay high; after
# --blank-on-exit the backlight is off. While a run draws, the kernel lists its three lines as held by fixel-run.
[[ $lines3 == ?11? ]] || die "after the panel run the lines are '$lines3', not reset and backlight high"
[ "$held4" = 3 ] || die "while fixel-run drives the panel the kernel lists $held4 of its lines held, not 3"
[ "$status4" = 0 ] || die "fixel-run --panel exited with status $status4 after SIGTERM"
[[ $lines4 == ??0? ]] || die "after SIGTERM with --blank-on-exit the lines are '$lines4', not backlight low"
# Refusals: "STATUS LINES MESSAGE": non-zero, one line, naming the device and the problem.
check_refusal() {  # NAME FOUND EXPECTED-FRAGMENT
  local status=${2%% *} rest=${2#* }
  local lines=${rest%% *} message=${rest#* }
  [ "$status" != 0 ] || die "fixel-run did not fail for $1: $message"
  [ "$lines" = 1 ] || die "fixel-run said $lines lines for $1, not one: $message"
  [[ $message == *"$3"* ]] || die "fixel-run's message for $1 lacks '$3': $message"
}
check_refusal "busy lines" "$busy" "line 0 is in use by fixel-run"
check_refusal "SPI mode 3" "${refused[mode]}" "/dev/spidev0.0: SPI mode 3 refused (Invalid argument)"
check_refusal "a 500 kHz clock" "${refused[clock]}" "/dev/spidev0.0: SPI clock 500000 Hz refused (Invalid argument)"
check_refusal "a missing spidev" "${refused[no_spidev]}" "/dev/spidev9.0: no such device"
check_refusal "a missing GPIO chip" "${refused[no_chip]}" "gpiochip9: no such GPIO chip"
check_refusal "a missing line" "${refused[no_line]}" "line 7 does not exist"
for name in $refusals; do  # "BYTES BEFORE AFTER": nothing recorded, the levels as they were
  read -r bytes levels_before levels_after <<<"${refused_wire[$name]}"
  [ "$bytes" = 0 ] && [ "$levels_before" = "$levels_after" ] ||
    die "the $name refusal touched the wires: $bytes bytes recorded, lines $levels_before -> $levels_after"
done
# Not root: the device files belong to groups spi and gpio (mode 660), as udev gives them on Raspberry Pi OS.
check_refusal "a user in neither group spi nor gpio" "${user[no_groups]}" \
  "/dev/spidev0.0: permission denied — add the user to group spi"
check_refusal "a user in group spi only" "${user[spi_only]}" ": permission denied — add the user to group gpio"
[[ ${user[spi_gpio]} == "0 "* ]] || die "fixel-run as a user in groups spi and gpio failed: ${user[spi_gpio]}"

# KMS: the still frame on the screen pixel for pixel, each frame after the first shown by a page flip (the first by
# the mode set), the console's screen back after SIGTERM; the refusals one line each, naming the card.
[ "$drm_status" = 0 ] || die "fixel-run --drm exited with status $drm_status after SIGTERM: $drm_summary"
"${sim[@]}" compare "$run/still-ref.png" "$run/drm-screen.png" --max-error 0 >"$run/drm.compare.txt" 2>&1 ||
  die "fixel-run --drm's screen differs from fixel-sim's frame of the still scene: $(cat "$run/drm.compare.txt")"
! "${sim[@]}" compare "$run/drm-before.png" "$run/drm-screen.png" --max-error 0 >/dev/null 2>&1 ||
  die "the console's screen passes as fixel-run --drm's too: the KMS check could not tell them apart"
"${sim[@]}" compare "$run/drm-before.png" "$run/drm-after.png" --max-error 0 >"$run/drm-restore.txt" 2>&1 ||
  die "after fixel-run --drm's SIGTERM the screen is not the console's as before: $(cat "$run/drm-restore.txt")"
drm_frames=$(echo "$drm_summary" | sed -n 's/^\([0-9]*\) frames in .*/\1/p')
drm_flips=$(echo "$drm_summary" | sed -n 's/.*, \([0-9]*\) page flips$/\1/p')
[ -n "$drm_frames" ] && [ -n "$drm_flips" ] && [ "$drm_flips" -eq $((drm_frames - 1)) ] ||
  die "fixel-run --drm showed its frames otherwise than by one mode set and a page flip each: '$drm_summary'"
check_refusal "a missing card" "${drm_refused[missing]}" "/dev/dri/card9: no such device"
check_refusal "/dev/null as a card" "${drm_refused[not_drm]}" "/dev/null: not a DRM device"
check_refusal "a render node" "${drm_refused[render_node]}" ": not a KMS display device"
check_refusal "a connector the card lacks" "${drm_refused[no_connector]}" \
  "/dev/dri/card0: no connector HDMI-A-9 (it has Virtual-1"
check_refusal "a mode the connector lacks" "${drm_refused[no_mode]}" \
  "/dev/dri/card0: connector Virtual-1 lists no mode 123x45"
[[ ${drm_refused[no_mode]} == *"(its modes: "*"${width}x$height@"* ]] ||
  die "fixel-run's message for a mode the connector lacks does not list ${width}x$height: ${drm_refused[no_mode]}"
check_refusal "DRM master held" "${drm_refused[master_held]}" "/dev/dri/card0: another process holds DRM master"

# First frame done: run 1's exit, less the loop time fixel-run reports for its N frames, plus one frame of it.
loop=$(echo "$run1_log" | sed -n 's/.* frames in \([0-9.]*\) s.*/\1/p' | tail -n 1)
t_first=$(awk -v e="$t_exit1" -v l="${loop:-0}" -v n="$frames" 'BEGIN { printf "%.1f", e - l + l / n }')
libraries=$(ls "$root/lib/aarch64-linux-gnu" | wc -l)
say "kernel $kver ($kernel_pkg), initramfs $image_mb MB, fixel-run with $libraries libraries"
say "framebuffer: $fb; $report2"
say "boot: /init at $t_init s after qemu started, fixel-run started at $t_run1 s, first frame done at ~$t_first s"
say "$match"
say "SIGTERM: console $modes2, exit status 0, \"$summary2\""
say "fixel-run.service's command as user fixel, SIGTERM: console $modes_service, \"$summary_service\""
say "KMS: fixel-run --drm's screen equals fixel-sim's still frame, \"$drm_summary\"; after SIGTERM the console's" \
  "screen is back; a missing card, /dev/null, a render node, a connector and a mode the card lacks and DRM master" \
  "held refused with one message each"
say "panel: $panel_wiring; $(head -n 1 "$run/replay.txt" | sed 's|^.*/panel.wire: ||')"
say "$panel_match"
say "panel lines: held 3 while drawing, backlight off after SIGTERM; busy lines, SPI mode 3, a 500 kHz clock," \
  "missing spidev, chip and line refused with one message each, nothing sent and no line set"
say "not root: spidev refused outside group spi, the GPIO chip outside group gpio; in both, fixel-run draws"
say "passed: downloads and unpacking $downloaded s, qemu $t_boot_total s, total $(since "$started") s"
