// SPDX-License-Identifier: MIT
// What mipmaps buy: the checkerboard floor to the horizon (tests/precision/checker-floor-mipmaps.toml) drawn by
// firmware_core with and without mipmaps, each against the exact floor averaged over 8 × 8 samples a pixel (the
// reference at 8 times the size, without mipmaps, box-filtered): the aliasing a filter removes is error against that.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "frame_image.h"
#include "reference.h"
#include "scene_command.h"
#include "scene_file.h"
#include "scene_renderer.h"

using namespace fixel;

namespace {

constexpr int supersampling = 8;

// PSNR of image's red channel (the floor is grey) against `truth` over rows [y0, y1).
double psnr(const host::Image& image, const std::vector<double>& truth, int y0, int y1) {
  double squared = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < image.width; ++x) {
      const size_t i = size_t(y) * size_t(image.width) + size_t(x);
      const double d = image.rgb[3 * i] - truth[i];
      squared += d * d;
    }
  return 10 * std::log10(255.0 * 255.0 / (squared / (double(y1 - y0) * image.width)));
}

// The reference's red channel at `supersampling` times the size, averaged over each pixel's samples.
std::vector<double> averaged_truth(platform::Scene scene, const std::vector<host::SceneMesh>& meshes,
                                   const std::vector<const TextureView*>& textures) {
  const int width = scene.width, height = scene.height;
  scene.width *= supersampling;
  scene.height *= supersampling;
  scene.objects[0].texture.mipmaps = false;
  const host::ReferenceFrame big = host::render_reference(scene, host::exact_meshes(meshes), 0, textures);
  std::vector<double> truth(size_t(width) * size_t(height), 0.0);
  for (int y = 0; y < scene.height; ++y)
    for (int x = 0; x < scene.width; ++x)
      truth[size_t(y / supersampling) * size_t(width) + size_t(x / supersampling)] +=
          big.rgb[3 * (size_t(y) * size_t(scene.width) + size_t(x))];
  for (double& t : truth) t /= supersampling * supersampling;
  return truth;
}

host::Image firmware_frame(const platform::Scene& scene, const std::vector<host::SceneMesh>& meshes,
                           const std::vector<const TextureView*>& textures) {
  platform::SceneRenderer renderer(scene, host::baked_views(meshes), textures, "floor");
  platform::FrameImage frame;
  REQUIRE(renderer.render(0, frame) == Status::ok);
  return host::to_image(frame);
}

}  // namespace

TEST_CASE("mipmaps remove most of the checkerboard floor's aliasing, measured against the exact floor averaged") {
  platform::Scene scene = platform::load_scene(FIXEL_SOURCE_DIR "/tests/precision/checker-floor-mipmaps.toml");
  const std::vector<host::SceneMesh> meshes = host::load_scene_meshes(scene);
  const std::vector<host::SceneTexture> loaded = host::load_scene_textures(scene, meshes, "floor");
  const std::vector<const TextureView*> textures = platform::texture_views(loaded);
  const std::vector<double> truth = averaged_truth(scene, meshes, textures);
  const host::Image mipmapped = firmware_frame(scene, meshes, textures);
  scene.objects[0].texture.mipmaps = false;
  const host::Image level0 = firmware_frame(scene, meshes, textures);
  // The far floor, up to the horizon, where a pixel spans many texels; and the whole frame.
  const int far0 = 90, far1 = 130;
  const double far_mipmapped = psnr(mipmapped, truth, far0, far1), far_level0 = psnr(level0, truth, far0, far1);
  const double all_mipmapped = psnr(mipmapped, truth, 0, scene.height), all_level0 = psnr(level0, truth, 0, scene.height);
  std::printf("checker floor against the exact floor averaged over 8x8 samples: rows %d-%d mipmaps %.2f dB, level 0 "
              "%.2f dB; whole frame mipmaps %.2f dB, level 0 %.2f dB\n",
              far0, far1, far_mipmapped, far_level0, all_mipmapped, all_level0);
  // Measured (docs/precision.md): rows 90-130 28.37 against 13.57 dB, the whole frame 23.58 against 16.18 dB.
  CHECK(far_mipmapped > far_level0 + 14);
  CHECK(all_mipmapped > all_level0 + 7);
}
