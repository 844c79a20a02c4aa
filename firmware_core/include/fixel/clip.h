// SPDX-License-Identifier: MIT
// Clip: cut triangles at the near plane, so the visible part of one that reaches behind the camera is drawn, and at
// the guard band (cull.h), so that no screen coordinate leaves the range raster.cpp's arithmetic is proven for.
// The other planes need no geometric clipping: x and y inside the guard band are clipped by the rasterizer's
// scissor for free, and the far plane per pixel by the depth stage (depth.h).
//
// Sutherland–Hodgman in clip space, one plane at a time: a triangle becomes a convex polygon of at most 3 + 5
// vertices (each plane adds at most one), which the renderer splits into a fan. Attributes are interpolated
// linearly in clip space, where they are linear.
#pragma once
#include <cstdint>

#include "fixel/cull.h"
#include "fixel/transform.h"

namespace fixel {

inline constexpr int max_vertex_attributes = 6;  // the most any shading mode carries (raster.h)
inline constexpr int max_clip_vertices = 3 + 5;

struct ClipVertex {
  ClipPos clip;
  int32_t attr[max_vertex_attributes];
};

// A vertex of a clipped polygon: one of the triangle's own (corner 0..2), or a new one on a plane (corner −1), which
// the renderer projects from its Q15.16 position; a corner keeps its own, finer, screen position.
struct ClippedVertex {
  ClipVertex vertex;
  int corner;
};

// Clips the triangle in[0..3) against the planes named in `planes` (outside_near and/or outside_guard); writes the
// resulting convex polygon to out (room for max_clip_vertices) and returns its vertex count (0 when nothing is left).
// Attributes whose bit is set in screen_linear are interpolated linearly in screen space (Gouraud colours, Phong
// vertex colours): at the guard-band planes they take the screen-space parameter of the intersection.
int clip_triangle(const ClipVertex in[3], ClippedVertex* out, uint16_t planes, const Projection& p, const GuardBand& g,
                  int attr_count, uint16_t screen_linear = 0);

}  // namespace fixel
