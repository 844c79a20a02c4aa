// SPDX-License-Identifier: MIT
// fixel-sim mesh: import a mesh, report on it, simplify it if asked, and write it baked (.fxm or a C++ header) or
// as OBJ, with the error the baking's quantization costs; with --texture, its texture baked beside it (.fxt) and in
// the same header.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

#include "bake.h"
#include "commands.h"
#include "mesh_io.h"
#include "output_files.h"
#include "texture_bake.h"
#include "tool_error.h"

namespace fixel::host {

namespace {

struct MeshOptions {
  std::string input;
  std::string output;  // .fxm
  std::string header;  // C++ header
  std::string symbol;
  std::string obj;
  std::string texture;         // .png or .fxt
  std::string texture_output;  // .fxt; by default the .fxm's path with .fxt
  size_t faces = 0;  // 0: no simplification
};

// Where the baked texture goes: --texture-output, else beside the .fxm, else nowhere (a header may still hold it).
std::string texture_output(const MeshOptions& o) {
  if (!o.texture_output.empty() || o.output.empty()) return o.texture_output;
  std::string path = std::filesystem::path(o.output).replace_extension(".fxt").string();
  if (path == o.output) fail(o.output, "is where the texture would go too; name the texture with --texture-output");
  return path;
}

// The header's arrays: the mesh as `symbol`, and its texture, when there is one, as `symbol_texture`.
std::string header_text(const MeshOptions& o, const std::vector<uint8_t>& blob, const std::vector<uint8_t>& texture) {
  const std::string symbol = header_symbol(o.header, o.symbol);
  std::vector<HeaderBlob> arrays{{blob, symbol}};
  if (!texture.empty()) arrays.push_back({texture, symbol + "_texture"});
  return baked_header(o.header, arrays);
}

void print_report(const std::string& title, const MeshReport& r) {
  std::printf("%s: %zu vertices, %zu triangles\n", title.c_str(), r.vertices, r.triangles);
  std::printf("  bounds (%.6g, %.6g, %.6g) to (%.6g, %.6g, %.6g)\n", r.min[0], r.min[1], r.min[2], r.max[0], r.max[1],
              r.max[2]);
  std::printf("  unused vertices %zu, degenerate faces %zu, non-manifold edges %zu, boundary edges %zu\n",
              r.unused_vertices, r.degenerate_faces, r.non_manifold_edges, r.boundary_edges);
}

// The largest distance between a position and its baked counterpart, and the mesh's largest extent.
// `numbers`: where bake_mesh() put each vertex.
void print_quantization(const HostMesh& mesh, const std::vector<uint8_t>& blob, const std::vector<uint32_t>& numbers) {
  const HostMesh baked = unbake(blob.data(), blob.size(), "baked mesh");
  double error = 0;
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    double d2 = 0;
    for (size_t k = 0; k < 3; ++k) d2 += std::pow(mesh.positions[i][k] - baked.positions[numbers[i]][k], 2);
    error = std::max(error, std::sqrt(d2));
  }
  const MeshReport r = inspect_mesh(mesh);
  const double extent = std::max({r.max[0] - r.min[0], r.max[1] - r.min[1], r.max[2] - r.min[2]});
  MeshHeader header;
  std::memcpy(&header, blob.data(), sizeof header);
  std::printf("baked: %zu bytes, step 2^%d = %.6g model units, max position error %.6g (%.3g of the extent)\n",
              blob.size(), header.position_exponent, std::ldexp(1.0, header.position_exponent), error,
              extent > 0 ? error / extent : 0.0);
  if (header.cluster_count > 0)
    std::printf("clusters: %u, %.1f triangles each on average\n", header.cluster_count,
                double(header.triangle_count) / header.cluster_count);
}

void run(const MeshOptions& o) {
  bool had_normals = false;
  HostMesh mesh = load_mesh(o.input, &had_normals);
  print_report(o.input, inspect_mesh(mesh, had_normals));
  std::printf("  normals %s\n",
              had_normals ? "from the file" : "computed, area-weighted (the file gives none, or not for every corner)");
  if (o.faces > 0) {
    const size_t before = mesh.triangles.size();
    mesh = simplify_mesh(mesh, o.faces);
    if (mesh.triangles.size() < before)
      print_report("simplified to " + std::to_string(mesh.triangles.size()) + " faces (--faces " +
                       std::to_string(o.faces) + ")",
                   inspect_mesh(mesh, false));
    else if (before <= o.faces)
      std::printf("not simplified: the mesh has %zu faces, no more than --faces %zu\n", before, o.faces);
    else
      std::printf("not simplified: no face of the %zu could be removed\n", before);
  }

  // Baking is always tried for the report; it is an error only when a baked output was asked for.
  const bool bake_wanted = !o.output.empty() || !o.header.empty();
  std::vector<uint8_t> blob;
  std::vector<uint32_t> numbers;
  try {
    blob = bake_mesh(mesh, o.input, &numbers);
  } catch (const ToolError& e) {
    if (bake_wanted) throw;
    std::printf("not bakeable: %s\n", e.what());
  }
  if (!blob.empty()) print_quantization(mesh, blob, numbers);
  std::vector<uint8_t> texture;
  if (!o.texture.empty()) {
    texture = load_texture(o.texture);
    std::fputs(texture_report(o.texture, texture_view(texture, o.texture)).c_str(), stdout);
    if (mesh.uvs.empty())
      std::printf("  note: %s has no texture coordinates to map the texture with\n", o.input.c_str());
  }

  // All the outputs or none: each staged, then renamed together.
  OutputSet outputs;
  const std::string_view fxm(reinterpret_cast<const char*>(blob.data()), blob.size());  // the file is the blob
  const std::string fxt = texture.empty() ? "" : texture_output(o);
  if (!o.output.empty()) outputs.stage(o.output, fxm);
  if (!fxt.empty()) outputs.stage(fxt, std::string_view(reinterpret_cast<const char*>(texture.data()), texture.size()));
  if (!o.header.empty()) outputs.stage(o.header, header_text(o, blob, texture));
  if (!o.obj.empty()) outputs.stage(o.obj, obj_text(mesh));
  outputs.commit();
  for (const std::string* path : {&o.output, &fxt, &o.header, &o.obj})
    if (!path->empty()) std::printf("wrote %s\n", path->c_str());
}

}  // namespace

void add_mesh_command(CLI::App& app) {
  auto options = std::make_shared<MeshOptions>();
  CLI::App* cmd = app.add_subcommand("mesh",
                                     "Import a mesh (.obj .ply .off .stl .fxm), report on it, simplify it "
                                     "and bake it for firmware_core");
  cmd->add_option("input", options->input, "mesh file to read")->required();
  cmd->add_option("-o,--output", options->output, "write the baked mesh (.fxm)");
  CLI::Option* header = cmd->add_option("--header", options->header, "write the baked mesh as a C++ header");
  cmd->add_option("--symbol", options->symbol, "array name in the header (default: the header's file name)")
      ->needs(header);
  cmd->add_option("--obj", options->obj, "write the (simplified) mesh as OBJ");
  CLI::Option* texture =
      cmd->add_option("--texture", options->texture, "bake this texture (.png, or a baked .fxt) with the mesh");
  cmd->add_option("--texture-output", options->texture_output,
                  "write the baked texture here (default: the .fxm's path with .fxt)")
      ->needs(texture);
  cmd->add_option("--faces", options->faces, "simplify to about this many triangles first")
      ->check(CLI::Range(size_t{1}, size_t{mesh_max_triangles}));
  cmd->callback([options] { run(*options); });
}

}  // namespace fixel::host
