// SPDX-License-Identifier: MIT
// Panel emulator: a MIPI-DBI controller decoding the bytes a driver sends (each byte with the D/C level of its
// transfer) into its RAM, and the image a viewer of the module sees.
//
// The emulator knows a module by its physical facts (PanelModule): the controller's RAM, which RAM cells the glass
// shows and in which direction, the glass's subpixel order and whether it is IPS. It addresses RAM as the
// datasheets' "memory data access control" describes (ST7735R datasheet 9.11, ST7789 and ILI9341 alike): the column
// counter runs over CASET's range and the row counter over RASET's; MV sends the column counter to the RAM row
// and the row counter to the RAM column; MX then mirrors the RAM column, MY the RAM row; pixels outside RAM are
// ignored. None of this is taken from the driver's rotation tables, so a wrong MADCTL or offset shows as a wrong image.
//
// Timing is checked against the datasheets' rules, on a clock (in ns) advanced by sleep() only: by the recorded
// sleeps, or by a record's real elapsed time (the time the bytes take on the wire is not counted, so the checks are
// on the safe side): a reset pulse is at least 10 µs low;
// no command within 5 ms of a reset, SWRESET or SLPOUT; no SLPOUT within 120 ms of a hardware reset, or of a SWRESET
// sent while awake; no SLPIN within 120 ms of SLPOUT. A hardware reset and SWRESET restore the registers' defaults;
// RAM after power-on and a hardware reset holds noise, so a pixel the driver never wrote shows.
#pragma once
#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "panel.h"

namespace fixel::test {

struct PanelModule {
  const char* name;                                  // the panel type it is
  int ram_width, ram_height;                         // the controller's RAM, columns × rows
  int glass_x, glass_y, glass_width, glass_height;   // the RAM cells the glass shows
  bool mirror_x, mirror_y;  // the glass's column 0 shows RAM column glass_x + glass_width - 1 (rows likewise)
  bool bgr_glass;           // subpixels B, G, R: the controller's BGR bit gives true colours
  bool ips;                 // normally black: colours are true with INVON
};

// The modules the panel types are for, as sold: facts about the hardware, not about the driver.
inline constexpr PanelModule panel_modules[] = {
    {"ili9341", 240, 320, 0, 0, 240, 320, true, false, true, false},
    {"st7789", 240, 320, 0, 0, 240, 320, false, false, false, true},
    {"st7789-240x240", 240, 320, 0, 0, 240, 240, false, false, false, true},
    {"st7735r-redtab", 128, 160, 0, 0, 128, 160, true, true, true, false},
    {"st7735r-greentab", 132, 162, 2, 1, 128, 160, true, true, true, false},
};

inline const PanelModule& panel_module(std::string_view name) {
  for (const PanelModule& m : panel_modules)
    if (m.name == name) return m;
  throw std::invalid_argument("no emulated module " + std::string(name));
}

class PanelEmulator {
 public:
  struct Command {
    int64_t time_us;
    uint8_t code;
    std::vector<uint8_t> params;  // for RAMWR: empty (the pixels go to RAM)
  };

  explicit PanelEmulator(const PanelModule& module) : m_(module), ram_(size_t(module.ram_width * module.ram_height)) {
    fill_noise();
    defaults();
  }

  // Inputs: time passing, the reset and backlight lines, bytes on the bus.
  void sleep(std::chrono::nanoseconds d) { now_ += d.count(); }
  void reset_line(bool high) {
    if (high == reset_high_) return;
    reset_high_ = high;
    if (!high) {
      reset_low_at_ = now_;
      return;
    }
    if (now_ - reset_low_at_ < 10'000) {
      error("reset pulse of " + us(now_ - reset_low_at_) + " µs is under 10 µs");
      return;
    }
    end_command();
    fill_noise();
    defaults();
    ++hardware_resets_;
    busy_until_ = now_ + 5'000'000;
    slpout_not_before_ = now_ + 120'000'000;
  }
  void backlight_line(bool high) { backlight_ = high; }
  void receive(const uint8_t* data, size_t n, bool dc) {
    if (!reset_high_) {
      error("bytes sent while reset is held low");
      return;
    }
    for (size_t i = 0; i < n; ++i) {
      if (dc)
        parameter(data[i]);
      else
        begin_command(data[i]);
    }
  }

  // What the viewer sees with the module turned `rotation` degrees counter-clockwise: rgb565 words row by row
  // (red in bits 15..11), empty while the panel shows nothing (asleep, display off or backlight off).
  std::vector<uint16_t> view(int rotation) const { return showing() ? glass(rotation) : std::vector<uint16_t>{}; }

  // What the glass shows of RAM, as view() does, whether lit or not: a blanked panel still holds its last frame.
  std::vector<uint16_t> glass(int rotation) const {
    const int gw = m_.glass_width, gh = m_.glass_height;
    const bool quarter = rotation == 90 || rotation == 270;
    const int w = quarter ? gh : gw, h = quarter ? gw : gh;
    std::vector<uint16_t> out(size_t(w * h));
    for (int vy = 0; vy < h; ++vy)
      for (int vx = 0; vx < w; ++vx) {
        int gc = vx, gr = vy;  // the glass cell under the viewer's pixel
        if (rotation == 90) gc = gw - 1 - vy, gr = vx;
        if (rotation == 180) gc = gw - 1 - vx, gr = gh - 1 - vy;
        if (rotation == 270) gc = vy, gr = gh - 1 - vx;
        const int col = m_.glass_x + (m_.mirror_x ? gw - 1 - gc : gc);
        const int row = m_.glass_y + (m_.mirror_y ? gh - 1 - gr : gr);
        out[size_t(vy) * size_t(w) + size_t(vx)] = seen(ram(col, row));
      }
    return out;
  }

  bool showing() const { return awake_ && display_on_ && backlight_; }
  bool awake() const { return awake_; }
  bool display_on() const { return display_on_; }
  bool backlight() const { return backlight_; }
  bool inverted() const { return inversion_; }
  uint8_t madctl() const { return madctl_; }
  uint8_t colmod() const { return colmod_; }
  int hardware_resets() const { return hardware_resets_; }
  uint64_t pixels_written() const { return pixels_written_; }
  uint16_t ram(int col, int row) const { return ram_[size_t(row) * size_t(m_.ram_width) + size_t(col)]; }
  int64_t now_us() const { return now_ / 1000; }
  const std::vector<Command>& commands() const { return commands_; }
  const std::vector<std::string>& errors() const { return errors_; }

 private:
  static constexpr uint8_t swreset = 0x01, slpin = 0x10, slpout = 0x11, noron = 0x13, invoff = 0x20, invon = 0x21,
                           dispoff = 0x28, dispon = 0x29, caset = 0x2A, raset = 0x2B, ramwr = 0x2C, madctl_cmd = 0x36,
                           colmod_cmd = 0x3A, nop = 0x00;
  static constexpr uint8_t my = 0x80, mx = 0x40, mv = 0x20, bgr = 0x08;

  void error(const std::string& what) {
    if (errors_.size() < 50) errors_.push_back("t=" + us(now_) + " µs: " + what);
  }
  static std::string us(int64_t ns) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3f", double(ns) * 1e-3);
    return text;
  }
  static std::string hex(uint8_t v) {
    char text[8];
    std::snprintf(text, sizeof text, "0x%02X", v);
    return text;
  }

  void fill_noise() {
    uint32_t s = 0x9E3779B9u + uint32_t(hardware_resets_) * 7919u;
    for (uint16_t& p : ram_) {
      s = s * 1664525u + 1013904223u;
      p = uint16_t(s >> 16);
    }
  }
  void defaults() {
    awake_ = false;
    display_on_ = false;
    inversion_ = false;
    madctl_ = 0;
    colmod_ = 0x66;  // 18 bits per pixel until COLMOD says otherwise
    xs_ = 0, xe_ = m_.ram_width - 1, ys_ = 0, ye_ = m_.ram_height - 1;
    current_ = -1;
  }

  void begin_command(uint8_t code) {
    end_command();
    if (now_ < busy_until_)
      error("command " + hex(code) + " " + us(busy_until_ - now_) + " µs too early after reset/SLPOUT");
    if (code == slpout && now_ < slpout_not_before_)
      error("SLPOUT " + us(slpout_not_before_ - now_) + " µs too early");
    if (code == slpin && now_ < slpin_not_before_) error("SLPIN within 120 ms of SLPOUT");
    commands_.push_back({now_ / 1000, code, {}});
    switch (code) {
      case swreset:
        if (awake_) slpout_not_before_ = now_ + 120'000'000;
        defaults();
        busy_until_ = now_ + 5'000'000;
        break;
      case slpout:
        awake_ = true;
        busy_until_ = now_ + 5'000'000;
        slpin_not_before_ = now_ + 120'000'000;
        break;
      case slpin: awake_ = false; break;
      case invoff: inversion_ = false; break;
      case invon: inversion_ = true; break;
      case dispoff: display_on_ = false; break;
      case dispon: display_on_ = true; break;
      case ramwr:
        if ((colmod_ & 0x07) != 0x05) error("RAMWR before COLMOD selects 16 bits per pixel");
        col_ = xs_;
        row_ = ys_;
        break;
      default: break;
    }
    current_ = code;
    params_.clear();
  }

  // Parameter counts of the commands the emulator interprets; others (power, gamma, ...) take any.
  static int expected_params(int code) {
    switch (code) {
      case caset:
      case raset: return 4;
      case madctl_cmd:
      case colmod_cmd: return 1;
      case nop:
      case swreset:
      case slpin:
      case slpout:
      case noron:
      case invoff:
      case invon:
      case dispoff:
      case dispon: return 0;
      default: return -1;
    }
  }

  void end_command() {
    if (current_ < 0) return;
    const int expected = expected_params(current_);
    if (current_ == ramwr && !params_.empty()) error("RAMWR ended in the middle of a pixel");
    if (expected >= 0 && int(params_.size()) != expected)
      error("command " + hex(uint8_t(current_)) + " got " + std::to_string(params_.size()) + " parameters, wants " +
            std::to_string(expected));
    if (current_ != ramwr) commands_.back().params = params_;
    current_ = -1;
  }

  void parameter(uint8_t b) {
    if (current_ < 0) {
      error("data byte with no command");
      return;
    }
    params_.push_back(b);
    if (current_ == ramwr) {
      if (params_.size() == 2) {
        pixel(uint16_t(params_[0] << 8 | params_[1]));
        params_.clear();
      }
      return;
    }
    // Act on the last expected parameter; extra ones are reported when the command ends.
    if (int(params_.size()) != expected_params(current_)) return;
    switch (current_) {
      case caset:
      case raset: {
        const int first = params_[0] << 8 | params_[1], last = params_[2] << 8 | params_[3];
        if (first > last) error(hex(uint8_t(current_)) + " start " + std::to_string(first) + " after end");
        (current_ == caset ? xs_ : ys_) = first;
        (current_ == caset ? xe_ : ye_) = last;
        break;
      }
      case madctl_cmd: madctl_ = params_[0]; break;
      case colmod_cmd: colmod_ = params_[0]; break;
      default: break;
    }
  }

  void pixel(uint16_t word) {
    int col = (madctl_ & mv) ? row_ : col_;
    int row = (madctl_ & mv) ? col_ : row_;
    if (madctl_ & mx) col = m_.ram_width - 1 - col;
    if (madctl_ & my) row = m_.ram_height - 1 - row;
    if (col < 0 || col >= m_.ram_width || row < 0 || row >= m_.ram_height)
      error("pixel outside RAM at counters (" + std::to_string(col_) + ", " + std::to_string(row_) + ")");
    else
      ram_[size_t(row) * size_t(m_.ram_width) + size_t(col)] = word;
    ++pixels_written_;
    if (++col_ > xe_) {
      col_ = xs_;
      if (++row_ > ye_) row_ = ys_;
    }
  }

  uint16_t seen(uint16_t word) const {
    if (bool(madctl_ & bgr) != m_.bgr_glass)  // red data lights blue subpixels and the other way round
      word = uint16_t((word & 0x07E0) | (word >> 11) | ((word & 0x1F) << 11));
    if (inversion_ != m_.ips) word = uint16_t(~word);
    return word;
  }

  PanelModule m_;
  std::vector<uint16_t> ram_;
  int64_t now_ = 0;  // ns
  bool reset_high_ = true;
  int64_t reset_low_at_ = 0;
  int64_t busy_until_ = 0, slpout_not_before_ = 0, slpin_not_before_ = 0;
  bool backlight_ = false, awake_ = false, display_on_ = false, inversion_ = false;
  uint8_t madctl_ = 0, colmod_ = 0x66;
  int xs_ = 0, xe_ = 0, ys_ = 0, ye_ = 0, col_ = 0, row_ = 0;
  int current_ = -1;
  std::vector<uint8_t> params_;
  std::vector<Command> commands_;
  std::vector<std::string> errors_;
  int hardware_resets_ = 0;
  uint64_t pixels_written_ = 0;
};

// A panel on the test bench: the emulator behind a recording SpiBus and recording OutputLines, a recording sleep,
// and a log of every event in order, the lines' releases included. It must outlive the PanelDisplay using its bus
// and lines.
class PanelBench {
 public:
  enum class Line { dc, reset, backlight };
  struct Event {
    enum Kind { line, sleep, transfer, release } kind;
    Line which = Line::dc;  // for line and release events
    int64_t value = 0;      // line level, sleep µs, or transfer bytes
    bool dc = false;        // the D/C level of a transfer
    uint8_t first = 0;      // the first byte of a transfer
  };

  explicit PanelBench(const PanelModule& module, size_t max_transfer = 4096)
      : emulator(module), max_transfer_(max_transfer) {}

  std::unique_ptr<platform::SpiBus> bus() { return std::make_unique<Bus>(*this); }
  // One line, as GpioChip::request_output gives it: held until the OutputLine is destroyed.
  std::unique_ptr<platform::OutputLine> line(Line which) { return std::make_unique<Output>(*this, which); }
  platform::PanelLines lines(bool with_reset = true, bool with_backlight = true) {
    platform::PanelLines l;
    l.dc = line(Line::dc);
    if (with_reset) l.reset = line(Line::reset);
    if (with_backlight) l.backlight = line(Line::backlight);
    return l;
  }
  // Lines of that kind requested and not yet released.
  int held(Line which) const { return held_[size_t(which)]; }
  platform::SleepFn sleeper() {
    return [this](std::chrono::microseconds d) {
      events.push_back({Event::sleep, Line::dc, d.count(), false, 0});
      emulator.sleep(d);
    };
  }

  PanelEmulator emulator;
  std::vector<Event> events;
  std::function<void()> on_transfer;  // run after each transfer has reached the emulator
  size_t largest_transfer = 0;
  uint64_t bytes = 0;
  int bad_transfers = 0;  // empty, or over max_transfer

 private:
  struct Bus : platform::SpiBus {
    explicit Bus(PanelBench& b) : bench(b) {}
    void transfer(const uint8_t* data, size_t n) override {
      bench.largest_transfer = std::max(bench.largest_transfer, n);
      if (n > bench.max_transfer_ || n == 0) ++bench.bad_transfers;
      bench.bytes += n;
      bench.events.push_back({Event::transfer, Line::dc, int64_t(n), bench.dc_, n ? data[0] : uint8_t(0)});
      bench.emulator.receive(data, n, bench.dc_);
      if (bench.on_transfer) bench.on_transfer();
    }
    size_t max_transfer() const override { return bench.max_transfer_; }
    PanelBench& bench;
  };
  struct Output : platform::OutputLine {
    Output(PanelBench& b, Line l) : bench(b), which(l) { ++bench.held_[size_t(which)]; }
    ~Output() override {
      --bench.held_[size_t(which)];
      bench.events.push_back({Event::release, which, 0, false, 0});
    }
    Output(const Output&) = delete;
    Output& operator=(const Output&) = delete;
    void set(bool high) override {
      bench.events.push_back({Event::line, which, high, false, 0});
      if (which == Line::dc) bench.dc_ = high;
      if (which == Line::reset) bench.emulator.reset_line(high);
      if (which == Line::backlight) bench.emulator.backlight_line(high);
    }
    PanelBench& bench;
    Line which;
  };

  size_t max_transfer_;
  bool dc_ = false;
  std::array<int, 3> held_{};
};

}  // namespace fixel::test
