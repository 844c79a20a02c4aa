// SPDX-License-Identifier: MIT
// Mesh files on the host: import of OBJ, PLY, OFF and STL (through OpenMesh, behind guards) and of baked .fxm
// meshes, a report on a mesh's soundness, simplification, and OBJ output.
#pragma once
#include <array>
#include <cstddef>
#include <string>

#include "host_mesh.h"

namespace fixel::host {

// Largest mesh file the tools read: anything bigger is refused before it is read.
inline constexpr size_t kMaxMeshFileBytes = size_t{512} << 20;

// Loads a mesh by its extension (case-insensitive): .obj .ply .off .stl through OpenMesh, .fxm as a baked mesh.
// Polygons are triangulated; vertices no face uses are kept. When the file has no normals they are computed
// (compute_vertex_normals). Texture coordinates (OBJ vt on every face corner, PLY u v, s t, texture_u texture_v)
// become HostMesh::uvs with t = 1 − v; a vertex faces use with different ones (a seam) is split, one per (s, t).
// *had_normals, when given, tells whether the normals came from the file.
// The file (regular, or a FIFO, read to its end) is read once and the bytes read are the bytes parsed; a text
// format whose first line is not text (NUL bytes, UTF-16) is refused as "not an OBJ file (...)" from its first
// 4 KiB. Every problem is a ToolError "path: problem"; malformed files are caught before OpenMesh sees them.
HostMesh load_mesh(const std::string& path, bool* had_normals = nullptr);

// Area-weighted vertex normals: each vertex gets the normalized sum of the unnormalized cross products of its
// faces. A vertex with no face of non-zero area gets +Z, so every normal is unit length.
void compute_vertex_normals(HostMesh& mesh);

struct MeshReport {
  size_t vertices = 0, triangles = 0;
  size_t unused_vertices = 0;          // referenced by no triangle
  size_t degenerate_faces = 0;         // repeated index, or (nearly) zero area
  size_t non_manifold_edges = 0;       // an undirected edge shared by more than two triangles
  size_t boundary_edges = 0;           // an undirected edge of exactly one triangle
  std::array<double, 3> min{}, max{};  // bounding box of all positions
  bool had_normals = false;
};

// had_normals is copied into the report: a HostMesh does not remember where its normals came from.
MeshReport inspect_mesh(const HostMesh& mesh, bool had_normals = true);

// Quadric-error decimation (OpenMesh Decimater, ModQuadricT) down to about target_faces triangles; normals are
// recomputed, colours kept, degenerate (repeated-index) triangles dropped, non-manifold faces kept as they are. It
// never returns more vertices than it was given. A mesh with no more than target_faces triangles comes back
// unchanged; any other with texture coordinates is refused.
HostMesh simplify_mesh(const HostMesh& mesh, size_t target_faces);

// "v x y z [r g b]", "vn", "vt s 1−t" (when the mesh has texture coordinates), "f a//a b//b c//c" (or a/a/a) with
// %.9g: the OBJ text, and that text written as a set of one file (output_files.h).
std::string obj_text(const HostMesh& mesh);
void write_obj(const std::string& path, const HostMesh& mesh);

}  // namespace fixel::host
