// SPDX-License-Identifier: MIT
// MIPI-DBI panel driver: reset and init, windowed writes, and per-frame partial updates (panel.h explains them).
#include "panel.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace fixel::platform {

void sleep_for(std::chrono::microseconds duration) { std::this_thread::sleep_for(duration); }

namespace {

using std::chrono::milliseconds;

constexpr uint8_t high_byte(int32_t v) { return uint8_t(v >> 8); }
constexpr uint8_t low_byte(int32_t v) { return uint8_t(v & 0xFF); }

// A gap of g unchanged pixels costs 2g bytes to resend; a new window costs window_bytes. Join while 2g < that.
constexpr int32_t join_gap = (PanelDisplay::window_bytes - 1) / 2;

}  // namespace

PanelDisplay::PanelDisplay(const PanelType& type, const PanelOptions& options, std::unique_ptr<SpiBus> bus,
                           PanelLines lines, SleepFn sleep)
    : bus_(std::move(bus)),
      lines_(std::move(lines)),
      sleep_(std::move(sleep)),
      partial_(options.partial),
      blank_on_exit_(options.blank_on_exit) {
  const std::string name = type.name;
  if (!bus_ || !lines_.dc || !sleep_) throw std::invalid_argument(name + ": a panel needs an SPI bus and a D/C line");
  const int r = options.rotation;
  if (r < 0 || r > 270 || r % 90 != 0)
    throw DisplayError(name + ": rotation " + std::to_string(r) + " is not 0, 90, 180 or 270");
  orientation_ = type.orientations[size_t(r / 90)];
  const bool quarter = r == 90 || r == 270;
  width_ = quarter ? type.height : type.width;
  height_ = quarter ? type.width : type.height;
  if (partial_) {
    previous_.resize(2 * size_t(width_) * size_t(height_));
    // A row has fewer than width runs, and each rectangle holds one at least: sized once, frames allocate nothing
    // (tests/test_soak.cpp found them growing at frames 75 and 281 of an animation).
    runs_.reserve(size_t(width_));
    open_.reserve(size_t(width_));
    growing_.reserve(size_t(width_));
  }
  staging_.resize(std::max<size_t>(bus_->max_transfer(), 1));

  if (lines_.backlight) lines_.backlight->set(false);
  if (lines_.reset) {
    lines_.reset->set(false);
    sleep_(std::chrono::microseconds(20));  // at least 10 µs low is a reset; shorter pulses may be ignored
    lines_.reset->set(true);
    sleep_(milliseconds(120));  // reset cancel: the panel loads its defaults
  }
  command(dcs::swreset);
  // After a hardware reset the panel is asleep and needs 5 ms; without one it may have been awake, and SLPOUT must
  // then wait 120 ms after SWRESET.
  sleep_(milliseconds(lines_.reset ? 5 : 120));
  command(dcs::madctl, {uint8_t(orientation_.madctl | (options.bgr.value_or(type.bgr) ? madctl::bgr : 0))});
  command(options.invert.value_or(type.invert) ? dcs::invon : dcs::invoff);
  for (const PanelInit& step : type.init) {
    command(step.command, step.params.data(), step.count);
    if (step.delay_ms) sleep_(milliseconds(step.delay_ms));
  }
  frame_ = {};  // the init sequence is not a frame's traffic
}

PanelDisplay::~PanelDisplay() {
  if (!blank_on_exit_) return;
  try {
    if (lines_.backlight) lines_.backlight->set(false);
    command(dcs::dispoff);
  } catch (...) {
    // A destructor must not throw; a panel that cannot be reached keeps showing its last frame.
  }
}

void PanelDisplay::band(const Band& band) {
  const Target& t = *band.color;
  if (t.format != PixelFormat::rgb565_be || t.width != width_ || band.y_begin < 0 || band.y_end > height_ ||
      band.y_begin >= band.y_end)
    throw std::invalid_argument("panel: a band must be rgb565_be rows of the panel's width " + std::to_string(width_) +
                                " within its height " + std::to_string(height_));
  if (whole_)
    send_whole(band);
  else
    send_changes(band);
  if (!partial_) return;
  const size_t row_bytes = 2 * size_t(width_);
  for (int32_t y = band.y_begin; y < band.y_end; ++y)
    std::memcpy(previous_.data() + size_t(y) * row_bytes, t.pixels + size_t(y - band.y_begin) * size_t(t.stride),
                row_bytes);
}

void PanelDisplay::end_frame() {
  flush();
  if (whole_ && whole_rows_ == height_) {
    whole_ = !partial_;  // the panel holds a complete frame: from now on only changes need to go
    if (lines_.backlight && !backlight_on_) {
      lines_.backlight->set(true);
      backlight_on_ = true;
    }
  }
  whole_next_row_ = -1;
  whole_rows_ = 0;
  last_ = frame_;
  report_bytes_ += frame_.bytes;
  report_windows_ += frame_.windows;
  ++report_frames_;
  frame_ = {};
}

std::string PanelDisplay::report() const {
  if (report_frames_ == 0) return {};
  const double frames = double(report_frames_);
  const double mean = double(report_bytes_) / frames;
  char text[160];
  std::snprintf(text, sizeof text, "%.0f bytes/frame (full frame %llu, %.3f), %.1f windows/frame", mean,
                static_cast<unsigned long long>(full_frame_bytes()), mean / double(full_frame_bytes()),
                double(report_windows_) / frames);
  report_bytes_ = report_windows_ = report_frames_ = 0;
  return text;
}

void PanelDisplay::send_whole(const Band& band) {
  if (band.y_begin != whole_next_row_) window(0, band.y_begin, width_ - 1, height_ - 1);
  whole_next_row_ = band.y_end;
  whole_rows_ += band.y_end - band.y_begin;
  send_rows(band, {0, width_, band.y_begin, band.y_end});
}

void PanelDisplay::send_changes(const Band& band) {
  const Target& t = *band.color;
  const size_t row_bytes = 2 * size_t(width_);
  open_.clear();  // rectangles reaching the previous row, still able to grow
  for (int32_t y = band.y_begin; y < band.y_end; ++y) {
    find_runs(t.pixels + size_t(y - band.y_begin) * size_t(t.stride), previous_.data() + size_t(y) * row_bytes);
    growing_.clear();  // rectangles reaching this row
    for (const Span& s : runs_) {
      // The cheapest home for the run: a window of its own, or the bounding box of an open or growing rectangle.
      int64_t best = window_bytes + 2 * int64_t(s.x1 - s.x0);
      std::vector<Rect>* home = nullptr;
      size_t index = 0;
      const auto consider = [&](std::vector<Rect>& rects, bool adds_row) {
        for (size_t i = 0; i < rects.size(); ++i) {
          const Rect& r = rects[i];
          const int64_t h = r.y1 - r.y0, w = r.x1 - r.x0;
          const int64_t union_w = std::max(r.x1, s.x1) - std::min(r.x0, s.x0);
          const int64_t cost = 2 * (adds_row ? union_w * (h + 1) - w * h : (union_w - w) * h);
          if (cost <= best) {
            best = cost;
            home = &rects;
            index = i;
          }
        }
      };
      consider(open_, true);
      consider(growing_, false);
      if (!home) {
        growing_.push_back({s.x0, s.x1, y, y + 1});
        continue;
      }
      Rect r = (*home)[index];
      r.x0 = std::min(r.x0, s.x0);
      r.x1 = std::max(r.x1, s.x1);
      r.y1 = y + 1;
      if (home == &growing_) {
        growing_[index] = r;
      } else {
        open_[index] = open_.back();
        open_.pop_back();
        growing_.push_back(r);
      }
    }
    for (const Rect& r : open_) send_rect(r, band);  // not extended to this row: finished
    std::swap(open_, growing_);
  }
  for (const Rect& r : open_) send_rect(r, band);
}

void PanelDisplay::find_runs(const uint8_t* now, const uint8_t* before) {
  runs_.clear();
  if (std::memcmp(now, before, 2 * size_t(width_)) == 0) return;
  for (int32_t x = 0; x < width_; ++x) {
    if (now[2 * x] == before[2 * x] && now[2 * x + 1] == before[2 * x + 1]) continue;
    if (!runs_.empty() && x - runs_.back().x1 <= join_gap)
      runs_.back().x1 = x + 1;
    else
      runs_.push_back({x, x + 1});
  }
}

void PanelDisplay::send_rect(const Rect& r, const Band& band) {
  window(r.x0, r.y0, r.x1 - 1, r.y1 - 1);
  send_rows(band, r);
}

void PanelDisplay::send_rows(const Band& band, const Rect& r) {
  const Target& t = *band.color;
  const size_t span = 2 * size_t(r.x1 - r.x0);
  const uint8_t* first = t.pixels + size_t(r.y0 - band.y_begin) * size_t(t.stride) + 2 * size_t(r.x0);
  if (size_t(t.stride) == span) {  // whole rows, back to back: one piece, sent from the band itself
    pixels(first, span * size_t(r.y1 - r.y0));
    return;
  }
  for (int32_t y = r.y0; y < r.y1; ++y) pixels(first + size_t(y - r.y0) * size_t(t.stride), span);
}

void PanelDisplay::window(int32_t x0, int32_t y0, int32_t x1, int32_t y1) {
  const int32_t xs = x0 + orientation_.x_offset, xe = x1 + orientation_.x_offset;
  const int32_t ys = y0 + orientation_.y_offset, ye = y1 + orientation_.y_offset;
  command(dcs::caset, {high_byte(xs), low_byte(xs), high_byte(xe), low_byte(xe)});
  command(dcs::raset, {high_byte(ys), low_byte(ys), high_byte(ye), low_byte(ye)});
  command(dcs::ramwr);
  ++frame_.windows;
}

void PanelDisplay::command(uint8_t cmd, std::initializer_list<uint8_t> params) {
  command(cmd, params.begin(), params.size());
}

void PanelDisplay::command(uint8_t cmd, const uint8_t* params, size_t n) {
  flush();
  write(false, &cmd, 1);
  if (n) write(true, params, n);
}

void PanelDisplay::pixels(const uint8_t* data, size_t n) {
  const size_t capacity = staging_.size();
  if (staged_ > 0) {
    const size_t take = std::min(n, capacity - staged_);
    std::memcpy(staging_.data() + staged_, data, take);
    staged_ += take;
    data += take;
    n -= take;
    if (staged_ < capacity) return;
    flush();
  }
  // Long pieces go straight from the caller's memory; only a short tail is kept to gather with what follows.
  const size_t direct = n - n % capacity;
  if (direct) write(true, data, direct);
  std::memcpy(staging_.data(), data + direct, n - direct);
  staged_ = n - direct;
}

void PanelDisplay::flush() {
  if (staged_ == 0) return;
  write(true, staging_.data(), staged_);
  staged_ = 0;
}

void PanelDisplay::write(bool dc, const uint8_t* data, size_t n) {
  if (dc_ != int(dc)) {
    lines_.dc->set(dc);
    dc_ = int(dc);
  }
  const size_t max = std::max<size_t>(bus_->max_transfer(), 1);
  for (size_t done = 0; done < n; done += max) bus_->transfer(data + done, std::min(max, n - done));
  frame_.bytes += n;
}

PanelLines request_panel_lines(const PanelWiring& wiring, const RequestLine& request) {
  PanelLines lines;  // owns each line as soon as it is requested, so a throw releases those before it
  if (wiring.dc >= 0) lines.dc = request(unsigned(wiring.dc), false);
  if (wiring.reset >= 0) lines.reset = request(unsigned(wiring.reset), true);
  if (wiring.backlight >= 0) lines.backlight = request(unsigned(wiring.backlight), false);
  return lines;
}

std::unique_ptr<PanelDisplay> open_panel(const PanelType& type, const PanelOptions& options,
                                         const PanelWiring& wiring) {
  if (wiring.dc < 0) throw DisplayError(std::string(type.name) + ": the D/C line is required");
  auto bus = std::make_unique<SpidevBus>(wiring.spi);
  GpioChip chip(wiring.gpio_chip);
  PanelLines lines = request_panel_lines(
      wiring, [&chip](unsigned line, bool initial) { return chip.request_output(line, initial); });
  return std::make_unique<PanelDisplay>(type, options, std::move(bus), std::move(lines));
}

}  // namespace fixel::platform
