// SPDX-License-Identifier: MIT
// fixel-sim upscale-quality DIR: the upscalers measured against native rendering. Each scene of DIR is rendered by
// firmware_core at twice its size (640×480 for a 320×240 scene) and at its own size upscaled 2× by each filter of
// upscale.h (nearest, bilinear, edge: the render_scale 0.5 path fixel-run takes), and each upscaled frame compared
// with the native one: PSNR over the whole frame, and over the native frame's edge pixels (edge_pixels below) as
// the edge-sharpness figure. Prints a Markdown table; --pictures writes NAME.png, native | bilinear | edge side by
// side, for looking at.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "baked_texture_file.h"
#include "commands.h"
#include "frame_image.h"
#include "output_files.h"
#include "precision.h"
#include "scene_command.h"
#include "scene_file.h"
#include "scene_renderer.h"
#include "tool_error.h"

namespace fixel::host {

namespace {

namespace fs = std::filesystem;

// A native pixel is an edge pixel when its luma R + 2G + B (8-bit channels, 0..1020) differs from a 4-neighbour's
// by at least upscale_edge_contrast, the step from which the edge filter leaves bilinear.
std::vector<bool> edge_pixels(const Image& native) {
  const auto luma = [&](int x, int y) {
    const uint8_t* p = &native.rgb[3 * (size_t(y) * size_t(native.width) + size_t(x))];
    return int(p[0]) + 2 * int(p[1]) + int(p[2]);
  };
  std::vector<bool> edges(size_t(native.width) * size_t(native.height));
  for (int y = 0; y < native.height; ++y)
    for (int x = 0; x < native.width; ++x) {
      const int c = luma(x, y);
      bool edge = false;
      if (x > 0) edge = edge || std::abs(luma(x - 1, y) - c) >= upscale_edge_contrast;
      if (x + 1 < native.width) edge = edge || std::abs(luma(x + 1, y) - c) >= upscale_edge_contrast;
      if (y > 0) edge = edge || std::abs(luma(x, y - 1) - c) >= upscale_edge_contrast;
      if (y + 1 < native.height) edge = edge || std::abs(luma(x, y + 1) - c) >= upscale_edge_contrast;
      edges[size_t(y) * size_t(native.width) + size_t(x)] = edge;
    }
  return edges;
}

// 10·log10(255² / MSE) over the pixels `mask` selects (all when empty), capped at kPsnrCap.
double psnr(const Image& a, const Image& b, const std::vector<bool>& mask) {
  double sum = 0;
  size_t samples = 0;
  for (size_t i = 0; i < size_t(a.width) * size_t(a.height); ++i) {
    if (!mask.empty() && !mask[i]) continue;
    for (size_t k = 0; k < 3; ++k) {
      const double d = double(a.rgb[3 * i + k]) - double(b.rgb[3 * i + k]);
      sum += d * d;
    }
    samples += 3;
  }
  if (samples == 0 || sum == 0) return kPsnrCap;
  return std::min(kPsnrCap, 10 * std::log10(255.0 * 255.0 * double(samples) / sum));
}

struct SceneQuality {
  std::string name;
  double edge_share = 0;    // of the native frame's pixels
  double whole[3] = {};     // PSNR: nearest, bilinear, edge
  double at_edges[3] = {};  // PSNR over the edge pixels
};

Image render(const platform::Scene& scene, const std::string& path) {
  const std::vector<SceneMesh> meshes = load_scene_meshes(scene);
  const std::vector<SceneTexture> textures = load_scene_textures(scene, meshes, path);
  platform::SceneRenderer renderer(scene, baked_views(meshes), platform::texture_views(textures), path);
  platform::FrameImage frame;
  const Status s = renderer.render(0, frame);
  if (s != Status::ok) throw ToolError(path + ": frame 0: " + status_text(s));
  return to_image(frame);
}

Image side_by_side(const std::vector<const Image*>& images) {
  Image out{0, images[0]->height, {}};
  for (const Image* i : images) out.width += i->width;
  out.rgb.resize(3 * size_t(out.width) * size_t(out.height));
  int left = 0;
  for (const Image* i : images) {
    for (int y = 0; y < i->height; ++y)
      std::copy_n(&i->rgb[3 * size_t(y) * size_t(i->width)], 3 * size_t(i->width),
                  &out.rgb[3 * (size_t(y) * size_t(out.width) + size_t(left))]);
    left += i->width;
  }
  return out;
}

SceneQuality measure(const std::string& path, OutputSet* pictures, const std::string& picture_dir) {
  platform::Scene scene = platform::load_scene(path);
  scene.band_height = 0;
  platform::Scene native = scene;
  native.width = 2 * scene.width;
  native.height = 2 * scene.height;
  if (native.width > max_target_size || native.height > max_target_size)
    throw ToolError(path + ": twice its size is beyond " + std::to_string(max_target_size) + " pixels");
  const Image reference = render(native, path);
  SceneQuality q;
  q.name = fs::path(path).stem().string();
  const std::vector<bool> edges = edge_pixels(reference);
  q.edge_share = double(std::count(edges.begin(), edges.end(), true)) / double(edges.size());
  Image upscaled[3];
  for (size_t f = 0; f < 3; ++f) {
    platform::Scene low = native;
    low.render_scale = 0.5;
    low.upscale_filter = std::string(platform::upscale_filter_names[f]);
    upscaled[f] = render(low, path);
    q.whole[f] = psnr(reference, upscaled[f], {});
    q.at_edges[f] = psnr(reference, upscaled[f], edges);
  }
  if (pictures)
    pictures->stage((fs::path(picture_dir) / (q.name + ".png")).string(),
                    encode_png(q.name + ".png", side_by_side({&reference, &upscaled[1], &upscaled[2]})));
  return q;
}

void print_table(const std::vector<SceneQuality>& rows) {
  std::printf("| scene | edge pixels | PSNR nearest | bilinear | edge | edge − bilinear | at edges: nearest | "
              "bilinear | edge | edge − bilinear |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  double gain = 0, edge_gain = 0;
  int below = 0;
  for (const SceneQuality& q : rows) {
    std::printf("| %s | %.2f%% | %.2f | %.2f | %.2f | %+.2f | %.2f | %.2f | %.2f | %+.2f |\n", q.name.c_str(),
                100 * q.edge_share, q.whole[0], q.whole[1], q.whole[2], q.whole[2] - q.whole[1], q.at_edges[0],
                q.at_edges[1], q.at_edges[2], q.at_edges[2] - q.at_edges[1]);
    gain += q.whole[2] - q.whole[1];
    edge_gain += q.at_edges[2] - q.at_edges[1];
    if (q.whole[2] - q.whole[1] < 1) ++below;
  }
  const double n = double(rows.size());
  std::printf("| mean of %zu | | | | | %+.2f | | | | %+.2f |\n", rows.size(), gain / n, edge_gain / n);
  std::printf("\nscenes where edge gains less than 1 dB over bilinear (whole frame): %d of %zu\n", below, rows.size());
}

struct QualityOptions {
  std::string dir, pictures;
};

void run_quality(const QualityOptions& o) {
  OutputSet pictures;
  std::vector<SceneQuality> rows;
  for (const std::string& path : precision_scene_paths(o.dir))
    rows.push_back(measure(path, o.pictures.empty() ? nullptr : &pictures, o.pictures));
  print_table(rows);
  pictures.commit();
}

}  // namespace

void add_upscale_quality_command(CLI::App& app) {
  auto o = std::make_shared<QualityOptions>();
  CLI::App* sub = app.add_subcommand(
      "upscale-quality",
      "Each DIR/*.toml rendered at twice its size, and at its size upscaled 2x by each filter: PSNR against native");
  sub->add_option("dir", o->dir, "folder of scenes (tests/precision)")->required()->check(CLI::ExistingDirectory);
  sub->add_option("--pictures", o->pictures, "also write NAME.png here: native | bilinear | edge, side by side")
      ->check(CLI::ExistingDirectory);
  sub->callback([o] { run_quality(*o); });
}

}  // namespace fixel::host
