// SPDX-License-Identifier: MIT
// Linux framebuffer display (/dev/fbN): frames rendered straight into the mapped video memory and shown by panning
// between two pages, or, where the driver cannot pan, rendered into RAM and copied in row by row (changed rows only).
//
// Everything the kernel does is behind FramebufferDevice, one function per operation, so tests run the real display
// code against a temporary file standing in for the device.
#pragma once
#include <linux/fb.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "display.h"

namespace fixel::platform {

// The kernel's framebuffer operations. Each returns 0 (or a handle) on success and −errno on failure.
class FramebufferDevice {
 public:
  virtual ~FramebufferDevice() = default;
  virtual int open(const std::string& path) = 0;  // a handle >= 0
  virtual int get_vscreeninfo(int handle, fb_var_screeninfo& var) = 0;  // FBIOGET_VSCREENINFO
  virtual int get_fscreeninfo(int handle, fb_fix_screeninfo& fix) = 0;  // FBIOGET_FSCREENINFO
  virtual int pan_display(int handle, const fb_var_screeninfo& var) = 0;  // FBIOPAN_DISPLAY to var.x/yoffset
  virtual int wait_for_vsync(int handle) = 0;                          // FBIO_WAITFORVSYNC, first CRTC
  virtual int mmap(int handle, size_t length, uint8_t*& memory) = 0;   // shared, read/write, from offset 0
  virtual void munmap(uint8_t* memory, size_t length) = 0;
  virtual void close(int handle) = 0;
};

// The real device: open(2), ioctl(2) and mmap(2). Stateless, so one instance serves every display.
class SystemFramebufferDevice final : public FramebufferDevice {
 public:
  int open(const std::string& path) override;
  int get_vscreeninfo(int handle, fb_var_screeninfo& var) override;
  int get_fscreeninfo(int handle, fb_fix_screeninfo& fix) override;
  int pan_display(int handle, const fb_var_screeninfo& var) override;
  int wait_for_vsync(int handle) override;
  int mmap(int handle, size_t length, uint8_t*& memory) override;
  void munmap(uint8_t* memory, size_t length) override;
  void close(int handle) override;
};
FramebufferDevice& system_framebuffer_device();

struct FramebufferOptions {
  bool vsync = true;  // wait for vertical blank after each flip or before each copy, where the driver can
};

// Supports 16 bpp (RGB565, BGR565), 24 bpp (RGB888, BGR888) and 32 bpp (XRGB8888, XBGR8888) true-colour modes.
// Throws DisplayError ("/dev/fb0: problem; what to do") for a device that is missing, refused or unsupported.
class FramebufferDisplay final : public Display {
 public:
  explicit FramebufferDisplay(const std::string& path, const FramebufferOptions& options = {},
                              FramebufferDevice& device = system_framebuffer_device());
  ~FramebufferDisplay() override;
  FramebufferDisplay(const FramebufferDisplay&) = delete;
  FramebufferDisplay& operator=(const FramebufferDisplay&) = delete;

  int32_t width() const override { return width_; }
  int32_t height() const override { return height_; }
  PixelFormat format() const override { return format_; }
  std::optional<Target> direct_target() override;  // the hidden page, or the RAM back buffer
  void band(const Band& band) override;
  void end_frame() override;
  std::string report() const override;  // "page flip" or "copied N of H rows"

  bool page_flipping() const { return flipping_; }

 private:
  void open_device();  // the constructor's work; release() undoes what it got to
  [[noreturn]] void fail(const std::string& problem) const;
  void release();
  uint8_t* page(uint32_t yoffset) const;  // row 0, column 0 of the visible area at this yoffset
  Target draw_target();                   // where this frame's pixels go
  void wait_for_vsync();
  void fall_back_to_copying();
  int32_t copy_changed_rows();

  std::string path_;
  FramebufferOptions options_;
  FramebufferDevice& device_;
  int handle_ = -1;
  fb_var_screeninfo original_{};  // as found: restored on exit if we panned
  fb_var_screeninfo var_{};       // var_.yoffset is the page being shown
  int32_t width_ = 0, height_ = 0, stride_ = 0, row_bytes_ = 0;
  PixelFormat format_ = PixelFormat::rgb565;
  uint8_t* map_ = nullptr;
  size_t map_length_ = 0;
  uint8_t* memory_ = nullptr;  // the framebuffer's byte 0: map_ plus smem_start's offset within its page
  bool flipping_ = false;
  uint32_t hidden_ = 0;        // yoffset of the page being drawn, when flipping
  bool panned_ = false;
  bool vsync_works_ = true;
  // Copying: the frame being drawn, and what the visible memory holds (valid once written in full).
  std::vector<uint8_t> back_, shown_;
  bool shown_valid_ = false;
  int32_t rows_copied_ = 0;
};

}  // namespace fixel::platform
