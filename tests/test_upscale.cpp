// SPDX-License-Identifier: MIT
// The fixed-point upscaler (firmware_core upscale.h) against its double-precision reference (host_sim
// upscale_reference.h) on frames with edges, ramps and noise in every pixel format and at scales from 0.5 to 1;
// the same bits for any band heights in and out; the overlay drawn at display size; the direction bins; refusals.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <vector>

#include "fixel/upscale.h"
#include "scene_fixture.h"
#include "scene_renderer.h"
#include "upscale_reference.h"

using namespace fixel;

namespace {

void put(const Target& t, int32_t x, int32_t y, Levels l) {
  uint8_t* row = t.pixels + ptrdiff_t{y} * t.stride;
  switch (t.format) {
    case PixelFormat::rgb565: return store_pixel<PixelFormat::rgb565>(row, x, l.r, l.g, l.b);
    case PixelFormat::rgb565_be: return store_pixel<PixelFormat::rgb565_be>(row, x, l.r, l.g, l.b);
    case PixelFormat::bgr565: return store_pixel<PixelFormat::bgr565>(row, x, l.r, l.g, l.b);
    case PixelFormat::rgb888: return store_pixel<PixelFormat::rgb888>(row, x, l.r, l.g, l.b);
    case PixelFormat::bgr888: return store_pixel<PixelFormat::bgr888>(row, x, l.r, l.g, l.b);
    case PixelFormat::xrgb8888: return store_pixel<PixelFormat::xrgb8888>(row, x, l.r, l.g, l.b);
    case PixelFormat::xbgr8888: return store_pixel<PixelFormat::xbgr8888>(row, x, l.r, l.g, l.b);
  }
}

struct Frame {
  int32_t width, height;
  PixelFormat format;
  std::vector<uint8_t> pixels;
  Frame(int32_t w, int32_t h, PixelFormat f)
      : width(w), height(h), format(f), pixels(size_t(w) * size_t(h) * size_t(bytes_per_pixel(f))) {}
  Target target() { return {pixels.data(), width, height, width * bytes_per_pixel(format), format}; }
};

// A frame a renderer could give: a smooth ramp, a disc and a slanted bar with hard edges over it, one-pixel lines,
// and a patch of noise.
Frame test_frame(int32_t w, int32_t h, PixelFormat f, uint32_t seed) {
  Frame frame(w, h, f);
  const Target t = frame.target();
  const ChannelMax m = channel_max(f);
  std::mt19937 random(seed);
  for (int32_t y = 0; y < h; ++y)
    for (int32_t x = 0; x < w; ++x) {
      const double dx = x - 0.4 * w, dy = y - 0.5 * h;
      Levels l{uint32_t(m.r * x / w), uint32_t(m.g * y / h), uint32_t(m.b / 3)};
      if (dx * dx + dy * dy < 0.09 * w * h) l = {uint32_t(m.r), uint32_t(m.g * 3 / 4), 0};
      if (std::abs(0.35 * x - y + 0.2 * h) < 2.5) l = {0, uint32_t(m.g / 5), uint32_t(m.b)};
      if (x == w - 5 || y == 3) l = {uint32_t(m.r), uint32_t(m.g), uint32_t(m.b)};
      if (x > w * 3 / 4 && y > h * 3 / 4)
        l = {uint32_t(random()) % uint32_t(m.r + 1), uint32_t(random()) % uint32_t(m.g + 1),
             uint32_t(random()) % uint32_t(m.b + 1)};
      put(t, x, y, l);
    }
  return frame;
}

struct Output {
  Frame frame;
  int bands = 0;
  bool depth_null = true;
};

void keep_band(void* user, const Band& band) {
  auto& out = *static_cast<Output*>(user);
  const int bpp = bytes_per_pixel(out.frame.format);
  for (int32_t y = band.y_begin; y < band.y_end; ++y)
    std::memcpy(&out.frame.pixels[size_t(y) * size_t(out.frame.width) * size_t(bpp)],
                band.color->pixels + ptrdiff_t{y - band.y_begin} * band.color->stride,
                size_t(out.frame.width) * size_t(bpp));
  out.depth_null = out.depth_null && band.depth == nullptr;
  ++out.bands;
}

// `in` upscaled by firmware_core, fed in input bands of in_band rows, out in bands of out_band rows.
Output upscale(Frame& in, int32_t ow, int32_t oh, UpscaleFilter filter, int32_t in_band, int32_t out_band,
               const Overlay* overlay = nullptr) {
  std::vector<uint32_t> rows(upscale_row_words(in.width));
  std::vector<uint16_t> luma(upscale_luma_entries(in.width));
  const int32_t stride = ow * bytes_per_pixel(in.format) + 3;  // padded: the stride is the config's
  std::vector<uint8_t> band(size_t(stride) * size_t(out_band));
  Output out{Frame(ow, oh, in.format)};
  UpscaleConfig c;
  c.in_width = in.width;
  c.in_height = in.height;
  c.out_width = ow;
  c.out_height = oh;
  c.format = in.format;
  c.filter = filter;
  c.rows = rows.data();
  c.luma = luma.data();
  c.band_height = std::min(out_band, oh);
  c.color = band.data();
  c.color_stride = stride;
  c.sink = keep_band;
  c.user = &out;
  Upscaler u;
  REQUIRE(u.init(c) == Status::ok);
  u.begin_frame(overlay);
  const Target t = in.target();
  for (int32_t y0 = 0; y0 < in.height; y0 += in_band) {
    const int32_t y1 = std::min(in.height, y0 + in_band);
    const Target b{t.pixels + ptrdiff_t{y0} * t.stride, t.width, y1 - y0, t.stride, t.format};
    REQUIRE_FALSE(u.frame_complete());
    Upscaler::take_band(&u, Band{&b, nullptr, y0, y1});
  }
  REQUIRE(u.frame_complete());
  return out;
}

int max_difference(Frame& fixed, const std::vector<Levels>& reference) {
  const Target t = fixed.target();
  int worst = 0;
  for (int32_t y = 0; y < t.height; ++y)
    for (int32_t x = 0; x < t.width; ++x) {
      const Levels a = load_pixel(t, x, y), b = reference[size_t(y) * size_t(t.width) + size_t(x)];
      worst = std::max({worst, std::abs(int(a.r) - int(b.r)), std::abs(int(a.g) - int(b.g)),
                        std::abs(int(a.b) - int(b.b))});
    }
  return worst;
}

}  // namespace

TEST_CASE("the fixed-point upscaler is within one level of the double reference, nearest exactly") {
  struct Size {
    int32_t iw, ih, ow, oh;
  };
  const Size sizes[] = {{64, 48, 128, 96}, {60, 45, 97, 70}, {40, 30, 40, 30}, {33, 17, 66, 20}, {1, 1, 2, 2},
                        {5, 3, 9, 6}};
  for (int f = 0; f < pixel_format_count; ++f)
    for (const Size& s : sizes)
      for (UpscaleFilter filter : {UpscaleFilter::nearest, UpscaleFilter::bilinear, UpscaleFilter::edge}) {
        INFO("format " << f << ", " << s.iw << "x" << s.ih << " to " << s.ow << "x" << s.oh << ", "
                       << host::upscale_filter_name(filter));
        Frame in = test_frame(s.iw, s.ih, PixelFormat(f), uint32_t(f * 31 + s.iw));
        Output out = upscale(in, s.ow, s.oh, filter, 7, 5);
        const auto reference = host::upscale_reference(in.target(), s.ow, s.oh, filter);
        CHECK(max_difference(out.frame, reference) <= (filter == UpscaleFilter::nearest ? 0 : 1));
        CHECK(out.depth_null);
      }
}

TEST_CASE("the edge filter differs from bilinear at edges and equals it where the frame is smooth") {
  Frame in = test_frame(64, 48, PixelFormat::rgb888, 1);
  Output edge = upscale(in, 128, 96, UpscaleFilter::edge, 48, 96);
  Output bilinear = upscale(in, 128, 96, UpscaleFilter::bilinear, 48, 96);
  CHECK(edge.frame.pixels != bilinear.frame.pixels);
  // The first columns of output row 80 sample only the ramp, below the disc and left of the bar.
  const Target e = edge.frame.target(), b = bilinear.frame.target();
  for (int32_t x = 0; x < 8; ++x) {
    const Levels le = load_pixel(e, x, 80), lb = load_pixel(b, x, 80);
    CHECK((le.r == lb.r && le.g == lb.g && le.b == lb.b));
  }
}

TEST_CASE("the upscaler gives the same bits for any band heights in and out") {
  for (PixelFormat f : {PixelFormat::rgb565, PixelFormat::xrgb8888}) {
    Frame in = test_frame(50, 37, f, 7);
    const Output whole = upscale(in, 91, 70, UpscaleFilter::edge, 37, 70);
    CHECK(whole.bands == 1);
    for (int32_t in_band : {1, 2, 5, 16})
      for (int32_t out_band : {1, 3, 16, 69}) {
        INFO("input bands of " << in_band << ", output bands of " << out_band);
        const Output banded = upscale(in, 91, 70, UpscaleFilter::edge, in_band, out_band);
        CHECK(banded.frame.pixels == whole.frame.pixels);
        CHECK(banded.bands == (70 + out_band - 1) / out_band);
      }
  }
}

TEST_CASE("the overlay is drawn over the upscaled frame, at display size, the same in every band") {
  OverlayItem items[2];
  Overlay overlay(items, 2);
  REQUIRE(overlay.text(3, 5, "Fixel 42", Rgb{q30::one(), q30::one(), q30::one()}));
  REQUIRE(overlay.rect(60, 40, 7, 9, Rgb{q30::one(), q30{}, q30{}}));
  Frame in = test_frame(48, 32, PixelFormat::rgb888, 3);
  Output plain = upscale(in, 96, 64, UpscaleFilter::edge, 8, 64);
  Output with = upscale(in, 96, 64, UpscaleFilter::edge, 8, 64, &overlay);
  Output banded = upscale(in, 96, 64, UpscaleFilter::edge, 3, 7, &overlay);
  CHECK(banded.frame.pixels == with.frame.pixels);
  // Drawn by the overlay itself onto the plain upscaled frame: exactly the upscaler's output.
  overlay.draw(plain.frame.target(), 0);
  CHECK(plain.frame.pixels == with.frame.pixels);
  const Levels red = load_pixel(with.frame.target(), 62, 45);
  CHECK((red.r == 255 && red.g == 0 && red.b == 0));
}

TEST_CASE("the upscaler's direction bins are the nearest of 16 to the gradient's angle") {
  std::mt19937 random(5);
  for (int n = 0; n < 20000; ++n) {
    const int32_t gx = int32_t(random() % 8161) - 4080, gy = int32_t(random() % 8161) - 4080;
    if (gx == 0 && gy == 0) continue;
    double angle = std::atan2(double(gy), double(gx));
    if (angle < 0) angle += std::numbers::pi;
    const double bins = angle / (std::numbers::pi / 16);
    const int expected = int(std::lround(bins)) % 16;
    INFO(gx << ", " << gy);
    CHECK(upscale_direction(gx, gy) == expected);
  }
  CHECK(upscale_direction(1, 0) == 0);
  CHECK(upscale_direction(0, 1) == 8);
  CHECK(upscale_direction(-1, 0) == 0);
  CHECK(upscale_direction(1, 1) == 4);
  CHECK(upscale_direction(-1, 1) == 12);
}

// What edge_kernel's division relies on (upscale.cpp): the four taps nearest p weigh more than 1/2 for every
// direction and position, with the stretch upscale.h sets.
TEST_CASE("the edge kernel's four nearest taps weigh more than half at every phase and direction") {
  const auto lanczos2 = [](double r) {
    const auto sinc = [](double x) { return x == 0 ? 1 : std::sin(std::numbers::pi * x) / (std::numbers::pi * x); };
    return r < 2 ? sinc(r) * sinc(r / 2) : 0.0;
  };
  const double stretch = double(upscale_stretch_num) / upscale_stretch_den;
  double least = 10;
  for (int bin = 0; bin < upscale_directions; ++bin)
    for (int i = 0; i <= 32; ++i)
      for (int j = 0; j <= 32; ++j) {
        const double a = bin * std::numbers::pi / 16, fx = i / 32.0, fy = j / 32.0;
        double sum = 0;
        for (int t = 0; t < 4; ++t) {
          const double dx = (t & 1) - fx, dy = (t >> 1) - fy;
          const double u = dx * std::cos(a) + dy * std::sin(a), v = (dy * std::cos(a) - dx * std::sin(a)) / stretch;
          sum += lanczos2(std::sqrt(u * u + v * v));
        }
        least = std::min(least, sum);
      }
  CHECK(least > 0.5);
}

TEST_CASE("the upscaler refuses sizes, scales and memory that cannot work") {
  std::vector<uint32_t> rows(upscale_row_words(10));
  std::vector<uint16_t> luma(upscale_luma_entries(10));
  std::vector<uint8_t> band(20 * 2 * 4);
  Output out{Frame(20, 16, PixelFormat::rgb565)};
  const UpscaleConfig good{10, 8, 20, 16, PixelFormat::rgb565, UpscaleFilter::edge, rows.data(), luma.data(), 4,
                           band.data(), 40, keep_band, &out};
  Upscaler u;
  CHECK(u.init(good) == Status::ok);
  auto refused = [&](auto change) {
    UpscaleConfig c = good;
    change(c);
    return u.init(c) == Status::bad_config;
  };
  CHECK(refused([](UpscaleConfig& c) { c.out_width = 21; }));   // beyond 2x
  CHECK(refused([](UpscaleConfig& c) { c.out_height = 7; }));   // smaller than the render
  CHECK(refused([](UpscaleConfig& c) { c.in_width = 0; }));
  CHECK(refused([](UpscaleConfig& c) { c.rows = nullptr; }));
  CHECK(refused([](UpscaleConfig& c) { c.luma = nullptr; }));
  CHECK(refused([](UpscaleConfig& c) { c.band_height = 0; }));
  CHECK(refused([](UpscaleConfig& c) { c.band_height = 17; }));
  CHECK(refused([](UpscaleConfig& c) { c.color_stride = 39; }));
  CHECK(refused([](UpscaleConfig& c) { c.sink = nullptr; }));
  CHECK(refused([](UpscaleConfig& c) { c.filter = UpscaleFilter(3); }));
  // A band out of order is ignored: the frame never completes.
  REQUIRE(u.init(good) == Status::ok);
  Frame in = test_frame(10, 8, PixelFormat::rgb565, 2);
  const Target t = in.target();
  const Target second{t.pixels + 4 * t.stride, 10, 4, t.stride, t.format};
  Upscaler::take_band(&u, Band{&second, nullptr, 4, 8});
  CHECK_FALSE(u.frame_complete());
  CHECK(out.bands == 0);
  CHECK_THROWS(host::upscale_reference(t, 21, 16, UpscaleFilter::edge));
}

// A scene rendered at render_scale 0.5 is the scene rendered at half size, then upscaled, its texts drawn after at
// the frame's size; the same in bands, and straight into a target.
TEST_CASE("SceneRenderer with a render scale renders at the scaled size and upscales") {
  platform::Scene scene = test::standard_scene();
  scene.width = 96;
  scene.height = 72;
  scene.pixel_format = "rgb888";
  scene.texts = {platform::SceneText{"Hi", {2, 2}, {1, 1, 1}, 1}};
  const platform::BakedMeshFile mesh = test::baked(host::make_icosphere(3, 1.0));
  platform::Scene half = scene;
  half.width = 48;
  half.height = 36;
  half.texts.clear();
  platform::SceneRenderer small(half, mesh.view(), "half");
  platform::FrameImage rendered;
  REQUIRE(small.render(0, rendered) == Status::ok);
  OverlayItem items[1];
  Overlay texts(items, 1);
  REQUIRE(texts.text(2, 2, "Hi", Rgb{q30::one(), q30::one(), q30::one()}));
  Frame in(48, 36, PixelFormat::rgb888);
  in.pixels = rendered.pixels;
  const Output expected = upscale(in, 96, 72, UpscaleFilter::edge, 36, 72, &texts);

  scene.render_scale = 0.5;
  for (int band : {0, 10}) {
    scene.band_height = band;
    platform::SceneRenderer upscaled(scene, mesh.view(), "upscaled", true);
    platform::FrameImage frame;
    REQUIRE(upscaled.render(0, frame) == Status::ok);
    CHECK(frame.width == 96);
    CHECK(frame.pixels == expected.frame.pixels);
    std::vector<uint8_t> direct(frame.pixels.size());
    REQUIRE(upscaled.render(0, Target{direct.data(), 96, 72, 96 * 3, PixelFormat::rgb888}) == Status::ok);
    CHECK(direct == expected.frame.pixels);
  }
}
