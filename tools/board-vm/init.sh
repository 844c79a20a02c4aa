#!/bin/sh
# SPDX-License-Identifier: MIT
# /init of the emulated arm64 board that tools/board-vm/run.sh boots: loads the virtio-gpu driver (whose DRM fbdev
# emulation gives /dev/fb0), installs the `fixel` package (/fixel.deb), then runs its /usr/bin/fixel-run and reports
# every step on the serial console in lines starting "BOARD_VM ", which run.sh waits for.
#   1. fixel-run --frames N with the console held in graphics mode, so the last frame stays on the screen for the
#      host's screendump; then it waits for the host to say it has taken it.
#   2. fixel-run without a frame limit, stopped with SIGTERM after its first report; the console mode is read
#      before, during and after (TEXT, GRAPHICS, TEXT when fixel-run switches and restores it). Then the same with
#      the installed fixel-run.service's command, run as systemd would (there is no systemd here).
# Then KMS: fixel-run --drm refused for a missing card, /dev/null, a render node, a connector or mode the card lacks
# and DRM master held; drawing until SIGTERM, the screen before and after it the console's (see below).
# Then an SPI panel on the wires fixel_board_sim.ko simulates (board_sim.c), through the kernel's spidev and GPIO
# character device:
#   3. fixel-run --panel --frames N, with the wires recorded; the record goes to the raw disk /dev/vda for the host
#      to replay into the panel emulator.
#   4. fixel-run --panel --blank-on-exit without a frame limit; while it holds the lines a second fixel-run must
#      find them busy; then SIGTERM: the lines must be released, the backlight off.
#   5. Refusals: SPI mode and clock the controller refuses, a missing spidev, GPIO chip and line. Each must exit
#      non-zero with one message, having sent nothing and set no line (the record stays empty, the levels as
#      they were).
#   6. As a user who is not root: permission denied for spidev, then for the GPIO chip, until the user is in
#      groups spi and gpio; then fixel-run draws.
# Settings come from /board-vm.conf (FRAMES, ACK_TIMEOUT, PANEL, ROTATE, SPI_HZ, and SCENE: the scene file, which
# run.sh put in /board with the files it names, and STILL beside it).

# No /dev/console node in an image built without root: mount devtmpfs first, then take the console as stdio.
/bin/busybox mount -t devtmpfs dev /dev
exec 0</dev/console 1>/dev/console 2>&1
/bin/busybox --install -s /bin
mount -t proc proc /proc
mount -t sysfs sys /sys
. /board-vm.conf

say() { echo "BOARD_VM $*"; }
fail() {
  say FAIL "$*"
  poweroff -f
}
# Each line of a fixel-run log, prefixed, so the host can tell it from kernel messages.
show_log() { sed "s/^/BOARD_VM $1: /" "$2"; }
host_says() {  # WHAT: says WHAT, then waits for the host's line
  say "$1"
  read -r -t "$ACK_TIMEOUT" reply || fail "no word from the host $ACK_TIMEOUT s after $1"
  say host "$reply"
}
# Stops the fixel-run of PID with SIGTERM, shows its log (/tmp/NAME.log) and says "NAME exit STATUS".
sigterm() {
  kill -TERM "$2"
  wait "$2"
  status=$?
  show_log "$1" "/tmp/$1.log"
  say "$1" exit $status
}
# Waits until the fixel-run of PID has written its first once-a-second report to LOG.
first_report() {
  tries=0
  until grep -q fps "$2"; do
    kill -0 "$1" 2>/dev/null || fail "fixel-run stopped before its first report: $(cat "$2")"
    tries=$((tries + 1))
    [ $tries -le 600 ] || fail "fixel-run printed no report within 60 s"
    sleep 0.1
  done
}

say init
while read -r module; do
  insmod "/modules/$module" || fail "insmod $module"
done </modules/order
tries=0
while [ ! -e /dev/fb0 ]; do
  tries=$((tries + 1))
  [ $tries -le 100 ] || fail "no /dev/fb0 10 s after loading virtio-gpu"
  sleep 0.1
done
fb=/sys/class/graphics/fb0
say fb "$(cat $fb/name) $(cat $fb/virtual_size) $(cat $fb/bits_per_pixel) bpp stride $(cat $fb/stride)"

# The package, installed by busybox's dpkg into an empty database. That dpkg resolves no Depends (the libraries
# come with the image: --force-depends), and busybox has no adduser for the postinst, so the package is unpacked
# and not configured; the service's user is made below as the postinst makes it.
mkdir -p /var/lib/dpkg/info
: >/var/lib/dpkg/status
dpkg --force-depends --unpack /fixel.deb >/tmp/dpkg.log 2>&1 || fail "dpkg --unpack /fixel.deb: $(cat /tmp/dpkg.log)"
[ -x /usr/bin/fixel-run ] || fail "the fixel package installed no /usr/bin/fixel-run"
rm /fixel.deb

run="/usr/bin/fixel-run $SCENE --fb /dev/fb0"

# 1: the known frame.
kdmode graphics || fail "cannot switch /dev/tty0 to graphics mode"
say run1 start
$run --frames "$FRAMES" 2>/tmp/run1.log
status=$?
show_log run1 /tmp/run1.log
say run1 exit $status
# fbdev emulation flushes mmap writes to the host's display by deferred I/O (50 ms); give it ample time.
sleep 1
host_says frame_shown
kdmode text || fail "cannot switch /dev/tty0 back to text mode"

# 2: SIGTERM in the middle of an endless run: "NAME mode_before|mode_during|mode_after MODE" and "NAME exit STATUS".
# COMMAND must be fixel-run or exec it, so that $! is fixel-run's pid.
sigterm_run() {  # NAME COMMAND...
  name=$1
  shift
  say "$name" mode_before "$(kdmode)"
  "$@" 2>"/tmp/$name.log" &
  pid=$!
  first_report $pid "/tmp/$name.log"
  say "$name" mode_during "$(kdmode)"
  sigterm "$name" $pid
  say "$name" mode_after "$(kdmode)"
}
sigterm_run run2 $run

# The installed unit's command, as systemd runs it: as user fixel in groups video, spi and gpio (made here as the
# postinst makes them; /dev/fb0 given to video as udev does), with tty1, given to the user, as its controlling
# terminal (TTYPath=/dev/tty1, StandardInput=tty), stopped by SIGTERM (KillSignal=).
service_command=$(sed -n 's/^ExecStart=//p' /lib/systemd/system/fixel-run.service)
[ -n "$service_command" ] || fail "the installed fixel-run.service has no ExecStart"
say service command "$service_command"
mkdir -p /etc
echo 'fixel:x:999:999::/nonexistent:/bin/sh' >/etc/passwd
printf 'fixel:x:999:\nvideo:x:44:fixel\nspi:x:990:fixel\ngpio:x:991:fixel\n' >/etc/group
chgrp video /dev/fb0 && chmod 660 /dev/fb0 && chown fixel /dev/tty1 || fail "cannot give /dev/fb0 and /dev/tty1 away"
as_service() { exec setsid -c su -s /bin/sh fixel -c "exec $service_command" </dev/tty1; }
sigterm_run service as_service

# KMS on the same screen, the fbdev emulation's console behind it: refusals on the real kernel ("drm_refuse NAME
# STATUS LINES MESSAGE"), then the still scene (STILL: SCENE without spin, so every frame is the same) drawn by
# fixel-run --drm until SIGTERM, while a second one finds DRM master held; the host takes a screendump of the
# console before (drm_before), of the drawing (drm_shown) and of the console after (drm_after).
drm=/dev/dri/card0
[ -c $drm ] || fail "no $drm: virtio-gpu gave no KMS device"
render_node=$(ls /dev/dri/renderD* 2>/dev/null | head -n 1)
[ -n "$render_node" ] || fail "no /dev/dri/renderD*: virtio-gpu gave no render node"
drm_refuse() {  # NAME ARGS...
  name=$1
  shift
  /usr/bin/fixel-run "$STILL" --frames 1 "$@" 2>/tmp/drm-refuse.log
  status=$?
  say drm_refuse "$name" $status "$(wc -l </tmp/drm-refuse.log)" "$(tr '\n' ' ' </tmp/drm-refuse.log)"
}
drm_refuse missing --drm /dev/dri/card9
drm_refuse not_drm --drm /dev/null
drm_refuse render_node --drm "$render_node"
drm_refuse no_connector --drm $drm --connector HDMI-A-9
drm_refuse no_mode --drm $drm --mode 123x45
host_says drm_before
/usr/bin/fixel-run "$STILL" --drm $drm 2>/tmp/drm.log &
pid=$!
first_report $pid /tmp/drm.log
drm_refuse master_held --drm $drm
host_says drm_shown
sigterm drm $pid
sleep 1  # the console's redraw, flushed by the fbdev emulation's deferred I/O
host_says drm_after

# The panel's wires: bind the simulated controller's device to spidev (as spidev.rst says, by driver_override).
mount -t debugfs debugfs /sys/kernel/debug || fail "cannot mount debugfs"
sim=/sys/kernel/debug/fixel_board_sim
spi=
for dev in /sys/bus/spi/devices/*; do
  [ "$(cat "$dev/modalias" 2>/dev/null)" = spi:fixel-panel ] && spi=$(basename "$dev")
done
[ -n "$spi" ] || fail "no fixel-panel SPI device: fixel_board_sim.ko did not load"
echo spidev >"/sys/bus/spi/devices/$spi/driver_override"
echo "$spi" >/sys/bus/spi/drivers/spidev/bind || fail "spidev does not bind $spi"
spidev=/dev/spidev${spi#spi}
chip=$(basename /sys/devices/platform/fixel_board_sim/gpiochip*)
tries=0
while [ ! -c "$spidev" ] || [ ! -c "/dev/$chip" ]; do
  tries=$((tries + 1))
  [ $tries -le 100 ] || fail "no $spidev or /dev/$chip 10 s after binding"
  sleep 0.1
done
say panel "$PANEL on $spidev, lines 0 1 2 of $chip"
# fixel-run on the panel: SPI DEVICE, CLOCK, MODE, GPIO CHIP, D/C LINE, then more options. With PANEL_EXEC=exec
# (in a background subshell) fixel-run replaces the subshell, so that $! is fixel-run's own pid.
PANEL_EXEC=
panel() {
  p_spi=$1 p_hz=$2 p_mode=$3 p_chip=$4 p_dc=$5
  shift 5
  $PANEL_EXEC /usr/bin/fixel-run "$SCENE" --panel "$PANEL" --rotate "$ROTATE" --spi "$p_spi" \
    --spi-hz "$p_hz" --spi-mode "$p_mode" --gpiochip "$p_chip" --dc "$p_dc" --reset 1 --backlight 2 "$@"
}
# The lines a running fixel-run holds, from the kernel's own account of GPIO consumers. (Once it has exited the
# kernel has released them whatever fixel-run did, so this is asked only while one runs.)
held() { grep -c '|fixel-run' /sys/kernel/debug/gpio; }

# 3: the recorded frames.
echo >$sim/wire
say run3 start
panel "$spidev" "$SPI_HZ" 0 "$chip" 0 --frames "$FRAMES" 2>/tmp/run3.log
status=$?
show_log run3 /tmp/run3.log
say run3 exit $status
say run3 lines "$(cat $sim/lines)"
cat $sim/wire >/dev/vda || fail "cannot write the record to /dev/vda"
sync
say run3 wire "$(wc -c <$sim/wire) bytes, $(cat $sim/dropped) dropped"

# 4: busy lines while a run holds them, then SIGTERM.
(
  PANEL_EXEC=exec
  panel "$spidev" "$SPI_HZ" 0 "$chip" 0 --blank-on-exit 2>/tmp/run4.log
) &
pid=$!
first_report $pid /tmp/run4.log
say run4 held_during "$(held)"
panel "$spidev" "$SPI_HZ" 0 "$chip" 0 --frames 1 2>/tmp/busy.log
status=$?
say refuse busy $status "$(wc -l </tmp/busy.log)" "$(tr '\n' ' ' </tmp/busy.log)"
sigterm run4 $pid
say run4 lines_after "$(cat $sim/lines)"

# 5: refusals, each on a fresh record: "refuse_wire NAME BYTES LEVELS-BEFORE LEVELS-AFTER".
refuse() {  # NAME ARGS...
  name=$1
  shift
  echo >$sim/wire
  levels=$(cat $sim/lines)
  panel "$@" --frames 1 2>/tmp/refuse.log
  status=$?
  say refuse "$name" $status "$(wc -l </tmp/refuse.log)" "$(tr '\n' ' ' </tmp/refuse.log)"
  say refuse_wire "$name" "$(wc -c <$sim/wire) $levels $(cat $sim/lines)"
}
refuse mode "$spidev" "$SPI_HZ" 3 "$chip" 0
refuse clock "$spidev" 500000 0 "$chip" 0
refuse no_spidev /dev/spidev9.0 "$SPI_HZ" 0 "$chip" 0
refuse no_chip "$spidev" "$SPI_HZ" 0 gpiochip9 0
refuse no_line "$spidev" "$SPI_HZ" 0 "$chip" 7

# 6: a user who is not root, as the README's set-up has it: refused until in groups spi and gpio, then it draws.
echo 'fixel:x:1000:1000::/tmp:/bin/sh' >/etc/passwd
chgrp 990 "$spidev" && chmod 660 "$spidev" && chgrp 991 "/dev/$chip" && chmod 660 "/dev/$chip" ||
  fail "cannot give $spidev and /dev/$chip to groups spi and gpio"
as_user() {  # NAME GROUPS-OF-fixel: one fixel-run as user fixel, in those of groups spi and gpio
  spi_members= gpio_members=
  case " $2 " in *" spi "*) spi_members=fixel ;; esac
  case " $2 " in *" gpio "*) gpio_members=fixel ;; esac
  printf 'fixel:x:1000:\nspi:x:990:%s\ngpio:x:991:%s\n' "$spi_members" "$gpio_members" >/etc/group
  su -s /bin/sh fixel -c "exec /usr/bin/fixel-run $SCENE --panel $PANEL --rotate $ROTATE \
    --spi $spidev --spi-hz $SPI_HZ --gpiochip $chip --dc 0 --reset 1 --backlight 2 --frames 1" 2>/tmp/user.log
  status=$?
  say user "$1" $status "$(wc -l </tmp/user.log)" "$(tr '\n' ' ' </tmp/user.log)"
}
as_user no_groups ""
as_user spi_only spi
as_user spi_gpio "spi gpio"
say done
poweroff -f
