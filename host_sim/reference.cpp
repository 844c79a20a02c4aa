// SPDX-License-Identifier: MIT
// The double-precision reference renderer (see reference.h): each step exactly as docs/pipeline.md's "exact rules"
// state it, written for clarity, not speed.
#include "reference.h"

#include <fixel/font.h>
#include <fixel/raster.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "scene_file.h"
#include "scene_setup.h"
#include "tool_error.h"

namespace fixel::host {
namespace {

using glm::dmat3;
using glm::dmat4;
using glm::dvec2;
using glm::dvec3;
using glm::dvec4;

dvec3 to_dvec3(const std::array<double, 3>& v) { return {v[0], v[1], v[2]}; }

// A zero vector stays zero instead of becoming NaN: a zero normal (opposite normals interpolated, a light sitting on
// the surface) then just gets no diffuse or specular.
dvec3 normalize_or_zero(dvec3 v) {
  const double length = glm::length(v);
  return length > 0 ? v / length : dvec3(0);
}

// NaN (only from degenerate input) becomes 0, so it can never reach an integer conversion.
double clamp01(double v) { return v > 0 ? (v < 1 ? v : 1) : 0; }

// ---- depth code --------------------------------------------------------------------------------------------------

// docs/pipeline.md: e = 31 - floor(log2 S) with S = 2^31 near / w. frexp gives S = f * 2^k, f in [0.5, 1), so
// floor(log2 S) = k - 1 exactly, with no log2 rounding at powers of two.
int depth_exponent(double w, double near) {
  int k = 0;
  std::frexp(std::ldexp(near / w, 31), &k);
  return 31 - (k - 1);
}

void check_depth_range(double near, double far) {
  if (!(near > 0) || !(far >= near) || !std::isfinite(far)) fail("depth code", "needs 0 < near <= far");
}

// ---- coverage ----------------------------------------------------------------------------------------------------

// Twice the signed area of (a, b, p), with y down. Evaluated with a and b always in the same (top-to-bottom, then
// left-to-right) order, so two triangles sharing an edge get exactly opposite values on it and rounding can never
// make a centre on a shared edge covered twice or not at all.
double edge_function(dvec2 a, dvec2 b, dvec2 p) {
  if (b.y < a.y || (b.y == a.y && b.x < a.x)) return -edge_function(b, a, p);
  return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
}

// docs/pipeline.md: a top edge is horizontal with the third vertex c below it (larger screen y); a left edge is any
// other edge with the triangle to its right. With a above b (or left of b when level), edge_function(a, b, c) is
// positive when c is below a level edge and negative when c is right of a descending one.
bool is_top_left(dvec2 a, dvec2 b, dvec2 c) {
  if (b.y < a.y || (b.y == a.y && b.x < a.x)) std::swap(a, b);
  const double side = edge_function(a, b, c);
  return a.y == b.y ? side > 0 : side < 0;
}

// ---- shading -----------------------------------------------------------------------------------------------------

struct EyeLight {
  bool directional = true;
  dvec3 vector{0};  // directional: unit direction toward the light; point: position. Eye space.
  dvec3 ambient{0}, diffuse{0}, specular{0};
};

struct Lighting {
  std::vector<EyeLight> lights;
  platform::Material material;

  // docs/pipeline.md lighting at eye-space point p with unit normal n; tint is the vertex colour ((1, 1, 1) without
  // colours), which multiplies the ambient and diffuse material colours.
  dvec3 shade(dvec3 p, dvec3 n, dvec3 tint) const {
    const dvec3 ma = to_dvec3(material.ambient) * tint;
    const dvec3 md = to_dvec3(material.diffuse) * tint;
    const dvec3 ms = to_dvec3(material.specular);
    const dvec3 to_eye = normalize_or_zero(-p);  // the eye sits at the origin of eye space
    dvec3 sum(0);
    for (const EyeLight& light : lights) {
      const dvec3 l = light.directional ? light.vector : normalize_or_zero(light.vector - p);
      const double nl = glm::dot(n, l);
      sum += ma * light.ambient;
      if (nl > 0) {  // one-sided: a surface facing away from the light gets no diffuse and no specular
        const dvec3 r = 2 * nl * n - l;
        const double s = std::pow(std::max(glm::dot(r, to_eye), 0.0), material.shininess);  // pow(0, 0) == 1
        sum += md * light.diffuse * nl + ms * light.specular * s;
      }
    }
    return {clamp01(sum.x), clamp01(sum.y), clamp01(sum.z)};
  }
};

Lighting eye_lighting(const platform::Scene& scene, const platform::Material& material, const dmat4& view) {
  Lighting lighting;
  lighting.material = material;
  for (const platform::Light& light : scene.lights) {
    EyeLight eye;
    eye.directional = light.kind == platform::LightKind::directional;
    // The view matrix is a rotation plus a translation: directions turn by its 3x3, positions take all of it.
    eye.vector = eye.directional ? normalize_or_zero(dmat3(view) * to_dvec3(platform::scaled_direction(light.vector)))
                                 : dvec3(view * dvec4(to_dvec3(light.vector), 1));
    eye.ambient = to_dvec3(light.ambient);
    eye.diffuse = to_dvec3(light.diffuse);
    eye.specular = to_dvec3(light.specular);
    lighting.lights.push_back(eye);
  }
  return lighting;
}

// ---- texturing (docs/pipeline.md "Texturing") ------------------------------------------------------------------

// Texel (i, j) of a level as 0..1 per channel: each channel's number over its largest (255, or 31, 63, 31).
dvec3 texel(const TextureView& texture, int level, int i, int j) {
  const size_t index = (size_t(j) << texture.width_bits(level)) + size_t(i);
  const uint8_t* p = texture.levels[level] + index * texel_bytes(texture.format());
  if (texture.format() == TexelFormat::rgb888) return dvec3(p[0], p[1], p[2]) / 255.0;
  const unsigned word = unsigned(p[0]) | unsigned(p[1]) << 8;
  return dvec3(word >> 11, (word >> 5) & 63, word & 31) / dvec3(31, 63, 31);
}

// A texel index (an integer in double) addressed into 0..size − 1 by the wrap rule. In double until then, so that
// no coordinate (huge, or NaN from degenerate input: texel 0) reaches the int conversion out of range.
int address(double i, int size, TextureWrap wrap) {
  if (!std::isfinite(i)) return 0;
  const double n = size;
  if (wrap == TextureWrap::clamp) return static_cast<int>(std::clamp(i, 0.0, n - 1));
  const double r = std::fmod(i, n);  // exact
  return static_cast<int>(r < 0 ? r + n : r);
}

// (s, t) at a pixel and its exact derivatives per pixel across (x) and down (y) the screen.
struct TexturePoint {
  dvec2 st{0}, d_dx{0}, d_dy{0};
};

// An object's texture and how it is sampled; `texture` nullptr when the object has none.
struct Sampler {
  const TextureView* texture = nullptr;
  platform::SceneTexture how;

  // The level for a span segment (raster.cpp's rule, exactly): from ρ, the largest of the four texel steps per
  // pixel, across from the segment's chord (its (s, t) change per pixel from its first pixel to its next point) and
  // down from the exact derivative at its first pixel (the max-of-components bound OpenGL allows, texture.h), log2
  // rounded to the nearest level.
  int level(const TexturePoint& first, dvec2 chord) const {
    if (!how.mipmaps || texture->level_count() == 1) return 0;
    const dvec2 size(1 << texture->width_bits(0), 1 << texture->height_bits(0));
    const dvec2 across = glm::abs(chord * size), down = glm::abs(first.d_dy * size);
    const double rho = std::max(std::max(across.x, across.y), std::max(down.x, down.y));
    if (!(rho > 0)) return 0;
    return static_cast<int>(std::clamp(std::floor(std::log2(rho) + 0.5), 0.0, texture->level_count() - 1.0));
  }

  dvec3 sample(const TexturePoint& p, int l) const {
    const int w = 1 << texture->width_bits(l), h = 1 << texture->height_bits(l);
    auto at = [&](double i, double j) { return texel(*texture, l, address(i, w, how.wrap), address(j, h, how.wrap)); };
    const dvec2 x = p.st * dvec2(w, h);
    if (how.filter == TextureFilter::nearest) return at(std::floor(x.x), std::floor(x.y));
    const dvec2 centred = x - 0.5;  // bilinear: between the four texel centres around the point
    const dvec2 i0 = glm::floor(centred), f = centred - i0;
    return (1 - f.x) * (1 - f.y) * at(i0.x, i0.y) + f.x * (1 - f.y) * at(i0.x + 1, i0.y) +
           (1 - f.x) * f.y * at(i0.x, i0.y + 1) + f.x * f.y * at(i0.x + 1, i0.y + 1);
  }
};

// ---- colour quantization -----------------------------------------------------------------------------------------

// docs/pipeline.md names the 4x4 ordered-dither matrix bayer4 without listing it: this is the standard Bayer matrix.
constexpr int bayer4[4][4] = {{0, 8, 2, 10}, {12, 4, 14, 6}, {3, 11, 1, 9}, {15, 7, 13, 5}};

// Largest r, g, b level of a pixel format: 31, 63, 31 for the 565 formats, 255 otherwise. The channel order in
// memory does not matter here: levels are always r, g, b.
std::array<int, 3> channel_max(const std::string& format) {
  if (format == "rgb565" || format == "rgb565_be" || format == "bgr565") return {31, 63, 31};
  if (format == "rgb888" || format == "bgr888" || format == "xrgb8888" || format == "xbgr8888") return {255, 255, 255};
  fail("scene", "unknown pixel format '" + format + "'");
}

struct Quantizer {
  std::array<int, 3> max;
  bool dither;

  // docs/pipeline.md: level = round(v * max), or floor(v * max + d) with d = (bayer4[y & 3][x & 3] + 0.5) / 16 when
  // dithering. The background is never dithered (docs/pipeline.md): `dithered` is false there.
  std::array<int, 3> levels(dvec3 colour, int x, int y, bool dithered) const {
    const double d = (bayer4[y & 3][x & 3] + 0.5) / 16;
    std::array<int, 3> out{};
    for (int c = 0; c < 3; ++c) {
      const double scaled = clamp01(colour[c]) * max[static_cast<size_t>(c)];
      out[static_cast<size_t>(c)] = static_cast<int>(dither && dithered ? std::floor(scaled + d) : std::round(scaled));
    }
    return out;
  }
};

// ---- geometry ----------------------------------------------------------------------------------------------------

// A vertex on its way to the screen, with everything that is interpolated across a triangle.
struct Vertex {
  dvec4 clip{0};
  dvec3 eye{0};
  dvec3 normal{0};
  dvec3 tint{1};     // vertex colour, (1, 1, 1) when the mesh has none
  dvec3 gouraud{0};  // lit colour at the vertex (Gouraud shading only)
  dvec2 st{0};       // texture coordinates (textured objects only)
};

Vertex mix(const Vertex& a, const Vertex& b, double t) {
  return {glm::mix(a.clip, b.clip, t), glm::mix(a.eye, b.eye, t), glm::mix(a.normal, b.normal, t),
          glm::mix(a.tint, b.tint, t), glm::mix(a.gouraud, b.gouraud, t), glm::mix(a.st, b.st, t)};
}

// Sutherland–Hodgman against the near plane w >= near in clip space: 0, 3 or 4 vertices, in the triangle's winding.
// The far plane and the viewport sides are not clipped: pixels beyond far are discarded one by one and the pixel loop
// is bounded by the screen, which gives the same visible part and keeps Gouraud interpolation over the whole
// triangle's screen barycentrics.
std::vector<Vertex> clip_near(const std::array<Vertex, 3>& triangle, double near) {
  std::vector<Vertex> polygon;
  for (size_t i = 0; i < 3; ++i) {
    const Vertex& a = triangle[i];
    const Vertex& b = triangle[(i + 1) % 3];
    const bool a_inside = a.clip.w >= near;
    const bool b_inside = b.clip.w >= near;
    if (a_inside) polygon.push_back(a);
    if (a_inside != b_inside) polygon.push_back(mix(a, b, (near - a.clip.w) / (b.clip.w - a.clip.w)));
  }
  return polygon;
}

void check_scene(const platform::Scene& scene, size_t meshes, size_t textures) {
  // A limit on the frame size keeps a bad scene from allocating absurdly; 16384 is far beyond any display Fixel drives.
  if (scene.width < 1 || scene.height < 1 || scene.width > 16384 || scene.height > 16384)
    fail("scene", "frame size " + std::to_string(scene.width) + "x" + std::to_string(scene.height) + " out of range");
  const platform::Camera& camera = scene.camera;
  if (!(camera.near > 0) || !(camera.far > camera.near) || !std::isfinite(camera.far))
    fail("scene", "camera needs 0 < near < far");
  // The range firmware_core's projection holds (scene_file.h), so that the two renderers draw the same scene.
  if (!(camera.fovy_degrees >= platform::min_fovy_degrees(scene.width, scene.height) &&
        camera.fovy_degrees <= platform::scene_max_fovy_degrees))
    fail("scene", "camera fovy must be in [" + std::to_string(platform::min_fovy_degrees(scene.width, scene.height)) +
                      ", 179] degrees");
  if (meshes != scene.objects.size())
    fail("scene", std::to_string(meshes) + " meshes for " + std::to_string(scene.objects.size()) + " objects");
  if (textures != 0 && textures != meshes)
    fail("scene", std::to_string(textures) + " textures for " + std::to_string(meshes) + " objects");
}

// `texture` is the one the object names (nullptr for none): the rule of platform::SceneRenderer, so that a caller
// that loaded no texture is told so rather than shown the object plain.
void check_mesh(const platform::SceneObject& object, const HostMesh& mesh, const TextureView* texture) {
  const std::string name = object.mesh.empty() ? "mesh" : object.mesh;
  const size_t count = mesh.positions.size();
  if (mesh.normals.size() != count) fail(name, "normal count differs from position count");
  if (!mesh.colors.empty() && mesh.colors.size() != count) fail(name, "colour count differs from position count");
  if (!texture != object.texture.file.empty())
    fail(name, texture ? "a texture is given for an object that names none" : "its texture was not given");
  if (texture && mesh.uvs.size() != count)
    fail(name, mesh.uvs.empty() ? "has no texture coordinates, and its object is textured"
                                : "texture coordinate count differs from position count");
  for (const auto& triangle : mesh.triangles)
    for (uint32_t index : triangle)
      if (index >= count) fail(name, "triangle index " + std::to_string(index) + " out of range");
}

}  // namespace

dmat4 reference_model_matrix(const platform::ModelTransform& model, double extra_y_degrees) {
  // docs/pipeline.md: M = T · Rz · Ry · Rx · S; each glm call multiplies on the right.
  dmat4 m = glm::translate(dmat4(1), to_dvec3(model.translate));
  m = glm::rotate(m, glm::radians(model.rotate_degrees[2]), dvec3(0, 0, 1));
  m = glm::rotate(m, glm::radians(model.rotate_degrees[1] + extra_y_degrees), dvec3(0, 1, 0));
  m = glm::rotate(m, glm::radians(model.rotate_degrees[0]), dvec3(1, 0, 0));
  return glm::scale(m, to_dvec3(model.scale));
}

int reference_depth_mantissa_bits(double near, double far) {
  check_depth_range(near, far);
  const int e_far = depth_exponent(far, near);
  int m = 15;  // at M = 16 the condition 2^0 - 1 > e(far) can never hold
  while (m > 0 && !((1 << (16 - m)) - 1 > e_far)) --m;
  return m;
}

uint16_t reference_depth_code(double w, double near, double far) {
  const int mantissa_bits = reference_depth_mantissa_bits(near, far);
  if (!(w <= far)) return 65535;
  w = std::max(w, near);  // a clipped surface can land a rounding error in front of near
  const int e = depth_exponent(w, near);
  const double s = std::ldexp(near / w, 31);
  const double one = std::ldexp(1.0, mantissa_bits);  // 2^M
  const double m = std::floor(std::ldexp(s, e - (31 - mantissa_bits))) - one;
  return static_cast<uint16_t>(e * one + (one - 1 - m));
}

std::vector<CoveredPixel> reference_covered_pixels(const std::array<std::array<double, 2>, 3>& screen, int width,
                                                   int height) {
  const std::array<dvec2, 3> v{dvec2(screen[0][0], screen[0][1]), dvec2(screen[1][0], screen[1][1]),
                               dvec2(screen[2][0], screen[2][1])};
  std::vector<CoveredPixel> covered;
  for (const dvec2& p : v)
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return covered;
  // Edge i is the one opposite vertex i, from v[i+1] to v[i+2]; its edge function is twice the signed area of the
  // sub-triangle on the far side, so edge_i(p) / area is p's barycentric weight of vertex i.
  auto edge = [&v](size_t i, dvec2 p) { return edge_function(v[(i + 1) % 3], v[(i + 2) % 3], p); };
  const double area = edge(0, v[0]);
  if (area == 0) return covered;
  std::array<bool, 3> top_left{};
  for (size_t i = 0; i < 3; ++i) top_left[i] = is_top_left(v[(i + 1) % 3], v[(i + 2) % 3], v[i]);

  // Every centre in the bounding box, clamped to the screen (in double first, so huge coordinates cannot overflow).
  const double min_x = std::min({v[0].x, v[1].x, v[2].x}), max_x = std::max({v[0].x, v[1].x, v[2].x});
  const double min_y = std::min({v[0].y, v[1].y, v[2].y}), max_y = std::max({v[0].y, v[1].y, v[2].y});
  const int x0 = static_cast<int>(std::clamp(std::floor(min_x), 0.0, double(width)));
  const int x1 = static_cast<int>(std::clamp(std::ceil(max_x), -1.0, width - 1.0));
  const int y0 = static_cast<int>(std::clamp(std::floor(min_y), 0.0, double(height)));
  const int y1 = static_cast<int>(std::clamp(std::ceil(max_y), -1.0, height - 1.0));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const dvec2 centre(x + 0.5, y + 0.5);
      CoveredPixel pixel{x, y, {}};
      bool inside = true;
      for (size_t i = 0; i < 3 && inside; ++i) {
        const double e = edge(i, centre);
        inside = e * area > 0 || (e == 0 && top_left[i]);
        pixel.barycentric[i] = e / area;
      }
      if (inside) covered.push_back(pixel);
    }
  }
  return covered;
}

namespace {

// What the objects draw into: each pixel's colour in [0, 1] (quantized at the end), depth w and coverage.
struct Canvas {
  std::vector<dvec3> colour;
  ReferenceFrame& frame;
};

// The camera's matrices, shared by every object.
struct CameraMatrices {
  dmat4 view, projection;
};

// One triangle of a clipped polygon's fan, as its pixels need it.
struct FanTriangle {
  std::array<const Vertex*, 3> v;
  std::array<dvec2, 3> gradient;  // each screen barycentric's change per pixel across (x) and down (y)
  dvec3 flat_colour{0};           // flat shading's lit colour, the whole triangle's
};

// The screen barycentrics are affine in the pixel position: b_i = edge_i(p) / area (reference_covered_pixels), whose
// gradient is edge i's direction turned a quarter, over the area.
std::array<dvec2, 3> barycentric_gradients(const std::array<std::array<double, 2>, 3>& screen) {
  auto at = [&screen](size_t i) { return dvec2(screen[i % 3][0], screen[i % 3][1]); };
  const double area = edge_function(at(1), at(2), at(0));
  std::array<dvec2, 3> gradient;
  for (size_t i = 0; i < 3; ++i) {
    const dvec2 edge = at(i + 2) - at(i + 1);
    gradient[i] = dvec2(-edge.y, edge.x) / area;
  }
  return gradient;
}

// (s, t) at a pixel, perspective-correct as Phong's attributes (weights b_i / w_i renormalized), and its exact
// derivatives: (s, t) = A / B with A = Σ b_i (s, t)_i / w_i and B = Σ b_i / w_i both affine on the screen, so
// ∂(s, t) = (∂A − (s, t) ∂B) / B.
TexturePoint texture_point(const FanTriangle& fan, const CoveredPixel& pixel, double inverse_w) {
  TexturePoint p;
  dvec2 da_dx(0), da_dy(0), db(0);
  for (size_t i = 0; i < 3; ++i) {
    const double r = 1 / fan.v[i]->clip.w;
    p.st += pixel.barycentric[i] * r / inverse_w * fan.v[i]->st;
    da_dx += fan.gradient[i].x * r * fan.v[i]->st;
    da_dy += fan.gradient[i].y * r * fan.v[i]->st;
    db += fan.gradient[i] * r;
  }
  p.d_dx = (da_dx - p.st * db.x) / inverse_w;
  p.d_dy = (da_dy - p.st * db.y) / inverse_w;
  return p;
}

// The pixel x of the row that `first` starts, and its 1/w.
CoveredPixel along_row(const FanTriangle& fan, const CoveredPixel& first, int x, double& inverse_w) {
  CoveredPixel p{x, first.y, first.barycentric};
  inverse_w = 0;
  for (size_t i = 0; i < 3; ++i) {
    p.barycentric[i] += fan.gradient[i].x * (x - first.x);
    inverse_w += p.barycentric[i] / fan.v[i]->clip.w;
  }
  return p;
}

// The mipmap level of pixel x in the row of covered pixels first.x .. end − 1, by the rasterizer's segments
// (raster.cpp, n = texture_segment_pixels): they start at the row's first pixel and every n pixels on; each samples
// at its first pixel and at its next point, n pixels on, or the row's last pixel when that is at most n on (which
// ends the row's last segment, of up to n + 1 pixels).
int segment_level(const Sampler& sampler, const FanTriangle& fan, const CoveredPixel& first, int end, int x) {
  constexpr int n = texture_segment_pixels;
  const int last_start = first.x + n * std::max(0, (end - 1 - n - first.x + n - 1) / n);
  const int start = std::min(first.x + (x - first.x) / n * n, last_start);
  const int next = end - 1 - start <= n ? end - 1 : start + n;
  double w_start = 0, w_next = 0;
  const CoveredPixel at_pixel = along_row(fan, first, start, w_start), to_pixel = along_row(fan, first, next, w_next);
  const TexturePoint at = texture_point(fan, at_pixel, w_start), to = texture_point(fan, to_pixel, w_next);
  return sampler.level(at, next > start ? (to.st - at.st) / double(next - start) : dvec2(0));
}

// The level of a triangle the rasterizer draws affine (raster.cpp's affine_texels(), its rule in doubles), or −1
// when it draws it in segments: affine when its texel coordinates' perspective bend, at most U/2 · (s_max − s_min) /
// s_min (U their range across the vertices, s = 1/w), is within texture_affine_error of a texel of the level its
// coordinates' screen gradients choose, by a segment's rule; never when a range reaches 16,384 texels or, clamped, a
// vertex lies that far out.
int affine_level(const Sampler& sampler, const FanTriangle& fan) {
  const dvec2 size(1 << sampler.texture->width_bits(0), 1 << sampler.texture->height_bits(0));
  constexpr double limit = 16384;
  dvec2 low(std::numeric_limits<double>::infinity()), high = -low, d_dx(0), d_dy(0);
  double s_min = std::numeric_limits<double>::infinity(), s_max = 0;
  for (size_t i = 0; i < 3; ++i) {
    const dvec2 texels = fan.v[i]->st * size;
    if (sampler.how.wrap == TextureWrap::clamp && (std::abs(texels.x) >= limit || std::abs(texels.y) >= limit))
      return -1;
    low = glm::min(low, texels);
    high = glm::max(high, texels);
    d_dx += fan.gradient[i].x * texels;
    d_dy += fan.gradient[i].y * texels;
    const double s = 1 / fan.v[i]->clip.w;
    s_min = std::min(s_min, s);
    s_max = std::max(s_max, s);
  }
  const dvec2 range = high - low;
  if (!(range.x < limit && range.y < limit)) return -1;
  const int level = sampler.level(TexturePoint{dvec2(0), dvec2(0), d_dy / size}, d_dx / size);
  const double bend = std::max(range.x, range.y) / 2 * (s_max - s_min) / s_min;
  return bend <= std::ldexp(texture_affine_error / 65536.0, level) ? level : -1;
}

// How an object's pixels get their colour (docs/pipeline.md "Shading" and "Texturing").
struct Painter {
  platform::Shading shading;
  const Lighting& lighting;
  Sampler sampler;

  dvec3 colour(const FanTriangle& fan, const CoveredPixel& pixel, double inverse_w, int level) const {
    const dvec3 texel = sampler.texture ? sampler.sample(texture_point(fan, pixel, inverse_w), level) : dvec3(1);
    if (shading == platform::Shading::flat) return fan.flat_colour * texel;
    dvec3 gouraud(0), eye(0), normal(0), tint(0);
    for (size_t i = 0; i < 3; ++i) {
      const double weight = pixel.barycentric[i] / fan.v[i]->clip.w / inverse_w;
      gouraud += pixel.barycentric[i] * fan.v[i]->gouraud;
      eye += weight * fan.v[i]->eye;
      normal += weight * fan.v[i]->normal;
      tint += pixel.barycentric[i] * fan.v[i]->tint;  // vertex colours: screen-linear, as Gouraud
    }
    if (shading == platform::Shading::gouraud) return gouraud * texel;
    // Phong: the texel in place of the vertex colour.
    return lighting.shade(eye, normalize_or_zero(normal), sampler.texture ? texel : tint);
  }
};

// The object's vertices transformed, normals turned, colours and texture coordinates read, Gouraud lit.
std::vector<Vertex> object_vertices(const platform::SceneObject& object, const HostMesh& mesh, const dmat4& view_model,
                                    const dmat4& projection, const Lighting& lighting, bool textured) {
  const dmat3 normal_matrix = glm::transpose(glm::inverse(dmat3(view_model)));
  std::vector<Vertex> vertices(mesh.positions.size());
  for (size_t i = 0; i < vertices.size(); ++i) {
    Vertex& v = vertices[i];
    v.eye = dvec3(view_model * dvec4(to_dvec3(mesh.positions[i]), 1));
    v.clip = projection * dvec4(v.eye, 1);
    v.normal = normalize_or_zero(normal_matrix * to_dvec3(mesh.normals[i]));
    if (!mesh.colors.empty()) v.tint = dvec3(mesh.colors[i][0], mesh.colors[i][1], mesh.colors[i][2]) / 255.0;
    if (textured) v.st = dvec2(mesh.uvs[i][0], mesh.uvs[i][1]);
    if (object.shading == platform::Shading::gouraud) v.gouraud = lighting.shade(v.eye, v.normal, v.tint);
  }
  return vertices;
}

// One object's triangles into the canvas, after those of the objects before it.
void draw_object(const platform::Scene& scene, const platform::SceneObject& object, const HostMesh& mesh,
                 const TextureView* texture, int frame_index, const CameraMatrices& camera_matrices, Canvas& canvas) {
  ReferenceFrame& frame = canvas.frame;
  const int width = frame.width, height = frame.height;
  const platform::Camera& camera = scene.camera;
  // ---- transforms (docs/pipeline.md "Model matrix", "Camera", "Normals")
  const dmat4 view_model =
      camera_matrices.view * reference_model_matrix(object.model, frame_index * object.spin_y_degrees);
  const Lighting lighting = eye_lighting(scene, object.material, camera_matrices.view);
  const Painter painter{object.shading, lighting, Sampler{texture, object.texture}};
  const std::vector<Vertex> vertices =
      object_vertices(object, mesh, view_model, camera_matrices.projection, lighting, texture != nullptr);

  // docs/pipeline.md "Screen": snapped to the 1/256-pixel grid, the nearest step (ties toward +x and +y).
  auto snapped = [](double v) { return std::floor(v * 256 + 0.5) / 256; };
  auto to_screen = [&](const dvec4& c) {
    return std::array<double, 2>{snapped((c.x / c.w + 1) * width / 2), snapped((1 - c.y / c.w) * height / 2)};
  };
  for (const auto& indices : mesh.triangles) {
    const std::array<Vertex, 3> triangle{vertices[indices[0]], vertices[indices[1]], vertices[indices[2]]};

    // Flat: lit once, at the centroid of the unclipped eye-space triangle, with its face normal. The vertex colour
    // there is the mean of the three (docs/pipeline.md is silent; it is the colour at the centroid).
    FanTriangle fan;
    if (object.shading == platform::Shading::flat) {
      const dvec3 face = glm::cross(triangle[1].eye - triangle[0].eye, triangle[2].eye - triangle[0].eye);
      if (glm::length(face) == 0) continue;  // zero area in eye space is zero area on screen: covers nothing
      fan.flat_colour = lighting.shade((triangle[0].eye + triangle[1].eye + triangle[2].eye) / 3.0,
                                       glm::normalize(face), (triangle[0].tint + triangle[1].tint + triangle[2].tint) / 3.0);
    }

    const std::vector<Vertex> polygon = clip_near(triangle, camera.near);
    if (polygon.size() < 3) continue;
    std::vector<std::array<double, 2>> screen;
    screen.reserve(polygon.size());
    for (const Vertex& v : polygon) screen.push_back(to_screen(v.clip));

    // Backface test on the whole clipped polygon (shoelace). Screen y points down, so a polygon counter-clockwise
    // in NDC (y up), the front face, has a negative signed area here.
    double area = 0;
    for (size_t i = 0; i < screen.size(); ++i) {
      const auto& a = screen[i];
      const auto& b = screen[(i + 1) % screen.size()];
      area += a[0] * b[1] - b[0] * a[1];
    }
    if (!(area != 0)) continue;  // zero area (or NaN from degenerate input) covers nothing
    const bool front = area < 0;
    if ((object.culling == platform::Culling::back && !front) || (object.culling == platform::Culling::front && front))
      continue;

    // The convex clipped polygon as a fan of triangles around its first vertex.
    for (size_t k = 1; k + 1 < polygon.size(); ++k) {
      fan.v = {&polygon[0], &polygon[k], &polygon[k + 1]};
      fan.gradient = barycentric_gradients({screen[0], screen[k], screen[k + 1]});
      const std::vector<CoveredPixel> covered =
          reference_covered_pixels({screen[0], screen[k], screen[k + 1]}, width, height);
      const int triangle_level = painter.sampler.texture ? affine_level(painter.sampler, fan) : -1;
      size_t row = 0, row_end = 0;  // the covered pixels of the current row (in order, contiguous in x)
      for (size_t q = 0; q < covered.size(); ++q) {
        const CoveredPixel& pixel = covered[q];
        if (q == row_end) {
          row = q;
          for (row_end = q; row_end < covered.size() && covered[row_end].y == pixel.y;) ++row_end;
        }
        // 1/w is linear in screen space; perspective-correct weights are the screen weights scaled by 1/w.
        double inverse_w = 0;
        for (size_t i = 0; i < 3; ++i) inverse_w += pixel.barycentric[i] / fan.v[i]->clip.w;
        const double w = 1 / inverse_w;
        if (!(w <= camera.far)) continue;  // beyond far: not drawn
        const size_t index = static_cast<size_t>(pixel.y) * static_cast<size_t>(width) + static_cast<size_t>(pixel.x);
        if (!(w < frame.w[index])) continue;  // depth test LESS: on a tie the triangle drawn first stays
        int level = triangle_level;  // an affine triangle's, else its segment's
        if (level < 0)
          level = painter.sampler.texture
                      ? segment_level(painter.sampler, fan, covered[row], covered[row_end - 1].x + 1, pixel.x)
                      : 0;
        canvas.colour[index] = painter.colour(fan, pixel, inverse_w, level);
        frame.w[index] = w;
        frame.covered[index] = 1;
      }
    }
  }
}

// The scene's texts over the quantized frame, in order: each glyph pixel set in the font takes the text's colour,
// rounded (never dithered), over what is there; depth and coverage stay the 3D frame's. The glyphs are firmware_core's
// font table (font.h): the font's definition, not arithmetic to check.
void draw_texts(const platform::Scene& scene, const Quantizer& quantizer, ReferenceFrame& frame) {
  for (const platform::SceneText& t : scene.texts) {
    const std::array<int, 3> levels = quantizer.levels(to_dvec3(t.color), 0, 0, false);
    for (size_t k = 0; k < t.text.size(); ++k) {
      const uint8_t* rows = fixel::glyph(t.text[k]);
      for (int gy = 0; gy < fixel::glyph_height * t.scale; ++gy) {
        for (int gx = 0; gx < fixel::glyph_width * t.scale; ++gx) {
          if (((rows[gy / t.scale] >> (7 - gx / t.scale)) & 1) == 0) continue;
          const int64_t x = int64_t{t.position[0]} + int64_t(k) * fixel::glyph_width * t.scale + gx;
          const int64_t y = int64_t{t.position[1]} + gy;
          if (x < 0 || y < 0 || x >= frame.width || y >= frame.height) continue;
          frame.levels[size_t(y) * size_t(frame.width) + size_t(x)] = levels;
          frame.overlaid[size_t(y) * size_t(frame.width) + size_t(x)] = 1;
        }
      }
    }
  }
}

}  // namespace

ReferenceFrame render_reference(const platform::Scene& scene, const HostMesh& mesh, int frame_index,
                                const TextureView* texture) {
  return render_reference(scene, std::vector<const HostMesh*>{&mesh}, frame_index,
                          std::vector<const TextureView*>{texture});
}

ReferenceFrame render_reference(const platform::Scene& scene, const std::vector<const HostMesh*>& meshes,
                                int frame_index, const std::vector<const TextureView*>& given) {
  check_scene(scene, meshes.size(), given.size());
  const std::vector<const TextureView*> textures =
      given.empty() ? std::vector<const TextureView*>(meshes.size()) : given;
  for (size_t i = 0; i < meshes.size(); ++i) check_mesh(scene.objects[i], *meshes[i], textures[i]);
  const int width = scene.width, height = scene.height;
  const platform::Camera& camera = scene.camera;
  const std::array<int, 3> max_level = channel_max(scene.pixel_format);
  // Dithering applies to the 565 formats only.
  const Quantizer quantizer{max_level, scene.dither && max_level[1] == 63};
  const CameraMatrices matrices{glm::lookAt(to_dvec3(camera.eye), to_dvec3(camera.target),
                                             to_dvec3(platform::scaled_direction(camera.up))),  // any length
                                 glm::perspective(glm::radians(camera.fovy_degrees), double(width) / double(height),
                                                  camera.near, camera.far)};

  const size_t pixel_count = static_cast<size_t>(width) * static_cast<size_t>(height);
  ReferenceFrame frame;
  frame.width = width;
  frame.height = height;
  frame.w.assign(pixel_count, std::numeric_limits<double>::infinity());
  frame.covered.assign(pixel_count, 0);
  frame.overlaid.assign(pixel_count, 0);
  Canvas canvas{std::vector<dvec3>(pixel_count, to_dvec3(scene.background)), frame};
  // In order, with one depth rule across objects: on a tie the one drawn first stays.
  for (size_t i = 0; i < meshes.size(); ++i)
    draw_object(scene, scene.objects[i], *meshes[i], textures[i], frame_index, matrices, canvas);
  const std::vector<dvec3>& colour = canvas.colour;

  // ---- quantization (the background rounded, never dithered)
  frame.levels.resize(pixel_count);
  frame.rgb.resize(pixel_count * 3);
  frame.depth_code.resize(pixel_count);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const size_t index = static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x);
      frame.levels[index] = quantizer.levels(colour[index], x, y, frame.covered[index] != 0);
      frame.depth_code[index] =
          frame.covered[index] ? reference_depth_code(frame.w[index], camera.near, camera.far) : uint16_t{65535};
    }
  }
  draw_texts(scene, quantizer, frame);
  for (size_t index = 0; index < pixel_count; ++index)
    for (size_t c = 0; c < 3; ++c)
      frame.rgb[index * 3 + c] = static_cast<uint8_t>(std::lround(frame.levels[index][c] * 255.0 / max_level[c]));
  return frame;
}

}  // namespace fixel::host
