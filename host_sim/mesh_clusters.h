// SPDX-License-Identifier: MIT
// Clusters: a mesh's triangles grouped into small connected patches of similar facing, so that the renderer can
// skip a whole patch that faces away from the camera (its normal cone) or lies outside the view (its bounding
// sphere) before transforming any of its vertices.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace fixel::host {

struct TriangleClusters {
  std::vector<uint32_t> order;  // every input triangle once, cluster by cluster: order[i] = input index
  std::vector<uint32_t> sizes;  // triangles per cluster, in cluster order; they sum to order.size(); each >= 1
};

// positions: vertex positions (double); triangles: vertex indices, counter-clockwise = front (all indices valid).
//
// Each cluster is grown greedily from a seed over shared edges (unordered vertex pairs), always taking the
// candidate whose centroid is nearest the cluster's mean centroid (ties: smaller index), until it holds
// max_triangles or no candidate qualifies. A triangle qualifies if its unit face normal is within
// max_cone_degrees of the cluster's reference normal: the seed's, or, for a seed without a normal, that of the
// first member that has one. Degenerate triangles (zero or non-finite cross product) have no normal and qualify
// for any cluster they touch. The next seed is the smallest unassigned triangle next to the cluster just built,
// else next to any built cluster, else the smallest unassigned triangle. Within a cluster, triangles are in the
// order they joined (seed first). Deterministic: basic IEEE arithmetic only, every tie broken by index.
//
// max_triangles 0 counts as 1; max_cone_degrees >= 180 sets no limit, below 0 (or NaN) counts as 0.
// Time O(n log n + n · frontier): a frontier (one cluster's candidates) stays short for small clusters, except
// where an edge is shared by many triangles (70,000 copies of one triangle take seconds).
TriangleClusters cluster_triangles(const std::vector<std::array<double, 3>>& positions,
                                   const std::vector<std::array<uint32_t, 3>>& triangles,
                                   size_t max_triangles = 64, double max_cone_degrees = 30);

}  // namespace fixel::host
