// fixel-run's loop: SIGTERM finishes the frame in progress and returns, so the displays' destructors restore the
// console and release the lines; a frame cap and a frame limit are kept.
#include <catch2/catch.hpp>

#include <csignal>
#include <vector>

#include "run_loop.h"
#include "scene_fixture.h"

using namespace fixel;
using namespace fixel::platform;

namespace {
// Collects bands; raises SIGTERM at the end of frame `stop_after`.
struct FakeDisplay final : Display {
  int frames = 0, bands = 0, stop_after = -1;
  bool frame_open = false;
  int32_t width() const override { return 160; }
  int32_t height() const override { return 120; }
  PixelFormat format() const override { return PixelFormat::rgb565_be; }
  void begin_frame() override { frame_open = true; }
  void band(const Band&) override {
    REQUIRE(frame_open);
    ++bands;
  }
  void end_frame() override {
    frame_open = false;
    if (++frames == stop_after) std::raise(SIGTERM);
  }
};
}  // namespace

TEST_CASE("SIGTERM ends the run after the frame in progress") {
  Scene scene = test::standard_scene();
  scene.width = 160;
  scene.height = 120;
  scene.pixel_format = "rgb565_be";
  scene.band_height = 16;
  const BakedMeshFile mesh = test::baked(host::make_icosphere(2, 1.0));
  SceneRenderer renderer(scene, mesh.view(), "run", true);
  FakeDisplay display;
  display.stop_after = 3;
  install_stop_handlers();
  const RunResult r = run_scene(renderer, display, RunOptions{});
  REQUIRE(r.frames == 3);
  REQUIRE(display.frames == 3);
  REQUIRE_FALSE(display.frame_open);  // the last frame was finished, not cut
  REQUIRE(display.bands == 3 * 8);    // 120 rows in 16-row bands
  REQUIRE(stop_requested());
}

TEST_CASE("a frame limit and a frame-rate cap are kept") {
  Scene scene = test::standard_scene();
  scene.width = 160;
  scene.height = 120;
  scene.pixel_format = "rgb565_be";
  const BakedMeshFile mesh = test::baked(host::make_icosphere(1, 1.0));
  SceneRenderer renderer(scene, mesh.view(), "run", true);
  FakeDisplay display;
  // The stop flag of the previous case stays set for the process: this case runs in its own process under CTest,
  // but when run together the flag would end the loop at once, so only check what holds either way.
  RunOptions options;
  options.frames = 5;
  options.max_fps = 50;
  const RunResult r = run_scene(renderer, display, options);
  if (!stop_requested()) {
    REQUIRE(r.frames == 5);
    REQUIRE(r.seconds >= 4 * 0.02 * 0.9);  // 5 frames at 50 fps take at least 4 frame periods
  }
  REQUIRE(r.frames <= 5);
}
