// The framebuffer display against a fake device whose memory is a real temporary file (mapped with the real mmap):
// every supported layout pixel for pixel, page flipping, the copy fallback, bad devices; and the console mode switch.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <linux/kd.h>
#include <sys/stat.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "console.h"
#include "framebuffer.h"
#include "scene_file.h"
#include "scene_fixture.h"
#include "scene_renderer.h"

using namespace fixel;
using platform::DisplayError;
using platform::FramebufferDisplay;
using platform::FrameImage;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  std::string path = (fs::temp_directory_path() / "fixel-test-framebuffer-XXXXXX").string();
  TempDir() { REQUIRE(mkdtemp(path.data()) != nullptr); }
  ~TempDir() { fs::remove_all(path); }
};

// A framebuffer driver as the display sees it: configurable screen info and failures; memory is `file`.
struct FakeFramebuffer : platform::FramebufferDevice {
  std::string file;
  fb_var_screeninfo var{};
  fb_fix_screeninfo fix{};
  int open_error = 0, fscreeninfo_error = 0, vscreeninfo_error = 0, pan_error = 0, mmap_error = 0;
  int vsync_error = 0;
  std::vector<uint32_t> pans;  // yoffset of every FBIOPAN_DISPLAY, refused or not
  std::vector<uint32_t> pan_vmodes;
  int vsync_calls = 0;
  int open_handles = 0, mappings = 0;

  int open(const std::string&) override {
    if (open_error) return open_error;
    const int fd = ::open(file.c_str(), O_RDWR | O_CLOEXEC);
    REQUIRE(fd >= 0);
    ++open_handles;
    return fd;
  }
  int get_vscreeninfo(int, fb_var_screeninfo& v) override {
    v = var;
    return vscreeninfo_error;
  }
  int get_fscreeninfo(int, fb_fix_screeninfo& f) override {
    f = fix;
    return fscreeninfo_error;
  }
  int pan_display(int, const fb_var_screeninfo& v) override {
    pans.push_back(v.yoffset);
    pan_vmodes.push_back(v.vmode);
    if (pan_error) return pan_error;
    REQUIRE(v.xoffset == var.xoffset);
    REQUIRE(v.yoffset + var.yres <= var.yres_virtual);
    var.yoffset = v.yoffset;  // what the kernel does: the visible page is now at yoffset
    return 0;
  }
  int wait_for_vsync(int) override {
    ++vsync_calls;
    return vsync_error;
  }
  int mmap(int handle, size_t length, uint8_t*& memory) override {
    if (mmap_error) return mmap_error;
    void* p = ::mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_SHARED, handle, 0);
    REQUIRE(p != MAP_FAILED);
    memory = static_cast<uint8_t*>(p);
    ++mappings;
    return 0;
  }
  void munmap(uint8_t* memory, size_t length) override {
    ::munmap(memory, length);
    --mappings;
  }
  void close(int handle) override {
    ::close(handle);
    --open_handles;
  }

  size_t page_offset() const { return size_t(fix.smem_start % uint64_t(sysconf(_SC_PAGESIZE))); }
  // Byte offset in the file of pixel (x, y) of the page at yoffset, as the kernel's documentation defines it.
  size_t offset(uint32_t x, uint32_t y, uint32_t yoffset) const {
    return page_offset() + (y + yoffset) * fix.line_length + (x + var.xoffset) * (var.bits_per_pixel / 8);
  }
  std::vector<uint8_t> bytes() const {
    std::vector<uint8_t> b(page_offset() + fix.smem_len);
    const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
    REQUIRE(fd >= 0);
    REQUIRE(::pread(fd, b.data(), b.size(), 0) == ssize_t(b.size()));
    ::close(fd);
    return b;
  }
  void poke(size_t at, uint8_t value) const {
    const int fd = ::open(file.c_str(), O_WRONLY | O_CLOEXEC);
    REQUIRE(fd >= 0);
    REQUIRE(::pwrite(fd, &value, 1, off_t(at)) == 1);
    ::close(fd);
  }
};

struct Channels {
  uint32_t bits_per_pixel;
  fb_bitfield red, green, blue;
};

constexpr uint32_t frame_w = 40, frame_h = 30;

// A true-colour mode of frame_w × frame_h with `extra` bytes of padding per row and yres_virtual pages, backed by
// a zeroed file in `dir`.
FakeFramebuffer fake_device(const std::string& dir, const Channels& c, uint32_t pages, uint32_t extra = 0,
                            uint32_t xoffset = 0, uint64_t smem_start = 0) {
  FakeFramebuffer d;
  d.file = dir + "/fb-memory";
  d.var.xres = frame_w;
  d.var.yres = frame_h;
  d.var.xoffset = xoffset;
  d.var.xres_virtual = frame_w + xoffset;
  d.var.yres_virtual = frame_h * pages;
  d.var.bits_per_pixel = c.bits_per_pixel;
  d.var.red = c.red;
  d.var.green = c.green;
  d.var.blue = c.blue;
  if (c.bits_per_pixel == 32) d.var.transp = {24, 8, 0};
  d.fix.visual = FB_VISUAL_TRUECOLOR;
  d.fix.line_length = d.var.xres_virtual * c.bits_per_pixel / 8 + extra;
  d.fix.smem_len = d.fix.line_length * d.var.yres_virtual;
  d.fix.smem_start = smem_start;
  d.fix.ypanstep = 1;
  const int fd = ::open(d.file.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  REQUIRE(fd >= 0);
  REQUIRE(::ftruncate(fd, off_t(d.page_offset() + d.fix.smem_len)) == 0);
  ::close(fd);
  return d;
}

const Channels rgb565{16, {11, 5, 0}, {5, 6, 0}, {0, 5, 0}};

// A torus off-centre and turning: frames differ in the middle rows; the top and bottom rows are background.
struct TestScene {
  platform::BakedMeshFile mesh = test::baked(host::make_torus(1.0, 0.35, 24, 12));
  platform::Scene scene = test::standard_scene();
  TestScene() {
    scene.width = int(frame_w);
    scene.height = int(frame_h);
    scene.background = {0.2, 0.45, 0.7};
    scene.model.translate = {0.2, 0, -3.5};
    scene.model.rotate_degrees = {60, 0, 0};
    scene.spin_y_degrees = 25;
  }
  FrameImage render(PixelFormat format, int frame) {
    scene.pixel_format = std::string(platform::pixel_format_names[int(format)]);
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

uint32_t field(uint32_t value, const fb_bitfield& f) { return (value >> f.offset) & ((1u << f.length) - 1u); }

// Pixels of the page at `yoffset` that differ from the image, both as bytes and as the kernel's channel bitfields
// decode them (little-endian pixel values) against the levels fixel meant.
int page_mismatches(const FakeFramebuffer& d, const std::vector<uint8_t>& bytes, uint32_t yoffset, FrameImage& image) {
  const uint32_t bpp = d.var.bits_per_pixel / 8;
  const Target expected = image.target();
  int bad = 0;
  for (uint32_t y = 0; y < d.var.yres; ++y)
    for (uint32_t x = 0; x < d.var.xres; ++x) {
      const uint8_t* got = bytes.data() + d.offset(x, y, yoffset);
      uint32_t value = 0;
      for (uint32_t i = 0; i < bpp; ++i) value |= uint32_t{got[i]} << (8 * i);
      const Levels want = load_pixel(expected, int32_t(x), int32_t(y));
      const bool same_bytes = std::memcmp(got, image.pixels.data() + y * uint32_t(image.stride) + x * bpp, bpp) == 0;
      if (!same_bytes || field(value, d.var.red) != want.r || field(value, d.var.green) != want.g ||
          field(value, d.var.blue) != want.b)
        ++bad;
    }
  return bad;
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
    uint64_t smem_start;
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
        INFO("bpp " << c.channels.bits_per_pixel << " format " << platform::pixel_format_names[int(c.format)]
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

namespace {

// The console's ioctls as a log: "open PATH", "get", "set MODE", "close".
struct FakeConsole : platform::ConsoleDevice {
  std::vector<std::string> log;
  std::string refuse_open;  // a path whose open fails with EACCES
  std::string no_vt;        // a path that is not a virtual console (KDGETMODE fails)
  int mode = KD_TEXT;
  std::string opened;

  int open(const std::string& path) override {
    log.push_back("open " + path);
    if (path == refuse_open) return -EACCES;
    opened = path;
    return 5;
  }
  int get_mode(int handle, int& m) override {
    REQUIRE(handle == 5);
    log.push_back("get");
    if (opened == no_vt) return -ENOTTY;
    m = mode;
    return 0;
  }
  int set_mode(int handle, int m) override {
    REQUIRE(handle == 5);
    log.push_back("set " + std::to_string(m));
    mode = m;
    return 0;
  }
  void close(int handle) override {
    REQUIRE(handle == 5);
    log.push_back("close");
  }
};

using Log = std::vector<std::string>;

}  // namespace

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
  CHECK(device.get_mode(handle, mode) == -ENOTTY);
  device.close(handle);
  CHECK(device.open(dir.path + "/missing") == -ENOENT);
}
