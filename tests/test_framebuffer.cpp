// SPDX-License-Identifier: MIT
// The framebuffer display against a fake device whose memory is a real temporary file (mapped with the real mmap):
// every supported layout pixel for pixel, page flipping, the copy fallback, bad devices; the console mode switch;
// and fixel-run's pairing of the two, which leaves the console alone when the framebuffer cannot be used.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <linux/kd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include "console.h"
#include "display_factory.h"
#include "fakes.h"
#include "framebuffer.h"
#include "scene_file.h"
#include "scene_fixture.h"
#include "scene_renderer.h"
#include "temp_dir.h"

using namespace fixel;
using platform::DisplayError;
using platform::FramebufferDisplay;
using platform::FrameImage;
using test::Channels;
using test::FakeConsole;
using test::FakeFramebuffer;
using test::frame_h;
using test::frame_w;
using test::Log;
using test::TempDir;
using test::fake_device;
using test::page_mismatches;
using test::rgb565;

namespace {

// A torus off-centre and turning: frames differ in the middle rows; the top and bottom rows are background.
struct TestScene {
  platform::BakedMeshFile mesh = test::baked(host::make_torus(1.0, 0.35, 24, 12));
  platform::Scene scene = test::standard_scene();
  TestScene() {
    scene.width = int(frame_w);
    scene.height = int(frame_h);
    scene.background = {0.2, 0.45, 0.7};
    scene.objects[0].model.translate = {0.2, 0, -3.5};
    scene.objects[0].model.rotate_degrees = {60, 0, 0};
    scene.objects[0].spin_y_degrees = 25;
  }
  FrameImage render(PixelFormat format, int frame) {
    scene.pixel_format = std::string(platform::pixel_format_names[size_t(format)]);
    platform::SceneRenderer renderer(scene, mesh.view(), "test scene");
    FrameImage image;
    REQUIRE(renderer.render(frame, image) == Status::ok);
    REQUIRE(renderer.stats().pixels_written > 100);
    return image;
  }
};

// One frame through the display: bands of `band_height` rows from the image, or (0) the image copied into
// direct_target() as the renderer would draw it there.
void show(platform::Display& display, FrameImage& image, int32_t band_height) {
  display.begin_frame();
  if (band_height == 0) {
    const std::optional<Target> t = display.direct_target();
    REQUIRE(t);
    REQUIRE(t->width == image.width);
    REQUIRE(t->height == image.height);
    REQUIRE(t->format == image.format);
    for (int32_t y = 0; y < image.height; ++y)
      std::memcpy(t->pixels + y * t->stride, image.pixels.data() + y * image.stride, size_t(image.stride));
  } else {
    for (int32_t y = 0; y < image.height; y += band_height) {
      const int32_t rows = std::min(band_height, image.height - y);
      const Target t{image.pixels.data() + y * image.stride, image.width, rows, image.stride, image.format};
      display.band({&t, image.depth.data() + y * image.width, y, y + rows});
    }
  }
  display.end_frame();
}


int rows_differing(const FrameImage& a, const FrameImage& b) {
  int n = 0;
  for (int32_t y = 0; y < a.height; ++y)
    n += std::memcmp(a.pixels.data() + y * a.stride, b.pixels.data() + y * b.stride, size_t(a.stride)) != 0;
  return n;
}

std::string error_of(FakeFramebuffer& d, const std::string& path = "/dev/fb7") {
  try {
    FramebufferDisplay display(path, {}, d);
  } catch (const DisplayError& e) {
    CHECK(d.open_handles == 0);
    CHECK(d.mappings == 0);
    return e.what();
  }
  FAIL("no DisplayError");
  return {};
}

std::string real_device_error(const std::string& path) {
  try {
    FramebufferDisplay display(path);
  } catch (const DisplayError& e) {
    return e.what();
  }
  FAIL("no DisplayError for " << path);
  return {};
}

}  // namespace

TEST_CASE("every supported layout lands pixel for pixel at base + y·line_length + x·bpp of the visible page") {
  struct Case {
    Channels channels;
    PixelFormat format;
  };
  const Case cases[] = {
      {rgb565, PixelFormat::rgb565},
      {{16, {0, 5, 0}, {5, 6, 0}, {11, 5, 0}}, PixelFormat::bgr565},
      {{24, {16, 8, 0}, {8, 8, 0}, {0, 8, 0}}, PixelFormat::bgr888},  // bytes B, G, R
      {{24, {0, 8, 0}, {8, 8, 0}, {16, 8, 0}}, PixelFormat::rgb888},
      {{32, {16, 8, 0}, {8, 8, 0}, {0, 8, 0}}, PixelFormat::xrgb8888},
      {{32, {0, 8, 0}, {8, 8, 0}, {16, 8, 0}}, PixelFormat::xbgr8888},
  };
  struct Geometry {
    uint32_t extra, xoffset;
    unsigned long smem_start;  // fb_fix_screeninfo's type: 32 bits on armhf
  };
  // Tight rows; then padded rows, a panned-right view and a framebuffer starting 0x340 bytes into its page.
  const Geometry geometries[] = {{0, 0, 0}, {20, 3, 0x12340}};
  TestScene scene;
  for (const Case& c : cases)
    for (const Geometry& g : geometries)
      for (uint32_t pages : {1u, 2u}) {
        TempDir dir;
        FakeFramebuffer d = fake_device(dir.path, c.channels, pages, g.extra, g.xoffset, g.smem_start);
        FramebufferDisplay display("/dev/fb0", {}, d);
        INFO("bpp " << c.channels.bits_per_pixel << " format " << platform::pixel_format_names[size_t(c.format)]
                    << " line_length " << d.fix.line_length << " pages " << pages);
        REQUIRE(display.format() == c.format);
        REQUIRE(display.width() == int32_t(frame_w));
        REQUIRE(display.height() == int32_t(frame_h));
        REQUIRE(display.page_flipping() == (pages == 2));
        int frame = 0;
        for (int32_t band_height : {1, 7, int32_t(frame_h), 0}) {
          FrameImage image = scene.render(c.format, frame++);
          show(display, image, band_height);
          INFO("band height " << band_height << " (0: direct) yoffset " << d.var.yoffset);
          CHECK(page_mismatches(d, d.bytes(), d.var.yoffset, image) == 0);
        }
        CHECK(d.pans.size() == (pages == 2 ? 4u : 0u));
      }
}

TEST_CASE("page flipping: frames alternate between the halves, panned to with their yoffset") {
  TempDir dir;
  FakeFramebuffer d = fake_device(dir.path, rgb565, 2, 6);
  d.var.vmode = FB_VMODE_YWRAP;  // as fbcon's wrap-around scrolling leaves it
  TestScene scene;
  FrameImage a = scene.render(PixelFormat::rgb565, 0), b = scene.render(PixelFormat::rgb565, 1);
  REQUIRE(rows_differing(a, b) > 0);
  {
    FramebufferDisplay display("/dev/fb0", {}, d);
    REQUIRE(display.page_flipping());
    CHECK(display.report() == "page flip");
    // Frames are drawn in place, into the page not on screen: here the lower half.
    CHECK(display.direct_target()->stride == int32_t(d.fix.line_length));
    show(display, a, 5);
    CHECK(d.pans == std::vector<uint32_t>{frame_h});
    CHECK(page_mismatches(d, d.bytes(), frame_h, a) == 0);
    show(display, b, 0);
    CHECK(d.pans == std::vector<uint32_t>{frame_h, 0});
    std::vector<uint8_t> bytes = d.bytes();
    CHECK(page_mismatches(d, bytes, 0, b) == 0);
    CHECK(page_mismatches(d, bytes, frame_h, a) == 0);  // the hidden page keeps the previous frame
    show(display, a, 30);
    CHECK(d.pans == std::vector<uint32_t>{frame_h, 0, frame_h});
    CHECK(page_mismatches(d, d.bytes(), frame_h, a) == 0);
    CHECK(d.vsync_calls == 3);  // after every flip
    for (uint32_t vmode : d.pan_vmodes) CHECK((vmode & FB_VMODE_YWRAP) == 0);  // pages are panned to, not wrapped
    CHECK(display.report() == "page flip");
  }
  CHECK(d.pans == std::vector<uint32_t>{frame_h, 0, frame_h, 0});  // back to the page found, on exit
  CHECK(d.open_handles == 0);
  CHECK(d.mappings == 0);
}

TEST_CASE("vsync: asked once per frame, not again once the driver says it has none, never when turned off") {
  TempDir dir;
  TestScene scene;
  FrameImage a = scene.render(PixelFormat::rgb565, 0);
  for (uint32_t pages : {1u, 2u}) {
    FakeFramebuffer d = fake_device(dir.path, rgb565, pages);
    d.vsync_error = -ENOTTY;
    {
      FramebufferDisplay display("/dev/fb0", {}, d);
      for (int i = 0; i < 3; ++i) show(display, a, 0);
    }
    CHECK(d.vsync_calls == 1);
    platform::FramebufferOptions no_vsync;
    no_vsync.vsync = false;
    d.vsync_calls = 0;
    {
      FramebufferDisplay display("/dev/fb0", no_vsync, d);
      show(display, a, 0);
    }
    CHECK(d.vsync_calls == 0);
  }
}

TEST_CASE("without room to pan, frames are copied in, changed rows only") {
  TempDir dir;
  TestScene scene;
  FrameImage a = scene.render(PixelFormat::rgb565, 0), b = scene.render(PixelFormat::rgb565, 1);
  const int changed = rows_differing(a, b);
  REQUIRE(changed > 0);
  REQUIRE(changed < int(frame_h) - 2);
  for (const bool pan_step_zero : {false, true}) {
    FakeFramebuffer d = fake_device(dir.path, rgb565, pan_step_zero ? 2 : 1, 8);
    if (pan_step_zero) d.fix.ypanstep = 0;
    FramebufferDisplay display("/dev/fb0", {}, d);
    REQUIRE_FALSE(display.page_flipping());
    CHECK(display.direct_target()->stride == int32_t(frame_w * 2));  // a back buffer in RAM
    show(display, a, 4);
    CHECK(display.report() == "copied 30 of 30 rows");
    CHECK(page_mismatches(d, d.bytes(), 0, a) == 0);
    show(display, a, 0);
    CHECK(display.report() == "copied 0 of 30 rows");
    // Spoil a byte of row 0, which is background in both frames: a copy of only the changed rows leaves it spoilt.
    const size_t spoilt = d.offset(5, 0, 0);
    const uint8_t was = d.bytes()[spoilt];
    d.poke(spoilt, uint8_t(~was));
    show(display, b, 3);
    CHECK(display.report() == "copied " + std::to_string(changed) + " of 30 rows");
    const std::vector<uint8_t> bytes = d.bytes();
    CHECK(bytes[spoilt] == uint8_t(~was));
    d.poke(spoilt, was);
    CHECK(page_mismatches(d, d.bytes(), 0, b) == 0);
    CHECK(d.pans.empty());
    CHECK(d.vsync_calls == 3);  // before every copy
  }
}

TEST_CASE("a refused pan falls back to copying, showing that frame, and is not tried again") {
  TempDir dir;
  TestScene scene;
  FrameImage a = scene.render(PixelFormat::xrgb8888, 0), b = scene.render(PixelFormat::xrgb8888, 1);
  FakeFramebuffer d = fake_device(dir.path, {32, {16, 8, 0}, {8, 8, 0}, {0, 8, 0}}, 2, 4);
  d.pan_error = -EINVAL;
  {
    FramebufferDisplay display("/dev/fb0", {}, d);
    REQUIRE(display.page_flipping());
    show(display, a, 7);
    CHECK(d.pans == std::vector<uint32_t>{frame_h});
    CHECK_FALSE(display.page_flipping());
    CHECK(display.report() == "copied 30 of 30 rows");
    CHECK(page_mismatches(d, d.bytes(), 0, a) == 0);  // the page on screen, yoffset 0
    show(display, b, 0);
    CHECK(display.report() == "copied " + std::to_string(rows_differing(a, b)) + " of 30 rows");
    CHECK(page_mismatches(d, d.bytes(), 0, b) == 0);
    show(display, b, 30);
    CHECK(display.report() == "copied 0 of 30 rows");
  }
  CHECK(d.pans.size() == 1);  // neither retried nor restored
  CHECK(d.open_handles == 0);
}

TEST_CASE("a band that does not fit the display is refused") {
  TempDir dir;
  FakeFramebuffer d = fake_device(dir.path, rgb565, 1);
  FramebufferDisplay display("/dev/fb0", {}, d);
  std::vector<uint8_t> pixels(frame_w * 4 * 4);
  const Target wrong_format{pixels.data(), int32_t(frame_w), 4, int32_t(frame_w) * 4, PixelFormat::xrgb8888};
  CHECK_THROWS_AS(display.band({&wrong_format, nullptr, 0, 4}), DisplayError);
  const Target t{pixels.data(), int32_t(frame_w), 4, int32_t(frame_w) * 2, PixelFormat::rgb565};
  CHECK_THROWS_AS(display.band({&t, nullptr, int32_t(frame_h) - 2, int32_t(frame_h) + 2}), DisplayError);
}

TEST_CASE("bad devices: one line naming the device and what to do") {
  TempDir dir;
  FakeFramebuffer d = fake_device(dir.path, rgb565, 1);

  SECTION("missing, refused, or not a framebuffer (the real device)") {
    CHECK(real_device_error(dir.path + "/fb9") ==
          dir.path + "/fb9: no such device: is the framebuffer driver loaded? ls /dev/fb*");
    const std::string file = dir.path + "/not-fb";
    std::vector<uint8_t> zeros(4096);
    const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
    REQUIRE(fd >= 0);
    REQUIRE(::write(fd, zeros.data(), zeros.size()) == ssize_t(zeros.size()));
    ::close(fd);
    const std::string regular = real_device_error(file);
    CHECK(regular.rfind(file + ": not a framebuffer device (FBIOGET_FSCREENINFO: ", 0) == 0);
    const std::string directory = real_device_error(dir.path);
    CHECK(directory.rfind(dir.path + ": not a framebuffer device", 0) == 0);
    for (const std::string& m : {regular, directory}) CHECK(m.find('\n') == std::string::npos);
  }
  SECTION("permission denied") {
    d.open_error = -EACCES;
    CHECK(error_of(d).rfind("/dev/fb7: permission denied; add your user to the 'video' group", 0) == 0);
  }
  SECTION("ioctl failures") {
    d.fscreeninfo_error = -EIO;
    CHECK(error_of(d) == "/dev/fb7: FBIOGET_FSCREENINFO failed: " + std::string(std::strerror(EIO)));
    d.fscreeninfo_error = 0;
    d.vscreeninfo_error = -EIO;
    CHECK(error_of(d) == "/dev/fb7: FBIOGET_VSCREENINFO failed: " + std::string(std::strerror(EIO)));
  }
  SECTION("unsupported modes") {
    d.var.bits_per_pixel = 8;
    d.fix.visual = FB_VISUAL_PSEUDOCOLOR;
    CHECK(error_of(d) ==
          "/dev/fb7: 8 bpp (pseudo-colour) is not supported; use a 16, 24 or 32 bpp mode (fbset -depth 16)");
    d.var.bits_per_pixel = 16;
    d.fix.visual = FB_VISUAL_TRUECOLOR;
    d.var.red = {10, 5, 0};
    d.var.green = {5, 5, 0};
    CHECK(error_of(d).rfind("/dev/fb7: 16 bpp with red at 10/5, green at 5/5, blue at 0/5 is not supported; ", 0) ==
          0);
    d.var.bits_per_pixel = 24;  // the right bitfields for 16 bpp, the wrong depth
    d.var.red = rgb565.red;
    d.var.green = rgb565.green;
    CHECK(error_of(d).rfind("/dev/fb7: 24 bpp with red at 11/5", 0) == 0);
  }
  SECTION("memory the mode does not fit in, or that cannot be mapped") {
    d.fix.smem_len = d.fix.line_length * frame_h - 1;
    CHECK(error_of(d) == "/dev/fb7: smem_len " + std::to_string(d.fix.smem_len) + " is smaller than line_length " +
                             std::to_string(d.fix.line_length) +
                             " x yres_virtual 30; the driver reports an inconsistent mode");
    d.fix.smem_len = d.fix.line_length * frame_h;
    d.fix.line_length = frame_w * 2 - 1;
    CHECK(error_of(d).rfind("/dev/fb7: line_length 79 is shorter than a row of 40 pixels", 0) == 0);
    d.fix.line_length = frame_w * 2;
    d.var.yoffset = 1;
    CHECK(error_of(d).rfind("/dev/fb7: yoffset 1 + yres 30 is beyond yres_virtual 30", 0) == 0);
    d.var.yoffset = 0;
    d.mmap_error = -ENOMEM;
    CHECK(error_of(d) == "/dev/fb7: mmap of " + std::to_string(frame_w * 2 * frame_h) +
                             " bytes failed: " + std::strerror(ENOMEM));
  }
}

TEST_CASE("console: graphics mode while alive, the mode found restored on destruction or restore_now()") {
  FakeConsole console;
  SECTION("destruction restores") {
    {
      platform::ConsoleGraphicsMode graphics("/dev/tty0", console);
      CHECK(graphics.active());
      CHECK(graphics.warning().empty());
      CHECK(console.log == Log{"open /dev/tty0", "get", "set 1"});
    }
    CHECK(console.log == Log{"open /dev/tty0", "get", "set 1", "set 0", "close"});
  }
  SECTION("restore_now restores once, as a signal handler would") {
    {
      platform::ConsoleGraphicsMode graphics("/dev/tty0", console);
      platform::ConsoleGraphicsMode::restore_now();
      CHECK(console.log == Log{"open /dev/tty0", "get", "set 1", "set 0"});
      platform::ConsoleGraphicsMode::restore_now();
    }
    CHECK(console.log == Log{"open /dev/tty0", "get", "set 1", "set 0", "close"});
  }
  SECTION("a console found in graphics mode is left in graphics mode") {
    console.mode = KD_GRAPHICS;
    { platform::ConsoleGraphicsMode graphics("/dev/tty0", console); }
    CHECK(console.log == Log{"open /dev/tty0", "get", "set 1", "set 1", "close"});
  }
  SECTION("falls back to /dev/tty when the console cannot be opened or is not a virtual console") {
    console.refuse_open = "/dev/tty0";
    {
      platform::ConsoleGraphicsMode graphics("/dev/tty0", console);
      CHECK(graphics.active());
    }
    CHECK(console.log == Log{"open /dev/tty0", "open /dev/tty", "get", "set 1", "set 0", "close"});
    console.log.clear();
    console.refuse_open.clear();
    console.no_vt = "/dev/tty3";
    {
      platform::ConsoleGraphicsMode graphics("/dev/tty3", console);
      CHECK(graphics.active());
    }
    CHECK(console.log == Log{"open /dev/tty3", "get", "close", "open /dev/tty", "get", "set 1", "set 0", "close"});
  }
  SECTION("no console: a warning for the caller, no mode change, nothing to restore") {
    console.refuse_open = "/dev/tty0";
    console.no_vt = "/dev/tty";
    {
      platform::ConsoleGraphicsMode graphics("/dev/tty0", console);
      CHECK_FALSE(graphics.active());
      CHECK(graphics.warning().rfind("/dev/tty0: " + std::string(std::strerror(EACCES)) +
                                         "; /dev/tty: not a virtual console (KDGETMODE: ",
                                     0) == 0);
      CHECK(graphics.warning().find("'tty' group") != std::string::npos);
      platform::ConsoleGraphicsMode::restore_now();
    }
    CHECK(console.log == Log{"open /dev/tty0", "open /dev/tty", "get", "close"});
    console.log.clear();
    { platform::ConsoleGraphicsMode graphics("/dev/tty", console); }  // /dev/tty given: tried once
    CHECK(console.log == Log{"open /dev/tty", "get", "close"});
  }
  SECTION("one at a time: a second one changes nothing") {
    platform::ConsoleGraphicsMode graphics("/dev/tty0", console);
    {
      FakeConsole other;
      platform::ConsoleGraphicsMode second("/dev/tty0", other);
      CHECK_FALSE(second.active());
      CHECK_FALSE(second.warning().empty());
      CHECK(other.log.empty());
    }
    CHECK(console.log == Log{"open /dev/tty0", "get", "set 1"});
  }
}

TEST_CASE("console: the real device says a regular file is not a virtual console") {
  TempDir dir;
  const std::string file = dir.path + "/not-a-tty";
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
  REQUIRE(fd >= 0);
  ::close(fd);
  platform::SystemConsoleDevice device;
  const int handle = device.open(file);
  REQUIRE(handle >= 0);
  int mode = -1;
  const int r = device.get_mode(handle, mode);
  // The kernel's answer; qemu-user (the cross suites) answers ENOSYS for the console ioctls it does not translate.
  CHECK((r == -ENOTTY || r == -ENOSYS));
  device.close(handle);
  CHECK(device.open(dir.path + "/missing") == -ENOENT);
}

TEST_CASE("a framebuffer that cannot be used leaves the console as it was") {
  TempDir dir;
  FakeFramebuffer d = fake_device(dir.path, rgb565, 1);
  platform::DisplayOptions options;
  options.fb = "/dev/fb7";
  FakeConsole console;
  SECTION("refused") { d.open_error = -EACCES; }
  SECTION("not a framebuffer") { d.fscreeninfo_error = -ENOTTY; }
  SECTION("an unsupported mode") { d.var.bits_per_pixel = 8; }
  SECTION("memory that cannot be mapped") { d.mmap_error = -ENOMEM; }
  CHECK_THROWS_AS(platform::open_framebuffer(options, d, console), DisplayError);
  CHECK(console.log.empty());  // not even opened
  CHECK(d.open_handles == 0);
  CHECK(d.mappings == 0);
}

namespace {

// The fake framebuffer, its closing logged in the console's log: the order of the two.
struct LoggedFramebuffer final : FakeFramebuffer {
  LoggedFramebuffer(FakeFramebuffer fake, Log& l) : FakeFramebuffer(std::move(fake)), log(l) {}
  void close(int handle) override {
    log.push_back("fb close");
    FakeFramebuffer::close(handle);
  }
  Log& log;
};

}  // namespace

TEST_CASE("fixel-run's framebuffer: graphics mode while it is open, the mode found back before the device closes") {
  TempDir dir;
  FakeConsole console;
  LoggedFramebuffer d(fake_device(dir.path, rgb565, 1), console.log);
  platform::DisplayOptions options;
  options.fb = "/dev/fb0";
  options.tty = "/dev/tty2";
  {
    const std::unique_ptr<platform::Display> display = platform::open_framebuffer(options, d, console);
    CHECK(console.log == Log{"open /dev/tty2", "get", "set 1"});
    TestScene scene;
    FrameImage image = scene.render(PixelFormat::rgb565, 0);
    show(*display, image, 0);
    CHECK(page_mismatches(d, d.bytes(), 0, image) == 0);
  }
  // Text mode comes back while the framebuffer is still open: the frame stays until the console redraws.
  CHECK(console.log == Log{"open /dev/tty2", "get", "set 1", "set 0", "close", "fb close"});
  CHECK(d.open_handles == 0);
  options.keep_console = true;  // --no-console-switch
  console.log.clear();
  { const std::unique_ptr<platform::Display> display = platform::open_framebuffer(options, d, console); }
  CHECK(console.log == Log{"fb close"});
}
