// Baked mesh validation: every field checked, nothing trusted.
#include "fixel/mesh.h"

#include "fixel/fixed.h"

namespace fixel {

namespace {

constexpr size_t align4(size_t n) { return (n + 3u) & ~size_t{3}; }

struct Layout {
  size_t positions, normals, colors, indices, total;
};

Layout layout_for(uint32_t vertices, uint32_t triangles, bool has_colors, bool wide_indices) {
  Layout l{};
  l.positions = sizeof(MeshHeader);
  l.normals = l.positions + align4(size_t{vertices} * 6u);
  l.colors = has_colors ? l.normals + align4(size_t{vertices} * 6u) : 0;
  l.indices = (has_colors ? l.colors + size_t{vertices} * 4u : l.normals + align4(size_t{vertices} * 6u));
  l.total = l.indices + align4(size_t{triangles} * 3u * (wide_indices ? 4u : 2u));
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
  }
  return "unknown error";
}

size_t baked_mesh_size(uint32_t vertex_count, uint32_t triangle_count, bool has_colors, bool wide_indices) {
  if (vertex_count > mesh_max_vertices || triangle_count > mesh_max_triangles) return 0;
  return layout_for(vertex_count, triangle_count, has_colors, wide_indices).total;
}

MeshError validate_mesh(const void* data, size_t size, MeshView* out) {
  if (data == nullptr || size < sizeof(MeshHeader)) return MeshError::too_small;
  if ((reinterpret_cast<uintptr_t>(data) & 3u) != 0) return MeshError::misaligned;
  const auto* bytes = static_cast<const uint8_t*>(data);
  const auto* h = static_cast<const MeshHeader*>(data);
  if (h->magic != mesh_magic) return MeshError::bad_magic;
  if (h->version != mesh_version) return MeshError::bad_version;
  if ((h->flags & ~uint16_t{mesh_has_colors | mesh_wide_indices}) != 0) return MeshError::bad_flags;
  if (h->vertex_count == 0 || h->triangle_count == 0 || h->vertex_count > mesh_max_vertices ||
      h->triangle_count > mesh_max_triangles)
    return MeshError::bad_counts;
  if (h->position_exponent < -30 || h->position_exponent > 15) return MeshError::bad_exponent;
  if (h->bound_radius < 0) return MeshError::bad_bounds;
  if (h->reserved != 0) return MeshError::bad_flags;
  const bool has_colors = (h->flags & mesh_has_colors) != 0;
  const bool wide = (h->flags & mesh_wide_indices) != 0;
  const Layout l = layout_for(h->vertex_count, h->triangle_count, has_colors, wide);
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
  *out = view;
  return MeshError::ok;
}

}  // namespace fixel
