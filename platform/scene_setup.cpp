// SPDX-License-Identifier: MIT
// Scene setup: the one place where a scene's doubles become fixed-point values.
#include "scene_setup.h"

#include "scene_file.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace fixel::platform {

namespace {

q16 checked_q16(double v, const std::string& name, const char* what) {
  if (!std::isfinite(v) || std::abs(v) > scene_max_coordinate)
    throw SceneError(name + ": " + what + " is beyond the fixed-point range (|value| < 32767)");
  return to_q16(v);
}

vec3 checked_vec3(const Vec3d& v, const std::string& name, const char* what) {
  return {checked_q16(v[0], name, what), checked_q16(v[1], name, what), checked_q16(v[2], name, what)};
}

fixel::Rgb to_rgb(const platform::Rgb& c) { return {to_q30(c[0]), to_q30(c[1]), to_q30(c[2])}; }

// The background and text colours are quantized once, straight to a level (level = round(v · max)): round their
// Q1.30 values up, so a colour exactly half-way between two levels (0.1 · 255 = 25.5) lands on the upper one as the
// rule says, instead of on the lower one through the representation error of 0.1.
fixel::Rgb to_rgb_rounding_up(const platform::Rgb& c) {
  auto up = [](double v) { return q30::from_raw(static_cast<int32_t>(std::ceil(v * 1073741824.0))); };
  return {up(c[0]), up(c[1]), up(c[2])};
}

}  // namespace

Vec3d scaled_direction(const Vec3d& v) {
  const double largest = std::max({std::abs(v[0]), std::abs(v[1]), std::abs(v[2])});
  if (largest == 0) return v;
  const int e = std::ilogb(largest);
  return {std::ldexp(v[0], -e), std::ldexp(v[1], -e), std::ldexp(v[2], -e)};
}

q16 to_q16(double v) { return q16::from_raw(static_cast<int32_t>(std::lround(v * 65536.0))); }
q30 to_q30(double v) { return q30::from_raw(static_cast<int32_t>(std::lround(v * 1073741824.0))); }

Angle to_angle(double degrees) {
  const double turns = degrees / 360.0 - std::floor(degrees / 360.0);  // in [0, 1)
  return Angle{static_cast<uint32_t>(static_cast<uint64_t>(std::llround(turns * 4294967296.0)) & 0xFFFFFFFFu)};
}

SceneSetup make_scene_setup(const Scene& scene, const std::string& name) {
  SceneSetup s;
  const auto format = enum_from_name<PixelFormat>(pixel_format_names, scene.pixel_format);
  if (!format) throw SceneError(name + ": pixel_format must be one of " + name_list(pixel_format_names));
  s.format = *format;
  for (const SceneObject& o : scene.objects) {
    ObjectSetup& d = s.objects.emplace_back();
    d.shading = static_cast<fixel::Shading>(o.shading);
    d.culling = static_cast<fixel::Culling>(o.culling);
    d.material.ambient = to_rgb(o.material.ambient);
    d.material.diffuse = to_rgb(o.material.diffuse);
    d.material.specular = to_rgb(o.material.specular);
    d.material.shininess = static_cast<uint16_t>(o.material.shininess);
  }
  const platform::Camera& c = scene.camera;
  s.frame.camera = fixel::Camera{checked_vec3(c.eye, name, "camera.eye"), checked_vec3(c.target, name, "camera.target"),
                    checked_vec3(scaled_direction(c.up), name, "camera.up"), to_angle(c.fovy_degrees),
                    checked_q16(c.near, name, "camera.near"), checked_q16(c.far, name, "camera.far")};
  if (s.frame.camera.near.raw <= 0) throw SceneError(name + ": camera.near is below the fixed-point step (2^-16)");
  s.frame.light_count = static_cast<int>(scene.lights.size());
  for (size_t i = 0; i < scene.lights.size() && i < size_t(max_lights); ++i) {
    const platform::Light& l = scene.lights[i];
    fixel::Light& f = s.lights[i];
    f.kind = l.kind == LightKind::point ? fixel::LightKind::point : fixel::LightKind::directional;
    f.vector = l.kind == LightKind::point ? checked_vec3(l.vector, name, "light position")
                                          : checked_vec3(scaled_direction(l.vector), name, "light direction");
    f.ambient = to_rgb(l.ambient);
    f.diffuse = to_rgb(l.diffuse);
    f.specular = to_rgb(l.specular);
  }
  s.frame.lights = s.lights;
  s.frame.background = to_rgb_rounding_up(scene.background);
  for (const SceneText& t : scene.texts) s.text_colors.push_back(to_rgb_rounding_up(t.color));
  s.frame.dither = scene.dither;
  s.band_height = scene.band_height > 0 ? scene.band_height : scene.height;
  // The render size rounded to nearest, so that a scale of at least 0.5 leaves each side at least half the frame's.
  s.render_width = std::max(1, int(std::lround(scene.width * scene.render_scale)));
  s.render_height = std::max(1, int(std::lround(scene.height * scene.render_scale)));
  s.upscaled = s.render_width < scene.width || s.render_height < scene.height;
  // Render bands cover the frame's bands' share of the render (the whole render when the frame is one band).
  s.render_band_height = s.band_height == scene.height
                             ? s.render_height
                             : std::max(1, int((int64_t{s.band_height} * s.render_height + scene.height - 1) /
                                               scene.height));
  s.upscale_filter =
      enum_from_name<fixel::UpscaleFilter>(upscale_filter_names, scene.upscale_filter).value_or(UpscaleFilter::edge);
  return s;
}

Affine model_matrix(const SceneObject& object, int frame) {
  const platform::ModelTransform& m = object.model;
  const std::string name = "scene model";
  return translate(checked_vec3(m.translate, name, "model.translate")) *
         rotate_z(to_angle(m.rotate_degrees[2])) *
         rotate_y(to_angle(m.rotate_degrees[1] + object.spin_y_degrees * frame)) *
         rotate_x(to_angle(m.rotate_degrees[0])) * scale(checked_vec3(m.scale, name, "model.scale"));
}

}  // namespace fixel::platform
