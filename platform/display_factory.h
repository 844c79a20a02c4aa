// SPDX-License-Identifier: MIT
// fixel-run's display options, and the display they name: DRM/KMS, the Linux framebuffer or an SPI panel.
#pragma once
#include <memory>
#include <optional>
#include <string>

#include "display.h"

namespace CLI {
class App;
}

namespace fixel::platform {

class ConsoleDevice;
class DrmDevice;
class FramebufferDevice;

struct DisplayOptions {
  std::string drm;             // --drm /dev/dri/card0
  std::string connector;       // --connector HDMI-A-1
  std::string mode;            // --mode 1280x720@60
  std::string fb;              // --fb /dev/fb0
  std::string tty = "/dev/tty0";  // console switched to graphics mode while drawing on the framebuffer
  bool keep_console = false;   // --no-console-switch
  std::string panel;           // --panel ili9341 | st7789 | st7789-240 | st7735 ...
  std::string spi = "/dev/spidev0.0";
  uint32_t spi_hz = 32000000;
  int spi_mode = 0;
  std::string gpiochip = "gpiochip0";
  int dc = 24;
  int reset = 25;              // -1: no reset line (software reset)
  int backlight = 18;          // -1: no backlight line
  int rotate = 0;              // 0, 90, 180, 270
  std::optional<bool> bgr;     // unset: the panel type's
  std::optional<bool> invert;  // unset: the panel type's
  bool full_frames = false;    // send every frame whole instead of what changed
  bool blank_on_exit = false;
};

void add_display_options(CLI::App& app, DisplayOptions& options);

// Opens what the options name (exactly one of --drm, --fb and --panel); throws DisplayError.
std::unique_ptr<Display> open_display(const DisplayOptions& options);

// The framebuffer options.fb with the console options.tty in graphics mode while it is open (unless keep_console),
// on these devices (open_display passes the real ones). The framebuffer is opened first, so a framebuffer that
// cannot be used leaves the console as it was.
std::unique_ptr<Display> open_framebuffer(const DisplayOptions& options, FramebufferDevice& framebuffer,
                                          ConsoleDevice& console);

// The DRM/KMS card options.drm on this device. The console's mode is left alone: the console draws into a
// framebuffer of its own, not shown while the card's are, and comes back when the display restores the CRTC.
std::unique_ptr<Display> open_drm(const DisplayOptions& options, DrmDevice& drm);

}  // namespace fixel::platform
