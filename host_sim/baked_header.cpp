// SPDX-License-Identifier: MIT
// C++ headers of baked blobs: one implementation for meshes, textures and a mesh with its texture.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>

#include "bake.h"
#include "fixel/texture.h"
#include "texture_bake.h"
#include "tool_error.h"

namespace fixel::host {

namespace {

bool is_identifier(const std::string& symbol) {
  return !symbol.empty() && !std::isdigit(static_cast<unsigned char>(symbol[0])) &&
         std::all_of(symbol.begin(), symbol.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

// Each symbol and its `_size` are names of the header: none may be given twice.
void check_symbols(const std::string& path, const std::vector<HeaderBlob>& blobs) {
  std::set<std::string> names;
  for (const HeaderBlob& b : blobs) {
    if (!is_identifier(b.symbol)) fail(path, "symbol '" + b.symbol + "' is not a C identifier");
    for (const std::string& name : {b.symbol, b.symbol + "_size"})
      if (!names.insert(name).second) fail(path, "the name '" + name + "' would be defined twice");
  }
}

// What the blob is, for the header's comment, once it is known to be valid: the device must never be handed a blob
// it would reject. Told apart by the magic (both are 4-byte little-endian words).
std::string describe(const std::string& path, std::span<const uint8_t> blob) {
  uint32_t magic = 0;
  if (blob.size() >= sizeof magic) std::memcpy(&magic, blob.data(), sizeof magic);
  if (magic == texture_magic) {
    const std::vector<uint8_t> copy(blob.begin(), blob.end());  // aligned, as validate_texture requires
    return "a baked Fixel texture (firmware_core/include/fixel/texture.h), " +
           texture_summary(texture_view(copy, path));
  }
  const HostMesh mesh = unbake(blob.data(), blob.size(), path);
  return "a baked Fixel mesh (firmware_core/include/fixel/mesh.h), " + std::to_string(mesh.positions.size()) +
         " vertices, " + std::to_string(mesh.triangles.size()) + " triangles, " + std::to_string(blob.size()) +
         " bytes";
}

std::string array_text(const HeaderBlob& b) {
  std::string text = "\nalignas(4) inline constexpr unsigned char " + b.symbol + "[] = {\n";
  char byte[8];
  for (size_t i = 0; i < b.blob.size(); ++i) {
    if (i % 16 == 0) text += "   ";
    std::snprintf(byte, sizeof byte, " 0x%02x,", b.blob[i]);
    text += byte;
    if (i % 16 == 15 || i + 1 == b.blob.size()) text += '\n';
  }
  text += "};\n";
  text += "inline constexpr unsigned " + b.symbol + "_size = " + std::to_string(b.blob.size()) + ";\n";
  return text;
}

}  // namespace

std::string header_symbol(const std::string& header_path, const std::string& symbol) {
  if (!symbol.empty()) return symbol;
  std::string stem = std::filesystem::path(header_path).stem().string();
  for (char& c : stem)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return stem;
}

std::string baked_header(const std::string& path, const std::vector<HeaderBlob>& blobs) {
  check_symbols(path, blobs);
  std::string text = "// Made by fixel-sim (host_sim/baked_header.cpp); bake it again rather than editing it.\n";
  for (const HeaderBlob& b : blobs) text += "// " + b.symbol + ": " + describe(path, b.blob) + ".\n";
  text += "#pragma once\n";
  for (const HeaderBlob& b : blobs) text += array_text(b);
  return text;
}

}  // namespace fixel::host
