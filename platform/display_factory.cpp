// SPDX-License-Identifier: MIT
// fixel-run's display options and the display they open.
#include "display_factory.h"

#include <CLI/CLI.hpp>

#include <cstdio>

#include "console.h"
#include "drm.h"
#include "framebuffer.h"
#include "panel.h"

namespace fixel::platform {

namespace {

// The framebuffer with the console kept in graphics mode for as long as it is shown.
class ConsoleFramebuffer final : public Display {
 public:
  ConsoleFramebuffer(const DisplayOptions& o, FramebufferDevice& framebuffer, ConsoleDevice& console)
      : fb_(o.fb, {}, framebuffer) {
    if (!o.keep_console) {
      console_ = std::make_unique<ConsoleGraphicsMode>(o.tty, console);
      if (!console_->active())
        std::fprintf(stderr, "fixel-run: %s (the text console may draw over the frame)\n", console_->warning().c_str());
    }
  }
  int32_t width() const override { return fb_.width(); }
  int32_t height() const override { return fb_.height(); }
  PixelFormat format() const override { return fb_.format(); }
  std::optional<Target> direct_target() override { return fb_.direct_target(); }
  void begin_frame() override { fb_.begin_frame(); }
  void band(const Band& band) override { fb_.band(band); }
  void end_frame() override { fb_.end_frame(); }
  std::string report() const override { return fb_.report(); }

 private:
  FramebufferDisplay fb_;
  std::unique_ptr<ConsoleGraphicsMode> console_;  // destroyed first: the console comes back before the fb closes
};

std::string panel_names() {
  std::string names;
  for (const PanelType& t : panel_types()) names += (names.empty() ? "" : ", ") + std::string(t.name);
  return names;
}

}  // namespace

void add_display_options(CLI::App& app, DisplayOptions& o) {
  auto* g = app.add_option_group("Display", "Where the frames go: --drm [DEVICE], --fb DEVICE or --panel TYPE");
  auto* drm = g->add_option("--drm", o.drm, "DRM/KMS card, page-flipped")
                  ->expected(0, 1)
                  ->default_str("/dev/dri/card0");
  g->add_option("--connector", o.connector, "DRM connector, e.g. HDMI-A-1 (default: the first connected)")
      ->needs(drm);
  g->add_option("--mode", o.mode, "DRM mode WxH or WxH@Hz (default: the connector's preferred)")
      ->needs(drm)
      ->check(CLI::Validator(
          [](std::string& m) {
            DrmModeRequest r;
            return parse_drm_mode(m, r) ? std::string() : "'" + m + "' is not WxH or WxH@Hz, e.g. 1280x720@60";
          },
          "WxH[@Hz]"));
  auto* fb = g->add_option("--fb", o.fb, "Linux framebuffer device, e.g. /dev/fb0");
  g->add_option("--tty", o.tty, "Console switched to graphics mode while drawing (default /dev/tty0)");
  g->add_flag("--no-console-switch", o.keep_console, "Leave the console's mode alone");
  auto* panel = g->add_option("--panel", o.panel, "SPI panel type: " + panel_names());
  g->add_option("--spi", o.spi, "spidev device of the panel (default /dev/spidev0.0)");
  g->add_option("--spi-hz", o.spi_hz, "SPI clock in Hz (default 32000000)");
  g->add_option("--spi-mode", o.spi_mode, "SPI mode 0..3 (default 0)")->check(CLI::Range(0, 3));
  g->add_option("--gpiochip", o.gpiochip, "GPIO chip of the D/C, reset and backlight lines (default gpiochip0)");
  g->add_option("--dc", o.dc, "D/C line number (default 24)")->check(CLI::NonNegativeNumber);
  g->add_option("--reset", o.reset, "Reset line number, -1 for none (default 25)")->check(CLI::Range(-1, 1023));
  g->add_option("--backlight", o.backlight, "Backlight line number, -1 for none (default 18)")
      ->check(CLI::Range(-1, 1023));
  g->add_option("--rotate", o.rotate, "Panel rotation in degrees: 0, 90, 180, 270 (default 0)")
      ->check(CLI::IsMember({0, 90, 180, 270}));
  g->add_option("--bgr", o.bgr, "Panel subpixel order BGR (true/false; default: the panel type's)");
  g->add_option("--invert", o.invert, "Panel colour inversion, for IPS glass (true/false; default: the panel's)");
  g->add_flag("--full-frames", o.full_frames, "Send every frame whole instead of only what changed");
  g->add_flag("--blank-on-exit", o.blank_on_exit, "Blank the panel and switch its backlight off on exit");
  fb->excludes(panel);
  drm->excludes(fb)->excludes(panel);
}

std::unique_ptr<Display> open_framebuffer(const DisplayOptions& o, FramebufferDevice& framebuffer,
                                          ConsoleDevice& console) {
  return std::make_unique<ConsoleFramebuffer>(o, framebuffer, console);
}

std::unique_ptr<Display> open_drm(const DisplayOptions& o, DrmDevice& drm) {
  return std::make_unique<DrmDisplay>(o.drm, DrmOptions{o.connector, o.mode}, drm);
}

std::unique_ptr<Display> open_display(const DisplayOptions& o) {
  if (o.fb.empty() && o.drm.empty() && o.panel.empty())
    throw DisplayError("no display: give --drm [/dev/dri/cardN], --fb /dev/fbN or --panel TYPE (see --help)");
  if (!o.drm.empty()) return open_drm(o, system_drm_device());
  if (!o.fb.empty()) return open_framebuffer(o, system_framebuffer_device(), system_console_device());
  const PanelType* type = find_panel_type(o.panel);
  if (!type) throw DisplayError(o.panel + ": unknown panel type; known: " + panel_names());
  PanelOptions options;
  options.rotation = o.rotate;
  options.bgr = o.bgr;
  options.invert = o.invert;
  options.partial = !o.full_frames;
  options.blank_on_exit = o.blank_on_exit;
  PanelWiring wiring;
  wiring.spi.device = o.spi;
  wiring.spi.mode = static_cast<uint8_t>(o.spi_mode);
  wiring.spi.speed_hz = o.spi_hz;
  wiring.gpio_chip = o.gpiochip;
  wiring.dc = o.dc;
  wiring.reset = o.reset;
  wiring.backlight = o.backlight;
  return open_panel(*type, options, wiring);
}

}  // namespace fixel::platform
