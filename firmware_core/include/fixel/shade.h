// SPDX-License-Identifier: MIT
// Shade: ambient + diffuse + specular (Phong) lighting, one function for all three shading modes.
//
//   I = Σ_lights [ Ma·La + Md·Ld·max(N·L, 0) + Ms·Ls·max(R·V, 0)^n ]   (specular only where N·L > 0)
//   R = 2(N·L)N − L, so R·V = 2(N·L)(N·V) − L·V and R itself is never formed.
//
// Lighting happens in eye space: lights are moved there once per frame. Colours and unit vectors are Q1.30; sums
// accumulate in 64 bits; the result is clamped to [0, 1]. Flat shading calls shade() once per triangle, Gouraud once
// per vertex and Phong once per pixel (raster.cpp) — the same code, so the modes differ only in where they sample.
#pragma once
#include <cstdint>

#include "fixel/fixed.h"
#include "fixel/linalg.h"
#include "fixel/texture.h"
#include "fixel/transform.h"

namespace fixel {

inline constexpr int max_lights = 4;  // compile-time maximum of lights per frame

struct Rgb {
  q30 r, g, b;  // linear 0..1
};

enum class LightKind : uint8_t { directional, point };

// A light as the scene gives it, in world space.
struct Light {
  LightKind kind = LightKind::directional;
  vec3 vector{};  // directional: direction toward the light (any length); point: position
  Rgb ambient{}, diffuse{}, specular{};
};

// A texture modulates the lit colour: flat and Gouraud multiply it by the texel, Phong takes the texel in place of
// the vertex colour (it multiplies ambient and diffuse; a textured Phong draw ignores vertex colours). The mesh must
// have texture coordinates (mesh.h), or draw() refuses it.
struct Material {
  Rgb ambient{}, diffuse{}, specular{};
  uint16_t shininess = 16;  // the Phong exponent n, 0..1024
  Texturing texture{};
};

// A light moved to eye space, its colours premultiplied by the material's.
struct EyeLight {
  LightKind kind;
  unit3 direction;               // directional lights: unit vector toward the light
  int32_t position[3];           // point lights: eye-space position, Q15.16
  int32_t position_over_near[3]; // the same divided by near, Q15.16 (saturated): for Phong's p/w points
  int64_t diffuse[3];            // Md·Ld per channel, Q1.30
  int64_t specular[3];           // Ms·Ls per channel, Q1.30
};

struct ShadeContext {
  int light_count = 0;
  EyeLight lights[max_lights];
  int64_t ambient[3];  // Ma · Σ La, Q1.30
  uint32_t shininess = 0;
  bool any_specular = false;
};

// Where shade() looks from: V = normalize(−p), and for a point light L = normalize(position − p).
//   s == 0: p is the eye-space position in Q15.16 (vertices and triangle centroids);
//   s  > 0: p is position / w in Q11.20 and s = near / w in Q1.31 (Phong pixels, which interpolate p/w exactly:
//           directions are unchanged by the positive factor 1/w, and position/w = position_over_near · s).
struct SurfacePoint {
  int64_t p[3];
  uint32_t s;
};
inline constexpr int phong_position_bits = 20;  // p/w in Q11.20: |x/w|, |y/w| < 2048 (saturated beyond: frusta over 178°)

// The lights of one draw in eye space, placed as precisely as the mesh's vertices (see View).
ShadeContext make_shade_context(const Light* lights, int light_count, const View& view, const Material& material,
                                q16 near);

// Lit colour at a point, clamped to [0, 1]. vertex_color multiplies ambient and diffuse; nullptr for none.
Rgb shade(const ShadeContext& ctx, unit3 normal, const SurfacePoint& point, const Rgb* vertex_color);

// A mesh's RGBA8 vertex colour as an Rgb (A ignored); `count` colours averaged (flat shading uses the mean of three).
Rgb vertex_color_mean(const uint8_t* const colors[], int count);

}  // namespace fixel
