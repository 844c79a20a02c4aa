// SPDX-License-Identifier: MIT
// Clustering a mesh's triangles into connected patches of similar facing, grown greedily over shared edges.
#include "mesh_clusters.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <queue>

namespace fixel::host {

namespace {

using Vec3 = std::array<double, 3>;
using Triangle = std::array<uint32_t, 3>;

constexpr uint32_t kNoEdge = std::numeric_limits<uint32_t>::max();

Vec3 subtract(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

double distance_squared(const Vec3& a, const Vec3& b) {
  const Vec3 d = subtract(a, b);
  return dot(d, d);
}

// The unit face normal, or none for a degenerate triangle. Dividing by the largest component first keeps the
// squared length from overflowing or underflowing, so any nonzero finite cross product has a normal.
std::optional<Vec3> unit_face_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
  Vec3 n = cross(subtract(b, a), subtract(c, a));
  const double largest = std::max({std::fabs(n[0]), std::fabs(n[1]), std::fabs(n[2])});
  if (!(largest > 0) || !std::isfinite(largest)) return std::nullopt;
  for (double& x : n) x /= largest;
  const double length = std::sqrt(dot(n, n));
  for (double& x : n) x /= length;
  return n;
}

Vec3 centroid(const Vec3& a, const Vec3& b, const Vec3& c) {
  return {(a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3, (a[2] + b[2] + c[2]) / 3};
}

// cos of an angle of 0..180 degrees from its Taylor series, in basic arithmetic only: std::cos may differ in the
// last bit between C libraries, and a triangle right on the cone's edge would then join a different cluster.
double cos_degrees(double degrees) {
  const double x = degrees * (std::numbers::pi / 180);
  const double x2 = x * x;
  double term = 1;
  double sum = 1;
  for (int k = 1; k <= 20; ++k) {  // at x = pi the 20th term is below 1e-30
    term *= -x2 / double((2 * k - 1) * (2 * k));
    sum += term;
  }
  return sum;
}

// Triangles grouped by edge, in compressed rows: edge e holds members[first[e] .. end[e]) in ascending order.
// Rows shrink as their triangles join clusters, so a heavily shared (non-manifold) edge gets cheaper to scan.
struct EdgeTable {
  std::vector<std::array<uint32_t, 3>> edges_of;  // per triangle; kNoEdge where two corners are the same vertex
  std::vector<uint32_t> first;
  std::vector<uint32_t> end;
  std::vector<uint32_t> members;
};

uint64_t edge_key(uint32_t a, uint32_t b) { return (uint64_t{std::min(a, b)} << 32) | uint64_t{std::max(a, b)}; }

EdgeTable build_edge_table(const std::vector<Triangle>& triangles) {
  struct Corner {
    uint64_t key;
    uint32_t triangle;
    uint32_t corner;
    bool operator<(const Corner& other) const {
      if (key != other.key) return key < other.key;
      if (triangle != other.triangle) return triangle < other.triangle;
      return corner < other.corner;
    }
  };
  std::vector<Corner> corners;
  corners.reserve(triangles.size() * 3);
  for (size_t t = 0; t < triangles.size(); ++t)
    for (uint32_t k = 0; k < 3; ++k) {
      const uint32_t a = triangles[t][k];
      const uint32_t b = triangles[t][(k + 1) % 3];
      if (a != b) corners.push_back({edge_key(a, b), static_cast<uint32_t>(t), k});
    }
  std::sort(corners.begin(), corners.end());

  EdgeTable table;
  table.edges_of.assign(triangles.size(), {kNoEdge, kNoEdge, kNoEdge});
  table.members.reserve(corners.size());
  for (size_t i = 0; i < corners.size(); ++i) {
    const Corner& c = corners[i];
    const bool new_edge = i == 0 || c.key != corners[i - 1].key;
    if (new_edge) {
      if (!table.first.empty()) table.end.push_back(static_cast<uint32_t>(table.members.size()));
      table.first.push_back(static_cast<uint32_t>(table.members.size()));
    }
    table.edges_of[c.triangle][c.corner] = static_cast<uint32_t>(table.first.size() - 1);
    // A triangle such as (a, b, a) has the edge {a, b} twice; it is listed once.
    if (new_edge || c.triangle != corners[i - 1].triangle) table.members.push_back(c.triangle);
  }
  if (!table.first.empty()) table.end.push_back(static_cast<uint32_t>(table.members.size()));
  return table;
}

class ClusterBuilder {
 public:
  ClusterBuilder(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles, size_t max_triangles,
                 double max_cone_degrees)
      : count_(static_cast<uint32_t>(triangles.size())),
        max_triangles_(std::max<size_t>(max_triangles, 1)),
        cone_limited_(!(max_cone_degrees >= 180)),
        cos_limit_(cos_degrees(max_cone_degrees > 0 ? std::min(max_cone_degrees, 180.0) : 0.0)),
        edges_(build_edge_table(triangles)),
        assigned_(count_, false),
        seen_in_(count_, 0),
        edge_scanned_in_(edges_.first.size(), 0),
        in_boundary_pool_(count_, false) {
    normals_.reserve(count_);
    centroids_.reserve(count_);
    for (const Triangle& t : triangles) {
      const Vec3& a = positions[t[0]];
      const Vec3& b = positions[t[1]];
      const Vec3& c = positions[t[2]];
      normals_.push_back(unit_face_normal(a, b, c));
      centroids_.push_back(centroid(a, b, c));
    }
  }

  TriangleClusters run() {
    result_.order.reserve(count_);
    for (std::optional<uint32_t> seed = next_seed(); seed; seed = next_seed()) grow_cluster(*seed);
    return std::move(result_);
  }

 private:
  void grow_cluster(uint32_t seed) {
    ++cluster_stamp_;
    centroid_sum_ = {0, 0, 0};
    cluster_size_ = 0;
    reference_normal_.reset();
    frontier_.clear();
    touched_.clear();
    add_member(seed);
    while (cluster_size_ < max_triangles_ && !frontier_.empty()) add_member(take_nearest_candidate());
    result_.sizes.push_back(static_cast<uint32_t>(cluster_size_));
    remember_boundary();
  }

  void add_member(uint32_t t) {
    assigned_[t] = true;
    seen_in_[t] = cluster_stamp_;
    result_.order.push_back(t);
    ++cluster_size_;
    for (size_t k = 0; k < 3; ++k) centroid_sum_[k] += centroids_[t][k];
    if (!reference_normal_ && normals_[t]) set_reference_normal(*normals_[t]);
    for (uint32_t e : edges_.edges_of[t])
      if (e != kNoEdge && edge_scanned_in_[e] != cluster_stamp_) scan_edge(e);
  }

  // A cluster seeded by a degenerate triangle admitted candidates without a test; now they get one.
  void set_reference_normal(const Vec3& normal) {
    reference_normal_ = normal;
    std::erase_if(frontier_, [this](uint32_t t) { return !within_cone(t); });
  }

  // Offers the edge's unassigned triangles to the cluster, once each; a triangle outside the cone stays out, since
  // the reference normal does not change. Assigned triangles are dropped from the row for good.
  void scan_edge(uint32_t e) {
    edge_scanned_in_[e] = cluster_stamp_;
    uint32_t kept = edges_.first[e];
    for (uint32_t i = edges_.first[e]; i < edges_.end[e]; ++i) {
      const uint32_t t = edges_.members[i];
      if (assigned_[t]) continue;
      edges_.members[kept++] = t;
      if (seen_in_[t] == cluster_stamp_) continue;
      seen_in_[t] = cluster_stamp_;
      touched_.push_back(t);
      if (within_cone(t)) frontier_.push_back(t);
    }
    edges_.end[e] = kept;
  }

  bool within_cone(uint32_t t) const {
    if (!cone_limited_ || !normals_[t] || !reference_normal_) return true;
    return dot(*normals_[t], *reference_normal_) >= cos_limit_;
  }

  // The candidate nearest the cluster's mean centroid, removed from the frontier. A linear scan, because every
  // distance changes as the centroid moves; the frontier of a small cluster is short.
  uint32_t take_nearest_candidate() {
    const double size = static_cast<double>(cluster_size_);
    const Vec3 mean{centroid_sum_[0] / size, centroid_sum_[1] / size, centroid_sum_[2] / size};
    size_t best = 0;
    double best_distance = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < frontier_.size(); ++i) {
      double d = distance_squared(centroids_[frontier_[i]], mean);
      if (!(d <= std::numeric_limits<double>::max())) d = std::numeric_limits<double>::infinity();  // NaN too
      const bool nearer = d < best_distance || (d == best_distance && frontier_[i] < frontier_[best]);
      if (i == 0 || nearer) {
        best = i;
        best_distance = d;
      }
    }
    const uint32_t t = frontier_[best];
    frontier_[best] = frontier_.back();
    frontier_.pop_back();
    return t;
  }

  // Every triangle the cluster touched but did not take borders it: the candidates for the next seeds. Each enters
  // the pool once; it borders a built cluster from then on, until it is assigned.
  void remember_boundary() {
    last_boundary_min_.reset();
    for (uint32_t t : touched_) {
      if (assigned_[t]) continue;
      if (!last_boundary_min_ || t < *last_boundary_min_) last_boundary_min_ = t;
      if (!in_boundary_pool_[t]) {
        in_boundary_pool_[t] = true;
        boundary_.push(t);
      }
    }
  }

  std::optional<uint32_t> next_seed() {
    if (last_boundary_min_) return last_boundary_min_;
    while (!boundary_.empty()) {
      const uint32_t t = boundary_.top();
      boundary_.pop();
      if (!assigned_[t]) return t;
    }
    while (first_unvisited_ < count_ && assigned_[first_unvisited_]) ++first_unvisited_;
    if (first_unvisited_ < count_) return first_unvisited_;
    return std::nullopt;
  }

  const uint32_t count_;
  const size_t max_triangles_;
  const bool cone_limited_;
  const double cos_limit_;
  EdgeTable edges_;
  std::vector<std::optional<Vec3>> normals_;
  std::vector<Vec3> centroids_;
  std::vector<bool> assigned_;
  // Stamps of the cluster being grown (1, 2, ...), so that no per-cluster clearing is needed.
  std::vector<uint32_t> seen_in_;
  std::vector<uint32_t> edge_scanned_in_;
  uint32_t cluster_stamp_ = 0;

  // The cluster being grown.
  Vec3 centroid_sum_{};
  size_t cluster_size_ = 0;
  std::optional<Vec3> reference_normal_;
  std::vector<uint32_t> frontier_;  // unassigned neighbours within the cone
  std::vector<uint32_t> touched_;   // every unassigned neighbour seen

  // Seeds: the previous cluster's smallest neighbour, else any built cluster's, else the first unassigned index.
  std::optional<uint32_t> last_boundary_min_;
  std::priority_queue<uint32_t, std::vector<uint32_t>, std::greater<>> boundary_;
  std::vector<bool> in_boundary_pool_;
  uint32_t first_unvisited_ = 0;

  TriangleClusters result_;
};

}  // namespace

TriangleClusters cluster_triangles(const std::vector<std::array<double, 3>>& positions,
                                   const std::vector<std::array<uint32_t, 3>>& triangles, size_t max_triangles,
                                   double max_cone_degrees) {
  return ClusterBuilder(positions, triangles, max_triangles, max_cone_degrees).run();
}

}  // namespace fixel::host
