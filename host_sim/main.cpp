// SPDX-License-Identifier: MIT
// fixel-sim: the host simulator and tools. Every failure is one line on stderr and a non-zero exit: 2 for a usage
// error, 1 for the rest.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "command_line.h"
#include "commands.h"
#include "output_files.h"

int main(int argc, char** argv) {
  fixel::host::install_output_signal_cleanup();  // a signal must not leave staged temporaries behind
  // Building the command line can throw too (std::bad_alloc), so everything is inside the one try.
  try {
    CLI::App app{"fixel-sim: render scenes with firmware_core, render the float reference, compare, and bake meshes "
                 "and textures"};
    app.require_subcommand(1);
    fixel::host::add_render_command(app);
    fixel::host::add_reference_command(app);
    fixel::host::add_compare_command(app);
    fixel::host::add_mesh_command(app);
    fixel::host::add_texture_command(app);
    fixel::host::add_generate_command(app);
    fixel::host::add_precision_command(app);
    fixel::host::add_depth_resolution_command(app);
    fixel::host::add_upscale_quality_command(app);
    if (const auto status = fixel::platform::parse_command_line(app, argc, argv, "fixel-sim")) return *status;
  } catch (const std::exception& e) {  // ToolError's message names the file and the problem
    std::fprintf(stderr, "fixel-sim: %s\n", e.what());
    return 1;
  }
  return 0;
}
