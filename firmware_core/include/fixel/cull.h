// SPDX-License-Identifier: MIT
// Cull: reject what cannot be seen before it costs anything.
//   - a whole mesh, by its bounding sphere against the six frustum planes (eye space);
//   - a cluster of a baked mesh (mesh.h), by its sphere, and by its normal cone when all of it faces away;
//   - a triangle, when all three vertices are outside the same clip plane (outcodes, clip space);
//   - a triangle facing away (or toward) the camera, by the sign of its screen-space area.
#pragma once
#include <cstdint>

#include "fixel/fixed.h"
#include "fixel/linalg.h"
#include "fixel/mesh.h"
#include "fixel/transform.h"

namespace fixel {

enum class Culling : uint8_t { back, front, none };  // which faces are dropped; counter-clockwise is front

// Outcode bits of a clip-space vertex.
enum Outcode : uint16_t {
  outside_near = 1u << 0,    // w < near
  outside_far = 1u << 1,     // w > far
  outside_left = 1u << 2,    // x < -w
  outside_right = 1u << 3,   // x > w
  outside_bottom = 1u << 4,  // y < -w
  outside_top = 1u << 5,     // y > w
  outside_guard = 1u << 6,   // beyond the guard band in x or y (clip.h)
};
inline constexpr uint16_t outcodes_frustum = outside_near | outside_far | outside_left | outside_right |
                                             outside_bottom | outside_top;
inline constexpr uint16_t outcodes_clip = outside_near | outside_guard;  // what forces geometric clipping

// The guard band: screen x in [-g, width + g] and y in [-g, height + g] pixels with g = min(8·size, 4096), so that
// screen coordinates stay within ±8192 pixels (2^21 in 1/256 pixel) for targets up to 4096 pixels: raster.cpp's
// products are bounded by it. In clip space: |x| <= kx·w, |y| <= ky·w, kx = 1 + 2g/width, ky likewise (Q15.16).
struct GuardBand {
  q16 kx, ky;
};
GuardBand make_guard_band(int32_t width, int32_t height);

inline uint16_t outcode(const Projection& p, const GuardBand& g, ClipPos c) {
  const int64_t x = clip_x(p, c), y = clip_y(p, c), w = c.w.raw;  // |x|, |y| < 2^46
  uint16_t code = 0;
  if (w < p.near.raw) code |= outside_near;
  if (w > p.far.raw) code |= outside_far;
  if (x < -w) code |= outside_left;
  if (x > w) code |= outside_right;
  if (y < -w) code |= outside_bottom;
  if (y > w) code |= outside_top;
  // |coordinate| > k·w, compared in Q32: below 2^62.
  const int64_t ax = x < 0 ? -x : x, ay = y < 0 ? -y : y;
  if ((ax << 16) > int64_t{g.kx.raw} * w || (ay << 16) > int64_t{g.ky.raw} * w) code |= outside_guard;
  return code;
}

// Where a sphere (eye-space centre, radius) lies: entirely outside the frustum, entirely inside it (between the
// near and far planes and inside the four side planes: then no point of it needs an outcode, and no triangle of a
// mesh it bounds is clipped), or crossing a plane.
enum class SphereSide : uint8_t { outside, inside, crossing };
SphereSide classify_sphere(const Projection& p, vec3 center, q16 radius);
inline bool sphere_outside_frustum(const Projection& p, vec3 center, q16 radius) {
  return classify_sphere(p, center, radius) == SphereSide::outside;
}

// An upper bound of the factor by which the upper 3×3 of `m` can lengthen a vector (its spectral norm), rounded up
// to Q15.16: the square root of Gershgorin's bound on the largest eigenvalue of MᵀM. Exact, up to a few steps, for
// rotations and scales (MᵀM is then diagonal); still a bound for shears, where the longest column is not.
q16 stretch_bound(const mat4& m);

// A cluster's sphere in eye space: its centre through the mesh's transform, its radius stretched by at most
// `stretch` (stretch_bound() of the model-view) and allowed 4 steps for the rounding, as the mesh's sphere is.
struct EyeSphere {
  vec3 center;
  q16 radius;
};
EyeSphere cluster_sphere(const MeshTransform& t, q16 stretch, const MeshCluster& c);

// Culling whole clusters by their normal cones. A cluster is dropped when every point of its sphere sees every
// normal of its cone from behind (for Culling::front, from the front), with the cone widened by cone_margin_sine:
// then each of its triangles faces away by more than the margin, and its screen area has the sign that the
// per-triangle test (culled(), below) drops.
//
// Why the margin: that test takes the sign of the snapped screen area, and a triangle facing away by an angle d
// moves to the other sign only if its vertices' rounding (about 1/256 pixel, and up to 0.9/256 more from eye
// space's rounding) is comparable to its extent times sin d; with d above 3.5°, only triangles under about a fifth
// of a pixel across could. Measured: with no margin at all the precision scenes still render bit for bit as
// without clusters, and the standard scene transforms 1,269 vertices a frame instead of 1,382, 0.7% of its
// instructions (tests/test_render_clusters.cpp). The margin also covers the rounding of the cone in
// validate_mesh() (under 0.25°), a model-view that is a similarity only up to 2^-10 (under 0.2°) and the turned
// axis's error (under 0.06°). A model-view farther from a similarity (a non-uniform scale or a shear, which bends
// normals differently from positions) turns the cone test off: every cluster is then drawn.
//
// Why a similarity suffices: for the model-view's linear part A = s·R (R orthogonal), a triangle's eye-space normal
// (the cross product of its eye-space edges) is det(R)·s²·R·n for its model normal n, so the cone turns with R and
// keeps its angle. A triangle faces away when N·P > 0 (N its eye-space normal, P any of its points, the eye at the
// origin), which holds for every normal of the cone and every point of the sphere when
//   axis·c − r·(1 + sine) > sine·|c|   (axis: the cone's in eye space; c, r: the sphere's centre and radius).
inline constexpr int32_t cone_margin_sine = 1024 + 128;  // Q1.14: sin 3.6° and the 0.45° of rounding above
struct ConeTest {
  bool enabled = false;
  // R (the model-view's upper 3×3 over s, Q1.30), negated for Culling::front and again for det(R) < 0: the axis
  // it turns points the way a dropped cluster's faces do.
  int32_t rotation[3][3] = {};
};
ConeTest make_cone_test(const mat4& model_view, Culling culling);
bool cone_culled(const ConeTest& test, const MeshCluster& c, const EyeSphere& sphere);

// Twice the signed area of a screen triangle (1/256 pixel units): negative for counter-clockwise in NDC (front).
inline int64_t screen_area2(int32_t x0, int32_t y0, int32_t x1, int32_t y1, int32_t x2, int32_t y2) {
  return (int64_t{x1} - x0) * (int64_t{y2} - y0) - (int64_t{x2} - x0) * (int64_t{y1} - y0);
}

inline bool culled(Culling mode, int64_t area2) {
  return (mode == Culling::back && area2 > 0) || (mode == Culling::front && area2 < 0);
}

}  // namespace fixel
