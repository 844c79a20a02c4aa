// SPDX-License-Identifier: MIT
// Linux framebuffer display: mode checks, mapping, page flipping by panning, and the copy-changed-rows fallback.
#include "framebuffer.h"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <cstring>

namespace fixel::platform {

namespace {

int result(int r) { return r < 0 ? -errno : r; }

bool operator==(const fb_bitfield& a, const fb_bitfield& b) {
  return a.offset == b.offset && a.length == b.length && a.msb_right == b.msb_right;
}

// The channel layouts fixel renders, as the kernel describes them: bit offset and length within the pixel value.
// A 24 bpp pixel is three bytes of that value in the CPU's order, so red at bit 16 is the third byte on little-endian.
struct Layout {
  uint32_t bits_per_pixel;
  fb_bitfield red, green, blue;
  PixelFormat format;
};
constexpr bool little_endian = std::endian::native == std::endian::little;
constexpr Layout layouts[] = {
    {16, {11, 5, 0}, {5, 6, 0}, {0, 5, 0}, PixelFormat::rgb565},
    {16, {0, 5, 0}, {5, 6, 0}, {11, 5, 0}, PixelFormat::bgr565},
    {24, {16, 8, 0}, {8, 8, 0}, {0, 8, 0}, little_endian ? PixelFormat::bgr888 : PixelFormat::rgb888},
    {24, {0, 8, 0}, {8, 8, 0}, {16, 8, 0}, little_endian ? PixelFormat::rgb888 : PixelFormat::bgr888},
    {32, {16, 8, 0}, {8, 8, 0}, {0, 8, 0}, PixelFormat::xrgb8888},
    {32, {0, 8, 0}, {8, 8, 0}, {16, 8, 0}, PixelFormat::xbgr8888},
};

std::optional<PixelFormat> pixel_format_of(const fb_var_screeninfo& var, const fb_fix_screeninfo& fix) {
  if (fix.visual != FB_VISUAL_TRUECOLOR || var.grayscale != 0 || var.nonstd != 0) return std::nullopt;
  for (const Layout& l : layouts)
    if (var.bits_per_pixel == l.bits_per_pixel && var.red == l.red && var.green == l.green && var.blue == l.blue)
      return l.format;
  return std::nullopt;
}

std::string bitfield_text(const char* name, const fb_bitfield& f) {
  return std::string(name) + " at " + std::to_string(f.offset) + "/" + std::to_string(f.length);
}

std::string unsupported_text(const fb_var_screeninfo& var, const fb_fix_screeninfo& fix) {
  const std::string bpp = std::to_string(var.bits_per_pixel) + " bpp";
  const char* kind = var.grayscale == 1                               ? "greyscale"
                     : var.grayscale != 0                             ? "FOURCC"
                     : fix.visual == FB_VISUAL_PSEUDOCOLOR            ? "pseudo-colour"
                     : fix.visual == FB_VISUAL_STATIC_PSEUDOCOLOR     ? "static pseudo-colour"
                     : fix.visual == FB_VISUAL_DIRECTCOLOR            ? "direct-colour"
                     : fix.visual == FB_VISUAL_MONO01 || fix.visual == FB_VISUAL_MONO10 ? "monochrome"
                     : fix.visual != FB_VISUAL_TRUECOLOR              ? "unknown visual"
                     : var.nonstd != 0                                ? "non-standard"
                                                                      : nullptr;
  if (kind) return bpp + " (" + kind + ") is not supported; use a 16, 24 or 32 bpp mode (fbset -depth 16)";
  return bpp + " with " + bitfield_text("red", var.red) + ", " + bitfield_text("green", var.green) + ", " +
         bitfield_text("blue", var.blue) +
         " is not supported; use an RGB565, BGR565, RGB888, BGR888, XRGB8888 or XBGR8888 mode (fbset -depth 16)";
}

}  // namespace

int SystemFramebufferDevice::open(const std::string& path) { return result(::open(path.c_str(), O_RDWR | O_CLOEXEC)); }

int SystemFramebufferDevice::get_vscreeninfo(int handle, fb_var_screeninfo& var) {
  return result(::ioctl(handle, FBIOGET_VSCREENINFO, &var));
}

int SystemFramebufferDevice::get_fscreeninfo(int handle, fb_fix_screeninfo& fix) {
  return result(::ioctl(handle, FBIOGET_FSCREENINFO, &fix));
}

int SystemFramebufferDevice::pan_display(int handle, const fb_var_screeninfo& var) {
  fb_var_screeninfo copy = var;  // the ioctl's argument is not const
  return result(::ioctl(handle, FBIOPAN_DISPLAY, &copy));
}

int SystemFramebufferDevice::wait_for_vsync(int handle) {
  __u32 crtc = 0;
  return result(::ioctl(handle, FBIO_WAITFORVSYNC, &crtc));
}

int SystemFramebufferDevice::mmap(int handle, size_t length, uint8_t*& memory) {
  void* p = ::mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_SHARED, handle, 0);
  if (p == MAP_FAILED) return -errno;
  memory = static_cast<uint8_t*>(p);
  return 0;
}

void SystemFramebufferDevice::munmap(uint8_t* memory, size_t length) { ::munmap(memory, length); }

void SystemFramebufferDevice::close(int handle) { ::close(handle); }

FramebufferDevice& system_framebuffer_device() {
  static SystemFramebufferDevice device;
  return device;
}

FramebufferDisplay::FramebufferDisplay(const std::string& path, const FramebufferOptions& options,
                                       FramebufferDevice& device)
    : path_(path), options_(options), device_(device) {
  try {
    open_device();
  } catch (...) {
    release();
    throw;
  }
}

FramebufferDisplay::~FramebufferDisplay() {
  if (panned_ && var_.yoffset != original_.yoffset) device_.pan_display(handle_, original_);
  release();
}

void FramebufferDisplay::fail(const std::string& problem) const { throw DisplayError(path_ + ": " + problem); }

void FramebufferDisplay::release() {
  if (map_) device_.munmap(map_, map_length_);
  if (handle_ >= 0) device_.close(handle_);
}

void FramebufferDisplay::open_device() {
  const int handle = device_.open(path_);
  if (handle < 0)
    fail(video_device_open_problem(-handle, "is the framebuffer driver loaded? ls /dev/fb*", "framebuffer",
                                   "give one such as /dev/fb0"));
  handle_ = handle;

  fb_fix_screeninfo fix{};
  if (const int r = device_.get_fscreeninfo(handle_, fix); r != 0)
    fail(r == -ENOTTY || r == -EINVAL ? std::string("not a framebuffer device (FBIOGET_FSCREENINFO: ") +
                                            std::strerror(-r) + "); give one such as /dev/fb0"
                                      : std::string("FBIOGET_FSCREENINFO failed: ") + std::strerror(-r));
  if (const int r = device_.get_vscreeninfo(handle_, original_); r != 0)
    fail(std::string("FBIOGET_VSCREENINFO failed: ") + std::strerror(-r));
  var_ = original_;

  const std::optional<PixelFormat> format = pixel_format_of(var_, fix);
  if (!format) fail(unsupported_text(var_, fix));
  format_ = *format;
  const uint64_t bpp = uint64_t(bytes_per_pixel(format_));
  if (var_.xres == 0 || var_.yres == 0 || var_.xres > uint32_t(max_target_size) ||
      var_.yres > uint32_t(max_target_size))
    fail(std::to_string(var_.xres) + "x" + std::to_string(var_.yres) + " is outside 1.." +
         std::to_string(max_target_size) + " pixels a side; choose another mode (fbset -xres W -yres H)");
  // The driver's own numbers must keep every write inside the mapping.
  const uint64_t row_pixels = uint64_t(var_.xoffset) + var_.xres;
  if (row_pixels * bpp > fix.line_length)
    fail("line_length " + std::to_string(fix.line_length) + " is shorter than a row of " +
         std::to_string(row_pixels) + " pixels; the driver reports an inconsistent mode");
  if (var_.yres_virtual < var_.yres || var_.yoffset > var_.yres_virtual - var_.yres)
    fail("yoffset " + std::to_string(var_.yoffset) + " + yres " + std::to_string(var_.yres) +
         " is beyond yres_virtual " + std::to_string(var_.yres_virtual) + "; the driver reports an inconsistent mode");
  if (uint64_t(fix.smem_len) < uint64_t(fix.line_length) * var_.yres_virtual)
    fail("smem_len " + std::to_string(fix.smem_len) + " is smaller than line_length " +
         std::to_string(fix.line_length) + " x yres_virtual " + std::to_string(var_.yres_virtual) +
         "; the driver reports an inconsistent mode");
  width_ = int32_t(var_.xres);
  height_ = int32_t(var_.yres);
  stride_ = int32_t(fix.line_length);
  row_bytes_ = width_ * bytes_per_pixel(format_);

  // mmap maps whole pages from the one holding smem_start; the framebuffer begins that far into the first page.
  const size_t page_offset = size_t(fix.smem_start % uint64_t(sysconf(_SC_PAGESIZE)));
  map_length_ = page_offset + fix.smem_len;
  uint8_t* map = nullptr;
  if (const int r = device_.mmap(handle_, map_length_, map); r != 0)
    fail("mmap of " + std::to_string(map_length_) + " bytes failed: " + std::strerror(-r));
  map_ = map;
  memory_ = map_ + page_offset;

  flipping_ = var_.yres_virtual >= 2 * var_.yres && fix.ypanstep != 0 && var_.yres % fix.ypanstep == 0;
  if (flipping_) {
    hidden_ = var_.yoffset < var_.yres ? var_.yres : 0;
  } else {
    back_.resize(size_t(row_bytes_) * size_t(height_));
    shown_.resize(back_.size());
  }
}

uint8_t* FramebufferDisplay::page(uint32_t yoffset) const {
  return memory_ + size_t(yoffset) * size_t(stride_) + size_t(var_.xoffset) * size_t(bytes_per_pixel(format_));
}

Target FramebufferDisplay::draw_target() {
  if (flipping_) return {page(hidden_), width_, height_, stride_, format_};
  return {back_.data(), width_, height_, row_bytes_, format_};
}

std::optional<Target> FramebufferDisplay::direct_target() { return draw_target(); }

void FramebufferDisplay::band(const Band& band) { copy_band(band, draw_target(), path_); }

void FramebufferDisplay::end_frame() {
  if (flipping_) {
    fb_var_screeninfo next = var_;
    next.yoffset = hidden_;
    next.vmode &= ~uint32_t(FB_VMODE_YWRAP);  // fbcon may have left wrap-around scrolling on; pages do not wrap
    if (device_.pan_display(handle_, next) == 0) {
      panned_ = true;
      var_.yoffset = hidden_;
      hidden_ = hidden_ == 0 ? var_.yres : 0;
      // Wait after the flip, so the page just hidden is off the screen before the next frame draws into it.
      wait_for_vsync();
      return;
    }
    fall_back_to_copying();
  }
  wait_for_vsync();
  rows_copied_ = copy_changed_rows();
}

void FramebufferDisplay::wait_for_vsync() {
  if (!options_.vsync || !vsync_works_) return;
  const int r = device_.wait_for_vsync(handle_);
  if (r != 0 && r != -EINTR) vsync_works_ = false;  // ENOTTY and the like: the driver has no vsync; stop asking
}

// The driver refused to pan: keep showing the current page, and draw in RAM from now on. This frame is already in
// the hidden page, so it becomes the first back buffer.
void FramebufferDisplay::fall_back_to_copying() {
  flipping_ = false;
  back_.resize(size_t(row_bytes_) * size_t(height_));
  shown_.resize(back_.size());
  const uint8_t* drawn = page(hidden_);
  for (int32_t y = 0; y < height_; ++y)
    std::memcpy(back_.data() + size_t(y) * size_t(row_bytes_), drawn + size_t(y) * size_t(stride_),
                size_t(row_bytes_));
}

int32_t FramebufferDisplay::copy_changed_rows() {
  uint8_t* visible = page(var_.yoffset);
  const size_t n = size_t(row_bytes_);
  int32_t copied = 0;
  for (int32_t y = 0; y < height_; ++y) {
    const uint8_t* row = back_.data() + size_t(y) * n;
    uint8_t* seen = shown_.data() + size_t(y) * n;
    if (shown_valid_ && std::memcmp(row, seen, n) == 0) continue;
    std::memcpy(visible + size_t(y) * size_t(stride_), row, n);
    std::memcpy(seen, row, n);
    ++copied;
  }
  shown_valid_ = true;
  return copied;
}

std::string FramebufferDisplay::report() const {
  if (flipping_) return "page flip";
  return "copied " + std::to_string(rows_copied_) + " of " + std::to_string(height_) + " rows";
}

}  // namespace fixel::platform
