// SPDX-License-Identifier: MIT
// Baked meshes: the compact, read-only form firmware_core draws from.
//
// A baked mesh is one contiguous little-endian blob, used in place (a const array compiled into firmware, or an
// mmap'ed file): nothing is parsed into new memory. validate_mesh() checks every size, offset and index before a
// MeshView is handed out, so a renderer never trusts unchecked data.
//
// Layout (all offsets from the start of the blob, every section 4-byte aligned):
//   MeshHeader                        72 bytes
//   positions  int16[vertex_count][3] model position = center + q * 2^position_exponent (model units)
//   normals    int16[vertex_count][3] unit normal in Q1.14 (16384 = 1.0); renormalized after transform
//   colors     uint8[vertex_count][4] optional (flag has_colors): RGBA8, multiplies the material's ambient and
//                                     diffuse colours; A is ignored
//   indices    uint16 or uint32 [triangle_count][3] (flag wide_indices), counter-clockwise = front
//   clusters   MeshCluster[cluster_count]  version 2, optional (cluster_count 0: none)
//   uvs        int32[vertex_count][2]  version 3, optional (flag has_uvs): texture coordinates (s, t) in Q16.16,
//                                     s across from the image's left edge, t down from its top (texture.h)
//
// Why int16 with a power-of-two step: positions cost 6 bytes a vertex and dequantizing is a shift, not a multiply,
// so no precision is lost folding it into the model-view transform. The step is chosen by the baker so the largest
// |q| is in 16384..32767: the quantization error is at most half a step, under 2^-15 of the mesh's extent.
//
// Why Q16.16 texture coordinates, not int16 with a step as positions: a floor tiled 64 times needs 6 bits of range
// and a 2048-texel texture 11 more of resolution before bilinear's 8 bits of fraction; 32 bits hold both.
//
// Why clusters. A mesh seen from outside faces away from the camera over about half its surface (two thirds for
// the standard sphere at 3 radii), and each of those triangles costs its vertex transforms and a cull. The baker
// orders the triangles in small connected patches of similar facing (host_sim/mesh_clusters.h), each with a sphere
// holding its vertices and a cone holding its face normals, so that the renderer drops a patch that lies outside
// the view or faces away before any of its vertices is transformed (cull.h).
#pragma once
#include <cstddef>
#include <cstdint>

namespace fixel {

inline constexpr uint32_t mesh_magic = 0x314D5846;  // "FXM1" read as little-endian bytes
inline constexpr uint16_t mesh_version = 3;  // 2: the same without texture coordinates, 1: nor clusters (still read)
// A bound_radius of this value stands for no bound: the mesh reaches further than Q16.16 can say (validation checks
// every other radius holds every vertex; the renderer never takes an unbounded mesh as wholly in or out of view).
inline constexpr int32_t mesh_unbounded = 2147483647;
inline constexpr uint32_t mesh_max_vertices = 1u << 24;   // bounds every size computation below 2^31 bytes
inline constexpr uint32_t mesh_max_triangles = 1u << 24;

enum MeshFlags : uint16_t {
  mesh_has_colors = 1u << 0,
  mesh_wide_indices = 1u << 1,  // uint32 indices; otherwise uint16
  mesh_has_uvs = 1u << 2,       // version 3: texture coordinates after the clusters
};

struct MeshHeader {
  uint32_t magic;
  uint16_t version;
  uint16_t flags;
  uint32_t vertex_count;
  uint32_t triangle_count;
  int32_t center[3];          // Q16.16 model units: the origin of the quantized positions
  int32_t position_exponent;  // quantization step = 2^position_exponent model units, in -30..15
  int32_t bound_center[3];    // Q16.16 model units: bounding sphere of the dequantized positions
  int32_t bound_radius;       // Q16.16 model units, >= 0; mesh_unbounded: larger than Q16.16 holds
  uint32_t positions_offset;
  uint32_t normals_offset;
  uint32_t colors_offset;     // 0 when there are no colours
  uint32_t indices_offset;
  uint32_t total_bytes;       // size of the whole blob
  uint32_t cluster_count;     // version 2: 0, or clusters tiling the triangles; version 1: 0
};
static_assert(sizeof(MeshHeader) == 72, "MeshHeader is part of the file format");

// A run of consecutive triangles that the renderer can skip at once. The clusters tile the triangles in order
// (cluster k starts where k − 1 ends). Checked by validate_mesh(): every vertex of the cluster's triangles lies
// within the sphere, and every face normal (the cross product of the quantized edges, counter-clockwise) within the
// cone, up to the check's rounding: the normal is reduced to 10 bits, under 0.25° (renderer.cpp widens the cone by
// more). A triangle of zero area in quantized units has no normal and is not checked.
struct MeshCluster {
  uint32_t first_triangle;
  uint32_t triangle_count;  // >= 1
  int16_t center[3];        // quantized position units, as the positions
  int16_t axis[3];          // the cone's axis, Q1.14, unit as baked (the checks take its direction only)
  uint32_t radius;          // quantized units, at most 2^17
  uint16_t cone_sine;       // sin of the cone's half-angle, Q1.14: 16384 when the normals span a half-space or more
  uint16_t zero;            // 0
};
static_assert(sizeof(MeshCluster) == 28, "MeshCluster is part of the file format");
inline constexpr uint32_t mesh_max_cluster_radius = 1u << 17;
inline constexpr int32_t mesh_cone_one = 16384;  // cone_sine of a cluster with no cone

// (q − p) × (r − p) of three quantized positions, exact: a face's normal up to its length, the one cluster cones hold
// (the baker builds them from it, validate_mesh checks them with it). Differences below 2^16: each component below
// 2^33.
struct FaceCross {
  int64_t x, y, z;
};
constexpr FaceCross face_cross(const int16_t* p, const int16_t* q, const int16_t* r) {
  const int64_t e1[3] = {int64_t{q[0]} - p[0], int64_t{q[1]} - p[1], int64_t{q[2]} - p[2]};
  const int64_t e2[3] = {int64_t{r[0]} - p[0], int64_t{r[1]} - p[1], int64_t{r[2]} - p[2]};
  return {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
}

// A validated mesh: pointers into the blob it was checked from. Cheap to copy.
struct MeshView {
  const MeshHeader* header = nullptr;
  const int16_t* positions = nullptr;
  const int16_t* normals = nullptr;
  const uint8_t* colors = nullptr;   // nullptr when the mesh has none
  const uint16_t* indices16 = nullptr;
  const uint32_t* indices32 = nullptr;
  const MeshCluster* clusters = nullptr;  // nullptr when the mesh has none
  const int32_t* uvs = nullptr;           // nullptr when the mesh has none
  int uv_bits = 0;  // bit length of the largest |s| or |t| (raw Q16.16): how far the renderer may scale them

  uint32_t vertex_count() const { return header->vertex_count; }
  uint32_t cluster_count() const { return header->cluster_count; }
  uint32_t triangle_count() const { return header->triangle_count; }
  uint32_t index(uint32_t i) const { return indices32 ? indices32[i] : indices16[i]; }
};

enum class MeshError : uint8_t {
  ok,
  too_small,            // shorter than a header
  misaligned,           // blob not 4-byte aligned in memory
  bad_magic,
  bad_version,
  bad_flags,            // unknown flag bits
  bad_counts,           // zero or above the maxima
  bad_exponent,
  bad_bounds,           // a negative radius, or a vertex outside the bounding sphere
  bad_layout,           // a section overlaps another, is misaligned, or runs past total_bytes
  size_mismatch,        // total_bytes differs from the size given
  index_out_of_range,
  bad_clusters,         // clusters that do not tile the triangles, or whose sphere or cone does not hold them
};

// Human-readable name of an error, for host tools' messages.
const char* mesh_error_text(MeshError error);

// Checks header, sizes, section layout, every index and every cluster. On ok, *out points into data.
MeshError validate_mesh(const void* data, size_t size, MeshView* out);

// Bytes a baked mesh with these counts occupies (the layout above); 0 when the counts exceed the maxima.
size_t baked_mesh_size(uint32_t vertex_count, uint32_t triangle_count, bool has_colors, bool wide_indices,
                       uint32_t cluster_count = 0, bool has_uvs = false);

}  // namespace fixel
