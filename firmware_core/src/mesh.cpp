// SPDX-License-Identifier: MIT
// Baked mesh validation: every field checked, nothing trusted.
#include "fixel/mesh.h"

#include <bit>

#include "fixel/fixed.h"

namespace fixel {

namespace {

constexpr size_t align4(size_t n) { return (n + 3u) & ~size_t{3}; }

struct Layout {
  size_t positions, normals, colors, indices, clusters, uvs, total;
};

Layout layout_for(uint32_t vertices, uint32_t triangles, bool has_colors, bool wide_indices, uint32_t clusters,
                  bool has_uvs) {
  Layout l{};
  l.positions = sizeof(MeshHeader);
  l.normals = l.positions + align4(size_t{vertices} * 6u);
  l.colors = has_colors ? l.normals + align4(size_t{vertices} * 6u) : 0;
  l.indices = (has_colors ? l.colors + size_t{vertices} * 4u : l.normals + align4(size_t{vertices} * 6u));
  l.clusters = l.indices + align4(size_t{triangles} * 3u * (wide_indices ? 4u : 2u));
  l.uvs = l.clusters + size_t{clusters} * sizeof(MeshCluster);
  l.total = l.uvs + (has_uvs ? size_t{vertices} * 8u : 0);
  return l;
}

// Every dequantized position within the bounding sphere: the renderer skips per-vertex outcodes for a mesh whose
// sphere lies inside the frustum, so a sphere that lied would send vertices behind the camera to the divide. The
// radius is allowed 2 steps of Q16.16 for the baker's rounding of the centre and radius.
bool sphere_holds_positions(const MeshHeader& h, const int16_t* positions) {
  if (h.bound_radius == mesh_unbounded) return true;
  const int64_t radius = int64_t{h.bound_radius} + 2;
  const int e = h.position_exponent + 16;  // a quantized step in Q16.16 raw units is 2^e
  int64_t offset[3];
  for (int k = 0; k < 3; ++k) offset[k] = int64_t{h.center[k]} - h.bound_center[k];
  for (uint32_t i = 0; i < h.vertex_count; ++i) {
    uint64_t distance_sq = 0;
    for (int k = 0; k < 3; ++k) {
      const int64_t q = positions[3 * size_t{i} + size_t(k)];
      const int64_t d = offset[k] + (e >= 0 ? q * (int64_t{1} << e) : round_shift(q, -e));  // below 2^47
      if (d > radius || d < -radius) return false;
      distance_sq += uint64_t(d * d);  // each below 2^62
    }
    if (distance_sq > uint64_t(radius * radius)) return false;
  }
  return true;
}

// The face normal of quantized positions p, q, r (face_cross) reduced to at most 10 bits a component (an arithmetic
// shift, so each component moves by less than one of its steps: under 0.25° for a vector of 9 to 10 bits); zero for
// a triangle of zero area.
using ReducedNormal = FaceCross;
ReducedNormal reduced_normal(const int16_t* p, const int16_t* q, const int16_t* r) {
  const FaceCross n = face_cross(p, q, r);
  auto magnitude = [](int64_t v) { return uint64_t(v < 0 ? -v : v); };
  const uint64_t largest = magnitude(n.x) | magnitude(n.y) | magnitude(n.z);
  const int bits = 64 - std::countl_zero(largest);
  const int shift = bits > 10 ? bits - 10 : 0;
  return {n.x >> shift, n.y >> shift, n.z >> shift};
}

// n within the cone: n·axis > 0 and (n·axis)² >= (1 − sine²) |n|² |axis|², with |n| below 2^11 and |axis| below
// 2^16, so every product stays below 2^63: (n·axis)² < 2^56, |n|²·|axis|² < 2^54 and cos² in Q.14 at most 2^14.
bool cone_holds(const MeshCluster& c, const ReducedNormal& n) {
  if (n.x == 0 && n.y == 0 && n.z == 0) return true;
  const int64_t along = n.x * c.axis[0] + n.y * c.axis[1] + n.z * c.axis[2];
  if (c.cone_sine >= mesh_cone_one) return true;
  if (along <= 0) return false;
  const int64_t axis2 =
      int64_t{c.axis[0]} * c.axis[0] + int64_t{c.axis[1]} * c.axis[1] + int64_t{c.axis[2]} * c.axis[2];
  const int64_t cos2_q14 = ((int64_t{mesh_cone_one} * mesh_cone_one - int64_t{c.cone_sine} * c.cone_sine) >> 14);
  const int64_t bound = ((n.x * n.x + n.y * n.y + n.z * n.z) * axis2 >> 14) * cos2_q14;
  return uint64_t(along) * uint64_t(along) >= uint64_t(bound);
}

bool sphere_holds(const MeshCluster& c, const int16_t* p) {
  uint64_t distance_sq = 0;
  for (int k = 0; k < 3; ++k) {
    const int64_t d = int64_t{p[k]} - c.center[k];  // below 2^16
    distance_sq += uint64_t(d * d);
  }
  return distance_sq <= uint64_t{c.radius} * c.radius;
}

// The clusters tile the triangles in order, and each one's sphere and cone hold its triangles.
template <class Index>
bool clusters_hold(const MeshView& v, const Index* indices) {
  const MeshHeader& h = *v.header;
  uint32_t next = 0;
  for (uint32_t k = 0; k < h.cluster_count; ++k) {
    const MeshCluster& c = v.clusters[k];
    if (c.first_triangle != next || c.triangle_count == 0 || c.triangle_count > h.triangle_count - next ||
        c.radius > mesh_max_cluster_radius || c.cone_sine > mesh_cone_one || c.zero != 0)
      return false;
    for (uint32_t t = c.first_triangle; t < c.first_triangle + c.triangle_count; ++t) {
      const int16_t* p[3];
      for (int j = 0; j < 3; ++j) p[j] = v.positions + 3 * size_t{indices[3 * size_t{t} + size_t(j)]};
      if (!sphere_holds(c, p[0]) || !sphere_holds(c, p[1]) || !sphere_holds(c, p[2])) return false;
      if (!cone_holds(c, reduced_normal(p[0], p[1], p[2]))) return false;
    }
    next += c.triangle_count;
  }
  return next == h.triangle_count;
}

// The bit length of the largest |s| or |t|.
int uv_bits(const int32_t* uvs, uint32_t vertices) {
  uint32_t any = 0;
  for (size_t i = 0; i < 2 * size_t{vertices}; ++i) any |= uvs[i] < 0 ? 0u - uint32_t(uvs[i]) : uint32_t(uvs[i]);
  return 32 - std::countl_zero(any);
}

}  // namespace

const char* mesh_error_text(MeshError error) {
  switch (error) {
    case MeshError::ok: return "ok";
    case MeshError::too_small: return "shorter than a mesh header";
    case MeshError::misaligned: return "data not 4-byte aligned";
    case MeshError::bad_magic: return "not a baked Fixel mesh (bad magic)";
    case MeshError::bad_version: return "unsupported baked mesh version";
    case MeshError::bad_flags: return "unknown flag bits";
    case MeshError::bad_counts: return "vertex or triangle count is zero or too large";
    case MeshError::bad_exponent: return "position exponent out of range";
    case MeshError::bad_bounds: return "bounding sphere does not hold every vertex";
    case MeshError::bad_layout: return "sections overlap, are misaligned or run past the end";
    case MeshError::size_mismatch: return "size in header differs from the data's size";
    case MeshError::index_out_of_range: return "triangle index out of range";
    case MeshError::bad_clusters: return "clusters do not tile the triangles, or their bounds do not hold them";
  }
  return "unknown error";
}

size_t baked_mesh_size(uint32_t vertex_count, uint32_t triangle_count, bool has_colors, bool wide_indices,
                       uint32_t cluster_count, bool has_uvs) {
  if (vertex_count > mesh_max_vertices || triangle_count > mesh_max_triangles || cluster_count > triangle_count)
    return 0;
  return layout_for(vertex_count, triangle_count, has_colors, wide_indices, cluster_count, has_uvs).total;
}

MeshError validate_mesh(const void* data, size_t size, MeshView* out) {
  if (data == nullptr || size < sizeof(MeshHeader)) return MeshError::too_small;
  if ((reinterpret_cast<uintptr_t>(data) & 3u) != 0) return MeshError::misaligned;
  const auto* bytes = static_cast<const uint8_t*>(data);
  const auto* h = static_cast<const MeshHeader*>(data);
  if (h->magic != mesh_magic) return MeshError::bad_magic;
  if (h->version < 1 || h->version > mesh_version) return MeshError::bad_version;
  const uint16_t known = h->version >= 3 ? mesh_has_colors | mesh_wide_indices | mesh_has_uvs
                                         : mesh_has_colors | mesh_wide_indices;
  if ((h->flags & ~known) != 0) return MeshError::bad_flags;
  if (h->vertex_count == 0 || h->triangle_count == 0 || h->vertex_count > mesh_max_vertices ||
      h->triangle_count > mesh_max_triangles)
    return MeshError::bad_counts;
  if (h->position_exponent < -30 || h->position_exponent > 15) return MeshError::bad_exponent;
  if (h->bound_radius < 0) return MeshError::bad_bounds;
  if (h->cluster_count > (h->version == 1 ? 0 : h->triangle_count)) return MeshError::bad_clusters;
  const bool has_colors = (h->flags & mesh_has_colors) != 0;
  const bool wide = (h->flags & mesh_wide_indices) != 0;
  const bool has_uvs = (h->flags & mesh_has_uvs) != 0;
  const Layout l = layout_for(h->vertex_count, h->triangle_count, has_colors, wide, h->cluster_count, has_uvs);
  if (h->positions_offset != l.positions || h->normals_offset != l.normals || h->colors_offset != l.colors ||
      h->indices_offset != l.indices || h->total_bytes != l.total)
    return MeshError::bad_layout;
  if (size != l.total) return MeshError::size_mismatch;

  MeshView view;
  view.header = h;
  view.positions = reinterpret_cast<const int16_t*>(bytes + l.positions);
  view.normals = reinterpret_cast<const int16_t*>(bytes + l.normals);
  view.colors = has_colors ? bytes + l.colors : nullptr;
  const auto all_in_range = [h](const auto* indices) {
    for (uint32_t i = 0; i < h->triangle_count * 3u; ++i)
      if (indices[i] >= h->vertex_count) return false;
    return true;
  };
  if (wide)
    view.indices32 = reinterpret_cast<const uint32_t*>(bytes + l.indices);
  else
    view.indices16 = reinterpret_cast<const uint16_t*>(bytes + l.indices);
  if (!(wide ? all_in_range(view.indices32) : all_in_range(view.indices16))) return MeshError::index_out_of_range;
  if (!sphere_holds_positions(*h, view.positions)) return MeshError::bad_bounds;
  if (h->cluster_count > 0) {
    view.clusters = reinterpret_cast<const MeshCluster*>(bytes + l.clusters);
    if (!(wide ? clusters_hold(view, view.indices32) : clusters_hold(view, view.indices16)))
      return MeshError::bad_clusters;
  }
  if (has_uvs) {
    view.uvs = reinterpret_cast<const int32_t*>(bytes + l.uvs);
    view.uv_bits = uv_bits(view.uvs, h->vertex_count);
  }
  *out = view;
  return MeshError::ok;
}

}  // namespace fixel
