// SPDX-License-Identifier: MIT
// The DRM/KMS display (drm.h): connector, mode, CRTC and format chosen before anything is shown, then two dumb
// buffers flipped by the legacy KMS API.
#include "drm.h"

#include <drm_fourcc.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/mman.h>
#include <unistd.h>
#include <xf86drm.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstring>

namespace fixel::platform {

namespace {

// The process-wide state restore_now() needs: written before `armed` is set, read only after it is taken back, so a
// handler interrupting the first mode set sees either nothing or the whole of it (as console.cpp's).
struct SavedCrtc {
  DrmDevice* device = nullptr;
  int handle = -1;
  uint32_t crtc = 0, connector = 0;
  DrmCrtc shown;
};
SavedCrtc saved;
std::atomic<bool> armed{false};
static_assert(std::atomic<bool>::is_always_lock_free, "restore_now() must not take a lock");

constexpr int flip_timeout_ms = 1000;  // a flip waits a frame (17 ms at 60 Hz); a second means the driver is stuck

int result(int r) { return r < 0 ? -errno : r; }
// libdrm's getters return null with errno from their ioctl, or none when allocation failed.
int lookup_failed() { return errno ? -errno : -ENODEV; }

std::string mode_name(const drmModeModeInfo& m) {
  return std::to_string(m.hdisplay) + "x" + std::to_string(m.vdisplay) + "@" + std::to_string(m.vrefresh);
}

}  // namespace

bool parse_drm_mode(const std::string& text, DrmModeRequest& out) {
  const char* at = text.data();
  const char* const end = text.data() + text.size();
  const auto number = [&](uint32_t& value) {
    const auto [next, error] = std::from_chars(at, end, value);
    const bool ok = error == std::errc{} && next != at && value > 0;
    at = next;
    return ok;
  };
  DrmModeRequest r;
  if (!number(r.width) || at == end || *at++ != 'x' || !number(r.height)) return false;
  if (at != end && (*at++ != '@' || !number(r.hz))) return false;
  if (at != end) return false;
  out = r;
  return true;
}

int SystemDrmDevice::open(const std::string& path) { return result(::open(path.c_str(), O_RDWR | O_CLOEXEC)); }

int SystemDrmDevice::dumb_buffers(int handle, uint64_t& supported) {
  return result(drmGetCap(handle, DRM_CAP_DUMB_BUFFER, &supported));
}

int SystemDrmDevice::become_master(int handle) { return result(drmSetMaster(handle)); }

int SystemDrmDevice::resources(int handle, std::vector<uint32_t>& crtcs, std::vector<uint32_t>& connectors) {
  drmModeRes* r = drmModeGetResources(handle);
  if (!r) return lookup_failed();
  crtcs.assign(r->crtcs, r->crtcs + r->count_crtcs);
  connectors.assign(r->connectors, r->connectors + r->count_connectors);
  drmModeFreeResources(r);
  return 0;
}

int SystemDrmDevice::connector(int handle, uint32_t id, DrmConnector& out) {
  drmModeConnector* c = drmModeGetConnector(handle, id);
  if (!c) return lookup_failed();
  const char* type = drmModeGetConnectorTypeName(c->connector_type);
  out.id = id;
  out.name = std::string(type ? type : "Unknown") + "-" + std::to_string(c->connector_type_id);
  out.connected = c->connection == DRM_MODE_CONNECTED;
  out.modes.assign(c->modes, c->modes + c->count_modes);
  out.encoder_id = c->encoder_id;
  out.encoders.assign(c->encoders, c->encoders + c->count_encoders);
  drmModeFreeConnector(c);
  return 0;
}

int SystemDrmDevice::encoder(int handle, uint32_t id, DrmEncoder& out) {
  drmModeEncoder* e = drmModeGetEncoder(handle, id);
  if (!e) return lookup_failed();
  out = {e->crtc_id, e->possible_crtcs};
  drmModeFreeEncoder(e);
  return 0;
}

int SystemDrmDevice::crtc(int handle, uint32_t id, DrmCrtc& out) {
  drmModeCrtc* c = drmModeGetCrtc(handle, id);
  if (!c) return lookup_failed();
  out.buffer_id = c->buffer_id;
  out.x = c->x, out.y = c->y;
  out.mode_valid = c->mode_valid != 0;
  out.mode = c->mode;
  drmModeFreeCrtc(c);
  return 0;
}

namespace {

bool is_primary(int handle, uint32_t plane) {
  drmModeObjectProperties* props = drmModeObjectGetProperties(handle, plane, DRM_MODE_OBJECT_PLANE);
  if (!props) return false;
  bool primary = false;
  for (uint32_t i = 0; i < props->count_props; ++i) {
    drmModePropertyRes* p = drmModeGetProperty(handle, props->props[i]);
    if (p && std::strcmp(p->name, "type") == 0) primary = props->prop_values[i] == DRM_PLANE_TYPE_PRIMARY;
    drmModeFreeProperty(p);
  }
  drmModeFreeObjectProperties(props);
  return primary;
}

}  // namespace

int SystemDrmDevice::primary_formats(int handle, uint32_t crtc_index, std::vector<uint32_t>& formats) {
  if (drmSetClientCap(handle, DRM_CLIENT_CAP_UNIVERSAL_PLANES, 1) != 0) return -errno;
  drmModePlaneRes* planes = drmModeGetPlaneResources(handle);
  if (!planes) return lookup_failed();
  int r = -ENOENT;
  for (uint32_t i = 0; i < planes->count_planes && r != 0; ++i) {
    drmModePlane* p = drmModeGetPlane(handle, planes->planes[i]);
    if (p && (p->possible_crtcs >> crtc_index & 1) && is_primary(handle, p->plane_id)) {
      formats.assign(p->formats, p->formats + p->count_formats);
      r = 0;
    }
    drmModeFreePlane(p);
  }
  drmModeFreePlaneResources(planes);
  return r;
}

int SystemDrmDevice::create_dumb(int handle, uint32_t width, uint32_t height, uint32_t bpp, DrmDumbBuffer& out) {
  return result(drmModeCreateDumbBuffer(handle, width, height, bpp, 0, &out.handle, &out.pitch, &out.size));
}

int SystemDrmDevice::map_dumb(int handle, const DrmDumbBuffer& buffer, uint8_t*& memory) {
  uint64_t offset = 0;
  if (drmModeMapDumbBuffer(handle, buffer.handle, &offset) != 0) return -errno;
  void* p = ::mmap(nullptr, size_t(buffer.size), PROT_READ | PROT_WRITE, MAP_SHARED, handle, off_t(offset));
  if (p == MAP_FAILED) return -errno;
  memory = static_cast<uint8_t*>(p);
  return 0;
}

void SystemDrmDevice::unmap(uint8_t* memory, size_t length) { ::munmap(memory, length); }

void SystemDrmDevice::destroy_dumb(int handle, uint32_t buffer) { drmModeDestroyDumbBuffer(handle, buffer); }

int SystemDrmDevice::add_framebuffer(int handle, uint32_t width, uint32_t height, uint32_t fourcc,
                                     const DrmDumbBuffer& buffer, uint32_t& id) {
  const uint32_t handles[4] = {buffer.handle}, pitches[4] = {buffer.pitch}, offsets[4] = {};
  return result(drmModeAddFB2(handle, width, height, fourcc, handles, pitches, offsets, &id, 0));
}

void SystemDrmDevice::remove_framebuffer(int handle, uint32_t id) { drmModeRmFB(handle, id); }

int SystemDrmDevice::set_crtc(int handle, uint32_t crtc, uint32_t buffer_id, uint32_t x, uint32_t y, uint32_t connector,
                              const drmModeModeInfo* mode) {
  drmModeModeInfo copy{};  // the call's argument is not const
  if (mode) copy = *mode;
  return result(drmModeSetCrtc(handle, crtc, buffer_id, x, y, connector ? &connector : nullptr, connector ? 1 : 0,
                               mode ? &copy : nullptr));
}

int SystemDrmDevice::page_flip(int handle, uint32_t crtc, uint32_t buffer_id) {
  return result(drmModePageFlip(handle, crtc, buffer_id, DRM_MODE_PAGE_FLIP_EVENT, nullptr));
}

// The events are read whole (struct drm_event headers, each with its length): a flip completion ends the wait. A
// signal interrupting the poll does not: the flip is under way, and the next frame must not draw into what it shows.
int SystemDrmDevice::wait_for_flip(int handle, int timeout_ms) {
  using clock = std::chrono::steady_clock;
  const auto deadline = clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - clock::now()).count();
    if (left <= 0) return -ETIMEDOUT;
    pollfd p{handle, POLLIN, 0};
    const int ready = ::poll(&p, 1, int(left));
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) return -errno;
    if (ready == 0) return -ETIMEDOUT;
    alignas(drm_event) char events[1024];
    const ssize_t n = ::read(handle, events, sizeof events);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n < 0) return -errno;
    for (ssize_t at = 0; at + ssize_t(sizeof(drm_event)) <= n;) {
      drm_event e{};
      std::memcpy(&e, events + at, sizeof e);
      if (e.type == DRM_EVENT_FLIP_COMPLETE) return 0;
      if (e.length < sizeof e) break;
      at += e.length;
    }
  }
}

void SystemDrmDevice::close(int handle) { ::close(handle); }

DrmDevice& system_drm_device() {
  static SystemDrmDevice device;
  return device;
}

DrmDisplay::DrmDisplay(const std::string& path, const DrmOptions& options, DrmDevice& device)
    : path_(path), options_(options), device_(device) {
  try {
    open_device();
  } catch (...) {
    release();
    throw;
  }
}

DrmDisplay::~DrmDisplay() {
  restore_now();
  release();
}

void DrmDisplay::restore_now() {
  if (!armed.exchange(false)) return;
  const DrmCrtc& s = saved.shown;
  if (s.buffer_id != 0 && s.mode_valid)
    saved.device->set_crtc(saved.handle, saved.crtc, s.buffer_id, s.x, s.y, saved.connector, &s.mode);
  else
    saved.device->set_crtc(saved.handle, saved.crtc, 0, 0, 0, 0, nullptr);  // it was off
}

void DrmDisplay::fail(const std::string& problem) const { throw DisplayError(path_ + ": " + problem); }

void DrmDisplay::release() {
  for (Buffer& b : buffers_) {
    if (b.framebuffer) device_.remove_framebuffer(handle_, b.framebuffer);
    if (b.memory) device_.unmap(b.memory, size_t(b.dumb.size));
    if (b.dumb.handle) device_.destroy_dumb(handle_, b.dumb.handle);
    b = {};
  }
  if (handle_ >= 0) device_.close(handle_);
  handle_ = -1;
}

void DrmDisplay::open_device() {
  const int handle = device_.open(path_);
  if (handle < 0)
    fail(video_device_open_problem(-handle, "is the GPU's KMS driver loaded? ls /dev/dri", "DRM",
                                   "give a card such as /dev/dri/card0"));
  handle_ = handle;
  uint64_t dumb = 0;
  if (const int r = device_.dumb_buffers(handle_, dumb); r != 0)
    fail(std::string("not a DRM device (DRM_IOCTL_GET_CAP: ") + std::strerror(-r) +
         "); give a card such as /dev/dri/card0");
  std::vector<uint32_t> crtcs, connectors;
  if (device_.resources(handle_, crtcs, connectors) != 0 || crtcs.empty() || connectors.empty() || !dumb)
    fail(
        "not a KMS display device (no CRTCs, connectors or dumb buffers: a render node or a GPU without "
        "display); give the card of a display, such as /dev/dri/card0");
  if (const int r = device_.become_master(handle_); r != 0)
    fail("another process holds DRM master (" + std::string(std::strerror(-r)) +
         "), most likely a desktop or compositor; run from a text console, or stop the compositor (e.g. sudo "
         "systemctl stop display-manager)");
  std::vector<DrmConnector> all;
  for (uint32_t id : connectors) {
    DrmConnector c;
    if (device_.connector(handle_, id, c) == 0) all.push_back(std::move(c));
  }
  choose_connector(all);
  choose_mode(options_.mode);
  choose_crtc(crtcs);
  choose_format();
  create_buffers();
}

void DrmDisplay::choose_connector(const std::vector<DrmConnector>& all) {
  std::string names;
  for (const DrmConnector& c : all)
    names += (names.empty() ? "" : ", ") + c.name + (c.connected ? "" : " (disconnected)");
  const bool by_name = !options_.connector.empty();
  const auto it = std::find_if(all.begin(), all.end(), [&](const DrmConnector& c) {
    return by_name ? c.name == options_.connector : c.connected;
  });
  if (it == all.end())
    fail(by_name ? "no connector " + options_.connector + " (it has " + names + ")"
                 : "no connected connector (" + names + "); plug a display in");
  if (!it->connected)
    fail("connector " + it->name + " is not connected; plug a display in, or give another (" + names + ")");
  if (it->modes.empty()) fail("connector " + it->name + " lists no modes");
  connector_ = *it;
}

void DrmDisplay::choose_mode(const std::string& wanted) {
  const std::vector<drmModeModeInfo>& modes = connector_.modes;
  DrmModeRequest r;
  if (!wanted.empty() && !parse_drm_mode(wanted, r))
    fail("mode '" + wanted + "' is not WxH or WxH@Hz (e.g. 1280x720 or 1280x720@60)");
  const auto matches = [&](const drmModeModeInfo& m) {
    return wanted.empty() || (m.hdisplay == r.width && m.vdisplay == r.height && (r.hz == 0 || m.vrefresh == r.hz));
  };
  const drmModeModeInfo* chosen = nullptr;
  for (const drmModeModeInfo& m : modes) {
    if (!matches(m)) continue;
    if (!chosen || ((m.type & DRM_MODE_TYPE_PREFERRED) && !(chosen->type & DRM_MODE_TYPE_PREFERRED))) chosen = &m;
  }
  if (!chosen) {
    std::string listed;
    for (const drmModeModeInfo& m : modes)
      if (listed.find(mode_name(m)) == std::string::npos) listed += (listed.empty() ? "" : ", ") + mode_name(m);
    fail("connector " + connector_.name + " lists no mode " + wanted + " (its modes: " + listed + ")");
  }
  mode_ = *chosen;
}

// The CRTC the connector's encoder drives now, else the first one any of its encoders can drive.
void DrmDisplay::choose_crtc(const std::vector<uint32_t>& crtcs) {
  DrmEncoder e;
  if (connector_.encoder_id && device_.encoder(handle_, connector_.encoder_id, e) == 0 && e.crtc_id) crtc_ = e.crtc_id;
  for (size_t k = 0; k < connector_.encoders.size() && !crtc_; ++k) {
    if (device_.encoder(handle_, connector_.encoders[k], e) != 0) continue;
    for (size_t i = 0; i < crtcs.size() && i < 32 && !crtc_; ++i)
      if (e.possible_crtcs >> i & 1) crtc_ = crtcs[i];
  }
  const auto it = std::find(crtcs.begin(), crtcs.end(), crtc_);
  if (!crtc_ || it == crtcs.end()) fail("no CRTC can drive connector " + connector_.name);
  crtc_index_ = uint32_t(it - crtcs.begin());
}

void DrmDisplay::choose_format() {
  std::vector<uint32_t> formats;
  // Without universal planes (kernels before 3.15) the primary plane is legacy's, which takes XRGB8888.
  const bool listed = device_.primary_formats(handle_, crtc_index_, formats) == 0;
  const auto offers = [&](uint32_t f) { return std::find(formats.begin(), formats.end(), f) != formats.end(); };
  if (listed && offers(DRM_FORMAT_RGB565)) {
    fourcc_ = DRM_FORMAT_RGB565, format_ = PixelFormat::rgb565;
  } else if (!listed || offers(DRM_FORMAT_XRGB8888)) {
    fourcc_ = DRM_FORMAT_XRGB8888, format_ = PixelFormat::xrgb8888;
  } else {
    fail("the primary plane of CRTC " + std::to_string(crtc_) + " offers neither RGB565 nor XRGB8888");
  }
}

void DrmDisplay::create_buffers() {
  const uint32_t w = mode_.hdisplay, h = mode_.vdisplay, bytes = uint32_t(bytes_per_pixel(format_));
  for (Buffer& b : buffers_) {
    if (const int r = device_.create_dumb(handle_, w, h, 8 * bytes, b.dumb); r != 0)
      fail("cannot allocate a " + mode_name(mode_) + " dumb buffer: " + std::strerror(-r));
    if (b.dumb.pitch < w * bytes || b.dumb.size < uint64_t{b.dumb.pitch} * h)
      fail("the driver's dumb buffer is smaller than " + std::to_string(w) + "x" + std::to_string(h));
    if (const int r = device_.map_dumb(handle_, b.dumb, b.memory); r != 0)
      fail(std::string("cannot map a dumb buffer: ") + std::strerror(-r));
    if (const int r = device_.add_framebuffer(handle_, w, h, fourcc_, b.dumb, b.framebuffer); r != 0)
      fail(std::string("cannot make a framebuffer of a dumb buffer: ") + std::strerror(-r));
  }
}

Target DrmDisplay::target(int buffer) const {
  return {buffers_[buffer].memory, width(), height(), int32_t(buffers_[buffer].dumb.pitch), format_};
}

std::optional<Target> DrmDisplay::direct_target() { return target(hidden_); }

void DrmDisplay::band(const Band& band) { copy_band(band, target(hidden_), path_); }

// The first frame sets the mode (what was shown is saved first, for restore_now()); each later one is flipped to,
// and shown, before the buffer it replaced is drawn into.
void DrmDisplay::end_frame() {
  const uint32_t shown = buffers_[hidden_].framebuffer;
  if (!mode_set_) {
    DrmCrtc before;
    if (const int r = device_.crtc(handle_, crtc_, before); r != 0)
      fail("cannot read CRTC " + std::to_string(crtc_) + ": " + std::strerror(-r));
    saved = {&device_, handle_, crtc_, connector_.id, before};
    armed.store(true);
    if (const int r = device_.set_crtc(handle_, crtc_, shown, 0, 0, connector_.id, &mode_); r != 0) {
      armed.store(false);
      fail("cannot set " + mode_name(mode_) + " on " + connector_.name + ": " + std::strerror(-r));
    }
    mode_set_ = true;
  } else {
    if (const int r = device_.page_flip(handle_, crtc_, shown); r != 0)
      fail(std::string("page flip refused: ") + std::strerror(-r));
    if (const int r = device_.wait_for_flip(handle_, flip_timeout_ms); r != 0)
      fail(r == -ETIMEDOUT ? "a page flip did not complete within a second; the driver is stuck"
                           : std::string("waiting for a page flip: ") + std::strerror(-r));
    ++flips_;
  }
  hidden_ ^= 1;
}

std::string DrmDisplay::report() const {
  return connector_.name + " " + mode_name(mode_) + (format_ == PixelFormat::rgb565 ? " RGB565" : " XRGB8888") + ", " +
         std::to_string(flips_) + " page flips";
}

}  // namespace fixel::platform
