// SPDX-License-Identifier: MIT
// Scene files: TOML to Scene (with toml++), and validate_scene, the rules shared with command-line overrides.
#include "scene_file.h"

#include "scene_setup.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <system_error>
#include <utility>
#include <vector>

// Debian's libtomlplusplus is built with exceptions (its symbols live in toml::v3::ex); parse errors are caught below.
static_assert(TOML_EXCEPTIONS, "scene_file.cpp expects toml++ to report parse errors as toml::parse_error");

namespace fixel::platform {
namespace {

[[noreturn]] void fail(const std::string& name, const std::string& what) { throw SceneError(name + ": " + what); }

// How an [[object]] file names object i's keys.
std::string object_prefix(std::size_t i) { return "object[" + std::to_string(i) + "]."; }

// Control characters as \xNN, so that text quoted from a file keeps a message on one line.
std::string escaped(std::string_view text) {
  std::string out;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x20 && byte != 0x7f) {
      out += c;
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", byte);
      out += hex;
    }
  }
  return out;
}

std::string format_number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

std::string format_vec3(const Vec3d& v) {
  char text[96];
  std::snprintf(text, sizeof text, "[%g, %g, %g]", v[0], v[1], v[2]);
  return text;
}

constexpr double pi = 3.14159265358979323846;

bool is_zero(const Vec3d& v) { return v[0] == 0 && v[1] == 0 && v[2] == 0; }
double largest(const Vec3d& v) { return std::max({std::abs(v[0]), std::abs(v[1]), std::abs(v[2])}); }

// Checks against one scene, each failure naming its key.
struct Validator {
  const std::string& name;

  void finite(const std::string& key, double v) const {
    if (!std::isfinite(v)) fail(name, key + " must be a finite number (got " + format_number(v) + ")");
  }
  void finite(const std::string& key, const Vec3d& v) const {
    for (double c : v)
      if (!std::isfinite(c)) fail(name, key + " must be finite numbers (got " + format_vec3(v) + ")");
  }
  void colour(const std::string& key, const Rgb& c) const {
    finite(key, c);
    for (double v : c)
      if (v < 0 || v > 1) fail(name, key + " channels must be in [0, 1] (got " + format_vec3(c) + ")");
  }
  void int_range(const std::string& key, int v, int lo, int hi) const {
    if (v < lo || v > hi)
      fail(name,
           key + " must be in " + std::to_string(lo) + ".." + std::to_string(hi) + " (got " + std::to_string(v) + ")");
  }
  void coordinates(const std::string& key, const Vec3d& v) const {
    finite(key, v);
    if (largest(v) > scene_max_coordinate)
      fail(name, key + " must be within +-32767 on each axis, the fixed-point world (got " + format_vec3(v) + ")");
  }
  void camera(const Camera& c, int width, int height) const {
    coordinates("camera.eye", c.eye);
    coordinates("camera.target", c.target);
    finite("camera.up", c.up);
    finite("camera.fovy", c.fovy_degrees);
    finite("camera.near", c.near);
    finite("camera.far", c.far);
    const Vec3d view = c.target - c.eye;
    coordinates("camera.target - camera.eye", view);
    // A difference of a step or more rounds to different fixed-point positions.
    if (largest(view) < scene_min_step)
      fail(name, "camera.target must be at least 2^-16 from camera.eye on some axis (eye " + format_vec3(c.eye) +
                     ", target " + format_vec3(c.target) + ")");
    if (is_zero(c.up)) fail(name, "camera.up must not be zero-length");
    // sin(angle between up and view) below 1e-6: lookAt would have no sideways axis. Scaled first, so that no length
    // underflows or overflows.
    const Vec3d up = scaled_direction(c.up), forward = scaled_direction(view);
    const Vec3d side = cross(up, forward);
    if (dot(side, side) <= 1e-12 * dot(up, up) * dot(forward, forward))
      fail(name, "camera.up " + format_vec3(c.up) + " must not be parallel to the view direction " + format_vec3(view));
    const double fovy_min = min_fovy_degrees(width, height);
    if (!(c.fovy_degrees >= fovy_min && c.fovy_degrees <= scene_max_fovy_degrees))
      fail(name, "camera.fovy must be in [" + format_number(fovy_min) + ", " + format_number(scene_max_fovy_degrees) +
                     "] degrees at " + std::to_string(width) + "x" + std::to_string(height) + " (got " +
                     format_number(c.fovy_degrees) + ")");
    if (!(c.near >= scene_min_step))
      fail(name, "camera.near must be at least 2^-16 (1.5e-05), the fixed-point step (got " + format_number(c.near) + ")");
    if (!(c.far - c.near >= scene_min_step))
      fail(name, "camera.far must exceed camera.near by at least 2^-16 (got far " + format_number(c.far) + ", near " +
                     format_number(c.near) + ")");
    if (c.far > scene_max_coordinate)
      fail(name, "camera.far must be at most 32767, the fixed-point world (got " + format_number(c.far) + ")");
    if (c.far / c.near > 1e6)
      fail(name, "camera.far / camera.near must be <= 1e6 (got " + format_number(c.far / c.near) + ")");
  }
  void angle(const std::string& key, double degrees) const {
    if (std::abs(degrees) > scene_max_angle_degrees)
      fail(name, key + " must be within +-1e7 degrees, where fixed-point and float rotations agree (got " +
                     format_number(degrees) + ")");
  }
  void model(const std::string& at, const ModelTransform& m) const {
    finite(at + "model.scale", m.scale);
    finite(at + "model.rotate", m.rotate_degrees);
    coordinates(at + "model.translate", m.translate);
    for (double s : m.scale)
      if (!(std::abs(s) >= scene_min_step && std::abs(s) <= scene_max_coordinate))
        fail(name, at + "model.scale components must be in [2^-16, 32767] in magnitude, the fixed-point range (got " +
                       format_vec3(m.scale) + ")");
    for (double degrees : m.rotate_degrees) angle(at + "model.rotate", degrees);
  }
  void material(const std::string& at, const Material& m) const {
    colour(at + "material.ambient", m.ambient);
    colour(at + "material.diffuse", m.diffuse);
    colour(at + "material.specular", m.specular);
    int_range(at + "material.shininess", m.shininess, 0, 1024);
  }
  void object(const std::string& at, const SceneObject& o, int frames) const {
    model(at, o.model);
    material(at, o.material);
    finite(at + "spin_y", o.spin_y_degrees);
    angle(at + "spin_y * (frames - 1)", o.spin_y_degrees * (frames - 1));
  }
  void text(const SceneText& t, std::size_t index) const {
    const std::string key = "text[" + std::to_string(index) + "].";
    if (t.text.size() > scene_max_text_length)
      fail(name, key + "text must be at most " + std::to_string(scene_max_text_length) + " characters (got " +
                     std::to_string(t.text.size()) + ")");
    for (const int p : t.position)
      if (p < -scene_max_text_offset || p > scene_max_text_offset)
        fail(name, key + "position must be within +-" + std::to_string(scene_max_text_offset) + " pixels");
    colour(key + "color", t.color);
    int_range(key + "scale", t.scale, 1, fixel::max_overlay_scale);
  }
  void light(const Light& l, std::size_t index) const {
    const std::string key = "light[" + std::to_string(index) + "].";
    if (l.kind == LightKind::directional) {
      finite(key + "direction", l.vector);
      if (is_zero(l.vector)) fail(name, key + "direction must not be zero-length");
    } else {
      coordinates(key + "position", l.vector);
    }
    colour(key + "ambient", l.ambient);
    colour(key + "diffuse", l.diffuse);
    colour(key + "specular", l.specular);
  }
};

// One TOML table being read: remembers which keys were asked for, so finish() can reject all others (typos).
class TableReader {
 public:
  TableReader(const toml::table& table, std::string prefix, const std::string& name)
      : table_(table), prefix_(std::move(prefix)), name_(name) {}

  // The node at `key`, or null if absent; either way `key` becomes a known key of this table.
  const toml::node* get(std::string_view key) {
    known_.push_back(key);
    return table_.get(key);
  }

  void number(std::string_view key, double& out) {
    if (const auto* n = get(key)) out = to_number(*n, key, "a number");
  }
  void integer(std::string_view key, int& out) {
    const auto* n = get(key);
    if (!n) return;
    const auto* i = n->as_integer();
    if (!i) fail_key(key, "must be an integer");
    out = to_int(*i, key);
  }
  void boolean(std::string_view key, bool& out) {
    const auto* n = get(key);
    if (!n) return;
    const auto* b = n->as_boolean();
    if (!b) fail_key(key, "must be true or false");
    out = b->get();
  }
  void text(std::string_view key, std::string& out) {
    const auto* n = get(key);
    if (!n) return;
    const auto* s = n->as_string();
    if (!s) fail_key(key, "must be a string");
    out = s->get();
  }
  // A vector or colour: [x, y, z]; with `scalar_ok`, a single number also stands for all three.
  void vec3(std::string_view key, Vec3d& out, bool scalar_ok = false) {
    const auto* n = get(key);
    if (!n) return;
    const char* expected = scalar_ok ? "a number or an array of 3 numbers" : "an array of 3 numbers";
    if (scalar_ok && (n->is_integer() || n->is_floating_point())) {
      const double v = to_number(*n, key, expected);
      out = {v, v, v};
      return;
    }
    const auto* a = n->as_array();
    if (!a || a->size() != 3) fail_key(key, std::string("must be ") + expected);
    for (std::size_t i = 0; i < 3; ++i) out[i] = to_number(*a->get(i), key, expected);
  }
  // [x, y] in whole pixels (validate_scene holds them to their range).
  void pixel_position(std::string_view key, std::array<int, 2>& out) {
    const auto* n = get(key);
    if (!n) return;
    const auto* a = n->as_array();
    if (!a || a->size() != 2) fail_key(key, "must be an array of 2 integers (pixels)");
    for (std::size_t i = 0; i < 2; ++i) {
      const auto* v = a->get(i)->as_integer();
      if (!v) fail_key(key, "must be an array of 2 integers (pixels)");
      out[i] = to_int(*v, key);
    }
  }
  template <class Enum, std::size_t N>
  void choice(std::string_view key, const std::array<std::string_view, N>& names, Enum& out) {
    const auto* n = get(key);
    if (!n) return;
    const auto* s = n->as_string();
    const auto e = s ? enum_from_name<Enum>(names, s->get()) : std::nullopt;
    if (!e) fail_key(key, "must be one of " + name_list(names) + (s ? " (got \"" + printable(s->get()) + "\")" : ""));
    out = *e;
  }
  // The tables of the array of tables at `key` ([[key]] in the file): none when absent.
  std::vector<const toml::table*> array_of_tables(std::string_view key) {
    std::vector<const toml::table*> tables;
    const auto* n = get(key);
    if (!n) return tables;
    const std::string hint = "must be an array of tables (write each " + std::string(key) + " as [[" +
                             std::string(key) + "]])";
    const auto* a = n->as_array();
    if (!a) fail_key(key, hint);
    for (const toml::node& element : *a) {
      tables.push_back(element.as_table());
      if (!tables.back()) fail_key(key, hint);
    }
    return tables;
  }
  // The sub-table at `key`, or null if absent.
  const toml::table* table(std::string_view key) {
    const auto* n = get(key);
    if (!n) return nullptr;
    const auto* t = n->as_table();
    if (!t) fail_key(key, "must be a table ([" + prefix_ + std::string(key) + "])");
    return t;
  }

  void finish() const {
    for (const auto& [key, node] : table_) {
      if (std::find(known_.begin(), known_.end(), key.str()) != known_.end()) continue;
      std::string valid;
      for (auto k : known_) valid.append(valid.empty() ? "" : ", ").append(k);
      fail_key(key.str(), "is not a known key (valid here: " + valid + ")");
    }
  }

  [[noreturn]] void fail_key(std::string_view key, const std::string& what) const {
    fail(name_, prefix_ + printable(key) + " " + what);
  }

 private:
  int to_int(const toml::value<int64_t>& i, std::string_view key) const {
    const int64_t v = i.get();
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
      fail_key(key, "is out of range (got " + std::to_string(v) + ")");
    return static_cast<int>(v);
  }
  double to_number(const toml::node& n, std::string_view key, const char* expected) const {
    if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
    if (const auto* f = n.as_floating_point()) return f->get();
    fail_key(key, std::string("must be ") + expected);
  }

  const toml::table& table_;
  std::string prefix_;
  const std::string& name_;
  std::vector<std::string_view> known_;  // the keys asked for so far (string literals), in the format's order
};

void read_camera(TableReader& top, Camera& c, const std::string& name) {
  const auto* t = top.table("camera");
  if (!t) return;
  TableReader r(*t, "camera.", name);
  r.vec3("eye", c.eye);
  r.vec3("target", c.target);
  r.vec3("up", c.up);
  r.number("fovy", c.fovy_degrees);
  r.number("near", c.near);
  r.number("far", c.far);
  r.finish();
}

void read_model(TableReader& object, const std::string& at, ModelTransform& m, const std::string& name) {
  const auto* t = object.table("model");
  if (!t) return;
  TableReader r(*t, at + "model.", name);
  r.vec3("scale", m.scale, true);
  r.vec3("rotate", m.rotate_degrees);
  r.vec3("translate", m.translate);
  r.finish();
}

void read_material(TableReader& object, const std::string& at, Material& m, const std::string& name) {
  const auto* t = object.table("material");
  if (!t) return;
  TableReader r(*t, at + "material.", name);
  r.vec3("ambient", m.ambient);
  r.vec3("diffuse", m.diffuse);
  r.vec3("specular", m.specular);
  r.integer("shininess", m.shininess);
  r.finish();
}

void read_texture(TableReader& object, const std::string& at, SceneTexture& texture, const std::string& name) {
  const auto* t = object.table("texture");
  if (!t) return;
  TableReader r(*t, at + "texture.", name);
  if (!t->contains("file")) r.fail_key("file", "is missing (the path of the baked texture this object draws with)");
  r.text("file", texture.file);
  if (texture.file.empty()) r.fail_key("file", "must not be empty");
  r.choice("filter", texture_filter_names, texture.filter);
  r.choice("wrap", texture_wrap_names, texture.wrap);
  r.boolean("mipmaps", texture.mipmaps);
  r.finish();
}

// An object's keys, from the top-level table of a one-mesh file (at = "") or from an [[object]] table.
SceneObject read_object(TableReader& r, const std::string& at, const std::string& name) {
  SceneObject o;
  r.text("mesh", o.mesh);
  if (o.mesh.empty()) r.fail_key("mesh", "must not be empty");
  r.choice("shading", shading_names, o.shading);
  r.choice("culling", culling_names, o.culling);
  r.number("spin_y", o.spin_y_degrees);
  read_model(r, at, o.model, name);
  read_material(r, at, o.material, name);
  read_texture(r, at, o.texture, name);
  return o;
}

// [[object]] tables, each with its own mesh.
std::vector<SceneObject> read_objects(TableReader& top, const std::string& name) {
  const std::vector<const toml::table*> tables = top.array_of_tables("object");
  if (tables.empty()) top.fail_key("object", "must hold at least one table (write each object as [[object]])");
  std::vector<SceneObject> objects;
  for (std::size_t i = 0; i < tables.size(); ++i) {
    const std::string at = object_prefix(i);
    if (!tables[i]->contains("mesh")) fail(name, at + "mesh is missing (the path of the mesh this object draws)");
    TableReader r(*tables[i], at, name);
    objects.push_back(read_object(r, at, name));
    r.finish();
  }
  return objects;
}

// [[text]] entries: a line of text over the frame each.
void read_texts(TableReader& top, std::vector<SceneText>& texts, const std::string& name) {
  const std::vector<const toml::table*> tables = top.array_of_tables("text");
  for (std::size_t i = 0; i < tables.size(); ++i) {
    TableReader r(*tables[i], "text[" + std::to_string(i) + "].", name);
    SceneText text;
    if (!tables[i]->contains("text")) r.fail_key("text", "is missing (the characters to draw)");
    r.text("text", text.text);
    r.pixel_position("position", text.position);
    r.vec3("color", text.color);
    r.integer("scale", text.scale);
    r.finish();
    texts.push_back(text);
  }
}

void read_lights(TableReader& top, std::vector<Light>& lights, const std::string& name) {
  const std::vector<const toml::table*> tables = top.array_of_tables("light");
  for (std::size_t i = 0; i < tables.size(); ++i) {
    TableReader r(*tables[i], "light[" + std::to_string(i) + "].", name);
    Light l;
    r.choice("type", light_kind_names, l.kind);
    r.vec3(l.kind == LightKind::directional ? "direction" : "position", l.vector);
    r.vec3("ambient", l.ambient);
    r.vec3("diffuse", l.diffuse);
    r.vec3("specular", l.specular);
    r.finish();
    lights.push_back(l);
  }
}

// A relative path made relative to base_dir (when given) instead; an empty one (no texture) stays empty.
void resolve_path(std::string& path, const std::string& base_dir) {
  const std::filesystem::path p(path);
  if (!base_dir.empty() && !path.empty() && p.is_relative())
    path = (std::filesystem::path(base_dir) / p).lexically_normal().string();
}

}  // namespace

std::string printable(std::string_view text) {
  constexpr std::size_t max_bytes = 60;
  return escaped(text.substr(0, max_bytes)) + (text.size() > max_bytes ? "..." : "");
}

Light default_light() {
  Light l;
  l.kind = LightKind::directional;
  l.vector = {1, 1, 1};
  l.ambient = {0.15, 0.15, 0.15};
  l.diffuse = {0.85, 0.85, 0.85};
  l.specular = {0, 0, 0};
  return l;
}

Scene default_scene() {
  Scene s;
  SceneObject& o = s.objects.at(0);
  o.model.translate = {0, 0, -3};
  o.material.ambient = {1, 0.75, 0.45};
  o.material.diffuse = {1, 0.75, 0.45};
  o.spin_y_degrees = 2;
  s.lights = {default_light()};
  return s;
}

void validate_scene(const Scene& s, const std::string& name) {
  const Validator v{name};
  v.int_range("width", s.width, 1, 4096);
  v.int_range("height", s.height, 1, 4096);
  v.colour("background", s.background);
  v.camera(s.camera, s.width, s.height);
  v.int_range("frames", s.frames, 1, 100000);
  if (s.objects.empty()) fail(name, "object: a scene draws at least one object");
  if (s.objects.size() > scene_max_objects)
    fail(name, "object: " + std::to_string(s.objects.size()) + " objects given, at most " +
                   std::to_string(scene_max_objects));
  for (std::size_t i = 0; i < s.objects.size(); ++i) v.object(object_key(s, i), s.objects[i], s.frames);
  if (s.lights.size() > scene_max_lights)
    fail(name,
         "light: " + std::to_string(s.lights.size()) + " lights given, at most " + std::to_string(scene_max_lights));
  for (std::size_t i = 0; i < s.lights.size(); ++i) v.light(s.lights[i], i);
  if (s.texts.size() > scene_max_texts)
    fail(name, "text: " + std::to_string(s.texts.size()) + " texts given, at most " + std::to_string(scene_max_texts));
  for (std::size_t i = 0; i < s.texts.size(); ++i) v.text(s.texts[i], i);
  if (!enum_from_name<int>(pixel_format_names, s.pixel_format))
    fail(name, "pixel_format must be one of " + name_list(pixel_format_names) + " (got \"" + printable(s.pixel_format) +
                   "\")");
  v.int_range("band_height", s.band_height, 0, s.height);
  if (!(s.render_scale >= 0.5 && s.render_scale <= 1))
    fail(name, "render_scale must be in [0.5, 1] (got " + format_number(s.render_scale) + ")");
  if (!enum_from_name<int>(upscale_filter_names, s.upscale_filter))
    fail(name, "upscale_filter must be one of " + name_list(upscale_filter_names) + " (got \"" +
                   printable(s.upscale_filter) + "\")");
  if (s.scratch != 0) v.int_range("scratch", s.scratch, int(min_streamed_scratch_bytes), 1 << 30);
}

std::string object_key(const Scene& scene, std::size_t i) {
  return scene.objects.size() == 1 ? std::string() : object_prefix(i);
}

double min_fovy_degrees(int width, int height) {
  const double tall = width > 0 && height > width ? double(height) / double(width) : 1.0;
  return std::max(0.01, 2 * std::atan(tall / scene_max_coordinate) * 180 / pi);
}

Scene parse_scene(std::string_view text, const std::string& name, const std::string& base_dir) {
  if (text.size() > scene_max_file_bytes) fail(name, "is larger than 1 MiB; not a scene file");
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos) fail(name, "is empty; a scene needs at least mesh");
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    fail(name, "TOML syntax error at line " + std::to_string(e.source().begin.line) + ", column " +
                   std::to_string(e.source().begin.column) + ": " + escaped(e.description()));
  }

  Scene s;
  TableReader top(root, "", name);
  const bool objects = root.contains("object");
  if (objects && root.contains("mesh"))
    fail(name, "mesh and [[object]] are both given: write the first object as an [[object]] too");
  if (!objects && !root.contains("mesh"))
    fail(name, "mesh is missing (the path of the .fxm mesh to draw, or [[object]] tables, each with its mesh)");
  s.objects = objects ? read_objects(top, name) : std::vector<SceneObject>{read_object(top, "", name)};
  top.integer("width", s.width);
  top.integer("height", s.height);
  top.vec3("background", s.background);
  top.text("pixel_format", s.pixel_format);
  top.boolean("dither", s.dither);
  top.integer("band_height", s.band_height);
  top.number("render_scale", s.render_scale);
  top.text("upscale_filter", s.upscale_filter);
  top.integer("scratch", s.scratch);
  top.integer("frames", s.frames);
  read_camera(top, s.camera, name);
  read_lights(top, s.lights, name);
  read_texts(top, s.texts, name);
  top.finish();
  if (s.lights.empty()) s.lights = {default_light()};

  // An [[object]] file's rules name its keys as written, object[i].model.scale, even when it lists one object.
  if (objects)
    for (std::size_t i = 0; i < s.objects.size(); ++i)
      Validator{name}.object(object_prefix(i), s.objects[i], s.frames);
  for (SceneObject& o : s.objects) {
    resolve_path(o.mesh, base_dir);
    resolve_path(o.texture.file, base_dir);
  }
  validate_scene(s, name);
  return s;
}

Scene load_scene(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail(path, "is a directory, not a scene file");
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!file) fail(path, std::string("cannot open: ") + std::strerror(errno));
  // Read at most one byte past the limit, so even an endless special file cannot make this allocate absurdly.
  std::string text;
  char chunk[65536];
  while (text.size() <= scene_max_file_bytes) {
    const std::size_t got = std::fread(chunk, 1, sizeof chunk, file.get());
    text.append(chunk, got);
    if (got < sizeof chunk) break;
  }
  if (std::ferror(file.get())) fail(path, std::string("cannot read: ") + std::strerror(errno));
  return parse_scene(text, path, std::filesystem::path(path).parent_path().string());
}

}  // namespace fixel::platform
