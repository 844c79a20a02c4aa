// SPDX-License-Identifier: MIT
// fixel-sim texture: bake a PNG into a texture for firmware_core (.fxt, and a C++ header if asked), reporting its
// levels.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <string>

#include "bake.h"
#include "commands.h"
#include "output_files.h"
#include "texture_bake.h"

namespace fixel::host {

namespace {

struct TextureOptions {
  std::string input;
  std::string output;  // .fxt
  std::string header;  // C++ header
  std::string symbol;
  std::string format = "rgb565";
  bool no_mipmaps = false;
};

void run(const TextureOptions& o) {
  const TexelFormat format = o.format == "rgb888" ? TexelFormat::rgb888 : TexelFormat::rgb565;
  const std::vector<uint8_t> blob = bake_texture(read_png(o.input), format, !o.no_mipmaps, o.input);
  std::fputs(texture_report(o.input, texture_view(blob, o.input)).c_str(), stdout);

  // Both outputs or neither: each staged, then renamed together.
  OutputSet outputs;
  outputs.stage(o.output, std::string_view(reinterpret_cast<const char*>(blob.data()), blob.size()));
  if (!o.header.empty()) outputs.stage(o.header, baked_header(o.header, blob, header_symbol(o.header, o.symbol)));
  outputs.commit();
  for (const std::string* path : {&o.output, &o.header})
    if (!path->empty()) std::printf("wrote %s\n", path->c_str());
}

}  // namespace

void add_texture_command(CLI::App& app) {
  auto options = std::make_shared<TextureOptions>();
  CLI::App* cmd = app.add_subcommand("texture", "Bake a PNG image (power-of-two sides up to 2048) into a texture "
                                                "for firmware_core");
  cmd->add_option("input", options->input, "PNG image to read")->required();
  cmd->add_option("-o,--output", options->output, "write the baked texture (.fxt)")->required();
  cmd->add_option("--format", options->format, "texel format")
      ->check(CLI::IsMember({"rgb565", "rgb888"}))
      ->capture_default_str();
  cmd->add_flag("--no-mipmaps", options->no_mipmaps, "bake level 0 only");
  CLI::Option* header = cmd->add_option("--header", options->header, "also write the texture as a C++ header");
  cmd->add_option("--symbol", options->symbol, "array name in the header (default: the header's file name)")
      ->needs(header);
  cmd->callback([options] { run(*options); });
}

}  // namespace fixel::host
