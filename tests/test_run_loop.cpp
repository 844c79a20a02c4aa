// SPDX-License-Identifier: MIT
// fixel-run's loop under real signals. Each signal case runs in a forked child, so a real SIGINT, SIGTERM, SIGHUP or
// SIGQUIT hits a real process and the process-wide, sticky stop flag is set in that child only; the child reports
// through a pipe and its exit status. The frame in progress is finished; then the displays' destructors restore the
// console (the framebuffer with a recording console) and release the lines (an SPI panel in the emulator); a second
// signal restores the console at once and ends the process. A signal during the pacing sleep of the slowest cap
// ends the run within 100 ms. And a frame limit and a frame-rate cap are kept.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "display_factory.h"
#include "fakes.h"
#include "panel.h"
#include "panel_emulator.h"
#include "run_loop.h"
#include "scene_fixture.h"
#include "temp_dir.h"

using namespace fixel;
using namespace fixel::platform;
using test::FakeConsole;
using test::FakeFramebuffer;
using test::Log;
using test::PanelBench;
using test::TempDir;

namespace {

using clock = std::chrono::steady_clock;

// The signals that stop fixel-run.
constexpr int stop_signals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};

// One line to the parent; a pipe takes a write under PIPE_BUF whole.
void tell(int fd, const std::string& line) {
  const std::string text = line + "\n";
  REQUIRE(::write(fd, text.data(), text.size()) == ssize_t(text.size()));
}

// A figure for the parent: the line "KEY=VALUE".
void report(int fd, const std::string& key, long value) { tell(fd, key + "=" + std::to_string(value)); }

// What a child process told, line by line, and how it ended.
struct ChildRun {
  std::vector<std::string> lines;
  int status = 0;  // as waitpid gives it
  clock::time_point ended;  // when waitpid returned

  bool exited_cleanly() const { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }
  bool killed_by(int signal) const { return WIFSIGNALED(status) && WTERMSIG(status) == signal; }
  // The value of a report(); -1 when there is none.
  long number(const std::string& key) const {
    for (const std::string& l : lines)
      if (l.rfind(key + "=", 0) == 0) return std::stol(l.substr(key.size() + 1));
    return -1;
  }
  bool told(const std::string& line) const { return std::find(lines.begin(), lines.end(), line) != lines.end(); }
  // The lines a FakeConsole reported: its log.
  Log console() const {
    Log log;
    for (const std::string& l : lines)
      if (l.rfind("open ", 0) == 0 || l == "get" || l.rfind("set ", 0) == 0 || l == "close") log.push_back(l);
    return log;
  }
  std::string text() const {
    std::string t = "status " + std::to_string(status) + "\n";
    for (const std::string& l : lines) t += l + "\n";
    return t;
  }
};

// Runs body(report_fd) in a forked child with fixel-run's stop handlers installed. The child exits 0 when body
// returns and 1 when it throws (a failed REQUIRE included); one that hangs is ended by SIGALRM. `watch`, if given,
// sees each line as it comes, with the child's pid (to signal it).
ChildRun run_in_child(const std::function<void(int report_fd)>& body,
                      const std::function<void(pid_t child, const std::string& line)>& watch = {}) {
  REQUIRE_FALSE(stop_requested());  // signals reach children only: this process's flag is clear
  int fds[2];
  REQUIRE(::pipe(fds) == 0);
  std::fflush(nullptr);  // or the child would print the parent's pending output again
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::close(fds[0]);
    ::alarm(60);
    const rlimit no_core{0, 0};
    ::setrlimit(RLIMIT_CORE, &no_core);  // SIGQUIT's default action dumps core
    int code = 0;
    try {
      install_stop_handlers();
      body(fds[1]);
    } catch (const std::exception& e) {
      tell(fds[1], std::string("error ") + e.what());
      code = 1;
    } catch (...) {
      tell(fds[1], "error: a check failed in the child (its output is above)");
      code = 1;
    }
    std::fflush(nullptr);
    ::_exit(code);  // not exit(): the parent's Catch session must not run on in the child
  }
  ::close(fds[1]);
  ChildRun run;
  std::string text;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n == 0) break;
    if (n < 0 && errno == EINTR) continue;
    REQUIRE(n > 0);
    text.append(buffer, size_t(n));
    for (size_t end; (end = text.find('\n')) != std::string::npos; text.erase(0, end + 1)) {
      run.lines.push_back(text.substr(0, end));
      if (watch) watch(pid, run.lines.back());
    }
  }
  ::close(fds[0]);
  REQUIRE(::waitpid(pid, &run.status, 0) == pid);
  run.ended = clock::now();
  return run;
}

// Collects bands; raises `signal` in the middle of the frames, at band number `signal_at_band`.
struct FakeDisplay final : Display {
  int frames = 0, bands = 0, signal_at_band = -1, signal = SIGTERM;
  bool frame_open = false;
  int32_t width() const override { return 160; }
  int32_t height() const override { return 120; }
  PixelFormat format() const override { return PixelFormat::rgb565_be; }
  void begin_frame() override { frame_open = true; }
  void band(const Band&) override {
    REQUIRE(frame_open);
    if (++bands == signal_at_band) std::raise(signal);
  }
  void end_frame() override {
    frame_open = false;
    ++frames;
  }
};

// A torus off-centre, tilted and turning fast: each frame differs from the next.
Scene turning_torus(int32_t width, int32_t height, const char* pixel_format) {
  Scene s = test::standard_scene();
  s.width = width;
  s.height = height;
  s.pixel_format = pixel_format;
  s.background = {0.2, 0.45, 0.7};
  s.objects[0].model.translate = {0.2, 0, -3.5};
  s.objects[0].model.rotate_degrees = {60, 0, 0};
  s.objects[0].spin_y_degrees = 25;
  return s;
}

// Frame `n` as fixel-run renders it for a display with memory of its own: in one band, straight into place.
FrameImage render_direct(const Scene& scene, const MeshView& mesh, int n) {
  FrameImage image;
  image.width = scene.width;
  image.height = scene.height;
  image.format = *enum_from_name<PixelFormat>(pixel_format_names, scene.pixel_format);
  image.stride = scene.width * bytes_per_pixel(image.format);
  image.pixels.assign(size_t(image.stride) * size_t(image.height), 0);
  SceneRenderer renderer(scene, mesh, "expected", true);
  REQUIRE(renderer.render(n, image.target()) == Status::ok);
  REQUIRE(renderer.stats().pixels_written > 100);
  return image;
}

}  // namespace

TEST_CASE("SIGINT, SIGTERM, SIGHUP and SIGQUIT end the run once the frame in progress is finished") {
  for (const int signal : stop_signals) {
    INFO("signal " << signal);
    const ChildRun child = run_in_child([signal](int out) {
      Scene scene = test::standard_scene();
      scene.width = 160;
      scene.height = 120;
      scene.pixel_format = "rgb565_be";
      scene.band_height = 16;  // 8 bands a frame
      const BakedMeshFile mesh = test::baked(host::make_icosphere(2, 1.0));
      SceneRenderer renderer(scene, mesh.view(), "run", true);
      FakeDisplay display;
      display.signal = signal;
      display.signal_at_band = 2 * 8 + 3;  // the third band of the third frame
      RunOptions limit;
      limit.frames = 50;
      const RunResult r = run_scene(renderer, display, limit);
      report(out, "frames", r.frames);
      report(out, "display frames", display.frames);
      report(out, "bands", display.bands);
      report(out, "frame open", display.frame_open);
      report(out, "stop", stop_requested());
    });
    INFO(child.text());
    REQUIRE(child.exited_cleanly());  // the handler caught the signal: it did not end the process
    CHECK(child.number("frames") == 3);
    CHECK(child.number("display frames") == 3);
    CHECK(child.number("bands") == 3 * 8);  // the rest of the third frame's bands, and no more
    CHECK(child.number("frame open") == 0);
    CHECK(child.number("stop") == 1);
  }
}

TEST_CASE("SIGTERM on the framebuffer: the frame is finished, then the console restored and the device closed") {
  const BakedMeshFile mesh = test::baked(host::make_torus(1.0, 0.35, 24, 12));
  const Scene scene = turning_torus(int32_t(test::frame_w), int32_t(test::frame_h), "rgb565");
  // With one page a frame is copied in after the vsync wait, where the signal comes: it must still be copied.
  // With two it is panned to before the wait.
  for (const uint32_t pages : {1u, 2u}) {
    INFO(pages << " page(s)");
    TempDir dir;
    FakeFramebuffer fb = test::fake_device(dir.path, test::rgb565, pages);
    const ChildRun child = run_in_child([&](int out) {
      FakeConsole console;
      console.report_fd = out;
      int presented = 0;
      fb.on_vsync = [&presented] {
        if (++presented == 3) ::kill(::getpid(), SIGTERM);
      };
      SceneRenderer renderer(scene, mesh.view(), "run", true);
      DisplayOptions options;
      options.fb = "/dev/fb0";
      RunOptions limit;
      limit.frames = 50;
      RunResult r;
      uint32_t shown = 0;
      {
        const std::unique_ptr<Display> display = open_framebuffer(options, fb, console);
        r = run_scene(renderer, *display, limit);
        shown = fb.var.yoffset;
      }
      report(out, "frames", r.frames);
      report(out, "shown", shown);
      report(out, "handles", fb.open_handles);
      report(out, "mappings", fb.mappings);
    });
    INFO(child.text());
    REQUIRE(child.exited_cleanly());
    // Graphics mode once while drawing, the mode found (text) once afterwards, and the console closed.
    CHECK(child.console() == Log{"open /dev/tty0", "get", "set " + std::to_string(KD_GRAPHICS),
                                 "set " + std::to_string(KD_TEXT), "close"});
    CHECK(child.number("frames") == 3);
    CHECK(child.number("handles") == 0);
    CHECK(child.number("mappings") == 0);
    // The last frame is on the page that was shown, whole: frame 2 and not the frame before it.
    const std::vector<uint8_t> memory = fb.bytes();
    const uint32_t shown = uint32_t(child.number("shown"));
    FrameImage last = render_direct(scene, mesh.view(), 2), before = render_direct(scene, mesh.view(), 1);
    CHECK(test::page_mismatches(fb, memory, shown, last) == 0);
    CHECK(test::page_mismatches(fb, memory, shown, before) > 0);
  }
}

TEST_CASE("a second signal, for a display stuck in a driver call, restores the console and ends the process") {
  const BakedMeshFile mesh = test::baked(host::make_torus(1.0, 0.35, 24, 12));
  const Scene scene = turning_torus(int32_t(test::frame_w), int32_t(test::frame_h), "rgb565");
  for (const int signal : stop_signals) {
    INFO("signal " << signal);
    TempDir dir;
    FakeFramebuffer fb = test::fake_device(dir.path, test::rgb565, 1);
    const ChildRun child = run_in_child([&](int out) {
      FakeConsole console;
      console.report_fd = out;
      int presented = 0;
      fb.on_vsync = [&presented, out, signal] {
        if (++presented != 2) return;
        ::kill(::getpid(), signal);  // the run is asked to stop, but the driver call does not come back
        tell(out, "first signal handled");
        ::kill(::getpid(), signal);
        tell(out, "alive after the second signal");
      };
      SceneRenderer renderer(scene, mesh.view(), "run", true);
      DisplayOptions options;
      options.fb = "/dev/fb0";
      const std::unique_ptr<Display> display = open_framebuffer(options, fb, console);
      run_scene(renderer, *display, RunOptions{});
      tell(out, "run ended");
    });
    INFO(child.text());
    REQUIRE(child.killed_by(signal));
    CHECK(child.told("first signal handled"));
    CHECK_FALSE(child.told("alive after the second signal"));
    // Exactly graphics, then text, once: the handler's restore; the process died before any destructor could run.
    CHECK(child.console() ==
          Log{"open /dev/tty0", "get", "set " + std::to_string(KD_GRAPHICS), "set " + std::to_string(KD_TEXT)});
  }
}

namespace {

// Runs body in a child and sends it `signal` 50 ms after it tells "shown" (its first frame is out, and it is in the
// pacing sleep); the milliseconds from the signal to the child's end are in `ms`.
ChildRun signal_after_first_frame(int signal, double& ms, const std::function<void(int report_fd)>& body) {
  clock::time_point sent{};
  ChildRun child = run_in_child(body, [&](pid_t pid, const std::string& line) {
    if (line != "shown" || sent != clock::time_point{}) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    sent = clock::now();
    ::kill(pid, signal);
  });
  REQUIRE(sent != clock::time_point{});
  ms = std::chrono::duration<double, std::milli>(child.ended - sent).count();
  return child;
}

// A frame every 100 s: the signal comes in the pacing sleep.
RunOptions slowest_cap() {
  RunOptions run;
  run.max_fps = min_frame_rate_cap;
  return run;
}

}  // namespace

TEST_CASE("each stop signal ends a framebuffer run at the slowest cap within 100 ms, the console restored") {
  const BakedMeshFile mesh = test::baked(host::make_torus(1.0, 0.35, 24, 12));
  for (const int signal : stop_signals) {
    INFO("signal " << signal);
    const Scene scene = turning_torus(int32_t(test::frame_w), int32_t(test::frame_h), "rgb565");
    TempDir dir;
    FakeFramebuffer fb = test::fake_device(dir.path, test::rgb565, 2);
    double ms = 0;
    const ChildRun child = signal_after_first_frame(signal, ms, [&](int out) {
      FakeConsole console;
      console.report_fd = out;
      fb.on_vsync = [out] { tell(out, "shown"); };
      SceneRenderer renderer(scene, mesh.view(), "run", true);
      DisplayOptions options;
      options.fb = "/dev/fb0";
      RunResult r;
      {
        const std::unique_ptr<Display> display = open_framebuffer(options, fb, console);
        r = run_scene(renderer, *display, slowest_cap());
      }
      report(out, "frames", r.frames);
      report(out, "handles", fb.open_handles);
    });
    INFO(child.text());
    REQUIRE(child.exited_cleanly());
    CHECK(ms < 100);
    CHECK(child.number("frames") == 1);
    CHECK(child.number("handles") == 0);
    CHECK(child.console() == Log{"open /dev/tty0", "get", "set " + std::to_string(KD_GRAPHICS),
                                 "set " + std::to_string(KD_TEXT), "close"});
  }
}

TEST_CASE("each stop signal ends an SPI panel run at the slowest cap within 100 ms, the lines released") {
  const BakedMeshFile mesh = test::baked(host::make_torus(1.0, 0.35, 24, 12));
  for (const int signal : stop_signals) {
    INFO("signal " << signal);
    const PanelType* type = find_panel_type("st7735r-redtab");
    REQUIRE(type != nullptr);
    const Scene scene = turning_torus(type->width, type->height, "rgb565_be");
    const uint64_t pixels = uint64_t(type->width) * uint64_t(type->height);
    double ms = 0;
    const ChildRun child = signal_after_first_frame(signal, ms, [&](int out) {
      PanelBench bench(test::panel_module(type->name));
      bool told = false;
      bench.on_transfer = [&] {
        if (!told && bench.emulator.pixels_written() >= pixels) tell(out, "shown");
        told = told || bench.emulator.pixels_written() >= pixels;
      };
      PanelOptions options;
      options.partial = false;
      SceneRenderer renderer(scene, mesh.view(), "run", true);
      RunResult r;
      {
        PanelDisplay display(*type, options, bench.bus(), bench.lines(), bench.sleeper());
        r = run_scene(renderer, display, slowest_cap());
      }
      report(out, "frames", r.frames);
      report(out, "pixels", long(bench.emulator.pixels_written()));
      for (const auto line : {PanelBench::Line::dc, PanelBench::Line::reset, PanelBench::Line::backlight})
        report(out, "held " + std::to_string(int(line)), bench.held(line));
    });
    INFO(child.text());
    REQUIRE(child.exited_cleanly());
    CHECK(ms < 100);
    CHECK(child.number("frames") == 1);
    CHECK(child.number("pixels") == long(pixels));
    for (const auto line : {PanelBench::Line::dc, PanelBench::Line::reset, PanelBench::Line::backlight})
      CHECK(child.number("held " + std::to_string(int(line))) == 0);
  }
}

TEST_CASE("SIGTERM on an SPI panel: the frame is finished, the lines released, the panel blanked if asked") {
  const PanelType* type = find_panel_type("st7735r-redtab");
  REQUIRE(type != nullptr);
  const int64_t pixels = int64_t(type->width) * type->height;
  const BakedMeshFile mesh = test::baked(host::make_torus(1.0, 0.35, 24, 12));
  Scene scene = turning_torus(type->width, type->height, "rgb565_be");
  scene.band_height = 16;
  for (const bool blank : {true, false}) {
    INFO("blank on exit " << blank);
    const ChildRun child = run_in_child([&](int out) {
      PanelBench bench(test::panel_module(type->name));
      // Frames go whole, so the pixel count says where in the run the bytes are: the signal comes halfway through
      // the third frame.
      uint64_t at_signal = 0;
      bench.on_transfer = [&] {
        if (at_signal == 0 && int64_t(bench.emulator.pixels_written()) >= 2 * pixels + pixels / 2) {
          at_signal = bench.emulator.pixels_written();
          ::kill(::getpid(), SIGTERM);
        }
      };
      PanelOptions options;
      options.partial = false;
      options.blank_on_exit = blank;
      SceneRenderer renderer(scene, mesh.view(), "run", true);
      RunOptions limit;
      limit.frames = 50;
      RunResult r;
      {
        PanelDisplay display(*type, options, bench.bus(), bench.lines(), bench.sleeper());
        r = run_scene(renderer, display, limit);
      }
      const std::vector<PanelBench::Event>& events = bench.events;
      const auto released = [&](PanelBench::Line which) {
        return std::count_if(events.begin(), events.end(), [which](const PanelBench::Event& e) {
          return e.kind == PanelBench::Event::release && e.which == which;
        });
      };
      // The backlight's last switching before its release.
      int last_backlight = -1;
      for (const PanelBench::Event& e : events) {
        if (e.kind == PanelBench::Event::release) break;
        if (e.kind == PanelBench::Event::line && e.which == PanelBench::Line::backlight) last_backlight = int(e.value);
      }
      FrameImage expected;
      SceneRenderer check(scene, mesh.view(), "expected");
      REQUIRE(check.render(int(r.frames) - 1, expected) == Status::ok);
      const std::vector<uint16_t> glass = bench.emulator.glass(0);
      long wrong = 0;
      for (size_t i = 0; i < glass.size(); ++i)
        wrong += glass[i] != uint16_t(expected.pixels[2 * i] << 8 | expected.pixels[2 * i + 1]);
      report(out, "frames", r.frames);
      report(out, "pixels at signal", long(at_signal));
      report(out, "pixels", long(bench.emulator.pixels_written()));
      report(out, "wrong pixels", wrong);
      report(out, "emulator errors", long(bench.emulator.errors().size()));
      for (const auto line : {PanelBench::Line::dc, PanelBench::Line::reset, PanelBench::Line::backlight}) {
        const std::string name = line == PanelBench::Line::dc ? "dc" : line == PanelBench::Line::reset ? "reset" : "bl";
        report(out, name + " held", bench.held(line));
        report(out, name + " released", released(line));
      }
      report(out, "last backlight level", last_backlight);
      report(out, "backlight on", bench.emulator.backlight());
      report(out, "display on", bench.emulator.display_on());
      report(out, "last command", bench.emulator.commands().back().code);
    });
    INFO(child.text());
    REQUIRE(child.exited_cleanly());
    CHECK(child.number("pixels at signal") > 2 * pixels);
    CHECK(child.number("pixels at signal") < 3 * pixels);  // the signal came mid-frame ...
    CHECK(child.number("frames") == 3);
    CHECK(child.number("pixels") == 3 * pixels);  // ... and that frame was sent to its end, no other begun
    CHECK(child.number("wrong pixels") == 0);      // the panel holds the last frame whole
    CHECK(child.number("emulator errors") == 0);
    for (const std::string line : {"dc", "reset", "bl"}) {
      INFO(line);
      CHECK(child.number(line + " held") == 0);
      CHECK(child.number(line + " released") == 1);
    }
    if (blank) {
      CHECK(child.number("last backlight level") == 0);  // switched off while the line was still held
      CHECK(child.number("backlight on") == 0);
      CHECK(child.number("display on") == 0);
      CHECK(child.number("last command") == dcs::dispoff);
    } else {
      CHECK(child.number("backlight on") == 1);  // the last frame stays on show
      CHECK(child.number("display on") == 1);
      CHECK(child.number("last command") == dcs::ramwr);
    }
  }
}

TEST_CASE("a frame limit and a frame-rate cap are kept") {
  Scene scene = test::standard_scene();
  scene.width = 160;
  scene.height = 120;
  scene.pixel_format = "rgb565_be";
  const BakedMeshFile mesh = test::baked(host::make_icosphere(1, 1.0));
  SceneRenderer renderer(scene, mesh.view(), "run", true);
  FakeDisplay display;
  REQUIRE_FALSE(stop_requested());  // the signal cases signal their children only
  RunOptions options;
  options.frames = 5;
  options.max_fps = 50;
  const RunResult r = run_scene(renderer, display, options);
  CHECK(r.frames == 5);
  CHECK(display.frames == 5);
  CHECK(r.seconds >= 4 * 0.02 * 0.9);  // 5 frames at 50 fps take at least 4 frame periods
}

TEST_CASE("fixel-run draws at the framebuffer's size and format, and says so only when the scene's differ") {
  TempDir dir;
  FakeFramebuffer fb = test::fake_device(dir.path, test::rgb565, 1);
  FakeConsole console;
  DisplayOptions options;
  options.fb = "/dev/fb0";
  const std::unique_ptr<Display> display = open_framebuffer(options, fb, console);
  struct Case {
    int width, height;
    const char* format;
    int band_height;
    const char* line;
  };
  for (const Case& c : {
           Case{320, 240, "xrgb8888", 16,
                "drawing 40x30 rgb565, the display's size and format, in place of the scene's 320x240 xrgb8888 (s)"},
           Case{320, 240, "rgb565", 64,
                "drawing 40x30 rgb565, the display's size, in place of the scene's 320x240 rgb565 (s)"},
           Case{40, 30, "rgb565_be", 0,
                "drawing 40x30 rgb565, the display's format, in place of the scene's 40x30 rgb565_be (s)"},
           Case{40, 30, "rgb565", 16, ""},
       }) {
    INFO(c.width << "x" << c.height << " " << c.format);
    Scene scene = test::standard_scene();
    scene.width = c.width;
    scene.height = c.height;
    scene.pixel_format = c.format;
    scene.band_height = c.band_height;
    CHECK(fit_scene_to_display(scene, *display, "s") == c.line);
    CHECK(scene.width == 40);
    CHECK(scene.height == 30);
    CHECK(scene.pixel_format == "rgb565");
    CHECK(scene.band_height == (c.band_height > 30 ? 0 : c.band_height));  // a band taller than the frame: whole
  }
}
