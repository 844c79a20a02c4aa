#!/bin/sh
# /init of the emulated arm64 board that tools/board-vm/run.sh boots: loads the virtio-gpu driver (whose DRM fbdev
# emulation gives /dev/fb0), then runs fixel-run twice and reports every step on the serial console in lines
# starting "BOARD_VM ", which run.sh waits for.
#   1. fixel-run --frames N with the console held in graphics mode, so the last frame stays on the screen for the
#      host's screendump; then it waits for the host to say it has taken it.
#   2. fixel-run without a frame limit, stopped with SIGTERM after its first report; the console mode is read
#      before, during and after (TEXT, GRAPHICS, TEXT when fixel-run switches and restores it).
# Settings come from /board-vm.conf (FRAMES, ACK_TIMEOUT).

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

run="fixel-run /scene.toml --mesh /mesh.fxm --fb /dev/fb0"

# 1: the known frame.
kdmode graphics || fail "cannot switch /dev/tty0 to graphics mode"
say run1 start
$run --frames "$FRAMES" 2>/tmp/run1.log
status=$?
show_log run1 /tmp/run1.log
say run1 exit $status
# fbdev emulation flushes mmap writes to the host's display by deferred I/O (50 ms); give it ample time.
sleep 1
say frame_shown
read -r -t "$ACK_TIMEOUT" reply || fail "no word from the host $ACK_TIMEOUT s after frame_shown"
say host "$reply"
kdmode text || fail "cannot switch /dev/tty0 back to text mode"

# 2: SIGTERM in the middle of an endless run.
say run2 mode_before "$(kdmode)"
$run 2>/tmp/run2.log &
pid=$!
tries=0
until grep -q fps /tmp/run2.log; do
  kill -0 $pid 2>/dev/null || fail "fixel-run stopped before its first report: $(cat /tmp/run2.log)"
  tries=$((tries + 1))
  [ $tries -le 600 ] || fail "fixel-run printed no report within 60 s"
  sleep 0.1
done
say run2 mode_during "$(kdmode)"
kill -TERM $pid
wait $pid
status=$?
show_log run2 /tmp/run2.log
say run2 exit $status
say run2 mode_after "$(kdmode)"
say done
poweroff -f
