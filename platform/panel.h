// SPDX-License-Identifier: MIT
// MIPI-DBI SPI panels (ILI9341, ST7789, ST7735R): the controller tables, and a Display that drives one over an
// SpiBus with D/C, reset and backlight OutputLines, sending each frame's changed rectangles only.
//
// Wire protocol: D/C low for a command byte, high for its parameters and for pixels. A window is CASET (0x2A) xs xe,
// RASET (0x2B) ys ye (16-bit big-endian, RAM offsets added), RAMWR (0x2C), then the pixels in rgb565_be: format() is
// rgb565_be, so the renderer's band goes to the wire as it is, with no conversion or byte swap.
//
// Rotation R (0, 90, 180, 270) means the panel is turned R degrees counter-clockwise from its native portrait
// orientation (the convention of Linux's "rotation" device-tree property): at 90 the native top edge is on the
// viewer's left. Each panel type maps a rotation to MADCTL's MY/MX/MV bits and to the RAM offset of the visible area.
#pragma once
#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "display.h"
#include "gpio.h"
#include "spi.h"

namespace fixel::platform {

// MIPI DCS commands the driver sends itself (the tables hold the controller-specific rest).
namespace dcs {
inline constexpr uint8_t swreset = 0x01, slpin = 0x10, slpout = 0x11, noron = 0x13, invoff = 0x20, invon = 0x21,
                         dispoff = 0x28, dispon = 0x29, caset = 0x2A, raset = 0x2B, ramwr = 0x2C, madctl = 0x36,
                         colmod = 0x3A;
}
// MADCTL (memory access control) bits: row order, column order, row/column exchange, refresh order, BGR subpixels.
namespace madctl {
inline constexpr uint8_t my = 0x80, mx = 0x40, mv = 0x20, ml = 0x10, bgr = 0x08;
}

// One step of an init table: a command, its parameters, then a delay. The shape of Linux's panel-mipi-dbi command
// files and of the drm tiny drivers' sequences.
struct PanelInit {
  uint8_t command = 0;
  uint8_t count = 0;  // parameters used
  std::array<uint8_t, 16> params{};
  uint16_t delay_ms = 0;
};

constexpr PanelInit init_step(uint8_t command, std::initializer_list<uint8_t> params = {}, uint16_t delay_ms = 0) {
  if (params.size() > PanelInit{}.params.size()) throw "init_step: more than 16 parameters";
  PanelInit step{command, uint8_t(params.size()), {}, delay_ms};
  size_t i = 0;
  for (const uint8_t p : params) step.params[i++] = p;
  return step;
}

// How a rotation is addressed: MADCTL's MY/MX/MV, and where the visible area starts in the controller's RAM along
// the CASET (x) and RASET (y) axes.
struct PanelOrientation {
  uint8_t madctl = 0;
  uint16_t x_offset = 0, y_offset = 0;
};

struct PanelType {
  const char* name;
  const char* description;
  int32_t width, height;                         // the visible area at rotation 0 (portrait)
  std::span<const PanelInit> init;               // sent after the reset pulse and SWRESET; ends with DISPON
  std::array<PanelOrientation, 4> orientations;  // rotation 0, 90, 180, 270
  bool bgr;     // the glass's subpixels are B, G, R: MADCTL's BGR bit gives true colours
  bool invert;  // IPS glass: INVON gives true colours
};

// The panel types fixel knows (panels.cpp), and one by name (nullptr when unknown).
std::span<const PanelType> panel_types();
const PanelType* find_panel_type(std::string_view name);

using SleepFn = std::function<void(std::chrono::microseconds)>;
void sleep_for(std::chrono::microseconds duration);  // the real one: std::this_thread::sleep_for

struct PanelOptions {
  int rotation = 0;             // 0, 90, 180 or 270 (see the top of this file)
  std::optional<bool> bgr;      // MADCTL's BGR bit; unset: the panel type's
  std::optional<bool> invert;   // INVON instead of INVOFF; unset: the panel type's
  bool partial = true;          // send only what changed since the previous frame; false: every frame whole
  bool blank_on_exit = true;    // backlight off and DISPOFF when the display is destroyed
};

struct PanelLines {
  std::unique_ptr<OutputLine> dc;         // required
  std::unique_ptr<OutputLine> reset;      // optional (without it the panel is reset by SWRESET alone)
  std::unique_ptr<OutputLine> backlight;  // optional; switched on once the first frame is on the panel
};

// Bytes on the wire (command bytes, parameters and pixels) and windows (CASET/RASET/RAMWR) of one frame.
struct FrameTraffic {
  uint64_t bytes = 0;
  uint32_t windows = 0;
};

// A MIPI-DBI panel as a Display. The constructor resets and initializes the panel:
//   reset low 20 µs, high, 120 ms;  SWRESET, 5 ms (120 ms without a reset line: the panel may be awake);
//   MADCTL (rotation, BGR); INVON or INVOFF; the type's table (SLPOUT 120 ms, COLMOD 16 bpp, ..., DISPON).
// Delays go through `sleep`, so tests record them instead of waiting.
//
// Partial updates work band by band: band() compares the band's rows with the same rows of the previous frame, kept
// in RAM (width × height × 2 bytes, 150 KiB for 320 × 240), and sends the changed rectangles at once:
//   - per row, the changed runs of pixels; runs whose gap costs less to resend (2 bytes a pixel) than a new window
//     (window_bytes) are joined;
//   - runs on consecutive rows join the open rectangle whose bounding box grows the least when that growth costs
//     no more bytes than a window of their own; a rectangle ends on the first row that does not extend it;
//   - each rectangle is one CASET/RASET/RAMWR and its pixels.
// Rectangles end at band boundaries (a boundary costs at most one window per rectangle crossing it); with the whole
// frame in one band (the scene's band_height 0) the rectangles are the frame's. The first frame, and every frame
// with partial off, is sent whole through one window that runs on across the bands.
class PanelDisplay : public Display {
 public:
  // A window costs 3 command bytes (CASET, RASET, RAMWR) and 8 parameter bytes, with D/C switched 5 times.
  static constexpr int window_bytes = 3 + 8;

  PanelDisplay(const PanelType& type, const PanelOptions& options, std::unique_ptr<SpiBus> bus, PanelLines lines,
               SleepFn sleep = sleep_for);
  ~PanelDisplay() override;
  PanelDisplay(const PanelDisplay&) = delete;
  PanelDisplay& operator=(const PanelDisplay&) = delete;

  int32_t width() const override { return width_; }
  int32_t height() const override { return height_; }
  PixelFormat format() const override { return PixelFormat::rgb565_be; }

  void band(const Band& band) override;
  void end_frame() override;
  // "N bytes/frame (full frame M, N/M), W windows/frame": the means over the frames since the previous report().
  std::string report() const override;

  const FrameTraffic& last_frame() const { return last_; }
  uint64_t full_frame_bytes() const { return uint64_t(window_bytes) + 2 * uint64_t(width_) * uint64_t(height_); }

 private:
  struct Span {
    int32_t x0, x1;  // [x0, x1)
  };
  struct Rect {
    int32_t x0, x1, y0, y1;  // [x0, x1) × [y0, y1)
  };

  void send_whole(const Band& band);
  void send_changes(const Band& band);
  void find_runs(const uint8_t* now, const uint8_t* before);
  void send_rect(const Rect& r, const Band& band);
  void send_rows(const Band& band, const Rect& r);
  void window(int32_t x0, int32_t y0, int32_t x1, int32_t y1);  // inclusive, visible coordinates
  void command(uint8_t cmd, std::initializer_list<uint8_t> params = {});
  void command(uint8_t cmd, const uint8_t* params, size_t n);
  void pixels(const uint8_t* data, size_t n);
  void flush();
  void write(bool dc, const uint8_t* data, size_t n);

  std::unique_ptr<SpiBus> bus_;
  PanelLines lines_;
  SleepFn sleep_;
  PanelOrientation orientation_;
  int32_t width_ = 0, height_ = 0;
  bool partial_ = true, blank_on_exit_ = true;

  int dc_ = -1;  // the D/C level last set, -1 before the first
  std::vector<uint8_t> staging_;  // pixel bytes not yet written: small pieces are gathered into one transfer
  size_t staged_ = 0;

  std::vector<uint8_t> previous_;  // what the panel shows: width × height rgb565_be (kept with partial updates on)
  bool whole_ = true;              // this frame goes whole (the first, or partial updates off)
  int32_t whole_next_row_ = -1;    // the row the open whole-frame window continues at
  int32_t whole_rows_ = 0;         // rows sent whole this frame: all of them, in any order (band threads), is a frame
  bool backlight_on_ = false;
  std::vector<Span> runs_;
  std::vector<Rect> open_, growing_;

  FrameTraffic frame_, last_;
  mutable uint64_t report_bytes_ = 0, report_windows_ = 0, report_frames_ = 0;
};

// The wiring of a panel on a Linux board: spidev and BCM GPIO numbers on one chip (-1: not connected).
struct PanelWiring {
  SpiConfig spi;
  std::string gpio_chip = "gpiochip0";
  int dc = 24, reset = 25, backlight = 18;
};

// Requests a GPIO output line at an initial level; throws DisplayError (GpioChip::request_output, or a test's).
using RequestLine = std::function<std::unique_ptr<OutputLine>(unsigned line, bool initial)>;

// The connected lines of `wiring`, requested in the order D/C (low), reset (high, not resetting), backlight (off).
// A request that fails throws, and the lines already requested are released on the way out.
PanelLines request_panel_lines(const PanelWiring& wiring, const RequestLine& request);

// Opens the SPI device and the GPIO lines and initializes the panel. Throws DisplayError; what was opened by then is
// closed and released again.
std::unique_ptr<PanelDisplay> open_panel(const PanelType& type, const PanelOptions& options,
                                         const PanelWiring& wiring);

}  // namespace fixel::platform
