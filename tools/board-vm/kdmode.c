// SPDX-License-Identifier: MIT
/* kdmode: the virtual console's mode, for the emulated board's init script (tools/board-vm/run.sh).
 *
 *   kdmode             prints TEXT or GRAPHICS (KDGETMODE on /dev/tty0)
 *   kdmode graphics    switches to KD_GRAPHICS, so fbcon leaves the framebuffer alone for a screendump
 *   kdmode text        switches back to KD_TEXT
 *
 * Built static for the guest, which has no C library of its own apart from the one copied for fixel-run. */
#include <fcntl.h>
#include <linux/kd.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <unistd.h>

int main(int argc, char** argv) {
  const int fd = open("/dev/tty0", O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    perror("kdmode: /dev/tty0");
    return 1;
  }
  if (argc > 1) {
    const int mode = strcmp(argv[1], "graphics") == 0 ? KD_GRAPHICS : strcmp(argv[1], "text") == 0 ? KD_TEXT : -1;
    if (mode < 0) {
      fprintf(stderr, "kdmode: unknown mode '%s' (text or graphics)\n", argv[1]);
      return 2;
    }
    if (ioctl(fd, KDSETMODE, mode) != 0) {
      perror("kdmode: KDSETMODE");
      return 1;
    }
    return 0;
  }
  int mode = -1;
  if (ioctl(fd, KDGETMODE, &mode) != 0) {
    perror("kdmode: KDGETMODE");
    return 1;
  }
  puts(mode == KD_TEXT ? "TEXT" : mode == KD_GRAPHICS ? "GRAPHICS" : "OTHER");
  return 0;
}
