// SPDX-License-Identifier: MIT
// Clip: Sutherland–Hodgman against the near plane and the four guard-band planes.
#include "fixel/clip.h"

#include <bit>

namespace fixel {

namespace {

enum class Plane { near, left, right, bottom, top };

// Signed distance inside the plane (>= 0 is kept), Q32.
int64_t distance(Plane plane, const ClippedVertex& v, const Projection& p, const GuardBand& g) {
  const ClipPos c = v.vertex.clip;
  const int64_t x = clip_x(p, c) << 16, y = clip_y(p, c) << 16, w = c.w.raw;  // below 2^62
  switch (plane) {
    case Plane::near: return (w - p.near.raw) << 16;
    case Plane::left: return g.kx.raw * w + x;
    case Plane::right: return g.kx.raw * w - x;
    case Plane::bottom: return g.ky.raw * w + y;
    case Plane::top: return g.ky.raw * w - y;
  }
  return 0;
}

int32_t lerp(int32_t a, int32_t b, int64_t t_q30) {
  return saturate32(a + round_shift((int64_t{b} - a) * t_q30, 30));
}

// The point where the edge a→b crosses the plane: t = da / (da − db), with da >= 0 > db.
ClippedVertex intersect(const ClippedVertex& corner_a, const ClippedVertex& corner_b, int64_t da, int64_t db,
                        int attr_count, uint16_t screen_linear) {
  const ClipVertex &a = corner_a.vertex, &b = corner_b.vertex;
  // 0 <= num < den; each distance is below 2^62 + 2^51 in magnitude, so den is taken unsigned.
  uint64_t num = uint64_t(da), den = uint64_t(da) + uint64_t(-db);
  const int excess = 64 - std::countl_zero(den) - 32;
  if (excess > 0) {  // keep den below 2^32 so num << 30 cannot overflow
    num >>= excess;
    den >>= excess;
    if (den == 0) den = 1;
  }
  const int64_t t = int64_t((num << 30) / den);
  ClipVertex r;
  r.clip = {q16::from_raw(lerp(a.clip.x.raw, b.clip.x.raw, t)), q16::from_raw(lerp(a.clip.y.raw, b.clip.y.raw, t)),
            q16::from_raw(lerp(a.clip.w.raw, b.clip.w.raw, t))};
  // The point's screen position is a's and b's mixed by t·w_b / w(t): what screen-linear attributes take.
  const int64_t ts = screen_linear != 0 ? round_div(t * b.clip.w.raw, r.clip.w.raw) : t;
  for (int i = 0; i < attr_count; ++i) r.attr[i] = lerp(a.attr[i], b.attr[i], (screen_linear >> i & 1) ? ts : t);
  for (int i = attr_count; i < max_vertex_attributes; ++i) r.attr[i] = 0;
  return {r, -1};
}

int clip_against(Plane plane, const ClippedVertex* in, int n, ClippedVertex* out, const Projection& p,
                 const GuardBand& g, int attr_count, uint16_t screen_linear) {
  int count = 0;
  for (int i = 0; i < n; ++i) {
    const ClippedVertex& a = in[i];
    const ClippedVertex& b = in[(i + 1) % n];
    const int64_t da = distance(plane, a, p, g), db = distance(plane, b, p, g);
    if (da >= 0) out[count++] = a;
    if ((da >= 0) != (db >= 0)) {
      // Screen-linear attributes are interpolated in clip space at the near plane (docs/pipeline.md, "Clipping").
      const uint16_t linear = plane == Plane::near ? 0 : screen_linear;
      ClippedVertex v =
          da >= 0 ? intersect(a, b, da, db, attr_count, linear) : intersect(b, a, db, da, attr_count, linear);
      if (plane == Plane::near && v.vertex.clip.w < p.near) v.vertex.clip.w = p.near;  // rounding must not put it behind
      out[count++] = v;
    }
  }
  return count;
}

}  // namespace

int clip_triangle(const ClipVertex in[3], ClippedVertex* out, uint16_t planes, const Projection& p,
                  const GuardBand& g, int attr_count, uint16_t screen_linear) {
  ClippedVertex buffer[2][max_clip_vertices];
  int n = 3;
  for (int i = 0; i < 3; ++i) buffer[0][i] = {in[i], i};
  int current = 0;
  const Plane guard_planes[] = {Plane::left, Plane::right, Plane::bottom, Plane::top};
  auto apply = [&](Plane plane) {
    if (n == 0) return;
    n = clip_against(plane, buffer[current], n, buffer[current ^ 1], p, g, attr_count, screen_linear);
    current ^= 1;
  };
  if (planes & outside_near) apply(Plane::near);
  if (planes & outside_guard)
    for (Plane plane : guard_planes) apply(plane);
  for (int i = 0; i < n; ++i) out[i] = buffer[current][i];
  return n;
}

}  // namespace fixel
