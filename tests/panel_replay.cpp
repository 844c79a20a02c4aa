// SPDX-License-Identifier: MIT
// panel-replay: what a panel would show after the bytes and line changes recorded on the emulated board's wires
// (tools/board-vm/board_sim.c, whose header comment gives the record's layout), replayed into the panel emulator
// on the recorded clock. Writes the glass as a PNG widened as fixel-sim widens an rgb565 frame, so that fixel-sim's
// compare can set it beside fixel-sim's render. Exit 1, with the emulator's findings, when the record breaks a
// datasheet rule (timing, command order), when a transfer ran at another clock or SPI mode than expected, or when
// the record is malformed; with --showing also when the panel is dark at the end. The glass is written either way:
// a dark panel still holds its last frame in RAM.
//
//   panel-replay WIRE --panel TYPE --rotate DEG --dc N [--reset N] [--backlight N] --spi-hz HZ [--showing] -o GLASS.png
#include <CLI/CLI.hpp>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "frame_image.h"
#include "image.h"
#include "panel_emulator.h"
#include "scene_renderer.h"

namespace {

using fixel::test::PanelEmulator;

struct Options {
  std::string wire, panel, out;
  int rotate = 0, dc = 0, reset = -1, backlight = -1;
  uint32_t spi_hz = 0;
  bool showing = false;
};

// One record as board_sim.c writes it (24 bytes, little-endian), with the bytes of a transfer.
struct Record {
  uint64_t time_ns = 0;
  uint32_t speed_hz = 0;
  char kind = 0;
  uint8_t lines = 0, line = 0, mode = 0;
  const uint8_t* data = nullptr;
  uint32_t length = 0;
};

constexpr size_t header_size = 24;

uint64_t little_endian(const uint8_t* p, int bytes) {
  uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = v << 8 | p[i];
  return v;
}

std::vector<Record> parse(const std::vector<uint8_t>& wire, const std::string& name) {
  std::vector<Record> records;
  size_t at = 0;
  while (at < wire.size()) {
    const auto bad = [&](const std::string& what) {
      std::string message = name;
      message += ": record at byte " + std::to_string(at) + " ";
      message += what;
      return std::runtime_error(message);
    };
    if (wire.size() - at < header_size) throw bad("is cut short in its header");
    const uint8_t* h = wire.data() + at;
    Record r;
    r.time_ns = little_endian(h, 8);
    r.length = uint32_t(little_endian(h + 8, 4));
    r.speed_hz = uint32_t(little_endian(h + 12, 4));
    r.kind = char(h[16]);
    r.lines = h[17];
    r.line = h[18];
    r.mode = h[19];
    if (r.kind != 'S' && r.kind != 'G') throw bad("has kind " + std::to_string(h[16]) + ", neither 'S' nor 'G'");
    if (r.kind == 'G' && r.length != 0) throw bad("sets a line but carries bytes");
    if (wire.size() - at - header_size < r.length) throw bad("is cut short in its bytes");
    if (!records.empty() && r.time_ns < records.back().time_ns) throw bad("goes back in time");
    r.data = h + header_size;
    records.push_back(r);
    at += header_size + r.length;
  }
  return records;
}

bool level(uint8_t lines, int line) { return line >= 0 && (lines >> line & 1) != 0; }

int replay(const Options& o) {
  std::ifstream in(o.wire, std::ios::binary);
  if (!in) throw std::runtime_error(o.wire + ": cannot open");
  const std::vector<uint8_t> wire{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const std::vector<Record> records = parse(wire, o.wire);

  const fixel::test::PanelModule& module = fixel::test::panel_module(o.panel);
  PanelEmulator panel(module);
  std::vector<std::string> problems;
  uint64_t transfers = 0, bytes = 0;
  const uint64_t start_ns = records.empty() ? 0 : records.front().time_ns;
  uint64_t previous_ns = start_ns;
  for (const Record& r : records) {
    panel.sleep(std::chrono::nanoseconds(int64_t(r.time_ns - previous_ns)));  // the kernel's clock, exactly
    previous_ns = r.time_ns;
    if (r.kind == 'G') {
      if (r.line == o.reset) panel.reset_line(level(r.lines, o.reset));
      if (r.line == o.backlight) panel.backlight_line(level(r.lines, o.backlight));
      continue;
    }
    if (r.speed_hz != o.spi_hz && problems.size() < 5)
      problems.push_back("transfer " + std::to_string(transfers) + " at " + std::to_string(r.speed_hz) + " Hz, not " +
                         std::to_string(o.spi_hz));
    if (r.mode != 0 && problems.size() < 5)
      problems.push_back("transfer " + std::to_string(transfers) + " in SPI mode " + std::to_string(r.mode));
    panel.receive(r.data, r.length, level(r.lines, o.dc));
    ++transfers;
    bytes += r.length;
  }
  for (const std::string& e : panel.errors()) problems.push_back("panel: " + e);
  if (o.showing && !panel.showing())
    problems.push_back(std::string("the panel is dark at the end: ") + (panel.awake() ? "" : "asleep, ") +
                       (panel.display_on() ? "" : "display off, ") + (panel.backlight() ? "" : "backlight off, ") +
                       "not showing its RAM");

  size_t ramwr = 0;
  for (const PanelEmulator::Command& c : panel.commands()) ramwr += c.code == 0x2C;
  std::printf("%s: %zu records over %.3f s: %llu transfers, %llu bytes, %zu commands (%zu RAMWR), %llu pixels written, "
              "%d hardware resets; panel %s\n",
              o.wire.c_str(), records.size(),
              records.empty() ? 0.0 : double(records.back().time_ns - records.front().time_ns) * 1e-9,
              static_cast<unsigned long long>(transfers), static_cast<unsigned long long>(bytes),
              panel.commands().size(), ramwr, static_cast<unsigned long long>(panel.pixels_written()),
              panel.hardware_resets(), panel.showing() ? "showing" : "dark");

  // The glass, as fixel-sim writes an rgb565 frame.
  const std::vector<uint16_t> glass = panel.glass(o.rotate);
  const bool quarter = o.rotate == 90 || o.rotate == 270;
  fixel::platform::FrameImage frame;
  frame.width = quarter ? module.glass_height : module.glass_width;
  frame.height = quarter ? module.glass_width : module.glass_height;
  frame.stride = 2 * frame.width;
  frame.format = fixel::PixelFormat::rgb565_be;
  frame.pixels.resize(2 * glass.size());
  for (size_t i = 0; i < glass.size(); ++i) {
    frame.pixels[2 * i] = uint8_t(glass[i] >> 8);
    frame.pixels[2 * i + 1] = uint8_t(glass[i]);
  }
  fixel::host::write_png(o.out, fixel::host::to_image(frame));

  for (const std::string& p : problems) std::fprintf(stderr, "panel-replay: %s: %s\n", o.wire.c_str(), p.c_str());
  return problems.empty() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    Options o;
    CLI::App app("Replays a record of the emulated board's SPI and GPIO wires into the panel emulator");
    app.add_option("wire", o.wire, "The record (debugfs fixel_board_sim/wire)")->required();
    app.add_option("--panel", o.panel, "Panel type, as fixel-run's --panel")->required();
    app.add_option("--rotate", o.rotate, "Rotation fixel-run was given")->check(CLI::IsMember({0, 90, 180, 270}));
    app.add_option("--dc", o.dc, "D/C line number")->required()->check(CLI::Range(0, 7));
    app.add_option("--reset", o.reset, "Reset line number, -1 for none")->check(CLI::Range(-1, 7));
    app.add_option("--backlight", o.backlight, "Backlight line number, -1 for none")->check(CLI::Range(-1, 7));
    app.add_option("--spi-hz", o.spi_hz, "The clock every transfer must have run at")->required();
    app.add_option("-o", o.out, "The glass as a PNG")->required();
    app.add_flag("--showing", o.showing, "Fail unless the panel is lit at the end (awake, display on, backlight on)");
    CLI11_PARSE(app, argc, argv);
    return replay(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "panel-replay: %s\n", e.what());
    return 1;
  }
}
