// fixel-sim: the host simulator and tools. Every failure is one line on stderr and a non-zero exit.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "commands.h"
#include "tool_error.h"

int main(int argc, char** argv) {
  CLI::App app{"fixel-sim: render scenes with firmware_core, render the float reference, compare, and bake meshes"};
  app.require_subcommand(1);
  fixel::host::add_render_command(app);
  fixel::host::add_reference_command(app);
  fixel::host::add_compare_command(app);
  fixel::host::add_mesh_command(app);
  fixel::host::add_generate_command(app);
  fixel::host::add_precision_command(app);
  fixel::host::add_depth_resolution_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const fixel::host::ToolError& e) {
    std::fprintf(stderr, "fixel-sim: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fixel-sim: %s\n", e.what());
    return 1;
  }
  return 0;
}
