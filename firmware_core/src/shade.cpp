// SPDX-License-Identifier: MIT
// Shade: lights to eye space once per draw, then the lighting equation wherever a shading mode samples it.
#include "fixel/shade.h"

#include <bit>

namespace fixel {

namespace {

int64_t mul30(int64_t a, int64_t b) { return round_shift(a * b, 30); }

int64_t dot30(unit3 a, unit3 b) {
  return round_shift(int64_t{a.x.raw} * b.x.raw + int64_t{a.y.raw} * b.y.raw + int64_t{a.z.raw} * b.z.raw, 30);
}

}  // namespace

ShadeContext make_shade_context(const Light* lights, int light_count, const View& view, const Material& material,
                                q16 near) {
  ShadeContext ctx{};
  ctx.light_count = light_count < 0 ? 0 : light_count > max_lights ? max_lights : light_count;
  ctx.shininess = material.shininess;
  const q30 ma[3] = {material.ambient.r, material.ambient.g, material.ambient.b};
  const q30 md[3] = {material.diffuse.r, material.diffuse.g, material.diffuse.b};
  const q30 ms[3] = {material.specular.r, material.specular.g, material.specular.b};
  int64_t ambient_sum[3] = {0, 0, 0};
  for (int i = 0; i < ctx.light_count; ++i) {
    const Light& l = lights[i];
    EyeLight& e = ctx.lights[i];
    e.kind = l.kind;
    if (l.kind == LightKind::directional) {
      e.direction = to_eye_direction(view, l.vector);
    } else {
      const vec3 p = to_eye_space(view, l.vector);
      const int32_t raw[3] = {p.x.raw, p.y.raw, p.z.raw};
      for (int c = 0; c < 3; ++c) {
        e.position[c] = raw[c];
        e.position_over_near[c] = saturate32(round_div(int64_t{raw[c]} << 16, near.raw));
      }
    }
    const q30 la[3] = {l.ambient.r, l.ambient.g, l.ambient.b};
    const q30 ld[3] = {l.diffuse.r, l.diffuse.g, l.diffuse.b};
    const q30 ls[3] = {l.specular.r, l.specular.g, l.specular.b};
    for (int c = 0; c < 3; ++c) {
      ambient_sum[c] += la[c].raw;
      e.diffuse[c] = mul30(md[c].raw, ld[c].raw);
      e.specular[c] = mul30(ms[c].raw, ls[c].raw);
      if (e.specular[c] != 0) ctx.any_specular = true;
    }
  }
  for (int c = 0; c < 3; ++c) ctx.ambient[c] = mul30(ma[c].raw, ambient_sum[c]);
  return ctx;
}

Rgb vertex_color_mean(const uint8_t* const colors[], int count) {
  int32_t out[3];
  for (int c = 0; c < 3; ++c) {
    int64_t sum = 0;
    for (int k = 0; k < count; ++k) sum += colors[k][c];
    out[c] = saturate32(round_div(sum << 30, int64_t{255} * count));
  }
  return {q30::from_raw(out[0]), q30::from_raw(out[1]), q30::from_raw(out[2])};
}

Rgb shade(const ShadeContext& ctx, unit3 n, const SurfacePoint& point, const Rgb* vertex_color) {
  // Channels as named locals and the loops over them unrolled: this runs once per Phong pixel.
  int64_t lit_r = ctx.ambient[0], lit_g = ctx.ambient[1], lit_b = ctx.ambient[2];  // before vertex colour
  int64_t spec_r = 0, spec_g = 0, spec_b = 0;
  unit3 v{};
  if (ctx.any_specular) v = normalize64(-point.p[0], -point.p[1], -point.p[2]);
  for (int i = 0; i < ctx.light_count; ++i) {
    const EyeLight& light = ctx.lights[i];
    unit3 l = light.direction;
    if (light.kind == LightKind::point) {
      int64_t d[3];
#pragma GCC unroll 3
      for (int c = 0; c < 3; ++c)
        d[c] = point.s == 0 ? light.position[c] - point.p[c]
                            : round_shift(int64_t{light.position_over_near[c]} * point.s,
                                          16 + 31 - phong_position_bits) - point.p[c];
      l = normalize64(d[0], d[1], d[2]);
    }
    const int64_t n_dot_l = dot30(n, l);
    if (n_dot_l <= 0) continue;
    lit_r += mul30(light.diffuse[0], n_dot_l);
    lit_g += mul30(light.diffuse[1], n_dot_l);
    lit_b += mul30(light.diffuse[2], n_dot_l);
    if (!ctx.any_specular) continue;
    const int64_t r_dot_v = 2 * mul30(n_dot_l, dot30(n, v)) - dot30(l, v);
    if (r_dot_v <= 0 && ctx.shininess != 0) continue;  // max(R·V, 0)^n is 0 there, except 0^0 = 1
    const int64_t highlight = pow_q30(q30::from_raw(saturate32(r_dot_v)), ctx.shininess).raw;
    spec_r += mul30(light.specular[0], highlight);
    spec_g += mul30(light.specular[1], highlight);
    spec_b += mul30(light.specular[2], highlight);
  }
  if (vertex_color) {  // without one the factor is 1.0, which mul30 reproduces exactly
    lit_r = mul30(lit_r, vertex_color->r.raw);
    lit_g = mul30(lit_g, vertex_color->g.raw);
    lit_b = mul30(lit_b, vertex_color->b.raw);
  }
  auto clamp01 = [](int64_t total) {
    return q30::from_raw(static_cast<int32_t>(total < 0 ? 0 : total > (int64_t{1} << 30) ? (int64_t{1} << 30) : total));
  };
  return {clamp01(lit_r + spec_r), clamp01(lit_g + spec_g), clamp01(lit_b + spec_b)};
}

}  // namespace fixel
