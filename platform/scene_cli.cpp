// SPDX-License-Identifier: MIT
// Command-line overrides of scene values: the CLI11 options, the X,Y,Z and light syntax, and applying them.
#include "scene_cli.h"

#include <CLI/CLI.hpp>

#include <charconv>
#include <cstdint>
#include <cstdio>
#include <functional>

#include <fixel/renderer.h>

#include "scene_file.h"

namespace fixel::platform {
namespace {

std::vector<std::string_view> split(std::string_view text, char sep) {
  std::vector<std::string_view> parts;
  for (std::size_t start = 0;;) {
    const auto end = text.find(sep, start);
    parts.push_back(text.substr(start, end - start));
    if (end == std::string_view::npos) return parts;
    start = end + 1;
  }
}

std::optional<double> parse_number(std::string_view text) {
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc{} || end != text.data() + text.size() || text.empty()) return std::nullopt;
  return v;
}

std::optional<Vec3d> parse_vec3(std::string_view text) {
  const auto parts = split(text, ',');
  if (parts.size() != 3) return std::nullopt;
  Vec3d v{};
  for (std::size_t i = 0; i < 3; ++i) {
    const auto c = parse_number(parts[i]);
    if (!c) return std::nullopt;
    v[i] = *c;
  }
  return v;
}

// One number for all three axes, or X,Y,Z.
std::optional<Vec3d> parse_scale(std::string_view text) {
  if (const auto s = parse_number(text)) return Vec3d{*s, *s, *s};
  return parse_vec3(text);
}

// KIND:VECTOR[:AMBIENT:DIFFUSE:SPECULAR]
std::optional<Light> parse_light(std::string_view text) {
  const auto parts = split(text, ':');
  if (parts.size() != 2 && parts.size() != 5) return std::nullopt;
  const auto kind = enum_from_name<LightKind>(light_kind_names, parts[0]);
  const auto vector = parse_vec3(parts[1]);
  if (!kind || !vector) return std::nullopt;
  Light l;
  l.kind = *kind;
  l.vector = *vector;
  if (parts.size() == 5) {
    const auto ambient = parse_vec3(parts[2]), diffuse = parse_vec3(parts[3]), specular = parse_vec3(parts[4]);
    if (!ambient || !diffuse || !specular) return std::nullopt;
    l.ambient = *ambient;
    l.diffuse = *diffuse;
    l.specular = *specular;
  }
  return l;
}

template <class Enum, std::size_t N>
std::function<std::optional<Enum>(std::string_view)> enum_parser(const std::array<std::string_view, N>& names) {
  return [&names](std::string_view text) { return enum_from_name<Enum>(names, text); };
}

std::string str(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}
std::string str(const Vec3d& v) { return str(v[0]) + "," + str(v[1]) + "," + str(v[2]); }
std::string str(int v) { return std::to_string(v); }
std::string str(bool v) { return v ? "on" : "off"; }
std::string str(const std::string& v) { return v; }
std::string str(Shading v) { return std::string(shading_names[static_cast<std::size_t>(v)]); }
std::string str(Culling v) { return std::string(culling_names[static_cast<std::size_t>(v)]); }

// A default as the help states it: scene.h's, which a scene file leaves alone, and the built-in scene's
// (default_scene) when that is not the same, since fixel-sim and fixel-run use it without a scene file.
template <class T>
std::string shown(const T& in_file, const T& built_in) {
  const std::string file_text = str(in_file), built_in_text = str(built_in);
  return file_text == built_in_text ? file_text : file_text + "; without a scene file " + built_in_text;
}

// "TEXT [KEY, default DEFAULT]": what the option is, which scene-file key it replaces, and the value with neither.
std::string help(const std::string& text, const std::string& key, const std::string& default_value) {
  return text + " [" + key + ", default " + default_value + "]";
}

// An option whose text `parse` turns into `out`; text it rejects is a CLI11 error saying what was `expected`.
template <class T>
void add_parsed(CLI::App& group, const std::string& flag, std::optional<T>& out,
                std::function<std::optional<T>(std::string_view)> parse, const std::string& type_name,
                const std::string& help_text, const std::string& expected) {
  group
      .add_option_function<std::string>(
          flag,
          [&out, parse, flag, expected](const std::string& text) {
            out = parse(text);
            if (!out) throw CLI::ValidationError(flag, "expected " + expected + ", got \"" + printable(text) + "\"");
          },
          help_text)
      ->type_name(type_name);
}

// The syntax of a vector option and of a colour option: the type name in the help, and what an error expected.
constexpr const char* xyz = "X,Y,Z";
constexpr const char* rgb = "R,G,B";

// A vector or colour option (`syntax` xyz or rgb) that sets the scene-file key `key`, whose default is `value`.
void add_triple(CLI::App& group, const std::string& flag, std::optional<Vec3d>& out, const char* syntax,
                const std::string& text, const std::string& key, const std::string& value) {
  add_parsed<Vec3d>(group, flag, out, parse_vec3, syntax, help(text, key, value),
                    std::string("three numbers ") + syntax);
}

}  // namespace

void add_scene_options(CLI::App& cmd, SceneOverrides& o) {
  // scene.h's defaults and the built-in scene, quoted so the help cannot go stale.
  const Scene d, b = default_scene();
  const SceneObject &od = d.objects[0], &ob = b.objects[0];
  auto& g = *cmd.add_option_group("Scene overrides",
                                  "Each replaces a value of the scene; [key] is the scene-file key it sets, and the "
                                  "default is what applies when neither sets it. An object's key (mesh, shading, "
                                  "culling, spin_y, model, material) is set in every object of the scene. Colours "
                                  "are linear, channels 0..1.");
  add_parsed<std::string>(
      g, "--mesh", o.mesh, [](std::string_view t) { return t.empty() ? std::nullopt : std::optional<std::string>(t); },
      "PATH", "Mesh file (.fxm) to draw, relative to the working directory [mesh]", "a path");
  g.add_option("--width", o.width, help("Image width, pixels, 1..4096", "width", shown(d.width, b.width)));
  g.add_option("--height", o.height, help("Image height, pixels, 1..4096", "height", shown(d.height, b.height)));
  add_triple(g, "--background", o.background, rgb, "Background colour", "background",
             shown(d.background, b.background));
  add_parsed<Shading>(g, "--shading", o.shading, enum_parser<Shading>(shading_names), "NAME",
                      help("Shading: " + name_list(shading_names), "shading", shown(od.shading, ob.shading)),
                      "one of " + name_list(shading_names));
  add_parsed<Culling>(g, "--culling", o.culling, enum_parser<Culling>(culling_names), "NAME",
                      help("Faces dropped: " + name_list(culling_names) + " (counter-clockwise faces are front)",
                           "culling", shown(od.culling, ob.culling)),
                      "one of " + name_list(culling_names));
  add_parsed<std::string>(
      g, "--pixel-format", o.pixel_format,
      [](std::string_view t) {
        return enum_from_name<int>(pixel_format_names, t) ? std::optional<std::string>(t) : std::nullopt;
      },
      "NAME", help("Pixel format: " + name_list(pixel_format_names), "pixel_format",
                   shown(d.pixel_format, b.pixel_format)),
      "one of " + name_list(pixel_format_names));
  // A function, not add_flag(optional<bool>), which CLI11 2.1 would set to false when the flag is absent.
  g.add_flag_function(
      "--dither,!--no-dither", [&o](std::int64_t count) { o.dither = count > 0; },
      help("Ordered dithering when reducing to 565 (--no-dither: off)", "dither", shown(d.dither, b.dither)));
  g.add_option("--band-height", o.band_height,
               help("Rows rendered per band, 0..height; 0 renders the whole frame at once", "band_height",
                    shown(d.band_height, b.band_height)));
  g.add_option("--render-scale", o.render_scale,
               help("Render the 3D frame at this fraction of width and height, 0.5..1, and upscale it to the frame "
                    "(texts drawn after, at full size; one thread)",
                    "render_scale", shown(d.render_scale, b.render_scale)));
  add_parsed<std::string>(
      g, "--upscale-filter", o.upscale_filter,
      [](std::string_view t) {
        return enum_from_name<int>(upscale_filter_names, t) ? std::optional<std::string>(t) : std::nullopt;
      },
      "NAME", help("Upscaler with a render scale below 1: " + name_list(upscale_filter_names), "upscale_filter",
                   shown(d.upscale_filter, b.upscale_filter)),
      "one of " + name_list(upscale_filter_names));
  g.add_option("--scratch", o.scratch,
               help("Bytes of geometry memory: 0 stores the frame's geometry (as much as the mesh needs), " +
                        std::to_string(fixel::min_streamed_scratch_bytes) +
                        " or more streams it through a vertex cache",
                    "scratch", shown(d.scratch, b.scratch)));
  g.add_option("--frames", o.frames, help("Animation length, frames, 1..100000", "frames", shown(d.frames, b.frames)));
  g.add_option("--spin-y", o.spin_y_degrees,
               help("Rotation about y added per frame, degrees", "spin_y",
                    shown(od.spin_y_degrees, ob.spin_y_degrees)));
  add_triple(g, "--eye", o.eye, xyz, "Camera position, world units", "camera.eye", shown(d.camera.eye, b.camera.eye));
  add_triple(g, "--target", o.target, xyz, "Point the camera looks at, world units; != eye", "camera.target",
             shown(d.camera.target, b.camera.target));
  add_triple(g, "--up", o.up, xyz, "Camera up direction, not parallel to the view", "camera.up",
             shown(d.camera.up, b.camera.up));
  g.add_option("--fovy", o.fovy_degrees,
               help("Vertical field of view, degrees, in (0, 180)", "camera.fovy",
                    shown(d.camera.fovy_degrees, b.camera.fovy_degrees)));
  g.add_option("--near", o.near,
               help("Near clip distance, world units, > 0", "camera.near", shown(d.camera.near, b.camera.near)));
  g.add_option("--far", o.far,
               help("Far clip distance, world units, > near, <= 1e6 * near", "camera.far",
                    shown(d.camera.far, b.camera.far)));
  add_parsed<Vec3d>(g, "--scale", o.scale, parse_scale, "S|X,Y,Z",
                    help("Model scale: one factor or one per axis, none 0", "model.scale",
                         shown(od.model.scale, ob.model.scale)),
                    "a number or three numbers X,Y,Z");
  add_triple(g, "--rotate", o.rotate_degrees, xyz, "Model rotation about x, y, z, degrees (applied x first)",
             "model.rotate", shown(od.model.rotate_degrees, ob.model.rotate_degrees));
  add_triple(g, "--translate", o.translate, xyz, "Model translation, world units", "model.translate",
             shown(od.model.translate, ob.model.translate));
  add_triple(g, "--ambient", o.ambient, rgb, "Material ambient colour", "material.ambient",
             shown(od.material.ambient, ob.material.ambient));
  add_triple(g, "--diffuse", o.diffuse, rgb, "Material diffuse colour", "material.diffuse",
             shown(od.material.diffuse, ob.material.diffuse));
  add_triple(g, "--specular", o.specular, rgb, "Material specular colour", "material.specular",
             shown(od.material.specular, ob.material.specular));
  g.add_option(
      "--shininess", o.shininess,
      help("Material Phong exponent, integer 0..1024", "material.shininess",
           shown(od.material.shininess, ob.material.shininess)));
  const std::string light_syntax = "directional:DX,DY,DZ[:AR,AG,AB:DR,DG,DB:SR,SG,SB] or point:PX,PY,PZ[:...]";
  const Light l, dl = default_light();
  const std::string light_help = "A light, repeatable, up to " + std::to_string(scene_max_lights) +
                                 "; replaces all of the scene's lights: " + light_syntax +
                                 ". The direction toward the light or the position, world units, then ambient, "
                                 "diffuse, specular colours (default " + str(l.ambient) + ", " + str(l.diffuse) +
                                 ", " + str(l.specular) + ") [[[light]], default one directional light toward " +
                                 str(dl.vector) + ", ambient " + str(dl.ambient) + ", diffuse " + str(dl.diffuse) + "]";
  g.add_option_function<std::vector<std::string>>(
       "--light",
       [&o, light_syntax](const std::vector<std::string>& texts) {
         o.lights.clear();
         for (const auto& text : texts) {
           const auto light = parse_light(text);
           if (!light)
             throw CLI::ValidationError("--light", "expected " + light_syntax + ", got \"" + printable(text) + "\"");
           o.lights.push_back(*light);
         }
       },
       light_help)
      ->type_name("KIND:X,Y,Z[:A:D:S]")
      ->allow_extra_args(false);  // one light per --light, so a following positional argument is not taken as one
}

Scene apply_overrides(Scene s, const SceneOverrides& o) {
  const auto set = [](auto& field, const auto& value) {
    if (value) field = *value;
  };
  set(s.width, o.width);
  set(s.height, o.height);
  set(s.background, o.background);
  set(s.pixel_format, o.pixel_format);
  set(s.dither, o.dither);
  set(s.band_height, o.band_height);
  set(s.render_scale, o.render_scale);
  set(s.upscale_filter, o.upscale_filter);
  set(s.scratch, o.scratch);
  set(s.frames, o.frames);
  set(s.camera.eye, o.eye);
  set(s.camera.target, o.target);
  set(s.camera.up, o.up);
  set(s.camera.fovy_degrees, o.fovy_degrees);
  set(s.camera.near, o.near);
  set(s.camera.far, o.far);
  for (SceneObject& object : s.objects) {  // an object's options set it in every object
    set(object.mesh, o.mesh);
    set(object.shading, o.shading);
    set(object.culling, o.culling);
    set(object.spin_y_degrees, o.spin_y_degrees);
    set(object.model.scale, o.scale);
    set(object.model.rotate_degrees, o.rotate_degrees);
    set(object.model.translate, o.translate);
    set(object.material.ambient, o.ambient);
    set(object.material.diffuse, o.diffuse);
    set(object.material.specular, o.specular);
    set(object.material.shininess, o.shininess);
  }
  if (!o.lights.empty()) s.lights = o.lights;
  validate_scene(s, "command line");
  return s;
}

}  // namespace fixel::platform
