// SPDX-License-Identifier: MIT
// Soak: fixel-run's loop (run_scene) for many frames of a spinning torus, on the framebuffer display over the tests'
// file-backed device (page flipping, and copying rows where a driver cannot pan) and on the SPI panel driver into the
// panel emulator (partial updates, band by band). The memory in use after the last frame must equal that after the
// first 100, and the last frame shown must equal fixel-sim's render of that frame bit for bit.
//
// Frames per case: FIXEL_SOAK_FRAMES (default 2,000, CTest's "soak" label); tools/soak.sh runs 100,000 and collects
// the line each case prints.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <malloc.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "display_factory.h"
#include "fakes.h"
#include "panel.h"
#include "panel_emulator.h"
#include "run_loop.h"
#include "scene_fixture.h"
#include "scene_renderer.h"
#include "asan.h"
#include "temp_dir.h"

// AddressSanitizer's allocator keeps freed blocks in quarantine and maps shadow memory as it goes: under ASan the
// memory is neither counted nor checked (the image still is), and ASan keeps its own operator new.
#define FIXEL_SOAK_COUNTS_MEMORY (!FIXEL_TEST_ASAN)

namespace {
std::atomic<long> live_blocks{0};
std::atomic<size_t> live_bytes{0};
}  // namespace

#if FIXEL_SOAK_COUNTS_MEMORY
// The heap in use, counted at every C++ allocation and release (the renderer, the drivers and the benches allocate
// through these). glibc's own figure, mallinfo2's uordblks, counts the blocks parked in its per-thread cache as in
// use: where the blocks in use grew by 96 and by 64 bytes it moved by +32 and -96, so it shows neither steadiness
// nor growth.
void* operator new(std::size_t n) {
  void* p = std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  live_blocks.fetch_add(1, std::memory_order_relaxed);
  live_bytes.fetch_add(malloc_usable_size(p), std::memory_order_relaxed);
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return operator new(n);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept {
  if (!p) return;
  live_blocks.fetch_sub(1, std::memory_order_relaxed);
  live_bytes.fetch_sub(malloc_usable_size(p), std::memory_order_relaxed);
  std::free(p);
}
void operator delete[](void* p) noexcept { operator delete(p); }
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }
void operator delete[](void* p, std::size_t) noexcept { operator delete(p); }
#endif

using namespace fixel;
using namespace fixel::platform;
using test::PanelBench;
using test::TempDir;

namespace {

constexpr long first_sample = 100;  // the memory after this many frames is the reference

long soak_frames() {
  const char* text = std::getenv("FIXEL_SOAK_FRAMES");
  if (!text) return 2000;
  char* end = nullptr;
  const long n = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || n <= first_sample)
    FAIL("FIXEL_SOAK_FRAMES=" << text << ": a whole number of frames above " << first_sample);
  return n;
}

struct Memory {
  long rss_kib = 0;       // resident pages, file-backed ones (the device's mapping, the code) included
  long heap_blocks = 0;   // C++ allocations not yet released
  size_t heap_bytes = 0;  // their size, as malloc_usable_size gives it
};

// The resident set as smaps_rollup counts it, walking the page tables: exact. (VmRSS in /proc/self/status is a
// counter the kernel batches per thread or per CPU, so it can lag.) Read into a stack buffer: sampling must not
// allocate.
long resident_kib() {
  char text[4096];
  const int fd = ::open("/proc/self/smaps_rollup", O_RDONLY | O_CLOEXEC);
  REQUIRE(fd >= 0);
  size_t length = 0;
  for (ssize_t n; length < sizeof text - 1 && (n = ::read(fd, text + length, sizeof text - 1 - length)) > 0;)
    length += size_t(n);
  ::close(fd);
  text[length] = '\0';
  const char* rss = std::strstr(text, "\nRss:");
  REQUIRE(rss != nullptr);
  return std::strtol(rss + 5, nullptr, 10);
}

Memory memory_now() { return {resident_kib(), live_blocks.load(), live_bytes.load()}; }

// The display under test, with the memory figures taken after frame first_sample and after frame `last`. `settle`
// runs after each frame, before any sample: the bench trims its own logs there.
class Sampled final : public Display {
 public:
  Sampled(Display& display, long last, std::function<void()> settle)
      : display_(display), last_(last), settle_(std::move(settle)) {}

  int32_t width() const override { return display_.width(); }
  int32_t height() const override { return display_.height(); }
  PixelFormat format() const override { return display_.format(); }
  std::optional<Target> direct_target() override { return display_.direct_target(); }
  void begin_frame() override { display_.begin_frame(); }
  void band(const Band& band) override { display_.band(band); }
  void end_frame() override {
    display_.end_frame();
    ++frames_;
    if (settle_) settle_();
    if (frames_ == first_sample) early = memory_now();
    if (frames_ == last_) late = memory_now();
  }
  std::string report() const override { return display_.report(); }

  Memory early, late;

 private:
  Display& display_;
  long frames_ = 0, last_;
  std::function<void()> settle_;
};

// A tilted torus, off centre, turning 7 degrees a frame: its silhouette and shading change every frame, and a turn
// takes 360 frames, so frame n and frame n - 1 always differ.
Scene soak_scene() {
  Scene s = test::standard_scene();
  s.background = {0.2, 0.45, 0.7};
  s.objects[0].model.translate = {0.2, 0, -3.5};
  s.objects[0].model.rotate_degrees = {60, 0, 0};
  s.objects[0].spin_y_degrees = 7;
  s.dither = true;
  s.band_height = 32;
  return s;
}

// As fixel-run does: the display decides size and format.
Scene for_display(Scene s, const Display& display) {
  s.width = display.width();
  s.height = display.height();
  s.pixel_format = std::string(pixel_format_names[size_t(display.format())]);
  if (s.band_height > s.height) s.band_height = 0;
  return s;
}

// What fixel-sim's render command makes of frame `n` of the scene.
FrameImage fixel_sim_frame(const Scene& scene, const MeshView& mesh, int n) {
  SceneRenderer sim(scene, mesh, "fixel-sim");
  FrameImage image;
  REQUIRE(sim.render(n, image) == Status::ok);
  REQUIRE(sim.stats().pixels_written > 1000);  // the torus is on screen
  return image;
}

struct Soak {
  RunResult run;
  Memory early, late;
};

// fixel-run's loop for `frames` frames of the scene on `display`.
Soak soak(const Scene& scene, const MeshView& mesh, Display& display, long frames, std::function<void()> settle) {
  SceneRenderer renderer(scene, mesh, "soak", true);
  Sampled sampled(display, frames, std::move(settle));
  // Once before the run: the first call faults in the sampling code itself (with the kernel's fault-around, 64 KiB
  // of libc's text at once), which would otherwise land between the two samples.
  memory_now();
  // No once-a-second report (fixel-run --quiet). Its first run, a second in and so after the first sample, faults in
  // its code and stack once: 4 to 68 KiB more resident at the end of runs that reported to /dev/null, with the heap
  // the same. That is not growth with the frames, but it would hide any that is.
  RunOptions options;
  options.frames = frames;
  REQUIRE_FALSE(stop_requested());
  Soak s;
  s.run = run_scene(renderer, sampled, options);
  s.early = sampled.early;
  s.late = sampled.late;
  return s;
}

// One line of figures, for tools/soak.sh and docs/robustness.md; then the checks.
void report_and_check(const char* name, const Soak& s, long frames, long wrong_pixels, long wrong_before) {
  char memory[200] = "memory not measured (ASan)";
  if (FIXEL_SOAK_COUNTS_MEMORY)
    std::snprintf(memory, sizeof memory,
                  "RSS %ld KiB after %ld frames, %ld KiB at the end; heap %ld blocks %zu B, %ld blocks %zu B",
                  s.early.rss_kib, first_sample, s.late.rss_kib, s.early.heap_blocks, s.early.heap_bytes,
                  s.late.heap_blocks, s.late.heap_bytes);
  std::printf("soak %s: %ld frames in %.1f s (%.0f fps); %s; last frame %s fixel-sim's\n", name, s.run.frames,
              s.run.seconds, double(s.run.frames) / s.run.seconds, memory,
              wrong_pixels == 0 ? "equals" : "differs from");
  std::fflush(stdout);
  CHECK(s.run.frames == frames);
  CHECK(wrong_pixels == 0);
  CHECK(wrong_before > 0);  // the animation still advances: the frame before the last looks different
  if (FIXEL_SOAK_COUNTS_MEMORY) {
    CHECK(s.late.heap_blocks == s.early.heap_blocks);
    CHECK(s.late.heap_bytes == s.early.heap_bytes);
    // Under qemu-user (the cross suites) the resident set is the emulator's, translation cache included: it is
    // printed, not checked; the heap still is.
#if !defined(FIXEL_UNDER_EMULATOR)
    CHECK(s.late.rss_kib == s.early.rss_kib);
#endif
  }
}

// The tests' file-backed framebuffer at the soak's size (fake_device's is 40 × 30), RGB565 with `pages` pages. The
// device's log of pans is emptied at each pan, so that the bench's own bookkeeping does not grow with the frames.
struct SoakFramebuffer : test::FakeFramebuffer {
  SoakFramebuffer(const std::string& dir, uint32_t width, uint32_t height, uint32_t pages) {
    file = dir + "/fb-memory";
    var.xres = var.xres_virtual = width;
    var.yres = height;
    var.yres_virtual = height * pages;
    var.bits_per_pixel = test::rgb565.bits_per_pixel;
    var.red = test::rgb565.red;
    var.green = test::rgb565.green;
    var.blue = test::rgb565.blue;
    fix.visual = FB_VISUAL_TRUECOLOR;
    fix.line_length = width * 2;
    fix.smem_len = fix.line_length * var.yres_virtual;
    fix.ypanstep = 1;
    const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    REQUIRE(fd >= 0);
    REQUIRE(::ftruncate(fd, off_t(fix.smem_len)) == 0);
    ::close(fd);
  }
  int pan_display(int handle, const fb_var_screeninfo& v) override {
    const int r = FakeFramebuffer::pan_display(handle, v);
    pans.clear();
    pan_vmodes.clear();
    return r;
  }
};

void soak_framebuffer(const char* name, uint32_t pages) {
  const long frames = soak_frames();
  const BakedMeshFile mesh = test::baked(host::make_torus(1.0, 0.35, 48, 24));
  TempDir dir;
  SoakFramebuffer fb(dir.path, 160, 120, pages);
  test::FakeConsole console;
  DisplayOptions options;
  options.fb = "/dev/fb0";
  Soak s;
  Scene scene;
  uint32_t shown = 0;  // the page on show at the end (closing the display pans back to the page it found)
  {
    const std::unique_ptr<Display> display = open_framebuffer(options, fb, console);
    scene = for_display(soak_scene(), *display);
    s = soak(scene, mesh.view(), *display, frames, {});
    CHECK(display->report().rfind(pages == 2 ? "page flip" : "copied ", 0) == 0);  // the configuration named
    shown = fb.var.yoffset;
  }
  const std::vector<uint8_t> memory = fb.bytes();
  FrameImage last = fixel_sim_frame(scene, mesh.view(), int(frames - 1));
  FrameImage before = fixel_sim_frame(scene, mesh.view(), int(frames - 2));
  report_and_check(name, s, frames, test::page_mismatches(fb, memory, shown, last),
                   test::page_mismatches(fb, memory, shown, before));
}

// The emulator's viewer image against a frame in rgb565_be: the pixels that differ.
long panel_mismatches(const std::vector<uint16_t>& seen, const FrameImage& frame) {
  if (seen.size() != size_t(frame.width) * size_t(frame.height)) return long(seen.size());
  long wrong = 0;
  for (size_t i = 0; i < seen.size(); ++i)
    wrong += seen[i] != uint16_t(frame.pixels[2 * i] << 8 | frame.pixels[2 * i + 1]);
  return wrong;
}

// The bench's logs emptied and their memory released, so that at the samples they hold nothing whatever the frame
// before sent. PanelEmulator keeps every command in a log it has no way to clear; the vector is not const (commands()
// hands out a const view of it), so emptying it through that view is defined. That is done only while the command in
// progress is RAMWR, which is never written back into the log.
void trim_logs(PanelBench& bench) {
  std::vector<PanelBench::Event>().swap(bench.events);
  const auto& commands = bench.emulator.commands();
  if (!commands.empty() && commands.back().code == dcs::ramwr)
    std::vector<test::PanelEmulator::Command>().swap(const_cast<std::vector<test::PanelEmulator::Command>&>(commands));
}

}  // namespace

TEST_CASE("soak: framebuffer with page flipping", "[soak]") { soak_framebuffer("framebuffer, page flip", 2); }

TEST_CASE("soak: framebuffer copying changed rows", "[soak]") { soak_framebuffer("framebuffer, row copy", 1); }

TEST_CASE("soak: SPI panel with partial updates into the panel emulator", "[soak]") {
  const long frames = soak_frames();
  const BakedMeshFile mesh = test::baked(host::make_torus(1.0, 0.35, 48, 24));
  const PanelType* type = find_panel_type("st7735r-greentab");  // 128 × 160 of a 132 × 162 RAM: offsets at work
  REQUIRE(type != nullptr);
  const int rotation = 90;
  PanelBench bench(test::panel_module(type->name));
  PanelOptions options;
  options.rotation = rotation;
  Soak s;
  Scene scene;
  {
    PanelDisplay display(*type, options, bench.bus(), bench.lines(), bench.sleeper());
    scene = for_display(soak_scene(), display);
    s = soak(scene, mesh.view(), display, frames, [&bench] { trim_logs(bench); });
    CHECK(display.last_frame().windows > 0);  // the last frame went as a partial update
    CHECK(display.last_frame().bytes < display.full_frame_bytes());
  }
  CHECK(bench.emulator.errors() == std::vector<std::string>{});
  CHECK(bench.bad_transfers == 0);
  const std::vector<uint16_t> glass = bench.emulator.glass(rotation);
  const FrameImage last = fixel_sim_frame(scene, mesh.view(), int(frames - 1));
  const FrameImage before = fixel_sim_frame(scene, mesh.view(), int(frames - 2));
  report_and_check("SPI panel, partial", s, frames, panel_mismatches(glass, last), panel_mismatches(glass, before));
}
