// fixel-run: a scene on the board's display, the Linux framebuffer or an SPI panel, until stopped.
//
//   fixel-run SCENE --fb /dev/fb0
//   fixel-run SCENE --panel ili9341 --spi /dev/spidev0.0 --spi-hz 62500000 --gpiochip gpiochip0 --dc 24 --reset 25
//             --backlight 18 --rotate 90
//
// Every option can also come from a config file (--config FILE, TOML keys named as the long options). SIGINT and
// SIGTERM finish the frame, restore the console, release the lines and (with --blank-on-exit) blank the panel.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "baked_mesh_file.h"
#include "display_factory.h"
#include "meshes/icosphere4_mesh.h"
#include "run_loop.h"
#include "scene_cli.h"
#include "scene_file.h"

using namespace fixel;
using namespace fixel::platform;

int main(int argc, char** argv) {
  try {
    CLI::App app{"fixel-run: render a scene with firmware_core on the Linux framebuffer or an SPI panel"};
    app.set_config("--config", "", "Read options from a TOML file (keys are the long option names)");
    std::string scene_path;
    DisplayOptions display_options;
    RunOptions run;
    bool quiet = false;
    SceneOverrides overrides;
    app.add_option("scene", scene_path, "Scene file (TOML, baked .fxm mesh); default: a spinning icosphere");
    add_display_options(app, display_options);
    app.add_option("--frames", run.frames, "Stop after this many frames (0: run until SIGINT or SIGTERM)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--max-fps", run.max_fps, "Cap the frame rate (0: no cap)")->check(CLI::NonNegativeNumber);
    app.add_flag("--quiet", quiet, "No once-a-second report of fps, frame time and bytes per frame");
    add_scene_options(app, overrides);
    // The scene's frame count is fixel-sim's animation length; here --frames is the frame limit above.
    CLI::App* scene_group = app.get_option_group("Scene overrides");
    scene_group->remove_option(scene_group->get_option("--frames"));
    CLI11_PARSE(app, argc, argv);
    Scene scene = scene_path.empty() ? default_scene() : load_scene(scene_path);
    scene = apply_overrides(scene, overrides);
    const std::string name = scene_path.empty() ? "default scene" : scene_path;
    const bool baked = scene.mesh.size() > 4 && scene.mesh.compare(scene.mesh.size() - 4, 4, ".fxm") == 0;
    if (!scene.mesh.empty() && !baked)
      throw SceneError(scene.mesh + ": fixel-run draws baked meshes; bake it first: fixel-sim mesh " + scene.mesh +
                       " -o MESH.fxm");
    std::unique_ptr<BakedMeshFile> mesh =
        scene.mesh.empty() ? std::make_unique<BakedMeshFile>(icosphere4_mesh, icosphere4_mesh_size, "built-in icosphere")
                           : std::make_unique<BakedMeshFile>(scene.mesh);
    install_stop_handlers();
    std::unique_ptr<Display> display = open_display(display_options);
    // The display decides size and format: the scene is rendered as it is shown.
    scene.width = display->width();
    scene.height = display->height();
    scene.pixel_format = std::string(pixel_format_names[size_t(display->format())]);
    if (scene.band_height > scene.height) scene.band_height = 0;
    SceneRenderer renderer(scene, mesh->view(), name, true);
    if (!quiet) run.report = stderr;
    const RunResult r = run_scene(renderer, *display, run);
    if (!quiet)
      std::fprintf(stderr, "%ld frames in %.1f s (%.1f fps)\n", r.frames, r.seconds,
                   r.seconds > 0 ? double(r.frames) / r.seconds : 0.0);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fixel-run: %s\n", e.what());
    return 1;
  }
  return 0;
}
