// SPDX-License-Identifier: MIT
// The DRM/KMS display against a fake device (the thinnest seam: one call per KMS operation): frames rendered into
// the hidden dumb buffer and page-flipped, each flip awaited; the connector, mode, CRTC and format chosen as drm.h
// says; what the CRTC showed restored on exit and by restore_now(); bad devices refused before anything changes on
// screen. The real kernel's side is the emulated board's (tools/board-vm).
#include <drm_fourcc.h>

#include <catch2/catch.hpp>
#include <cerrno>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "display_factory.h"
#include "drm.h"
#include "fakes.h"
#include "scene_fixture.h"
#include "scene_renderer.h"

using namespace fixel;
using platform::DisplayError;
using platform::DrmConnector;
using platform::DrmCrtc;
using platform::DrmDisplay;
using platform::DrmDumbBuffer;
using platform::DrmEncoder;
using platform::FrameImage;

namespace {

drmModeModeInfo mode(uint16_t w, uint16_t h, uint32_t hz, bool preferred = false) {
  drmModeModeInfo m{};
  m.hdisplay = w, m.vdisplay = h, m.vrefresh = hz;
  m.type = DRM_MODE_TYPE_DRIVER | (preferred ? DRM_MODE_TYPE_PREFERRED : 0);
  std::snprintf(m.name, sizeof m.name, "%ux%u", unsigned{w}, unsigned{h});
  return m;
}

// A KMS driver as the display sees it: two CRTCs, a connected HDMI connector and a disconnected DSI one, dumb
// buffers in memory with a padded pitch; every call that changes the screen is logged.
struct FakeDrm : platform::DrmDevice {
  int open_error = 0, cap_error = 0, master_error = 0, resources_error = 0, formats_error = 0, set_crtc_error = 0;
  int flip_error = 0, wait_error = 0;
  uint64_t dumb = 1;
  std::vector<uint32_t> crtcs{40, 41};
  std::vector<DrmConnector> connectors{
      {60, "DSI-1", false, {}, 0, {50}},
      {61,
       "HDMI-A-1",
       true,
       {mode(1280, 720, 60), mode(320, 240, 75), mode(320, 240, 60, true), mode(320, 240, 50)},
       51,
       {51}}};
  std::map<uint32_t, DrmEncoder> encoders{{50, {0, 0b01}}, {51, {41, 0b11}}};
  std::vector<uint32_t> formats{DRM_FORMAT_XRGB8888, DRM_FORMAT_ARGB8888};
  DrmCrtc shown{7, 0, 0, true, mode(1280, 720, 60)};  // fbcon's framebuffer, say
  uint32_t shown_crtc = 41;
  static constexpr int32_t pitch_padding = 64;

  struct Dumb {
    std::vector<uint8_t> memory;
    uint32_t pitch = 0;
  };
  std::map<uint32_t, Dumb> dumbs;             // by handle
  std::map<uint32_t, uint32_t> framebuffers;  // id → dumb handle
  std::map<uint32_t, uint32_t> fourccs;       // id → format
  uint32_t next_id = 100;
  int open_handles = 0, mappings = 0;
  std::vector<std::string> log;  // set_crtc and page_flip calls
  bool flip_pending = false;

  int open(const std::string&) override {
    if (open_error) return open_error;
    ++open_handles;
    return 3;
  }
  int dumb_buffers(int, uint64_t& supported) override {
    supported = dumb;
    return cap_error;
  }
  int become_master(int) override { return master_error; }
  int resources(int, std::vector<uint32_t>& c, std::vector<uint32_t>& k) override {
    c = crtcs;
    for (const DrmConnector& d : connectors) k.push_back(d.id);
    return resources_error;
  }
  int connector(int, uint32_t id, DrmConnector& out) override {
    for (const DrmConnector& d : connectors)
      if (d.id == id) return out = d, 0;
    return -ENOENT;
  }
  int encoder(int, uint32_t id, DrmEncoder& out) override {
    if (!encoders.count(id)) return -ENOENT;
    out = encoders[id];
    return 0;
  }
  int crtc(int, uint32_t id, DrmCrtc& out) override {
    out = id == shown_crtc ? shown : DrmCrtc{};
    return 0;
  }
  int primary_formats(int, uint32_t crtc_index, std::vector<uint32_t>& out) override {
    REQUIRE(crtc_index < crtcs.size());
    out = formats;
    return formats_error;
  }
  int create_dumb(int, uint32_t width, uint32_t height, uint32_t bpp, DrmDumbBuffer& out) override {
    const uint32_t pitch = width * bpp / 8 + uint32_t{pitch_padding};
    out = {next_id++, pitch, uint64_t{pitch} * height};
    dumbs[out.handle] = {std::vector<uint8_t>(size_t(out.size), 0xAB), pitch};
    return 0;
  }
  int map_dumb(int, const DrmDumbBuffer& b, uint8_t*& memory) override {
    REQUIRE(dumbs.count(b.handle));
    memory = dumbs[b.handle].memory.data();
    ++mappings;
    return 0;
  }
  void unmap(uint8_t*, size_t) override { --mappings; }
  void destroy_dumb(int, uint32_t b) override { REQUIRE(dumbs.erase(b) == 1); }
  int add_framebuffer(int, uint32_t, uint32_t, uint32_t fourcc, const DrmDumbBuffer& b, uint32_t& id) override {
    id = next_id++;
    framebuffers[id] = b.handle;
    fourccs[id] = fourcc;
    return 0;
  }
  void remove_framebuffer(int, uint32_t id) override { REQUIRE(framebuffers.erase(id) == 1); }
  int set_crtc(int, uint32_t c, uint32_t fb, uint32_t, uint32_t, uint32_t connector,
               const drmModeModeInfo* m) override {
    log.push_back(
        "set_crtc " + std::to_string(c) + " fb " + std::to_string(fb) + " connector " + std::to_string(connector) +
        " mode " +
        (m ? std::to_string(m->hdisplay) + "x" + std::to_string(m->vdisplay) + "@" + std::to_string(m->vrefresh)
           : "none"));
    if (set_crtc_error) return set_crtc_error;
    shown_crtc = c;
    shown = {fb, 0, 0, m != nullptr, m ? *m : drmModeModeInfo{}};
    return 0;
  }
  int page_flip(int, uint32_t c, uint32_t fb) override {
    log.push_back("page_flip " + std::to_string(c) + " fb " + std::to_string(fb));
    REQUIRE_FALSE(flip_pending);  // one flip at a time: the last one was awaited
    if (flip_error) return flip_error;
    REQUIRE(c == shown_crtc);
    shown.buffer_id = fb;
    flip_pending = true;
    return 0;
  }
  int wait_for_flip(int, int timeout_ms) override {
    REQUIRE(timeout_ms > 0);
    REQUIRE(flip_pending);
    if (wait_error) return wait_error;
    flip_pending = false;
    return 0;
  }
  void close(int) override { --open_handles; }

  // The rows the CRTC scans out now, packed (no pitch padding).
  std::vector<uint8_t> scanout(uint32_t width, uint32_t height, uint32_t bytes) const {
    const Dumb& d = dumbs.at(framebuffers.at(shown.buffer_id));
    std::vector<uint8_t> rows;
    for (uint32_t y = 0; y < height; ++y) {
      const uint8_t* row = d.memory.data() + size_t{y} * d.pitch;
      rows.insert(rows.end(), row, row + size_t{width} * bytes);
    }
    return rows;
  }
};

std::string error_of(FakeDrm& d, const platform::DrmOptions& options = {}) {
  try {
    DrmDisplay display("/dev/dri/card3", options, d);
  } catch (const DisplayError& e) {
    CHECK(d.open_handles == 0);
    CHECK(d.mappings == 0);
    CHECK(d.dumbs.empty());
    CHECK(d.framebuffers.empty());
    CHECK(d.log.empty());  // nothing on screen changed
    return e.what();
  }
  FAIL("no DisplayError");
  return {};
}

std::vector<uint8_t> packed(const FrameImage& image) {
  std::vector<uint8_t> rows;
  const size_t row = size_t(image.width) * size_t(bytes_per_pixel(image.format));
  for (int32_t y = 0; y < image.height; ++y) {
    const uint8_t* start = image.pixels.data() + size_t(y) * size_t(image.stride);
    rows.insert(rows.end(), start, start + row);
  }
  return rows;
}

}  // namespace

TEST_CASE("drm: each frame is rendered into the hidden buffer and shown by a page flip awaited before the next") {
  FakeDrm d;
  d.formats.push_back(GENERATE(uint32_t{0}, uint32_t{DRM_FORMAT_RGB565}));
  const bool rgb565 = d.formats.back() == DRM_FORMAT_RGB565;
  platform::BakedMeshFile mesh = test::baked(host::make_torus(1.0, 0.35, 24, 12));
  platform::Scene scene = test::standard_scene();
  {
    DrmDisplay display("/dev/dri/card3", {}, d);
    // The preferred of the connector's modes, on the CRTC its encoder drives, in RGB565 where the plane has it.
    REQUIRE(display.width() == 320);
    REQUIRE(display.height() == 240);
    REQUIRE(display.format() == (rgb565 ? PixelFormat::rgb565 : PixelFormat::xrgb8888));
    REQUIRE(display.connector_name() == "HDMI-A-1");
    REQUIRE(d.log.empty());  // nothing shown before the first frame is drawn
    scene.width = display.width(), scene.height = display.height();
    scene.pixel_format = std::string(platform::pixel_format_names[size_t(display.format())]);
    platform::SceneRenderer direct(scene, mesh.view(), "test scene", true);
    platform::SceneRenderer banded(scene, mesh.view(), "test scene");
    std::vector<uint32_t> buffers;
    for (int frame = 0; frame < 4; ++frame) {
      display.begin_frame();
      const std::optional<Target> into = display.direct_target();
      REQUIRE(into);
      REQUIRE(into->stride == 320 * bytes_per_pixel(display.format()) + FakeDrm::pitch_padding);
      REQUIRE(direct.render(frame, *into) == Status::ok);
      display.end_frame();
      buffers.push_back(d.shown.buffer_id);
      FrameImage expected;
      REQUIRE(banded.render(frame, expected) == Status::ok);
      CHECK(d.scanout(320, 240, uint32_t(bytes_per_pixel(display.format()))) == packed(expected));
      CHECK(d.fourccs.at(d.shown.buffer_id) == (rgb565 ? DRM_FORMAT_RGB565 : DRM_FORMAT_XRGB8888));
    }
    // The first frame sets the mode; the others flip, alternating between the two buffers.
    REQUIRE(d.log.size() == 4);
    CHECK(d.log[0] == "set_crtc 41 fb " + std::to_string(buffers[0]) + " connector 61 mode 320x240@60");
    CHECK(d.log[1] == "page_flip 41 fb " + std::to_string(buffers[1]));
    CHECK(d.log[2] == "page_flip 41 fb " + std::to_string(buffers[0]));
    CHECK(d.log[3] == "page_flip 41 fb " + std::to_string(buffers[1]));
    CHECK(buffers[0] != buffers[1]);
    CHECK(display.flips() == 3);
    CHECK(display.report() ==
          std::string("HDMI-A-1 320x240@60 ") + (rgb565 ? "RGB565" : "XRGB8888") + ", 3 page flips");
  }
  // Closed: fbcon's framebuffer and mode back on the CRTC, and nothing of the display's left.
  CHECK(d.log.back() == "set_crtc 41 fb 7 connector 61 mode 1280x720@60");
  CHECK(d.open_handles == 0);
  CHECK(d.mappings == 0);
  CHECK(d.dumbs.empty());
  CHECK(d.framebuffers.empty());
}

TEST_CASE("drm: bands are copied into the hidden buffer, at the driver's pitch") {
  FakeDrm d;
  platform::BakedMeshFile mesh = test::baked(host::make_torus(1.0, 0.35, 24, 12));
  platform::Scene scene = test::standard_scene();
  DrmDisplay display("/dev/dri/card3", {}, d);
  scene.width = 320, scene.height = 240, scene.pixel_format = "xrgb8888", scene.band_height = 16;
  platform::SceneRenderer banded(scene, mesh.view(), "test scene");
  FrameImage expected;
  REQUIRE(banded.render(2, expected) == Status::ok);
  display.begin_frame();
  REQUIRE(banded.render(
              2, [](void* user, const Band& b) { static_cast<DrmDisplay*>(user)->band(b); }, &display) == Status::ok);
  display.end_frame();
  CHECK(d.scanout(320, 240, 4) == packed(expected));
  const Target wrong{expected.pixels.data(), 100, 16, expected.stride, PixelFormat::xrgb8888};
  CHECK_THROWS_WITH(display.band({&wrong, expected.depth.data(), 0, 16}),
                    Catch::Contains("/dev/dri/card3: a band of another format, width or height"));
}

TEST_CASE("drm: --connector and --mode choose, else the preferred mode, on a CRTC an encoder can drive") {
  FakeDrm d;
  d.connectors[1].encoder_id = 0;  // nothing driven yet: the encoder's first possible CRTC
  SECTION("WxH@Hz") {
    DrmDisplay display("/dev/dri/card3", {"HDMI-A-1", "320x240@75"}, d);
    display.end_frame();
    CHECK(d.log.back() == "set_crtc 40 fb " + std::to_string(d.shown.buffer_id) + " connector 61 mode 320x240@75");
  }
  SECTION("WxH: the preferred one of that size") {
    DrmDisplay display("/dev/dri/card3", {"", "320x240"}, d);
    display.end_frame();
    CHECK(d.log.back().ends_with("mode 320x240@60"));
  }
  SECTION("another size") {
    DrmDisplay display("/dev/dri/card3", {"", "1280x720"}, d);
    CHECK(display.width() == 1280);
    CHECK(display.height() == 720);
  }
  SECTION("the CRTC was off: off again on exit") {
    d.shown = {};
    {
      DrmDisplay display("/dev/dri/card3", {}, d);
      display.end_frame();
    }
    CHECK(d.log.back() == "set_crtc 40 fb 0 connector 0 mode none");
  }
}

TEST_CASE("drm: restore_now() shows what the CRTC showed, once, and nothing for a display never shown") {
  FakeDrm d;
  {
    DrmDisplay display("/dev/dri/card3", {}, d);
    DrmDisplay::restore_now();  // before the first frame: nothing was changed
    CHECK(d.log.empty());
    display.end_frame();
    DrmDisplay::restore_now();  // a second signal's handler
    CHECK(d.log.back() == "set_crtc 41 fb 7 connector 61 mode 1280x720@60");
    DrmDisplay::restore_now();
  }
  CHECK(d.log.size() == 2);  // the mode set and one restore: neither the second call nor the destructor again
}

TEST_CASE("drm: bad devices give one line naming the device and what to do, and change nothing on screen") {
  FakeDrm d;
  SECTION("missing") {
    d.open_error = -ENOENT;
    CHECK_THAT(error_of(d), Catch::StartsWith("/dev/dri/card3: no such device") && Catch::Contains("ls /dev/dri"));
  }
  SECTION("not permitted") {
    d.open_error = -EACCES;
    CHECK_THAT(error_of(d), Catch::Contains("permission denied") && Catch::Contains("'video' group"));
  }
  SECTION("not DRM") {
    d.cap_error = -ENOTTY;
    CHECK_THAT(error_of(d), Catch::Contains("not a DRM device"));
  }
  SECTION("not KMS: a render node") {
    d.resources_error = -EOPNOTSUPP;
    CHECK_THAT(error_of(d), Catch::Contains("not a KMS display device"));
  }
  SECTION("not KMS: no dumb buffers") {
    d.dumb = 0;
    CHECK_THAT(error_of(d), Catch::Contains("not a KMS display device"));
  }
  SECTION("master held by a compositor") {
    d.master_error = -EBUSY;
    CHECK_THAT(error_of(d), Catch::Contains("another process holds DRM master") && Catch::Contains("text console") &&
                                Catch::Contains("stop the compositor"));
  }
  SECTION("nothing connected") {
    d.connectors[1].connected = false;
    CHECK_THAT(error_of(d), Catch::Contains("no connected connector (DSI-1 (disconnected), HDMI-A-1 (disconnected))"));
  }
  SECTION("no such connector") {
    CHECK_THAT(error_of(d, {"HDMI-A-2", ""}),
               Catch::Contains("no connector HDMI-A-2 (it has DSI-1 (disconnected), HDMI-A-1)"));
  }
  SECTION("a disconnected connector") {
    CHECK_THAT(error_of(d, {"DSI-1", ""}), Catch::Contains("connector DSI-1 is not connected"));
  }
  SECTION("a mode the connector does not list") {
    CHECK_THAT(error_of(d, {"", "800x480@60"}),
               Catch::Contains("connector HDMI-A-1 lists no mode 800x480@60 (its modes: 1280x720@60, 320x240@75, "
                               "320x240@60, 320x240@50)"));
  }
  SECTION("no CRTC for the connector") {
    d.encoders[51] = {0, 0};
    CHECK_THAT(error_of(d), Catch::Contains("no CRTC can drive connector HDMI-A-1"));
  }
  SECTION("a plane without either format") {
    d.formats = {DRM_FORMAT_NV12};
    CHECK_THAT(error_of(d), Catch::Contains("offers neither RGB565 nor XRGB8888"));
  }
}

TEST_CASE(
    "drm: a refused mode set leaves the screen as it was, and a flip that never completes is an error, not a hang") {
  FakeDrm d;
  DrmDisplay display("/dev/dri/card3", {}, d);
  SECTION("mode set refused") {
    d.set_crtc_error = -EACCES;
    CHECK_THROWS_WITH(display.end_frame(), Catch::Contains("cannot set 320x240@60 on HDMI-A-1"));
    d.set_crtc_error = 0;
    DrmDisplay::restore_now();
    CHECK(d.log.size() == 1);  // the refused set only: there is nothing to restore
  }
  SECTION("flip stuck") {
    display.end_frame();
    d.wait_error = -ETIMEDOUT;
    CHECK_THROWS_WITH(display.end_frame(),
                      Catch::Contains("/dev/dri/card3: a page flip did not complete within a second"));
  }
}

TEST_CASE("drm: the real device says what a path that is not a KMS card is") {
  const auto error = [](const std::string& path) {
    try {
      DrmDisplay display(path);
    } catch (const DisplayError& e) {
      return std::string(e.what());
    }
    FAIL("no DisplayError for " << path);
    return std::string();
  };
  CHECK_THAT(error("/dev/dri/fixel-none"), Catch::StartsWith("/dev/dri/fixel-none: no such device"));
  CHECK_THAT(error("/dev/null"), Catch::StartsWith("/dev/null: not a DRM device"));
}

TEST_CASE("drm: modes are WxH or WxH@Hz") {
  platform::DrmModeRequest r;
  CHECK(platform::parse_drm_mode("1280x720", r));
  CHECK((r.width == 1280 && r.height == 720 && r.hz == 0));
  CHECK(platform::parse_drm_mode("800x480@60", r));
  CHECK((r.width == 800 && r.height == 480 && r.hz == 60));
  for (const char* bad : {"", "1280", "1280x", "x720", "1280x720@", "1280x720@60Hz", "0x720", "1280X720", "-1x5",
                          " 1280x720", "1280x720@0"})
    CHECK_FALSE(platform::parse_drm_mode(bad, r));
}

TEST_CASE("fixel-run's DRM display: the options' card, connector and mode") {
  FakeDrm d;
  platform::DisplayOptions o;
  o.drm = "/dev/dri/card3";
  o.mode = "320x240@50";
  {
    std::unique_ptr<platform::Display> display = platform::open_drm(o, d);
    display->end_frame();
    CHECK(d.log.back().ends_with("connector 61 mode 320x240@50"));
  }
  o.connector = "DSI-1";
  CHECK_THROWS_WITH(platform::open_drm(o, d), Catch::Contains("connector DSI-1 is not connected"));
}
