// SPDX-License-Identifier: MIT
// fixel-sim render: a scene drawn by firmware_core exactly as a device draws it, written as PNG.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "command_line.h"
#include "commands.h"
#include "frame_image.h"
#include "image.h"
#include "scene_command.h"
#include "scene_renderer.h"
#include "tool_error.h"

namespace fixel::host {

namespace {

struct RenderOptions {
  SceneCommandOptions scene;
  bool stats = false;
  int threads = 1;
};

void print_stats(int frame, const FrameStats& s) {
  std::printf("frame %d: triangles %u submitted, %u rejected by frustum, %u backface, %u degenerate, %u clipped, "
              "%u rasterized; pixels %llu tested, %llu written, %llu rejected by depth; %u bands\n",
              frame, s.triangles_submitted, s.rejected_frustum, s.rejected_backface, s.rejected_degenerate, s.clipped,
              s.rasterized, static_cast<unsigned long long>(s.pixels_tested),
              static_cast<unsigned long long>(s.pixels_written),
              static_cast<unsigned long long>(s.pixels_depth_rejected), s.bands);
}

void run(const RenderOptions& o) {
  const platform::Scene scene = resolve_scene(o.scene);
  const std::vector<SceneMesh> meshes = load_scene_meshes(scene);
  const std::string name = scene_name(o.scene);
  const std::vector<SceneTexture> textures = load_scene_textures(scene, meshes, name);
  platform::SceneRenderer renderer(scene, baked_views(meshes), texture_views(textures), name, false, o.threads);
  platform::FrameImage frame;
  OutputSet outputs;  // every frame's files, renamed into place only when all are written
  for (int f = 0; f < scene.frames; ++f) {
    const Status s = renderer.render(f, frame);
    if (s != Status::ok) fail(name, std::string("frame ") + std::to_string(f) + ": " + status_text(s));
    stage_frame(outputs, o.scene, f, scene.frames, to_image(frame), frame.depth);
    if (o.stats) print_stats(f, renderer.stats());
    report_progress(f + 1, scene.frames);
  }
  outputs.commit();
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto options = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Render a scene with firmware_core (the device's fixed-point pipeline)");
  add_scene_command_options(*cmd, options->scene);
  cmd->add_flag("--stats", options->stats, "Print each frame's statistics");
  platform::add_threads_option(*cmd, options->threads);
  cmd->callback([options] { run(*options); });
}

}  // namespace fixel::host
