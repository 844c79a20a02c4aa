// SPDX-License-Identifier: MIT
// Triangle clusters: every triangle once, clusters edge-connected and within the normal cone, seeds and growth
// as documented, cluster sizes on the generated meshes, determinism, and meshes with awkward topology. The checks
// here recompute adjacency and normals on their own (glm, std::map) rather than trusting mesh_clusters.cpp's.
#include <catch2/catch.hpp>

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "mesh_clusters.h"
#include "mesh_gen.h"

using namespace fixel::host;
using glm::dvec3;

namespace {

using Triangle = std::array<uint32_t, 3>;
using Cluster = std::vector<uint32_t>;

TriangleClusters cluster_mesh(const HostMesh& mesh, size_t max_triangles = 64, double max_cone_degrees = 30) {
  return cluster_triangles(mesh.positions, mesh.triangles, max_triangles, max_cone_degrees);
}

dvec3 position(const HostMesh& mesh, uint32_t i) {
  const auto& p = mesh.positions[i];
  return {p[0], p[1], p[2]};
}

dvec3 centroid(const HostMesh& mesh, uint32_t t) {
  const Triangle& v = mesh.triangles[t];
  return (position(mesh, v[0]) + position(mesh, v[1]) + position(mesh, v[2])) / 3.0;
}

std::optional<dvec3> unit_normal(const HostMesh& mesh, uint32_t t) {
  const Triangle& v = mesh.triangles[t];
  const dvec3 a = position(mesh, v[0]);
  const dvec3 n = glm::cross(position(mesh, v[1]) - a, position(mesh, v[2]) - a);
  const double length = glm::length(n);
  if (!(length > 0) || !std::isfinite(length)) return std::nullopt;
  return n / length;
}

double degrees_between(const dvec3& a, const dvec3& b) {
  return std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0)) * 180 / 3.14159265358979323846;
}

// The clusters as lists, cut from order by sizes (as far as order goes).
std::vector<Cluster> clusters_of(const TriangleClusters& c) {
  std::vector<Cluster> clusters;
  size_t next = 0;
  for (uint32_t size : c.sizes) {
    const size_t end = std::min(c.order.size(), next + size);
    clusters.emplace_back(c.order.begin() + std::ptrdiff_t(next), c.order.begin() + std::ptrdiff_t(end));
    next = end;
  }
  return clusters;
}

// Each triangle's edge-neighbours (sharing an unordered pair of distinct vertices), itself excluded.
std::vector<std::set<uint32_t>> neighbours(const HostMesh& mesh) {
  std::map<std::pair<uint32_t, uint32_t>, std::set<uint32_t>> on_edge;
  for (uint32_t t = 0; t < mesh.triangles.size(); ++t)
    for (size_t k = 0; k < 3; ++k) {
      const uint32_t a = mesh.triangles[t][k];
      const uint32_t b = mesh.triangles[t][(k + 1) % 3];
      if (a != b) on_edge[{std::min(a, b), std::max(a, b)}].insert(t);
    }
  std::vector<std::set<uint32_t>> result(mesh.triangles.size());
  for (const auto& [edge, triangles] : on_edge)
    for (uint32_t t : triangles)
      for (uint32_t u : triangles)
        if (u != t) result[t].insert(u);
  return result;
}

// "" when order holds every index below count once and the sizes (each 1..max) sum to count.
std::string partition_problem(const TriangleClusters& c, size_t count, size_t max_triangles) {
  if (c.order.size() != count) return "order has " + std::to_string(c.order.size()) + " entries";
  std::vector<int> uses(count, 0);
  for (uint32_t t : c.order) {
    if (t >= count) return "index " + std::to_string(t) + " out of range";
    if (++uses[t] > 1) return "triangle " + std::to_string(t) + " twice";
  }
  size_t sum = 0;
  for (uint32_t size : c.sizes) {
    if (size < 1 || size > max_triangles) return "a cluster of " + std::to_string(size);
    sum += size;
  }
  if (sum != count) return "sizes sum to " + std::to_string(sum);
  return "";
}

// "" when a breadth-first search over shared edges, inside each cluster, reaches all of it from its seed.
std::string connectivity_problem(const HostMesh& mesh, const TriangleClusters& c) {
  const auto adjacent = neighbours(mesh);
  const auto clusters = clusters_of(c);
  for (size_t k = 0; k < clusters.size(); ++k) {
    const std::set<uint32_t> members(clusters[k].begin(), clusters[k].end());
    std::set<uint32_t> reached{clusters[k].front()};
    std::vector<uint32_t> queue{clusters[k].front()};
    while (!queue.empty()) {
      const uint32_t t = queue.back();
      queue.pop_back();
      for (uint32_t u : adjacent[t])
        if (members.count(u) && reached.insert(u).second) queue.push_back(u);
    }
    if (reached.size() != members.size()) return "cluster " + std::to_string(k) + " is not edge-connected";
  }
  return "";
}

// The cone's reference: the seed's normal, or the first member's that has one.
std::optional<dvec3> reference_normal(const HostMesh& mesh, const Cluster& cluster) {
  for (uint32_t t : cluster)
    if (auto n = unit_normal(mesh, t)) return n;
  return std::nullopt;
}

// "" when every member with a normal is within max_degrees of its cluster's reference normal.
std::string cone_problem(const HostMesh& mesh, const TriangleClusters& c, double max_degrees) {
  const auto clusters = clusters_of(c);
  for (size_t k = 0; k < clusters.size(); ++k) {
    const auto reference = reference_normal(mesh, clusters[k]);
    for (uint32_t t : clusters[k])
      if (auto n = unit_normal(mesh, t); n && degrees_between(*n, *reference) > max_degrees + 1e-9)
        return "triangle " + std::to_string(t) + " is " + std::to_string(degrees_between(*n, *reference)) +
               " degrees from cluster " + std::to_string(k) + "'s reference";
  }
  return "";
}

// "" when each seed is the smallest unassigned triangle next to the previous cluster, else next to any earlier
// cluster, else the smallest unassigned triangle.
std::string seed_problem(const HostMesh& mesh, const TriangleClusters& c) {
  const auto adjacent = neighbours(mesh);
  const auto clusters = clusters_of(c);
  std::vector<bool> assigned(mesh.triangles.size(), false);
  std::set<uint32_t> next_to_any;  // unassigned triangles next to a built cluster
  for (size_t k = 0; k < clusters.size(); ++k) {
    std::set<uint32_t> next_to_last;
    if (k > 0)
      for (uint32_t t : clusters[k - 1])
        for (uint32_t u : adjacent[t])
          if (!assigned[u]) next_to_last.insert(u);
    uint32_t expected = 0;
    if (!next_to_last.empty()) {
      expected = *next_to_last.begin();
    } else if (!next_to_any.empty()) {
      expected = *next_to_any.begin();
    } else {
      while (assigned[expected]) ++expected;
    }
    if (clusters[k].front() != expected)
      return "cluster " + std::to_string(k) + " starts at " + std::to_string(clusters[k].front()) + ", expected " +
             std::to_string(expected);
    for (uint32_t t : clusters[k]) {
      assigned[t] = true;
      next_to_any.erase(t);
    }
    for (uint32_t t : clusters[k])
      for (uint32_t u : adjacent[t])
        if (!assigned[u]) next_to_any.insert(u);
  }
  return "";
}

// "" when every cluster grew by the documented rule: each member after the seed was a candidate (unassigned when
// the cluster began, next to a member, within the cone) with no candidate clearly nearer the members' mean
// centroid, and a cluster smaller than max_triangles stopped for want of candidates. Candidates within 1e-6
// degrees of the cone's edge, and distances within a relative 1e-9, are left to the implementation's rounding.
std::string growth_problem(const HostMesh& mesh, const TriangleClusters& c, size_t max_triangles, double degrees) {
  const auto adjacent = neighbours(mesh);
  const auto clusters = clusters_of(c);
  std::vector<bool> assigned(mesh.triangles.size(), false);
  for (size_t k = 0; k < clusters.size(); ++k) {
    const Cluster& cluster = clusters[k];
    std::optional<dvec3> reference;
    dvec3 sum{0};
    std::set<uint32_t> members;
    auto clearly_qualifies = [&](uint32_t u) {
      const auto n = unit_normal(mesh, u);
      return !reference || !n || degrees_between(*n, *reference) < degrees - 1e-6;
    };
    for (size_t i = 0; i <= cluster.size(); ++i) {
      if (i > 0) {
        std::set<uint32_t> candidates;
        for (uint32_t t : members)
          for (uint32_t u : adjacent[t])
            if (!assigned[u] && !members.count(u)) candidates.insert(u);
        const dvec3 mean = sum / double(members.size());
        if (i == cluster.size()) {
          if (cluster.size() >= max_triangles) break;
          for (uint32_t u : candidates)
            if (clearly_qualifies(u))
              return "cluster " + std::to_string(k) + " stopped at " + std::to_string(i) + " with candidate " +
                     std::to_string(u) + " left";
          break;
        }
        const uint32_t taken = cluster[i];
        if (!candidates.count(taken))
          return "cluster " + std::to_string(k) + " took " + std::to_string(taken) + ", not a neighbour";
        const double taken_distance = glm::dot(centroid(mesh, taken) - mean, centroid(mesh, taken) - mean);
        for (uint32_t u : candidates) {
          const double d = glm::dot(centroid(mesh, u) - mean, centroid(mesh, u) - mean);
          if (clearly_qualifies(u) && d < taken_distance - 1e-9 * std::max(1.0, taken_distance))
            return "cluster " + std::to_string(k) + " took " + std::to_string(taken) + " over nearer " +
                   std::to_string(u);
        }
      }
      members.insert(cluster[i]);
      sum += centroid(mesh, cluster[i]);
      if (!reference) reference = unit_normal(mesh, cluster[i]);
    }
    for (uint32_t t : cluster) assigned[t] = true;
  }
  return "";
}

void check_clusters(const HostMesh& mesh, const TriangleClusters& c, size_t max_triangles, double degrees) {
  REQUIRE(partition_problem(c, mesh.triangles.size(), max_triangles) == "");
  CHECK(connectivity_problem(mesh, c) == "");
  CHECK(cone_problem(mesh, c, degrees) == "");
  CHECK(seed_problem(mesh, c) == "");
  CHECK(growth_problem(mesh, c, max_triangles, degrees) == "");
}

double mean_size(const TriangleClusters& c) { return double(c.order.size()) / double(c.sizes.size()); }

// FNV-1a of order and sizes: the same on every platform, or clustering is not deterministic.
uint64_t fingerprint(const TriangleClusters& c) {
  uint64_t h = 14695981039346656037u;
  auto mix = [&h](uint32_t x) {
    for (int shift = 0; shift < 32; shift += 8) h = (h ^ ((x >> shift) & 0xffu)) * 1099511628211u;
  };
  for (uint32_t t : c.order) mix(t);
  mix(0xffffffffu);
  for (uint32_t s : c.sizes) mix(s);
  return h;
}

HostMesh mesh_of(std::vector<std::array<double, 3>> positions, std::vector<Triangle> triangles) {
  HostMesh mesh;
  mesh.positions = std::move(positions);
  mesh.triangles = std::move(triangles);
  return mesh;
}

}  // namespace

TEST_CASE("clusters of the generated meshes are connected partitions within the cone, seeded and grown as documented") {
  for (const std::string& name : generator_names()) {
    const HostMesh mesh = generate_mesh(name);
    for (const auto& [max_triangles, degrees] : {std::pair<size_t, double>{64, 30}, {16, 10}, {200, 60}}) {
      INFO(name << ", max " << max_triangles << ", " << degrees << " degrees");
      check_clusters(mesh, cluster_mesh(mesh, max_triangles, degrees), max_triangles, degrees);
    }
  }
}

TEST_CASE("the level-4 icosphere makes clusters of 36 triangles or more on average") {
  const TriangleClusters c = cluster_mesh(make_icosphere(4, 1));
  WARN("icosphere-4, max 64, 30 degrees: " << c.sizes.size() << " clusters, mean " << mean_size(c));
  // Measured: 134 clusters, mean 38.2 triangles (69 clusters full; 33 of 1 or 2 triangles, pockets that the
  // clusters around them closed off). The cone does not limit them: 180 degrees gives 137 clusters.
  CHECK(mean_size(c) >= 36);
}

TEST_CASE("a flat square is cut into nearly full clusters") {
  const HostMesh grid = make_grid_quad(20, 16);  // 512 coplanar triangles
  const TriangleClusters c = cluster_mesh(grid);
  WARN("16 x 16 grid, max 64: " << c.sizes.size() << " clusters, mean " << mean_size(c));
  // Measured: 11 clusters (7 full, then 37, 21, 5 and 1 triangles); 8 is the least possible.
  CHECK(c.sizes.size() <= 12);
}

TEST_CASE("each face of the cube is a cluster of its own") {
  // The cube's faces have their own vertices, so no two faces share an edge.
  const TriangleClusters c = cluster_mesh(make_cube(1), 64, 180);
  CHECK(c.sizes == std::vector<uint32_t>(6, 2));
}

TEST_CASE("clustering is deterministic") {
  const HostMesh mesh = make_torus(1, 0.4, 48, 24);
  const TriangleClusters first = cluster_mesh(mesh);
  const TriangleClusters second = cluster_mesh(mesh);
  CHECK(first.order == second.order);
  CHECK(first.sizes == second.sizes);
  // Recorded on x86-64 with GCC 12 (Clang 14 and -O0 agree): a different value on another platform or compiler is
  // a determinism bug; an intended change to the algorithm changes it too. It relies on -ffp-contract=off (the top
  // CMakeLists.txt): fused multiply-adds round the icosphere's equal distances apart and move its clusters.
  CHECK(fingerprint(cluster_mesh(make_icosphere(3, 1))) == 0x16b01cf18a63df1du);
}

TEST_CASE("max_triangles 1 gives one cluster per triangle") {
  const HostMesh mesh = make_icosphere(2, 1);
  for (size_t max_triangles : {size_t{1}, size_t{0}}) {  // 0 counts as 1
    const TriangleClusters c = cluster_mesh(mesh, max_triangles);
    CHECK(partition_problem(c, mesh.triangles.size(), 1) == "");
    CHECK(c.sizes == std::vector<uint32_t>(mesh.triangles.size(), 1));
    CHECK(seed_problem(mesh, c) == "");
  }
}

TEST_CASE("a single triangle is one cluster") {
  const HostMesh flat = mesh_of({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
  const HostMesh degenerate = mesh_of({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 1, 2}});
  for (const HostMesh* mesh : {&flat, &degenerate}) {
    const TriangleClusters c = cluster_mesh(*mesh);
    CHECK(c.order == std::vector<uint32_t>{0});
    CHECK(c.sizes == std::vector<uint32_t>{1});
  }
  CHECK(cluster_triangles({}, {}).sizes.empty());
}

TEST_CASE("a non-manifold edge, degenerate, duplicate and isolated triangles") {
  // Three fins on the edge 0-1 at 90 degrees to each other (0: facing +z, 1: -y, 2: -z), a duplicate of fin 0,
  // a triangle with no area on fin 0's edge 1-2, one with a repeated vertex, and an isolated triangle.
  const HostMesh mesh =
      mesh_of({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, -1, 0}, {2, -1, 0}, {5, 5, 5}, {6, 5, 5}, {5, 6, 5}},
              {{0, 1, 2}, {0, 1, 3}, {0, 1, 4}, {0, 1, 2}, {1, 2, 5}, {2, 2, 5}, {6, 7, 8}});
  REQUIRE(!unit_normal(mesh, 4));
  REQUIRE(!unit_normal(mesh, 5));
  const TriangleClusters tight = cluster_mesh(mesh, 64, 30);
  check_clusters(mesh, tight, 64, 30);
  // Fin 0 seeds, takes its duplicate and the flat triangle on its edge, and the repeated-vertex triangle on that
  // one's edge 2-5; fins 1 and 2 are each alone; then the isolated triangle.
  CHECK(tight.order == std::vector<uint32_t>{0, 3, 4, 5, 1, 2, 6});
  CHECK(tight.sizes == std::vector<uint32_t>{4, 1, 1, 1});

  const TriangleClusters loose = cluster_mesh(mesh, 64, 180);
  check_clusters(mesh, loose, 64, 180);
  CHECK(loose.sizes == std::vector<uint32_t>{6, 1});
}

TEST_CASE("a cluster seeded by a degenerate triangle takes its cone from its first member with a normal") {
  // Triangle 0 has no area and shares edge 0-1 with triangle 1 (facing +z) and triangle 2 (facing -y); they are
  // 90 degrees apart, so one cluster cannot hold both.
  const HostMesh mesh =
      mesh_of({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 1, 2}, {0, 1, 3}, {0, 1, 4}});
  const TriangleClusters c = cluster_mesh(mesh, 64, 30);
  check_clusters(mesh, c, 64, 30);
  CHECK(c.sizes == std::vector<uint32_t>{2, 1});
}

TEST_CASE("the checks catch broken clusterings") {
  const HostMesh mesh = make_icosphere(2, 1);
  const size_t count = mesh.triangles.size();
  const TriangleClusters good = cluster_mesh(mesh);
  REQUIRE(partition_problem(good, count, 64) == "");
  REQUIRE(good.sizes.size() >= 2);
  REQUIRE(good.sizes[0] >= 3);

  TriangleClusters twice = good;
  twice.order[1] = twice.order[0];
  CHECK(partition_problem(twice, count, 64) != "");
  TriangleClusters empty_cluster = good;
  empty_cluster.sizes.push_back(0);
  CHECK(partition_problem(empty_cluster, count, 64) != "");
  CHECK(partition_problem(good, count, good.sizes[0] - 1) != "");  // a cluster over the maximum
  TriangleClusters short_sizes = good;
  short_sizes.sizes.pop_back();
  CHECK(partition_problem(short_sizes, count, 64) != "");

  // Two antipodal triangles in one cluster are not connected; all triangles in one are not within 30 degrees.
  uint32_t far = 0;
  for (uint32_t t = 0; t < count; ++t)
    if (glm::dot(centroid(mesh, t), centroid(mesh, 0)) < glm::dot(centroid(mesh, far), centroid(mesh, 0))) far = t;
  TriangleClusters apart;
  apart.order = {0, far};
  apart.sizes = {2};
  for (uint32_t t = 0; t < count; ++t)
    if (t != 0 && t != far) {
      apart.order.push_back(t);
      apart.sizes.push_back(1);
    }
  CHECK(connectivity_problem(mesh, apart) != "");
  const TriangleClusters whole = cluster_mesh(mesh, count, 180);
  REQUIRE(whole.sizes.size() == 1);
  CHECK(cone_problem(mesh, whole, 30) != "");

  // The last cluster moved to the front starts somewhere else than triangle 0; swapping a cluster's second and
  // last members breaks its growth order.
  TriangleClusters rotated;
  const auto clusters = clusters_of(good);
  for (size_t k = 0; k < clusters.size(); ++k) {
    const Cluster& cluster = clusters[(k + clusters.size() - 1) % clusters.size()];
    rotated.order.insert(rotated.order.end(), cluster.begin(), cluster.end());
    rotated.sizes.push_back(uint32_t(cluster.size()));
  }
  CHECK(seed_problem(mesh, rotated) != "");
  TriangleClusters swapped = good;
  std::swap(swapped.order[1], swapped.order[good.sizes[0] - 1]);
  CHECK(growth_problem(mesh, swapped, 64, 30) != "");
  // A cluster cut short while a candidate remains.
  TriangleClusters cut = good;
  cut.sizes[0] -= 1;
  cut.sizes.insert(cut.sizes.begin() + 1, 1);
  CHECK(growth_problem(mesh, cut, 64, 30) != "");
}
