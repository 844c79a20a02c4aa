// SPDX-License-Identifier: MIT
// fixel-sim's subcommands: each module registers its own on the one CLI11 app.
#pragma once

namespace CLI {
class App;
}

namespace fixel::host {

void add_render_command(CLI::App& app);     // render.cpp: firmware_core render of a scene to PNG
void add_reference_command(CLI::App& app);  // reference_command.cpp: double-precision reference render
void add_compare_command(CLI::App& app);    // compare.cpp: image and depth comparison
void add_mesh_command(CLI::App& app);       // mesh_command.cpp: import, report, simplify, bake
void add_texture_command(CLI::App& app);    // texture_command.cpp: bake a PNG into a texture
void add_generate_command(CLI::App& app);   // mesh_gen.cpp: the project's own procedural meshes
void add_precision_command(CLI::App& app);  // precision.cpp: the precision regression suite
void add_depth_resolution_command(CLI::App& app);  // depth_resolution.cpp: measured z-buffer resolution
void add_upscale_quality_command(CLI::App& app);  // upscale_quality.cpp: the upscalers against native rendering

}  // namespace fixel::host
