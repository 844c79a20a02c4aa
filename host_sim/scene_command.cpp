// SPDX-License-Identifier: MIT
// Shared parts of the scene commands.
#include "scene_command.h"

#include "texture_bake.h"

#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "bake.h"
#include "mesh_io.h"
#include "scene_file.h"
#include "scene_renderer.h"
#include "tool_error.h"

namespace fixel::host {

void add_scene_command_options(CLI::App& command, SceneCommandOptions& options) {
  // Not checked here: load_scene says why a path cannot be read (CLI11 says "does not exist" for a symlink loop too).
  command.add_option("scene", options.scene_path, "Scene file (TOML); without one, the default scene and --mesh");
  command.add_option("-o,--output", options.output, "Output PNG (numbered per frame with --frames > 1)")->required();
  command.add_option("--depth-out", options.depth_output, "Also write the depth buffer as a 16-bit grey PNG");
  platform::add_scene_options(command, options.overrides);
}

platform::Scene resolve_scene(const SceneCommandOptions& options) {
  platform::Scene scene = options.scene_path.empty() ? platform::default_scene() : platform::load_scene(options.scene_path);
  scene = platform::apply_overrides(scene, options.overrides);
  const std::string name = options.scene_path.empty() ? "command line" : options.scene_path;
  for (const platform::SceneObject& o : scene.objects)
    if (o.mesh.empty()) fail(name, "no mesh given (--mesh)");
  return scene;
}

SceneMesh load_scene_mesh(const std::string& path) {
  const bool baked = path.size() >= 4 && path.compare(path.size() - 4, 4, ".fxm") == 0;
  if (baked) {
    platform::BakedMeshFile file(path);
    HostMesh exact = dequantize(file.view());
    return {std::move(file), std::move(exact)};
  }
  const std::vector<uint8_t> blob = bake_mesh(load_mesh(path), path);
  platform::BakedMeshFile file(blob.data(), blob.size(), path);
  HostMesh exact = dequantize(file.view());
  return {std::move(file), std::move(exact)};
}

std::vector<SceneMesh> load_scene_meshes(const platform::Scene& scene) {
  std::vector<SceneMesh> meshes;
  meshes.reserve(scene.objects.size());
  for (const platform::SceneObject& o : scene.objects) meshes.push_back(load_scene_mesh(o.mesh));
  return meshes;
}

std::vector<MeshView> baked_views(const std::vector<SceneMesh>& meshes) {
  std::vector<MeshView> views;
  views.reserve(meshes.size());
  for (const SceneMesh& m : meshes) views.push_back(m.baked.view());
  return views;
}

std::vector<const HostMesh*> exact_meshes(const std::vector<SceneMesh>& meshes) {
  std::vector<const HostMesh*> exact;
  exact.reserve(meshes.size());
  for (const SceneMesh& m : meshes) exact.push_back(&m.exact);
  return exact;
}

std::vector<SceneTexture> load_scene_textures(const platform::Scene& scene, const std::vector<SceneMesh>& meshes,
                                              const std::string& name) {
  std::vector<SceneTexture> textures(scene.objects.size());
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const std::string& file = scene.objects[i].texture.file;
    if (file.empty()) continue;
    platform::require_texture_coordinates(scene, i, meshes.at(i).baked.view(), name);
    const std::vector<uint8_t> blob = load_texture(file);
    textures[i].emplace(blob.data(), blob.size(), file);
  }
  return textures;
}

std::string scene_name(const SceneCommandOptions& options) {
  return options.scene_path.empty() ? "default scene" : options.scene_path;
}

std::string frame_path(const std::string& path, int frame, int frames) {
  if (frames <= 1) return path;
  const size_t dot = path.rfind('.');
  const size_t slash = path.rfind('/');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  char number[16];
  std::snprintf(number, sizeof number, "-%04d", frame);
  return has_ext ? path.substr(0, dot) + number + path.substr(dot) : path + number;
}

void stage_frame(OutputSet& outputs, const SceneCommandOptions& options, int frame, int frames, const Image& image,
                 const std::vector<uint16_t>& depth) {
  const std::string path = frame_path(options.output, frame, frames);
  outputs.stage(path, encode_png(path, image));
  if (options.depth_output.empty()) return;
  const std::string depth_path = frame_path(options.depth_output, frame, frames);
  outputs.stage(depth_path, encode_depth_png(depth_path, DepthImage{image.width, image.height, depth}));
}

void report_progress(int done, int total) {
  if (total < 10) return;
  static const bool terminal = isatty(STDERR_FILENO) != 0;
  if (terminal)
    std::fprintf(stderr, "\rframe %d/%d%s", done, total, done == total ? "\n" : "");
  else if (done == total || done % ((total + 9) / 10) == 0)
    std::fprintf(stderr, "frame %d/%d\n", done, total);
}

}  // namespace fixel::host
