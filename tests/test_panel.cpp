// SPDX-License-Identifier: MIT
// SPI panels end to end: scenes rendered in rgb565_be go through PanelDisplay over a recording bus and recording
// lines into the panel emulator, whose viewer image must equal the render pixel for pixel, for every panel type and
// rotation, for the first (whole) frame and for partial updates of an animation; the init sequence and its delays;
// the emulator's own addressing rules; the errors for devices that are missing or wrong; and the lines released
// again when opening a panel fails part-way.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "gpio.h"
#include "panel.h"
#include "panel_emulator.h"
#include "scene_fixture.h"
#include "scene_renderer.h"
#include "spi.h"
#include "temp_dir.h"

using namespace fixel;
using platform::DisplayError;
using platform::FrameImage;
using platform::PanelDisplay;
using platform::PanelOptions;
using platform::PanelType;
using test::PanelBench;
using test::PanelEmulator;
using test::TempDir;

namespace {

const PanelType& panel_type(const char* name) {
  const PanelType* t = platform::find_panel_type(name);
  REQUIRE(t != nullptr);
  return *t;
}

platform::Scene panel_scene(int32_t width, int32_t height, int band_height) {
  platform::Scene s = test::standard_scene();
  s.width = width;
  s.height = height;
  s.pixel_format = "rgb565_be";
  s.band_height = band_height;
  s.background = {0.12, 0.2, 0.35};
  return s;
}

// A spinning, tilted torus on the static background: its silhouette and shading change from frame to frame.
platform::Scene animation_scene(int32_t width, int32_t height, int band_height) {
  platform::Scene s = panel_scene(width, height, band_height);
  s.objects[0].model.translate = {0, 0, -3.5};
  s.objects[0].model.rotate_degrees = {60, 0, 0};
  s.objects[0].spin_y_degrees = 6;
  s.frames = 20;
  return s;
}

// Each band goes to the panel, and into `frame`: what the panel should now show.
struct Tee {
  PanelDisplay* display;
  FrameImage* frame;
};

void tee_band(void* user, const Band& band) {
  const Tee& tee = *static_cast<Tee*>(user);
  const size_t row = size_t(tee.frame->stride);
  for (int32_t y = band.y_begin; y < band.y_end; ++y)
    std::memcpy(tee.frame->pixels.data() + size_t(y) * row,
                band.color->pixels + size_t(y - band.y_begin) * size_t(band.color->stride), row);
  tee.display->band(band);
}

// Renders frame `n` through the panel; returns the frame as rgb565 words (red in bits 15..11).
std::vector<uint16_t> show(platform::SceneRenderer& renderer, PanelDisplay& display, int n) {
  FrameImage frame;
  frame.width = display.width();
  frame.height = display.height();
  frame.stride = 2 * frame.width;
  frame.format = PixelFormat::rgb565_be;
  frame.pixels.assign(size_t(frame.stride) * size_t(frame.height), 0);
  Tee tee{&display, &frame};
  display.begin_frame();
  REQUIRE(renderer.render(n, tee_band, &tee) == Status::ok);
  display.end_frame();
  REQUIRE(renderer.stats().pixels_written > 1000);  // the mesh is on screen
  std::vector<uint16_t> words(size_t(frame.width) * size_t(frame.height));
  for (size_t i = 0; i < words.size(); ++i) words[i] = uint16_t(frame.pixels[2 * i] << 8 | frame.pixels[2 * i + 1]);
  return words;
}

// Pixels that differ; every pixel when the sizes differ (an empty view: the panel shows nothing).
size_t mismatches(const std::vector<uint16_t>& seen, const std::vector<uint16_t>& rendered) {
  if (seen.size() != rendered.size()) return std::max(seen.size(), rendered.size());
  size_t n = 0;
  for (size_t i = 0; i < seen.size(); ++i) n += seen[i] != rendered[i];
  return n;
}

std::string first_error(const PanelEmulator& e) { return e.errors().empty() ? "" : e.errors().front(); }

PanelOptions rotated(int rotation) {
  PanelOptions o;
  o.rotation = rotation;
  return o;
}

const int rotations[] = {0, 90, 180, 270};

}  // namespace

TEST_CASE("every panel type shows the rendered frame at every rotation") {
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(3, 1.0));
  for (const PanelType& type : platform::panel_types()) {
    for (const int rotation : rotations) {
      INFO(type.name << " at rotation " << rotation);
      PanelBench bench(test::panel_module(type.name));
      PanelDisplay display(type, rotated(rotation), bench.bus(), bench.lines(), bench.sleeper());
      const bool quarter = rotation == 90 || rotation == 270;
      REQUIRE(display.width() == (quarter ? type.height : type.width));
      REQUIRE(display.height() == (quarter ? type.width : type.height));
      REQUIRE(display.format() == PixelFormat::rgb565_be);
      platform::SceneRenderer renderer(panel_scene(display.width(), display.height(), 48), sphere.view(), "panel");
      const std::vector<uint16_t> rendered = show(renderer, display, 0);
      INFO("first emulator error: " << first_error(bench.emulator));
      REQUIRE(bench.emulator.errors().empty());
      REQUIRE(mismatches(bench.emulator.view(rotation), rendered) == 0);
      // The first frame goes whole, through one window across all the bands.
      REQUIRE(display.last_frame().windows == 1);
      REQUIRE(display.last_frame().bytes == display.full_frame_bytes());
      REQUIRE(bench.bad_transfers == 0);
    }
  }
}

TEST_CASE("a wrong rotation map, RAM offset, colour order or inversion shows in the emulator's image") {
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(3, 1.0));
  struct Case {
    const char* what;
    PanelType type;
    PanelOptions options;
  };
  PanelType swapped = panel_type("ili9341");
  std::swap(swapped.orientations[1], swapped.orientations[3]);
  PanelType unshifted = panel_type("st7789-240x240");
  unshifted.orientations[2].y_offset = 0;
  PanelType green_as_red = panel_type("st7735r-greentab");
  green_as_red.orientations = panel_type("st7735r-redtab").orientations;
  PanelOptions rgb = rotated(0);
  rgb.bgr = false;
  PanelOptions not_inverted = rotated(90);
  not_inverted.invert = false;
  const Case cases[] = {
      {"90 and 270 swapped", swapped, rotated(90)},
      {"240x240 at 180 without its 80-row offset", unshifted, rotated(180)},
      {"green tab without its offsets", green_as_red, rotated(0)},
      {"BGR glass driven as RGB", panel_type("ili9341"), rgb},
      {"IPS glass without INVON", panel_type("st7789"), not_inverted},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    PanelBench bench(test::panel_module(c.type.name));
    PanelDisplay display(c.type, c.options, bench.bus(), bench.lines(), bench.sleeper());
    platform::SceneRenderer renderer(panel_scene(display.width(), display.height(), 0), sphere.view(), "panel");
    const std::vector<uint16_t> rendered = show(renderer, display, 0);
    REQUIRE(mismatches(bench.emulator.view(c.options.rotation), rendered) > rendered.size() / 10);
  }
}

TEST_CASE("partial updates of an animation: every frame exact, far fewer bytes than whole frames") {
  const platform::BakedMeshFile torus = test::baked(host::make_torus(1.0, 0.35, 40, 20));
  for (const PanelType& type : platform::panel_types()) {
    // Over the 19 partial frames of each rotation: bytes sent, windows, and the bytes of the pixels that changed.
    uint64_t sent = 0, windows = 0, changed = 0, frames = 0, full = 0;
    for (const int rotation : rotations) {
      const int band_height = rotation % 180 == 0 ? 0 : 20;  // whole-frame rectangles, and rectangles cut by bands
      INFO(type.name << " at rotation " << rotation << ", band height " << band_height);
      PanelBench bench(test::panel_module(type.name));
      PanelDisplay display(type, rotated(rotation), bench.bus(), bench.lines(), bench.sleeper());
      platform::SceneRenderer renderer(animation_scene(display.width(), display.height(), band_height), torus.view(),
                                       "animation");
      full = display.full_frame_bytes();
      uint64_t reported = 0;
      std::vector<uint16_t> previous;
      for (int n = 0; n < 20; ++n) {
        INFO("frame " << n);
        const uint64_t before = bench.bytes;
        const std::vector<uint16_t> rendered = show(renderer, display, n);
        INFO("first emulator error: " << first_error(bench.emulator));
        REQUIRE(bench.emulator.errors().empty());
        REQUIRE(mismatches(bench.emulator.view(rotation), rendered) == 0);
        REQUIRE(display.last_frame().bytes == bench.bytes - before);  // the display counts what the bus carried
        reported += display.last_frame().bytes;
        if (n > 0) {
          REQUIRE(display.last_frame().bytes < full / 2);
          REQUIRE(display.last_frame().windows > 0);
          sent += display.last_frame().bytes;
          windows += display.last_frame().windows;
          changed += 2 * mismatches(previous, rendered);
          ++frames;
        }
        previous = rendered;
      }
      // report(): the mean of the frames since the previous report, the first (whole) frame included.
      const std::string report = display.report();
      INFO(report);
      char mean[32];
      std::snprintf(mean, sizeof mean, "%.0f", double(reported) / 20.0);
      REQUIRE(report.rfind(std::string(mean) + " bytes/frame (full frame " + std::to_string(full) + ", ", 0) == 0);
      REQUIRE(display.report().empty());
    }
    const double per_frame = double(sent) / double(frames);
    std::printf("%-17s partial: %6.0f bytes/frame in %5.1f windows (changed pixels %6.0f bytes), full frame %6llu, "
                "ratio %.3f\n",
                type.name, per_frame, double(windows) / double(frames), double(changed) / double(frames),
                static_cast<unsigned long long>(full), per_frame / double(full));
    REQUIRE(per_frame < 0.35 * double(full));
    // Joining runs and rows costs little over sending exactly the changed pixels (each with a window of its own
    // would cost 6.5 times as much).
    REQUIRE(double(sent) < 1.3 * double(changed));
  }
}

TEST_CASE("with partial updates off every frame goes whole, and small transfers still carry exact frames") {
  const platform::BakedMeshFile torus = test::baked(host::make_torus(1.0, 0.35, 40, 20));
  const PanelType& type = panel_type("st7789");
  PanelOptions whole = rotated(270);
  whole.partial = false;
  PanelBench bench(test::panel_module(type.name), 333);  // an odd limit: pieces end mid-pixel
  PanelDisplay display(type, whole, bench.bus(), bench.lines(), bench.sleeper());
  platform::SceneRenderer renderer(animation_scene(display.width(), display.height(), 7), torus.view(), "whole");
  for (int n = 0; n < 4; ++n) {
    const std::vector<uint16_t> rendered = show(renderer, display, n);
    INFO("frame " << n << ", first emulator error: " << first_error(bench.emulator));
    REQUIRE(bench.emulator.errors().empty());
    REQUIRE(mismatches(bench.emulator.view(270), rendered) == 0);
    REQUIRE(display.last_frame().bytes == display.full_frame_bytes());
    REQUIRE(display.last_frame().windows == 1);
  }
  REQUIRE(bench.largest_transfer == 333);
  REQUIRE(bench.bad_transfers == 0);
}

TEST_CASE("init: reset pulse, SWRESET, the table with its delays, backlight after the first frame, blank on exit") {
  const platform::BakedMeshFile sphere = test::baked(host::make_icosphere(3, 1.0));
  const PanelType& type = panel_type("ili9341");
  using Event = PanelBench::Event;
  using Line = PanelBench::Line;
  PanelBench bench(test::panel_module(type.name));
  {
    PanelDisplay display(type, rotated(90), bench.bus(), bench.lines(), bench.sleeper());
    const std::vector<Event>& e = bench.events;
    // Backlight off, reset low ≥ 10 µs, high, ≥ 120 ms, then the first byte: SWRESET, as a command.
    REQUIRE(e.size() > 6);
    CHECK((e[0].kind == Event::line && e[0].which == Line::backlight && e[0].value == 0));
    CHECK((e[1].kind == Event::line && e[1].which == Line::reset && e[1].value == 0));
    CHECK((e[2].kind == Event::sleep && e[2].value >= 10));
    CHECK((e[3].kind == Event::line && e[3].which == Line::reset && e[3].value == 1));
    CHECK((e[4].kind == Event::sleep && e[4].value >= 120'000));
    const auto first_transfer =
        std::find_if(e.begin(), e.end(), [](const Event& x) { return x.kind == Event::transfer; });
    REQUIRE(first_transfer != e.end());
    CHECK_FALSE(first_transfer->dc);
    CHECK(first_transfer->first == platform::dcs::swreset);

    const PanelEmulator& emu = bench.emulator;
    INFO("first emulator error: " << first_error(emu));
    REQUIRE(emu.errors().empty());
    REQUIRE(emu.hardware_resets() == 1);
    const std::vector<PanelEmulator::Command>& c = emu.commands();
    REQUIRE(c.size() == 3 + type.init.size());
    CHECK(c[0].code == platform::dcs::swreset);
    CHECK(c[1].time_us - c[0].time_us >= 5'000);
    CHECK(c[1].code == platform::dcs::madctl);
    CHECK(c[1].params == std::vector<uint8_t>{platform::madctl::mv | platform::madctl::bgr});
    CHECK(c[2].code == platform::dcs::invoff);
    for (size_t i = 0; i < type.init.size(); ++i) {
      const platform::PanelInit& step = type.init[i];
      CHECK(c[3 + i].code == step.command);
      CHECK(c[3 + i].params == std::vector<uint8_t>(step.params.begin(), step.params.begin() + step.count));
      if (step.command == platform::dcs::slpout) CHECK(c[4 + i].time_us - c[3 + i].time_us >= 120'000);
    }
    CHECK(c.back().code == platform::dcs::dispon);
    CHECK(emu.colmod() == 0x55);
    CHECK(emu.awake());
    CHECK(emu.display_on());
    CHECK_FALSE(emu.backlight());  // RAM holds noise until the first frame is in

    platform::SceneRenderer renderer(panel_scene(display.width(), display.height(), 0), sphere.view(), "panel");
    const std::vector<uint16_t> rendered = show(renderer, display, 0);
    REQUIRE(emu.backlight());
    const auto last_transfer =
        std::find_if(e.rbegin(), e.rend(), [](const Event& x) { return x.kind == Event::transfer; });
    const auto backlight_on = std::find_if(
        e.rbegin(), e.rend(), [](const Event& x) { return x.kind == Event::line && x.which == Line::backlight; });
    CHECK(backlight_on->value == 1);
    CHECK(backlight_on < last_transfer);  // reverse iterators: the backlight came on after the last pixels
    REQUIRE(mismatches(emu.view(90), rendered) == 0);
  }
  // Destroyed: backlight off and DISPOFF.
  CHECK_FALSE(bench.emulator.backlight());
  CHECK_FALSE(bench.emulator.display_on());
  CHECK(bench.emulator.commands().back().code == platform::dcs::dispoff);

  // A hardware reset restores the registers' defaults, and a new display starts afresh on the same panel.
  REQUIRE(bench.emulator.madctl() != 0);
  PanelOptions keep = rotated(0);
  keep.blank_on_exit = false;
  {
    PanelDisplay again(type, keep, bench.bus(), bench.lines(), bench.sleeper());
    REQUIRE(bench.emulator.hardware_resets() == 2);
    REQUIRE(bench.emulator.madctl() == (platform::madctl::mx | platform::madctl::bgr));
    platform::SceneRenderer renderer(panel_scene(again.width(), again.height(), 0), sphere.view(), "panel");
    const std::vector<uint16_t> rendered = show(renderer, again, 0);
    REQUIRE(mismatches(bench.emulator.view(0), rendered) == 0);
  }
  CHECK(bench.emulator.showing());  // blank_on_exit off: the last frame stays
  bench.emulator.reset_line(false);
  bench.emulator.sleep(std::chrono::microseconds(10));
  bench.emulator.reset_line(true);
  CHECK(bench.emulator.madctl() == 0);
  CHECK_FALSE(bench.emulator.awake());
  CHECK_FALSE(bench.emulator.display_on());
  CHECK(bench.emulator.colmod() == 0x66);
}

TEST_CASE("without a reset line SWRESET waits 120 ms, and a driver that does not wait is caught") {
  const PanelType& type = panel_type("st7789-240x240");
  {
    PanelBench bench(test::panel_module(type.name));
    PanelDisplay display(type, rotated(0), bench.bus(), bench.lines(false, false), bench.sleeper());
    const std::vector<PanelEmulator::Command>& c = bench.emulator.commands();
    REQUIRE(c.size() > 2);
    CHECK(c[0].code == platform::dcs::swreset);
    CHECK(c[1].time_us - c[0].time_us >= 120'000);
    CHECK(bench.emulator.hardware_resets() == 0);
    CHECK(bench.emulator.errors().empty());
    CHECK(bench.emulator.inverted());  // IPS: INVON by default
  }
  // Sleeping not at all: the reset pulse is too short. Sleeping only microseconds: the commands come too early.
  PanelBench hasty(test::panel_module(type.name));
  PanelDisplay no_sleep(type, rotated(0), hasty.bus(), hasty.lines(), [](std::chrono::microseconds) {});
  REQUIRE_FALSE(hasty.emulator.errors().empty());
  CHECK(hasty.emulator.errors().front().find("reset pulse") != std::string::npos);
  PanelBench rushed(test::panel_module(type.name));
  PanelDisplay short_sleeps(type, rotated(0), rushed.bus(), rushed.lines(), [&](std::chrono::microseconds d) {
    if (d.count() < 1000) rushed.emulator.sleep(d);
  });
  REQUIRE_FALSE(rushed.emulator.errors().empty());
  CHECK(rushed.emulator.errors().front().find("too early") != std::string::npos);
}

namespace {

void send(PanelEmulator& e, uint8_t command, std::vector<uint8_t> params = {}) {
  e.receive(&command, 1, false);
  if (!params.empty()) e.receive(params.data(), params.size(), true);
}

void window(PanelEmulator& e, int xs, int xe, int ys, int ye) {
  send(e, 0x2A, {uint8_t(xs >> 8), uint8_t(xs), uint8_t(xe >> 8), uint8_t(xe)});
  send(e, 0x2B, {uint8_t(ys >> 8), uint8_t(ys), uint8_t(ye >> 8), uint8_t(ye)});
}

}  // namespace

TEST_CASE("the emulator addresses RAM as the datasheet's memory data access control table says") {
  // ST7735R datasheet 9.11.2 (132 × 162 RAM): MX → column 131 − c, MY → row 161 − r, MV → CASET addresses rows.
  PanelEmulator e(test::panel_module("st7735r-greentab"));
  send(e, 0x3A, {0x05});
  const auto write = [&](uint8_t madctl, int xs, int xe, int ys, int ye, const std::vector<uint8_t>& pixels) {
    send(e, 0x36, {madctl});
    window(e, xs, xe, ys, ye);
    send(e, 0x2C, pixels);
  };
  write(0x00, 2, 3, 1, 1, {0x12, 0x34, 0x56, 0x78});
  CHECK(e.ram(2, 1) == 0x1234);
  CHECK(e.ram(3, 1) == 0x5678);
  write(0x40, 0, 0, 0, 0, {0xAA, 0x01});  // MX
  CHECK(e.ram(131, 0) == 0xAA01);
  write(0x80, 7, 7, 0, 0, {0xAA, 0x02});  // MY
  CHECK(e.ram(7, 161) == 0xAA02);
  write(0x20, 3, 4, 9, 9, {0xAA, 0x03, 0xAA, 0x04});  // MV: the column counter walks RAM rows
  CHECK(e.ram(9, 3) == 0xAA03);
  CHECK(e.ram(9, 4) == 0xAA04);
  write(0xA0, 0, 0, 5, 5, {0xAA, 0x05});  // MV|MY: CASET → 161 − row
  CHECK(e.ram(5, 161) == 0xAA05);
  write(0x60, 3, 3, 0, 0, {0xAA, 0x06});  // MV|MX: RASET → 131 − column
  CHECK(e.ram(131, 3) == 0xAA06);
  // A window wraps: the fifth pixel of a 2 × 2 window lands on its first cell.
  write(0x00, 10, 11, 20, 21, {0, 1, 0, 2, 0, 3, 0, 4, 0, 5});
  CHECK(e.ram(10, 20) == 5);
  CHECK(e.ram(11, 20) == 2);
  CHECK(e.ram(11, 21) == 4);
  CHECK(e.errors().empty());
  CHECK(e.pixels_written() == 13);

  PanelEmulator fresh(test::panel_module("ili9341"));
  send(fresh, 0x2C, {0x12, 0x34, 0x56});  // 18 bits per pixel after reset, and half a 16-bit pixel
  send(fresh, 0x29);
  REQUIRE(fresh.errors().size() == 2);
  CHECK(fresh.errors()[0].find("COLMOD") != std::string::npos);
  CHECK(fresh.errors()[1].find("middle of a pixel") != std::string::npos);
}

TEST_CASE("missing or wrong devices give errors naming the device and the fix") {
  TempDir dir;
  const auto message = [](auto&& make) -> std::string {
    try {
      make();
    } catch (const DisplayError& e) {
      return e.what();
    }
    return "no error";
  };
  platform::SpiConfig spi;
  spi.device = dir.path + "/spidev0.0";
  const std::string missing = message([&] { platform::SpidevBus bus(spi); });
  CHECK(missing.find(spi.device + ": no such device") == 0);
  CHECK(missing.find("dtparam=spi=on") != std::string::npos);

  std::ofstream(spi.device) << "not a device";
  const std::string regular = message([&] { platform::SpidevBus bus(spi); });
  CHECK(regular.find(spi.device + ": SPI mode 0 refused") == 0);
  CHECK(regular.find("not an SPI device") != std::string::npos);
  spi.mode = 4;
  CHECK(message([&] { platform::SpidevBus bus(spi); }).find("SPI mode 4 is not 0..3") != std::string::npos);

  const std::string bufsiz = dir.path + "/bufsiz";
  CHECK(platform::spidev_bufsiz(bufsiz) == 4096);  // missing: spidev's default
  std::ofstream(bufsiz) << "65536\n";
  CHECK(platform::spidev_bufsiz(bufsiz) == 65536);
  std::ofstream(bufsiz) << "lots\n";
  CHECK(platform::spidev_bufsiz(bufsiz) == 4096);

  const std::string no_chip = message([] { platform::GpioChip chip("gpiochip-fixel-none"); });
  CHECK(no_chip.find("gpiochip-fixel-none: no such GPIO chip") == 0);
  CHECK(no_chip.find("gpiodetect") != std::string::npos);
  const std::string not_chip = message([&] { platform::GpioChip chip(spi.device); });
  CHECK(not_chip.find(spi.device + ": not a usable GPIO chip") == 0);

  platform::PanelWiring wiring;
  wiring.spi.device = dir.path + "/spidev9.9";
  CHECK(message([&] { platform::open_panel(panel_type("ili9341"), {}, wiring); }).find("dtparam=spi=on") !=
        std::string::npos);

  PanelBench bench(test::panel_module("ili9341"));
  CHECK(message([&] { PanelDisplay d(panel_type("ili9341"), rotated(45), bench.bus(), bench.lines()); }) ==
        "ili9341: rotation 45 is not 0, 90, 180 or 270");
  CHECK(platform::find_panel_type("ili9342") == nullptr);
}

namespace {

// A line whose every set() fails, as gpiod_line_set_value can: a stand-in for the recording line it owns.
struct FailingLine final : platform::OutputLine {
  explicit FailingLine(std::unique_ptr<platform::OutputLine> l) : line(std::move(l)) {}
  void set(bool) override { throw DisplayError("gpiochip0: setting line 25 failed (Input/output error)"); }
  std::unique_ptr<platform::OutputLine> line;
};

}  // namespace

TEST_CASE("a line request that fails part-way releases the lines already requested") {
  using Line = PanelBench::Line;
  PanelBench bench(test::panel_module("ili9341"));
  platform::PanelWiring wiring;  // D/C 24, reset 25, backlight 18
  struct Request {
    unsigned line;
    bool initial;
    bool operator==(const Request&) const = default;
  };
  std::vector<Request> asked;
  unsigned refused = ~0u;
  const platform::RequestLine request = [&](unsigned line, bool initial) {
    asked.push_back({line, initial});
    if (line == refused)
      throw DisplayError("gpiochip0: line " + std::to_string(line) + " is in use by another consumer");
    return bench.line(line == unsigned(wiring.dc) ? Line::dc : line == unsigned(wiring.reset) ? Line::reset
                                                                                             : Line::backlight);
  };
  const auto released = [&](Line which) {
    return std::count_if(bench.events.begin(), bench.events.end(), [which](const PanelBench::Event& e) {
      return e.kind == PanelBench::Event::release && e.which == which;
    });
  };

  SECTION("all granted: D/C low, reset high, backlight off, in that order") {
    {
      const platform::PanelLines lines = platform::request_panel_lines(wiring, request);
      CHECK(asked == std::vector<Request>{{24, false}, {25, true}, {18, false}});
      CHECK((lines.dc && lines.reset && lines.backlight));
      CHECK(bench.held(Line::dc) + bench.held(Line::reset) + bench.held(Line::backlight) == 3);
    }
    CHECK(bench.held(Line::dc) + bench.held(Line::reset) + bench.held(Line::backlight) == 0);
  }
  SECTION("the reset line refused after D/C was granted: D/C is released, the backlight never asked for") {
    refused = 25;
    CHECK_THROWS_WITH(platform::request_panel_lines(wiring, request),
                      "gpiochip0: line 25 is in use by another consumer");
    CHECK(asked == std::vector<Request>{{24, false}, {25, true}});
    CHECK(bench.held(Line::dc) == 0);
    CHECK(released(Line::dc) == 1);
    CHECK(released(Line::backlight) == 0);
  }
  SECTION("the backlight refused after D/C and reset were granted: both are released") {
    refused = 18;
    CHECK_THROWS_AS(platform::request_panel_lines(wiring, request), DisplayError);
    CHECK(asked.size() == 3);
    CHECK(bench.held(Line::dc) == 0);
    CHECK(bench.held(Line::reset) == 0);
    CHECK(released(Line::dc) == 1);
    CHECK(released(Line::reset) == 1);
  }
  SECTION("lines wired as -1 are not requested") {
    wiring.reset = -1;
    wiring.backlight = -1;
    const platform::PanelLines lines = platform::request_panel_lines(wiring, request);
    CHECK(asked == std::vector<Request>{{24, false}});
    CHECK_FALSE(lines.reset);
    CHECK_FALSE(lines.backlight);
  }
}

TEST_CASE("a panel whose set-up fails releases its lines") {
  using Line = PanelBench::Line;
  const PanelType& type = panel_type("ili9341");
  PanelBench bench(test::panel_module(type.name));
  const auto held = [&] { return bench.held(Line::dc) + bench.held(Line::reset) + bench.held(Line::backlight); };
  SECTION("a refused option") {
    CHECK_THROWS_AS(PanelDisplay(type, rotated(45), bench.bus(), bench.lines(), bench.sleeper()), DisplayError);
  }
  SECTION("a line that cannot be set during the reset pulse") {
    platform::PanelLines lines = bench.lines();
    lines.reset = std::make_unique<FailingLine>(std::move(lines.reset));
    CHECK_THROWS_WITH(PanelDisplay(type, rotated(0), bench.bus(), std::move(lines), bench.sleeper()),
                      "gpiochip0: setting line 25 failed (Input/output error)");
  }
  CHECK(held() == 0);
  CHECK(std::count_if(bench.events.begin(), bench.events.end(),
                      [](const PanelBench::Event& e) { return e.kind == PanelBench::Event::release; }) == 3);
}
