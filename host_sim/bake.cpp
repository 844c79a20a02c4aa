// SPDX-License-Identifier: MIT
// Baking a HostMesh into the blob layout of fixel/mesh.h, and reading blobs back (headers: baked_header.cpp).
#include "bake.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

#include "baked_mesh_file.h"
#include "mesh_clusters.h"
#include "mesh_io.h"
#include "tool_error.h"

// The blob is assembled with memcpy of host integers, so the host must share the format's byte order.
static_assert(std::endian::native == std::endian::little, "baked meshes are little-endian");

namespace fixel::host {

namespace {

constexpr size_t align4(size_t n) { return (n + 3u) & ~size_t{3}; }
constexpr double kQ16 = 65536.0;
constexpr double kQ16Limit = 32768.0;  // |x| below this fits Q16.16

int32_t to_q16_rounded(double x) {
  return static_cast<int32_t>(std::clamp<long long>(std::llround(x * kQ16), std::numeric_limits<int32_t>::min(),
                                                    std::numeric_limits<int32_t>::max()));
}

int16_t to_int16(double x) { return static_cast<int16_t>(std::clamp<long long>(std::llround(x), -32768, 32767)); }

// uint16 indices reach vertex 65535 at most.
bool needs_wide_indices(size_t vertices) { return vertices > 65535; }

void check_size(size_t total, size_t vertices, size_t triangles, const std::string& name) {
  const std::string too_large = platform::baked_mesh_too_large(total);
  if (!too_large.empty())
    fail(name, std::to_string(vertices) + " vertices and " + std::to_string(triangles) + " triangles bake to " +
                   too_large);
}

void check_bakeable(const HostMesh& mesh, const std::string& name) {
  const size_t vertices = mesh.positions.size();
  if (vertices == 0 || mesh.triangles.empty()) fail(name, "cannot bake a mesh without vertices and triangles");
  if (vertices > mesh_max_vertices)
    fail(name, std::to_string(vertices) + " vertices; a baked mesh holds at most " + std::to_string(mesh_max_vertices));
  if (mesh.triangles.size() > mesh_max_triangles)
    fail(name, std::to_string(mesh.triangles.size()) + " triangles; a baked mesh holds at most " +
                   std::to_string(mesh_max_triangles));
  // Without its clusters, the least the blob can be (the exact size is checked once they are known).
  const auto triangles = static_cast<uint32_t>(mesh.triangles.size());
  check_size(baked_mesh_size(uint32_t(vertices), triangles, !mesh.colors.empty(), needs_wide_indices(vertices)),
             vertices, triangles, name);
  if (mesh.normals.size() != vertices) fail(name, "needs exactly one normal per vertex");
  if (!mesh.colors.empty() && mesh.colors.size() != vertices) fail(name, "needs one colour per vertex, or none");
  if (!mesh.uvs.empty() && mesh.uvs.size() != vertices)
    fail(name, "needs one texture coordinate per vertex, or none");
  for (size_t i = 0; i < mesh.uvs.size(); ++i)
    for (const double x : mesh.uvs[i])
      if (!(std::fabs(x) < kQ16Limit))
        fail(name, "vertex " + std::to_string(i) + " has texture coordinate " + std::to_string(x) +
                       ", outside the Q16.16 range (|s|, |t| < 32768)");
  for (size_t i = 0; i < vertices; ++i)
    for (size_t k = 0; k < 3; ++k) {
      const double x = mesh.positions[i][k];
      if (!std::isfinite(x)) fail(name, "vertex " + std::to_string(i) + " has a non-finite coordinate");
      if (std::fabs(x) >= kQ16Limit)
        fail(name, "vertex " + std::to_string(i) + " has coordinate " + std::to_string(x) +
                       ", outside the Q16.16 range (|x| < 32768); scale the mesh down");
    }
  for (size_t i = 0; i < vertices; ++i) {
    const auto& n = mesh.normals[i];
    const double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!std::isfinite(length) || length == 0) fail(name, "vertex " + std::to_string(i) + " has no usable normal");
  }
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (uint32_t v : mesh.triangles[t])
      if (v >= vertices)
        fail(name, "triangle " + std::to_string(t) + " refers to vertex " + std::to_string(v) + "; there are " +
                       std::to_string(vertices));
}


// Clusters of at most 32 triangles within 30° of their first one's facing. Measured on the standard scene
// (fixel-bench standard, x86-64 instructions a frame): at most 16 triangles 3.405 M, 24 3.382 M, 32 3.375 M,
// 64 3.389 M, 128 3.421 M; smaller clusters drop more of the faces turned away, larger ones cost fewer tests.
// At 32 triangles the cone limit hardly binds (20° and 45° give within 0.1%).
constexpr size_t cluster_size = 32;
constexpr double cluster_cone_degrees = 30;

// The face normal of quantized positions (counter-clockwise), exact: as validate_mesh() computes it.
std::array<double, 3> quantized_face_normal(const int16_t* p, const int16_t* q, const int16_t* r) {
  const FaceCross n = face_cross(p, q, r);
  return {double(n.x), double(n.y), double(n.z)};
}

double length(const std::array<double, 3>& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// A cluster's sphere: the centre of its quantized vertices' box, the radius the smallest whole number holding them
// (exact integer distances).
void set_cluster_sphere(MeshCluster& c, const std::vector<int16_t>& positions,
                        const std::vector<std::array<uint32_t, 3>>& triangles) {
  std::array<int, 3> lo{32767, 32767, 32767}, hi{-32768, -32768, -32768};
  for (uint32_t t = c.first_triangle; t < c.first_triangle + c.triangle_count; ++t)
    for (const uint32_t v : triangles[t])
      for (size_t k = 0; k < 3; ++k) {
        lo[k] = std::min<int>(lo[k], positions[3 * size_t{v} + k]);
        hi[k] = std::max<int>(hi[k], positions[3 * size_t{v} + k]);
      }
  for (size_t k = 0; k < 3; ++k) c.center[k] = static_cast<int16_t>((lo[k] + hi[k]) / 2);
  int64_t farthest = 0;
  for (uint32_t t = c.first_triangle; t < c.first_triangle + c.triangle_count; ++t)
    for (const uint32_t v : triangles[t]) {
      int64_t d2 = 0;
      for (size_t k = 0; k < 3; ++k) {
        const int64_t d = positions[3 * size_t{v} + k] - c.center[k];
        d2 += d * d;
      }
      farthest = std::max(farthest, d2);
    }
  auto radius = static_cast<int64_t>(std::sqrt(static_cast<double>(farthest)));
  while (radius * radius < farthest) ++radius;
  c.radius = static_cast<uint32_t>(radius);
}

// A cluster's cone: the axis along the mean of its unit face normals, the half-angle the largest angle from the
// quantized axis to a normal, plus 0.3° for validate_mesh()'s rounding of the normals (under 0.25°); from 90° on,
// no cone.
void set_cluster_cone(MeshCluster& c, const std::vector<int16_t>& positions,
                      const std::vector<std::array<uint32_t, 3>>& triangles) {
  std::vector<std::array<double, 3>> normals;
  std::array<double, 3> sum{};
  for (uint32_t t = c.first_triangle; t < c.first_triangle + c.triangle_count; ++t) {
    const auto& v = triangles[t];
    const std::array<double, 3> n =
        quantized_face_normal(&positions[3 * size_t{v[0]}], &positions[3 * size_t{v[1]}], &positions[3 * size_t{v[2]}]);
    const double l = length(n);
    if (l == 0) continue;
    normals.push_back({n[0] / l, n[1] / l, n[2] / l});
    for (size_t k = 0; k < 3; ++k) sum[k] += normals.back()[k];
  }
  const double sum_length = length(sum);
  c.cone_sine = mesh_cone_one;
  if (sum_length < 1e-9) {  // no normals, or ones that cancel: any axis, no cone
    c.axis[0] = c.axis[1] = 0;
    c.axis[2] = mesh_cone_one;
    return;
  }
  for (size_t k = 0; k < 3; ++k) c.axis[k] = to_int16(sum[k] / sum_length * 16384.0);
  const std::array<double, 3> axis{c.axis[0] / 16384.0, c.axis[1] / 16384.0, c.axis[2] / 16384.0};
  const double axis_length = length(axis);
  double widest = 0;  // radians
  for (const auto& n : normals) {
    const double cosine = (n[0] * axis[0] + n[1] * axis[1] + n[2] * axis[2]) / axis_length;
    widest = std::max(widest, std::acos(std::clamp(cosine, -1.0, 1.0)));
  }
  const double half_angle = widest + 0.3 * std::numbers::pi / 180;
  if (half_angle < std::numbers::pi / 2)
    c.cone_sine = static_cast<uint16_t>(std::min(16384.0, std::ceil(std::sin(half_angle) * 16384.0)));
}

// HostMesh's colours and triangles, and the baked uvs, are copied as whole arrays, which needs them unpadded.
static_assert(sizeof(std::array<uint8_t, 4>) == 4 && sizeof(std::array<uint32_t, 3>) == 12 &&
              sizeof(std::array<int32_t, 2>) == 8);

// The vertices renumbered in the order the clustered triangles first use them (any no triangle uses after them), so
// that a cluster's vertices have neighbouring numbers, which a streamed frame's direct-mapped vertex cache keeps in
// distinct entries (renderer.h). The triangles are rewritten, positions, normals, colours and texture coordinates
// moved along; returns each old vertex's new number.
std::vector<uint32_t> number_by_first_use(std::vector<std::array<uint32_t, 3>>& triangles,
                                          std::vector<int16_t>& positions, std::vector<int16_t>& normals,
                                          std::vector<std::array<uint8_t, 4>>& colors,
                                          std::vector<std::array<int32_t, 2>>& uvs) {
  const size_t vertices = positions.size() / 3;
  constexpr uint32_t unused = std::numeric_limits<uint32_t>::max();
  std::vector<uint32_t> renumbered(vertices, unused);
  uint32_t next = 0;
  for (auto& t : triangles)
    for (uint32_t& v : t) {
      if (renumbered[v] == unused) renumbered[v] = next++;
      v = renumbered[v];
    }
  for (uint32_t& r : renumbered)
    if (r == unused) r = next++;
  const std::vector<int16_t> old_positions = positions, old_normals = normals;
  const std::vector<std::array<uint8_t, 4>> old_colors = colors;
  const std::vector<std::array<int32_t, 2>> old_uvs = uvs;
  for (size_t i = 0; i < vertices; ++i) {
    const size_t to = renumbered[i];
    for (size_t k = 0; k < 3; ++k) {
      positions[3 * to + k] = old_positions[3 * i + k];
      normals[3 * to + k] = old_normals[3 * i + k];
    }
    if (!colors.empty()) colors[to] = old_colors[i];
    if (!uvs.empty()) uvs[to] = old_uvs[i];
  }
  return renumbered;
}

template <typename T>
void put(std::vector<uint8_t>& blob, size_t offset, const T* values, size_t count) {
  std::memcpy(blob.data() + offset, values, count * sizeof(T));
}

}  // namespace

std::vector<uint8_t> bake_mesh(const HostMesh& mesh, const std::string& name, std::vector<uint32_t>* numbers) {
  check_bakeable(mesh, name);
  const auto vertices = static_cast<uint32_t>(mesh.positions.size());
  const auto triangles = static_cast<uint32_t>(mesh.triangles.size());
  const bool has_colors = !mesh.colors.empty();
  const bool has_uvs = !mesh.uvs.empty();
  const bool wide = needs_wide_indices(vertices);

  MeshHeader h{};
  h.magic = mesh_magic;
  h.version = mesh_version;
  h.flags = static_cast<uint16_t>((has_colors ? mesh_has_colors : 0) | (wide ? mesh_wide_indices : 0) |
                                  (has_uvs ? mesh_has_uvs : 0));
  h.vertex_count = vertices;
  h.triangle_count = triangles;

  // Quantization origin: the bounding-box centre on the Q16.16 grid.
  std::array<double, 3> lo = mesh.positions[0], hi = mesh.positions[0];
  for (const auto& p : mesh.positions)
    for (size_t k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  std::array<double, 3> center{};
  for (size_t k = 0; k < 3; ++k) {
    h.center[k] = to_q16_rounded((lo[k] + hi[k]) / 2);
    center[k] = h.center[k] / kQ16;
  }
  double deviation = 0;
  for (const auto& p : mesh.positions)
    for (size_t k = 0; k < 3; ++k) deviation = std::max(deviation, std::fabs(p[k] - center[k]));
  // The smallest step 2^e with deviation / 2^e <= 32767, so the largest |q| lands in 16384..32767.
  int e = -30;
  while (e < 15 && deviation > std::ldexp(32767.0, e)) ++e;
  h.position_exponent = e;

  std::vector<int16_t> positions(size_t{vertices} * 3), normals(size_t{vertices} * 3);
  double radius2 = 0;  // of the dequantized positions, around the same centre
  for (size_t i = 0; i < vertices; ++i) {
    double d2 = 0;
    for (size_t k = 0; k < 3; ++k) {
      const int16_t q = to_int16(std::ldexp(mesh.positions[i][k] - center[k], -e));
      positions[3 * i + k] = q;
      const double d = std::ldexp(static_cast<double>(q), e);
      d2 += d * d;
    }
    radius2 = std::max(radius2, d2);
    const auto& n = mesh.normals[i];
    const double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (size_t k = 0; k < 3; ++k) normals[3 * i + k] = to_int16(n[k] / length * 16384.0);
  }
  for (size_t k = 0; k < 3; ++k) h.bound_center[k] = h.center[k];
  // Rounded up, then nudged until it provably contains every dequantized vertex.
  double radius_q = std::ceil(std::sqrt(radius2) * kQ16);
  while ((radius_q / kQ16) * (radius_q / kQ16) < radius2) ++radius_q;
  if (radius_q > std::numeric_limits<int32_t>::max())
    fail(name,
         "bounding radius " + std::to_string(radius_q / kQ16) + " is beyond the Q16.16 range; scale the mesh down");
  h.bound_radius = static_cast<int32_t>(radius_q);

  // The triangles in clusters (host_sim/mesh_clusters.h), grouped by the quantized positions the device sees.
  std::vector<std::array<double, 3>> quantized(vertices);
  for (size_t i = 0; i < vertices; ++i)
    for (size_t k = 0; k < 3; ++k) quantized[i][k] = positions[3 * i + k];
  const TriangleClusters grouping = cluster_triangles(quantized, mesh.triangles, cluster_size, cluster_cone_degrees);
  std::vector<std::array<uint32_t, 3>> ordered;
  ordered.reserve(triangles);
  for (const uint32_t t : grouping.order) ordered.push_back(mesh.triangles[t]);
  std::vector<std::array<uint8_t, 4>> colors = mesh.colors;
  std::vector<std::array<int32_t, 2>> uvs;
  uvs.reserve(mesh.uvs.size());
  for (const auto& uv : mesh.uvs) uvs.push_back({to_q16_rounded(uv[0]), to_q16_rounded(uv[1])});
  const std::vector<uint32_t> renumbered = number_by_first_use(ordered, positions, normals, colors, uvs);
  if (numbers) *numbers = renumbered;
  std::vector<MeshCluster> clusters(grouping.sizes.size());
  for (size_t k = 0, first = 0; k < clusters.size(); first += grouping.sizes[k], ++k) {
    clusters[k].first_triangle = static_cast<uint32_t>(first);
    clusters[k].triangle_count = grouping.sizes[k];
    set_cluster_sphere(clusters[k], positions, ordered);
    set_cluster_cone(clusters[k], positions, ordered);
  }
  h.cluster_count = static_cast<uint32_t>(clusters.size());

  const size_t vector_bytes = align4(size_t{vertices} * 6);
  h.positions_offset = sizeof(MeshHeader);
  h.normals_offset = static_cast<uint32_t>(h.positions_offset + vector_bytes);
  h.colors_offset = has_colors ? static_cast<uint32_t>(h.normals_offset + vector_bytes) : 0;
  h.indices_offset =
      static_cast<uint32_t>(has_colors ? h.colors_offset + size_t{vertices} * 4 : h.normals_offset + vector_bytes);
  const size_t clusters_offset = h.indices_offset + align4(size_t{triangles} * 3 * (wide ? 4 : 2));
  const size_t uvs_offset = clusters_offset + clusters.size() * sizeof(MeshCluster);
  const size_t total = baked_mesh_size(vertices, triangles, has_colors, wide, h.cluster_count, has_uvs);
  check_size(total, vertices, triangles, name);
  h.total_bytes = static_cast<uint32_t>(total);
  if (total != uvs_offset + uvs.size() * sizeof(uvs[0]))
    fail(name, "internal error: baked layout disagrees with fixel/mesh.h");

  std::vector<uint8_t> blob(total, 0);
  put(blob, 0, &h, 1);
  put(blob, h.positions_offset, positions.data(), positions.size());
  put(blob, h.normals_offset, normals.data(), normals.size());
  if (has_colors) put(blob, h.colors_offset, colors.data()->data(), size_t{vertices} * 4);
  if (wide) {
    put(blob, h.indices_offset, ordered.data()->data(), size_t{triangles} * 3);
  } else {
    std::vector<uint16_t> indices;
    indices.reserve(size_t{triangles} * 3);
    for (const auto& t : ordered)
      for (uint32_t v : t) indices.push_back(static_cast<uint16_t>(v));
    put(blob, h.indices_offset, indices.data(), indices.size());
  }
  put(blob, clusters_offset, clusters.data(), clusters.size());
  if (has_uvs) put(blob, uvs_offset, uvs.data()->data(), uvs.size() * 2);
  return blob;
}

double baked_position_step(const fixel::MeshView& view) { return std::ldexp(1.0, view.header->position_exponent); }

HostMesh dequantize(const fixel::MeshView& view) {
  const MeshHeader& h = *view.header;
  HostMesh mesh;
  bool zero_normal = false;
  for (uint32_t i = 0; i < h.vertex_count; ++i) {
    std::array<double, 3> p{}, n{};
    for (size_t k = 0; k < 3; ++k) {
      p[k] = h.center[k] / kQ16 + std::ldexp(static_cast<double>(view.positions[3 * i + k]), h.position_exponent);
      n[k] = view.normals[3 * i + k] / 16384.0;
    }
    const double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    zero_normal = zero_normal || length == 0;
    if (length > 0)
      for (double& c : n) c /= length;
    mesh.positions.push_back(p);
    mesh.normals.push_back(n);
    if (view.colors) {
      const uint8_t* c = view.colors + 4 * size_t{i};
      mesh.colors.push_back({c[0], c[1], c[2], c[3]});
    }
    if (view.uvs) mesh.uvs.push_back({view.uvs[2 * size_t{i}] / kQ16, view.uvs[2 * size_t{i} + 1] / kQ16});
  }
  for (uint32_t t = 0; t < h.triangle_count; ++t)
    mesh.triangles.push_back({view.index(3 * t), view.index(3 * t + 1), view.index(3 * t + 2)});
  if (zero_normal) {
    // A zero vector has no direction to renormalize; the faces give one.
    HostMesh computed = mesh;
    compute_vertex_normals(computed);
    for (size_t i = 0; i < mesh.normals.size(); ++i)
      if (mesh.normals[i] == std::array<double, 3>{0, 0, 0}) mesh.normals[i] = computed.normals[i];
  }
  return mesh;
}

HostMesh unbake(const void* data, size_t size, const std::string& name) {
  std::vector<uint32_t> aligned((size + 3) / 4);
  if (size > 0) std::memcpy(aligned.data(), data, size);
  MeshView view;
  const MeshError error = validate_mesh(aligned.data(), size, &view);
  if (error != MeshError::ok) fail(name, std::string("not a valid baked mesh: ") + mesh_error_text(error));
  return dequantize(view);
}

}  // namespace fixel::host
