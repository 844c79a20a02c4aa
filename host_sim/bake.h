// SPDX-License-Identifier: MIT
// Baking: HostMesh → the blob firmware_core draws from (fixel/mesh.h), and back, and the files a blob goes into.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "fixel/mesh.h"
#include "host_mesh.h"

namespace fixel::host {

// The baked form of mesh, laid out exactly as fixel/mesh.h describes. Positions are quantized around the
// bounding-box centre with the smallest power-of-two step that keeps every |q| <= 32767, so the error of any
// coordinate is at most half a step (see baked_position_step). The triangles are reordered in clusters
// (mesh_clusters.h), each with its sphere and normal cone (fixel/mesh.h), and the vertices numbered in the order the
// clustered triangles first use them (for the vertex cache of streamed geometry, fixel/renderer.h): `numbers`, when
// given, receives each vertex's new number. Texture coordinates, when the mesh has them, are rounded to the nearest
// Q16.16 and the mesh baked with mesh_has_uvs. Throws ToolError "name: problem" for an empty mesh, a mesh over the
// format's maxima, coordinates or texture coordinates outside Q16.16 (|x| >= 32768), non-finite values or indices
// out of range.
std::vector<uint8_t> bake_mesh(const HostMesh& mesh, const std::string& name = "mesh",
                               std::vector<uint32_t>* numbers = nullptr);

// The quantization step 2^position_exponent of a baked mesh, in model units.
double baked_position_step(const fixel::MeshView& view);

// A validated baked mesh back in double precision: position = center + q * 2^e, normal = n / 16384 renormalized
// (a zero normal is recomputed from the faces), colours as stored, texture coordinates as raw / 65536.
HostMesh dequantize(const fixel::MeshView& view);

// Validates size bytes of a baked mesh (copied to aligned memory first) and dequantizes them; throws ToolError
// "name: problem" naming the validator's complaint.
HostMesh unbake(const void* data, size_t size, const std::string& name);

// One array of a generated header: a baked mesh or a baked texture, and its name.
struct HeaderBlob {
  std::span<const uint8_t> blob;
  std::string symbol;
};

// The text of a C++ header holding each blob (host_sim/baked_header.cpp): a comment line naming what each is, then
// for each `alignas(4) inline constexpr unsigned char symbol[]`, 16 bytes a line, and `symbol_size`. Every symbol
// must be a C identifier, and no name may repeat. Each blob is validated first, as a mesh or a texture by its magic:
// a blob the device would reject is refused. path only names the header in a ToolError. (An .fxm or .fxt file is
// the blob itself.)
std::string baked_header(const std::string& path, const std::vector<HeaderBlob>& blobs);
inline std::string baked_header(const std::string& path, const std::vector<uint8_t>& blob, const std::string& symbol) {
  return baked_header(path, {{blob, symbol}});
}

// The symbol a header's array takes: `symbol` when given, else the header's file name without its extension, each
// character that cannot be in a C identifier made '_' ("out/wood-256.h" → "wood_256").
std::string header_symbol(const std::string& header_path, const std::string& symbol);

}  // namespace fixel::host
