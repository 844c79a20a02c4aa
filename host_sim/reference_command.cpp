// SPDX-License-Identifier: MIT
// fixel-sim reference: the same scene drawn by the double-precision reference renderer.
#include <CLI/CLI.hpp>

#include "commands.h"
#include "image.h"
#include "reference.h"
#include "scene_command.h"

namespace fixel::host {

void add_reference_command(CLI::App& app) {
  auto options = std::make_shared<SceneCommandOptions>();
  CLI::App* cmd = app.add_subcommand("reference", "Render a scene with the double-precision reference renderer");
  add_scene_command_options(*cmd, *options);
  cmd->callback([options] {
    const platform::Scene scene = resolve_scene(*options);
    const std::vector<SceneMesh> meshes = load_scene_meshes(scene);
    const std::vector<SceneTexture> textures = load_scene_textures(scene, meshes, scene_name(*options));
    OutputSet outputs;  // as render: all frames or none
    for (int f = 0; f < scene.frames; ++f) {
      const ReferenceFrame frame = render_reference(scene, exact_meshes(meshes), f, texture_views(textures));
      stage_frame(outputs, *options, f, scene.frames, Image{frame.width, frame.height, frame.rgb}, frame.depth_code);
      report_progress(f + 1, scene.frames);
    }
    outputs.commit();
  });
}

}  // namespace fixel::host
