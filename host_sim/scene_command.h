// SPDX-License-Identifier: MIT
// What `render` and `reference` share: the scene argument, its overrides, the mesh it names, output naming.
#pragma once
#include <fixel/texture.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "baked_mesh_file.h"
#include "baked_texture_file.h"
#include "host_mesh.h"
#include "image.h"
#include "output_files.h"
#include "scene.h"
#include "scene_cli.h"

namespace CLI {
class App;
}

namespace fixel::host {

struct SceneCommandOptions {
  std::string scene_path;  // empty: the default scene (then --mesh is required)
  std::string output;
  std::string depth_output;
  platform::SceneOverrides overrides;
};

// Registers SCENE, -o, --depth-out and every scene override on a subcommand.
void add_scene_command_options(CLI::App& command, SceneCommandOptions& options);

// The scene file read (or the default scene) with the command line's overrides applied and validated.
platform::Scene resolve_scene(const SceneCommandOptions& options);

// The mesh a scene names, in both the forms the tools need: baked exactly as a device holds it, and that baked
// form dequantized in double for the reference, so both renderers see the same geometry. An original mesh file
// (OBJ, PLY, OFF, STL) is imported and baked in memory; a .fxm file is used as it is.
struct SceneMesh {
  platform::BakedMeshFile baked;
  HostMesh exact;
};
SceneMesh load_scene_mesh(const std::string& path);
// Each object's mesh, in the scene's order, and the two forms' lists for SceneRenderer and render_reference.
std::vector<SceneMesh> load_scene_meshes(const platform::Scene& scene);
std::vector<MeshView> baked_views(const std::vector<SceneMesh>& meshes);
std::vector<const HostMesh*> exact_meshes(const std::vector<SceneMesh>& meshes);

// Each object's texture, in the scene's order (none for an object without texture.file): a baked .fxt, or a PNG
// baked as `fixel-sim texture` does by default (texture_bake.h), after checking that each textured object's mesh has
// texture coordinates; `name` is the scene's, for messages. The views' list is what SceneRenderer and
// render_reference take (nullptr where there is none).
using SceneTexture = std::optional<platform::BakedTextureFile>;
std::vector<SceneTexture> load_scene_textures(const platform::Scene& scene, const std::vector<SceneMesh>& meshes,
                                              const std::string& name);

// How messages name the scene the options give: its path, or "default scene".
std::string scene_name(const SceneCommandOptions& options);

// out.png for a single frame; out-0000.png, out-0001.png, ... for an animation.
std::string frame_path(const std::string& path, int frame, int frames);

// Stages frame `frame` of `frames`: the image at frame_path(options.output, ...) and, when --depth-out is given, the
// depth codes (one per pixel of the image) at frame_path(options.depth_output, ...).
void stage_frame(OutputSet& outputs, const SceneCommandOptions& options, int frame, int frames, const Image& image,
                 const std::vector<uint16_t>& depth);

// "frame 3/120" on stderr, rewritten in place on a terminal, every 10% otherwise.
void report_progress(int done, int total);

}  // namespace fixel::host
