// SPDX-License-Identifier: MIT
// Fakes of the devices the displays drive, shared by the display tests: a framebuffer driver whose memory is a real
// temporary file (mapped with the real mmap), and a recording virtual console.
#pragma once
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <linux/kd.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "console.h"
#include "framebuffer.h"
#include "scene_renderer.h"

namespace fixel::test {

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
  std::function<void()> on_vsync;  // run at each FBIO_WAITFORVSYNC: a test acting in the middle of end_frame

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
    if (on_vsync) on_vsync();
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

inline constexpr uint32_t frame_w = 40, frame_h = 30;

// A true-colour mode of frame_w × frame_h with `extra` bytes of padding per row and yres_virtual pages, backed by
// a zeroed file in `dir`.
inline FakeFramebuffer fake_device(const std::string& dir, const Channels& c, uint32_t pages, uint32_t extra = 0,
                            uint32_t xoffset = 0, unsigned long smem_start = 0) {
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

inline const Channels rgb565{16, {11, 5, 0}, {5, 6, 0}, {0, 5, 0}};

inline uint32_t field(uint32_t value, const fb_bitfield& f) { return (value >> f.offset) & ((1u << f.length) - 1u); }

// Pixels of the page at `yoffset` that differ from the image, both as bytes and as the kernel's channel bitfields
// decode them (little-endian pixel values) against the levels fixel meant.
inline int page_mismatches(const FakeFramebuffer& d, const std::vector<uint8_t>& bytes, uint32_t yoffset,
                           platform::FrameImage& image) {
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

// The console's ioctls as a log: "open PATH", "get", "set MODE", "close". With report_fd set, each entry is written
// there as a line instead, for a child process to tell its parent; set_mode then does only a write(2), which is
// async-signal-safe, since a signal handler may call it (ConsoleGraphicsMode::restore_now).
struct FakeConsole : platform::ConsoleDevice {
  std::vector<std::string> log;
  int report_fd = -1;
  std::string refuse_open;  // a path whose open fails with EACCES
  std::string no_vt;        // a path that is not a virtual console (KDGETMODE fails)
  int mode = KD_TEXT;
  std::string opened;

  int open(const std::string& path) override {
    record("open " + path);
    if (path == refuse_open) return -EACCES;
    opened = path;
    return 5;
  }
  int get_mode(int handle, int& m) override {
    REQUIRE(handle == 5);
    record("get");
    if (opened == no_vt) return -ENOTTY;
    m = mode;
    return 0;
  }
  int set_mode(int handle, int m) override {
    char entry[] = "set ?";  // built without allocating: see above
    if (m >= 0 && m <= 9) entry[4] = char('0' + m);
    record(handle == 5 ? entry : "set on a handle never opened");
    mode = m;
    return 0;
  }
  void close(int handle) override {
    REQUIRE(handle == 5);
    record("close");
  }

 private:
  void record(std::string_view entry) {
    if (report_fd < 0) {
      log.emplace_back(entry);
      return;
    }
    // One write per line, under PIPE_BUF, so a pipe takes it whole; if the reader is gone there is no one to tell.
    char line[128];
    const size_t n = std::min(entry.size(), sizeof line - 1);
    std::memcpy(line, entry.data(), n);
    line[n] = '\n';
    if (::write(report_fd, line, n + 1) < 0) return;
  }
};

using Log = std::vector<std::string>;

}  // namespace fixel::test
