// SPDX-License-Identifier: MIT
// Vertex snap agreement: how many of the screen coordinates firmware_core snapped its vertices to are the 1/256-pixel
// step that exact arithmetic rounds to (docs/precision.md; issue: at least 98%).
//
// "Exact" starts from the inputs as firmware_core holds them, so that only its arithmetic is measured: the scene's
// positions, scales, directions and distances rounded to Q15.16 as scene setup rounds them, its angles to 2^-32 turns,
// the baked mesh's positions dequantized (exactly, in double). From there M = T · Rz · Ry · Rx · S, the view
// R · (p − eye) and the projection are computed in double and rounded to the nearest 1/256 pixel, ties toward +x and
// +y, as docs/pipeline.md's "Screen" says.
#pragma once
#include <fixel/mesh.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "scene.h"
#include "scene_renderer.h"

namespace fixel::host {

struct SnapCount {
  uint64_t coordinates = 0;  // x and y of each vertex firmware_core projected (clipped vertices are not counted)
  uint64_t exact = 0;        // of those, the ones on exact arithmetic's step
  double share() const { return coordinates == 0 ? 1.0 : double(exact) / double(coordinates); }
  SnapCount& operator+=(const SnapCount& o) {
    coordinates += o.coordinates;
    exact += o.exact;
    return *this;
  }
};

inline constexpr double kMinExactSnapShare = 0.98;

// The vertices of `mesh`, object `object`'s, that `rendered` projected in frame `frame` of `scene` (its last
// render()), counted. Object i is the renderer's draw i: none of the objects before it may be outside the frustum
// (rejected whole, it would take no draw).
SnapCount count_exact_snaps(const platform::Scene& scene, size_t object, const MeshView& mesh,
                            const platform::SceneRenderer& rendered, int frame);
// Every object's.
SnapCount count_exact_snaps(const platform::Scene& scene, const std::vector<MeshView>& meshes,
                            const platform::SceneRenderer& rendered, int frame);

}  // namespace fixel::host
