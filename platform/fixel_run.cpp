// SPDX-License-Identifier: MIT
// fixel-run: a scene on the board's display, DRM/KMS, the Linux framebuffer or an SPI panel, until stopped.
//
//   fixel-run SCENE --drm [/dev/dri/card0] [--connector HDMI-A-1] [--mode 1280x720@60]
//   fixel-run SCENE --fb /dev/fb0
//   fixel-run SCENE --panel ili9341 --spi /dev/spidev0.0 --spi-hz 62500000 --gpiochip gpiochip0 --dc 24 --reset 25
//             --backlight 18 --rotate 90
//
// Every option can also come from a config file (--config FILE, TOML keys named as the long options). SIGINT,
// SIGTERM, SIGHUP and SIGQUIT finish the frame, restore what the screen showed and the console, release the lines
// and (with --blank-on-exit) blank the panel.
#include <CLI/CLI.hpp>

#include <charconv>
#include <cstdio>
#include <memory>
#include <optional>
#include <vector>

#include "baked_mesh_file.h"
#include "baked_texture_file.h"
#include "command_line.h"
#include "display_factory.h"
#include "meshes/icosphere4_mesh.h"
#include "run_loop.h"
#include "scene_renderer.h"
#include "scene_cli.h"
#include "scene_file.h"

using namespace fixel;
using namespace fixel::platform;

namespace {

// The one line for a mesh fixel-run cannot draw: an original (OBJ, PLY, OFF, STL) it would have to bake.
void require_baked(const std::string& mesh) {
  if (!mesh.ends_with(".fxm"))
    throw SceneError(mesh + ": fixel-run draws baked meshes; bake it first: fixel-sim mesh " + mesh + " -o MESH.fxm");
}

// The scene the positional argument names: a scene file, or a baked mesh drawn in the default scene.
Scene scene_from_argument(const std::string& path) {
  if (path.empty()) return default_scene();
  for (const char* original : {".obj", ".ply", ".off", ".stl"})
    if (path.ends_with(original)) require_baked(path);
  if (!path.ends_with(".fxm")) return load_scene(path);
  Scene scene = default_scene();
  scene.objects.at(0).mesh = path;
  return scene;
}

// Each object's mesh: its .fxm file, or the built-in icosphere where it names none (the default scene); a textured
// object's with texture coordinates.
std::vector<BakedMeshFile> load_meshes(const Scene& scene, const std::string& name) {
  std::vector<BakedMeshFile> meshes;
  meshes.reserve(scene.objects.size());
  for (const SceneObject& o : scene.objects) {
    if (o.mesh.empty()) {
      meshes.emplace_back(icosphere4_mesh, icosphere4_mesh_size, "built-in icosphere");
    } else {
      require_baked(o.mesh);
      meshes.emplace_back(o.mesh);
    }
    require_texture_coordinates(scene, meshes.size() - 1, meshes.back().view(), name);
  }
  return meshes;
}

// Each object's texture (a baked .fxt: fixel-run bakes nothing), none where it names none; their views, nullptr
// there, are what SceneRenderer takes.
std::vector<std::optional<BakedTextureFile>> load_textures(const Scene& scene) {
  std::vector<std::optional<BakedTextureFile>> textures(scene.objects.size());
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const std::string& file = scene.objects[i].texture.file;
    if (file.empty()) continue;
    if (!file.ends_with(".fxt"))
      throw SceneError(std::string(file).append(": fixel-run draws baked textures; bake it first: fixel-sim texture ")
                           .append(file)
                           .append(" -o TEXTURE.fxt"));
    textures[i].emplace(file);
  }
  return textures;
}

// `text` is a T, whole.
template <class T>
bool parses_as(const std::string& text, T& value) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc{} && end == text.data() + text.size();
}

// --frames: a count of 0 or more.
const CLI::Validator frame_count(
    [](const std::string& text) {
      long n = 0;
      return parses_as(text, n) && n >= 0 ? "" : "a frame count, 0 (until stopped) or more, got " + text;
    },
    "");

// --max-fps: 0, or in the range run_scene takes.
const CLI::Validator frame_rate_cap(
    [](const std::string& text) {
      double fps = 0;
      if (parses_as(text, fps) && valid_frame_rate_cap(fps)) return std::string();
      char range[64];
      std::snprintf(range, sizeof range, "0 (no cap) or %g to %g frames a second", min_frame_rate_cap,
                    max_frame_rate_cap);
      return std::string(range) + ", got " + text;
    },
    "");

}  // namespace

int main(int argc, char** argv) {
  try {
    CLI::App app{"fixel-run: render a scene with firmware_core on a KMS display, the Linux framebuffer or an SPI panel"};
    add_toml_config(app, "--config", "Read options from a TOML file (keys are the long option names)");
    std::string scene_path;
    DisplayOptions display_options;
    RunOptions run;
    bool quiet = false;
    int threads = 1;
    SceneOverrides overrides;
    app.add_option("scene", scene_path,
                   "Scene file (TOML), or a baked .fxm mesh to draw in the default scene; default: a spinning "
                   "icosphere");
    add_display_options(app, display_options);
    app.add_option("--frames", run.frames, "Stop after this many frames (0: run until SIGINT or SIGTERM)")
        ->check(frame_count);
    app.add_option("--max-fps", run.max_fps, "Cap the frame rate: 0 (no cap) or 0.01 to 1000 frames a second")
        ->check(frame_rate_cap);
    add_threads_option(app, threads);
    app.add_flag("--quiet", quiet, "No once-a-second report of fps, frame time and bytes per frame");
    app.add_flag("--hud", run.hud, "Show fps and frame time over the frame's top left, renewed once a second");
    add_scene_options(app, overrides);
    // The scene's frame count is fixel-sim's animation length; here --frames is the frame limit above.
    CLI::App* scene_group = app.get_option_group("Scene overrides");
    scene_group->remove_option(scene_group->get_option("--frames"));
    if (const std::optional<int> status = parse_command_line(app, argc, argv, "fixel-run")) return *status;
    Scene scene = apply_overrides(scene_from_argument(scene_path), overrides);
    const std::string name = scene_path.empty() ? "default scene" : scene_path;
    const std::vector<BakedMeshFile> meshes = load_meshes(scene, name);
    const std::vector<std::optional<BakedTextureFile>> textures = load_textures(scene);
    install_stop_handlers();
    std::unique_ptr<Display> display = open_display(display_options);
    // Said even with --quiet, which silences the reports a second: a scene drawn otherwise than it reads is news.
    const std::string fitted = fit_scene_to_display(scene, *display, name);
    if (!fitted.empty()) std::fprintf(stderr, "fixel-run: %s\n", fitted.c_str());
    SceneRenderer renderer(scene, views(meshes), texture_views(textures), name, true, threads);
    if (!quiet) run.report = stderr;
    const RunResult r = run_scene(renderer, *display, run);
    if (!quiet) {
      const std::string shown = display->report();  // the display's own count: a KMS display's flips
      std::fprintf(stderr, "%ld frames in %.1f s (%.1f fps)%s%s\n", r.frames, r.seconds,
                   r.seconds > 0 ? double(r.frames) / r.seconds : 0.0, shown.empty() ? "" : "; ", shown.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fixel-run: %s\n", e.what());
    return 1;
  }
  return 0;
}
