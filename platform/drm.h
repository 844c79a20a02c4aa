// SPDX-License-Identifier: MIT
// Linux DRM/KMS display (/dev/dri/cardN): a connector's mode on a CRTC, two dumb buffers, each frame rendered straight
// into the hidden one and shown by a page flip whose completion event is awaited before the next frame (paced by
// vertical blank, no tearing). The legacy KMS API (drmModeSetCrtc, drmModePageFlip): every KMS driver has it, and a
// full-screen frame needs nothing of atomic's but the primary plane, which legacy drives. The CRTC's framebuffer,
// position and mode found at start are restored on exit, and by restore_now() from a signal handler.
//
// Everything the kernel does is behind DrmDevice, one function per operation, so tests run the real display code
// against a fake device.
#pragma once
#include <xf86drmMode.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "display.h"

namespace fixel::platform {

struct DrmConnector {
  uint32_t id = 0;
  std::string name;  // as the kernel names it in sysfs: type and number, "HDMI-A-1", "DSI-1", "Virtual-1"
  bool connected = false;
  std::vector<drmModeModeInfo> modes;
  uint32_t encoder_id = 0;  // the encoder in use, or 0
  std::vector<uint32_t> encoders;
};
struct DrmEncoder {
  uint32_t crtc_id = 0;         // the CRTC in use, or 0
  uint32_t possible_crtcs = 0;  // bit i: the resources' CRTC i
};
struct DrmCrtc {
  uint32_t buffer_id = 0;  // the framebuffer shown, or 0
  uint32_t x = 0, y = 0;
  bool mode_valid = false;
  drmModeModeInfo mode{};
};
struct DrmDumbBuffer {
  uint32_t handle = 0, pitch = 0;
  uint64_t size = 0;
};

// The kernel's KMS operations. Each returns 0 (or a handle) on success and −errno on failure.
class DrmDevice {
 public:
  virtual ~DrmDevice() = default;
  virtual int open(const std::string& path) = 0;                  // a handle >= 0
  virtual int dumb_buffers(int handle, uint64_t& supported) = 0;  // DRM_CAP_DUMB_BUFFER
  virtual int become_master(int handle) = 0;                      // DRM_IOCTL_SET_MASTER
  virtual int resources(int handle, std::vector<uint32_t>& crtcs, std::vector<uint32_t>& connectors) = 0;
  virtual int connector(int handle, uint32_t id, DrmConnector& out) = 0;
  virtual int encoder(int handle, uint32_t id, DrmEncoder& out) = 0;
  virtual int crtc(int handle, uint32_t id, DrmCrtc& out) = 0;
  // The formats of the primary plane of the resources' CRTC crtc_index (universal planes).
  virtual int primary_formats(int handle, uint32_t crtc_index, std::vector<uint32_t>& formats) = 0;
  virtual int create_dumb(int handle, uint32_t width, uint32_t height, uint32_t bpp, DrmDumbBuffer& out) = 0;
  virtual int map_dumb(int handle, const DrmDumbBuffer& buffer, uint8_t*& memory) = 0;  // buffer.size bytes
  virtual void unmap(uint8_t* memory, size_t length) = 0;
  virtual void destroy_dumb(int handle, uint32_t buffer) = 0;
  virtual int add_framebuffer(int handle, uint32_t width, uint32_t height, uint32_t fourcc, const DrmDumbBuffer& buffer,
                              uint32_t& id) = 0;  // drmModeAddFB2
  virtual void remove_framebuffer(int handle, uint32_t id) = 0;
  // Shows framebuffer `buffer_id` at (x, y) on the CRTC in `mode` to `connector`; buffer 0 and no mode: off.
  virtual int set_crtc(int handle, uint32_t crtc, uint32_t buffer_id, uint32_t x, uint32_t y, uint32_t connector,
                       const drmModeModeInfo* mode) = 0;
  virtual int page_flip(int handle, uint32_t crtc, uint32_t buffer_id) = 0;  // asks for the completion event
  virtual int wait_for_flip(int handle, int timeout_ms) = 0;                 // until that event; −ETIMEDOUT
  virtual void close(int handle) = 0;
};

// The real device: open(2), libdrm and mmap(2). Stateless, so one instance serves every display.
class SystemDrmDevice final : public DrmDevice {
 public:
  int open(const std::string& path) override;
  int dumb_buffers(int handle, uint64_t& supported) override;
  int become_master(int handle) override;
  int resources(int handle, std::vector<uint32_t>& crtcs, std::vector<uint32_t>& connectors) override;
  int connector(int handle, uint32_t id, DrmConnector& out) override;
  int encoder(int handle, uint32_t id, DrmEncoder& out) override;
  int crtc(int handle, uint32_t id, DrmCrtc& out) override;
  int primary_formats(int handle, uint32_t crtc_index, std::vector<uint32_t>& formats) override;
  int create_dumb(int handle, uint32_t width, uint32_t height, uint32_t bpp, DrmDumbBuffer& out) override;
  int map_dumb(int handle, const DrmDumbBuffer& buffer, uint8_t*& memory) override;
  void unmap(uint8_t* memory, size_t length) override;
  void destroy_dumb(int handle, uint32_t buffer) override;
  int add_framebuffer(int handle, uint32_t width, uint32_t height, uint32_t fourcc, const DrmDumbBuffer& buffer,
                      uint32_t& id) override;
  void remove_framebuffer(int handle, uint32_t id) override;
  int set_crtc(int handle, uint32_t crtc, uint32_t buffer_id, uint32_t x, uint32_t y, uint32_t connector,
               const drmModeModeInfo* mode) override;
  int page_flip(int handle, uint32_t crtc, uint32_t buffer_id) override;
  int wait_for_flip(int handle, int timeout_ms) override;
  void close(int handle) override;
};
DrmDevice& system_drm_device();

// A mode asked for, "WxH" or "WxH@Hz" (hz 0: any rate): false, and out untouched, for anything else.
struct DrmModeRequest {
  uint32_t width = 0, height = 0, hz = 0;
};
bool parse_drm_mode(const std::string& text, DrmModeRequest& out);

struct DrmOptions {
  std::string connector;  // by name; "": the first connected one
  std::string mode;       // "WxH" or "WxH@Hz"; "": the connector's preferred mode
};

// Renders in RGB565 where the CRTC's primary plane offers it (half the memory traffic of XRGB8888), else XRGB8888.
// Throws DisplayError ("/dev/dri/card0: problem — what to do") before anything on screen changes, for a device that
// is missing, not KMS, without a connected connector or the mode asked for, or whose DRM master another process holds.
class DrmDisplay final : public Display {
 public:
  explicit DrmDisplay(const std::string& path, const DrmOptions& options = {}, DrmDevice& device = system_drm_device());
  ~DrmDisplay() override;
  DrmDisplay(const DrmDisplay&) = delete;
  DrmDisplay& operator=(const DrmDisplay&) = delete;

  int32_t width() const override { return int32_t(mode_.hdisplay); }
  int32_t height() const override { return int32_t(mode_.vdisplay); }
  PixelFormat format() const override { return format_; }
  std::optional<Target> direct_target() override;  // the hidden buffer
  void band(const Band& band) override;            // copied into the hidden buffer
  void end_frame() override;                       // the first frame sets the mode, the others flip
  std::string report() const override;             // "HDMI-A-1 1920x1080@60, N flips"

  const std::string& connector_name() const { return connector_.name; }
  long flips() const { return flips_; }

  // Shows what the CRTC showed before this display set its mode. Async-signal-safe (one ioctl); later calls and the
  // destructor then leave the CRTC alone.
  static void restore_now();

 private:
  void open_device();  // the constructor's work; release() undoes what it got to
  [[noreturn]] void fail(const std::string& problem) const;
  void release();
  void choose_connector(const std::vector<DrmConnector>& all);
  void choose_mode(const std::string& wanted);
  void choose_crtc(const std::vector<uint32_t>& crtcs);
  void choose_format();
  void create_buffers();
  Target target(int buffer) const;

  std::string path_;
  DrmOptions options_;
  DrmDevice& device_;
  int handle_ = -1;
  DrmConnector connector_;
  drmModeModeInfo mode_{};
  uint32_t crtc_ = 0, crtc_index_ = 0;
  uint32_t fourcc_ = 0;
  PixelFormat format_ = PixelFormat::xrgb8888;
  struct Buffer {
    DrmDumbBuffer dumb;
    uint8_t* memory = nullptr;
    uint32_t framebuffer = 0;
  };
  Buffer buffers_[2];
  int hidden_ = 0;  // the buffer being drawn
  bool mode_set_ = false;
  long flips_ = 0;
};

}  // namespace fixel::platform
