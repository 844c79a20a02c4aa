// SPDX-License-Identifier: MIT
// Scene files and command-line overrides: parsing, defaults, every validation rule, and overrides through CLI11.
#include <catch2/catch.hpp>

#include <CLI/CLI.hpp>

#include <unistd.h>  // symlink

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "scene_cli.h"
#include "scene_command.h"
#include "scene_file.h"
#include "scene_setup.h"
#include "temp_dir.h"
#include "texture_fixture.h"

using namespace fixel::platform;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
namespace fs = std::filesystem;
using fixel::test::TempDir;

namespace {

// Every field of a scene as text, so a comparison failure shows which field differs.
std::string describe(const Scene& s) {
  std::string out;
  const auto num = [&out](const char* key, double v) {
    char text[64];
    std::snprintf(text, sizeof text, "%s=%.17g\n", key, v);
    out += text;
  };
  const auto vec = [&num](const std::string& key, const Vec3d& v) {
    for (std::size_t i = 0; i < 3; ++i) num((key + "[" + std::to_string(i) + "]").c_str(), v[i]);
  };
  out += "pixel_format=" + s.pixel_format + "\n";
  num("width", s.width);
  num("height", s.height);
  vec("background", s.background);
  num("dither", s.dither);
  num("band_height", s.band_height);
  num("frames", s.frames);
  vec("eye", s.camera.eye);
  vec("target", s.camera.target);
  vec("up", s.camera.up);
  num("fovy", s.camera.fovy_degrees);
  num("near", s.camera.near);
  num("far", s.camera.far);
  num("objects", static_cast<double>(s.objects.size()));
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const SceneObject& o = s.objects[i];
    const std::string at = "object" + std::to_string(i) + ".";
    out += at + "mesh=" + o.mesh + "\n";
    num((at + "shading").c_str(), static_cast<double>(o.shading));
    num((at + "culling").c_str(), static_cast<double>(o.culling));
    num((at + "spin_y").c_str(), o.spin_y_degrees);
    vec(at + "scale", o.model.scale);
    vec(at + "rotate", o.model.rotate_degrees);
    vec(at + "translate", o.model.translate);
    vec(at + "material.ambient", o.material.ambient);
    vec(at + "material.diffuse", o.material.diffuse);
    vec(at + "material.specular", o.material.specular);
    num((at + "shininess").c_str(), o.material.shininess);
    out += at + "texture.file=" + o.texture.file + "\n";
    num((at + "texture.filter").c_str(), static_cast<double>(o.texture.filter));
    num((at + "texture.wrap").c_str(), static_cast<double>(o.texture.wrap));
    num((at + "texture.mipmaps").c_str(), o.texture.mipmaps);
  }
  num("lights", static_cast<double>(s.lights.size()));
  for (std::size_t i = 0; i < s.lights.size(); ++i) {
    const std::string l = "light" + std::to_string(i) + ".";
    num((l + "kind").c_str(), static_cast<double>(s.lights[i].kind));
    vec(l + "vector", s.lights[i].vector);
    vec(l + "ambient", s.lights[i].ambient);
    vec(l + "diffuse", s.lights[i].diffuse);
    vec(l + "specular", s.lights[i].specular);
  }
  return out;
}

// The message of the SceneError `f` throws; any other exception fails the test.
std::string scene_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(no SceneError thrown)";
}

const std::string file_name = "scenes/t.toml";

Scene parse(const std::string& text) { return parse_scene(text, file_name, ""); }

// The error of parsing `text` after a valid mesh line.
std::string error_of(const std::string& text) {
  return scene_error([&] { parse("mesh = \"m.fxm\"\n" + text); });
}

// `base` with the overrides of the command line `args` (program name not included) applied.
Scene override_scene(const Scene& base, std::vector<const char*> args) {
  CLI::App app{"test"};
  SceneOverrides o;
  add_scene_options(app, o);
  args.insert(args.begin(), "prog");
  app.parse(static_cast<int>(args.size()), args.data());
  return apply_overrides(base, o);
}

const char* const full_scene = R"(
mesh = "../meshes/cube.fxm"
width = 200
height = 100
background = [0.25, 0.5, 0.75]
shading = "flat"
culling = "none"
pixel_format = "xbgr8888"
dither = true
band_height = 16
frames = 12
spin_y = 7.5

[camera]
eye = [1, 2, 3]
target = [0.5, -0.5, 0]
up = [0, 0, 1]
fovy = 45
near = 0.5
far = 50.0

[model]
scale = [2, 3, 4]
rotate = [10, 20, 30]
translate = [-1, -2, -3]

[material]
ambient = [0.1, 0.2, 0.3]
diffuse = [0.4, 0.5, 0.6]
specular = [0.7, 0.8, 0.9]
shininess = 100

[[light]]
type = "point"
position = [5, 6, 7]
ambient = [0.01, 0.02, 0.03]
diffuse = [0.2, 0.3, 0.4]
specular = [1, 1, 1]

[[light]]
direction = [0, -1, 0]
)";

}  // namespace

TEST_CASE("a scene with every key is read exactly") {
  const Scene s = parse_scene(full_scene, file_name, "scenes");
  CHECK(s.objects[0].mesh == "meshes/cube.fxm");  // resolved against base_dir and normalized
  CHECK(s.width == 200);
  CHECK(s.height == 100);
  CHECK(s.background == Rgb{0.25, 0.5, 0.75});
  CHECK(s.objects[0].shading == Shading::flat);
  CHECK(s.objects[0].culling == Culling::none);
  CHECK(s.pixel_format == "xbgr8888");
  CHECK(s.dither);
  CHECK(s.band_height == 16);
  CHECK(s.frames == 12);
  CHECK(s.objects[0].spin_y_degrees == 7.5);
  CHECK(s.camera.eye == Vec3d{1, 2, 3});
  CHECK(s.camera.target == Vec3d{0.5, -0.5, 0});
  CHECK(s.camera.up == Vec3d{0, 0, 1});
  CHECK(s.camera.fovy_degrees == 45);
  CHECK(s.camera.near == 0.5);
  CHECK(s.camera.far == 50);
  CHECK(s.objects[0].model.scale == Vec3d{2, 3, 4});
  CHECK(s.objects[0].model.rotate_degrees == Vec3d{10, 20, 30});
  CHECK(s.objects[0].model.translate == Vec3d{-1, -2, -3});
  CHECK(s.objects[0].material.ambient == Rgb{0.1, 0.2, 0.3});
  CHECK(s.objects[0].material.diffuse == Rgb{0.4, 0.5, 0.6});
  CHECK(s.objects[0].material.specular == Rgb{0.7, 0.8, 0.9});
  CHECK(s.objects[0].material.shininess == 100);
  REQUIRE(s.lights.size() == 2);
  CHECK(s.lights[0].kind == LightKind::point);
  CHECK(s.lights[0].vector == Vec3d{5, 6, 7});
  CHECK(s.lights[0].ambient == Rgb{0.01, 0.02, 0.03});
  CHECK(s.lights[0].diffuse == Rgb{0.2, 0.3, 0.4});
  CHECK(s.lights[0].specular == Rgb{1, 1, 1});
  // The second light gives only a direction: the type and colours are scene.h's Light defaults.
  const Light d;
  CHECK(s.lights[1].kind == LightKind::directional);
  CHECK(s.lights[1].vector == Vec3d{0, -1, 0});
  CHECK(s.lights[1].ambient == d.ambient);
  CHECK(s.lights[1].diffuse == d.diffuse);
  CHECK(s.lights[1].specular == d.specular);
}

TEST_CASE("missing keys keep the defaults of scene.h, and a scene without lights gets the default light") {
  const Scene s = parse("mesh = \"m.fxm\"");
  Scene expected;
  expected.objects[0].mesh = "m.fxm";
  expected.lights = {default_light()};
  CHECK(describe(s) == describe(expected));

  const Light l = default_light();
  CHECK(l.kind == LightKind::directional);
  CHECK(l.vector == Vec3d{1, 1, 1});
  CHECK(l.ambient == Rgb{0.15, 0.15, 0.15});
  CHECK(l.diffuse == Rgb{0.85, 0.85, 0.85});
  CHECK(l.specular == Rgb{0, 0, 0});
}

TEST_CASE("a single number scales all three axes, and integers are accepted as numbers") {
  const Scene s = parse("mesh = \"m.fxm\"\nspin_y = 3\n[model]\nscale = 2\n[camera]\nfovy = 90\nfar = 20\n");
  CHECK(s.objects[0].model.scale == Vec3d{2, 2, 2});
  CHECK(s.objects[0].spin_y_degrees == 3);
  CHECK(s.camera.fovy_degrees == 90);
  CHECK(s.camera.far == 20);
}

TEST_CASE("mesh paths: relative ones are resolved against the scene's folder, absolute ones kept") {
  TempDir dir;
  // The mesh does not exist: the parser only resolves the path, it never opens the mesh.
  const auto relative = dir.write("scenes/a.toml", "mesh = \"../meshes/x.fxm\"");
  CHECK(fs::path(load_scene(relative).objects[0].mesh) == fs::path(dir.file("meshes/x.fxm")));
  const auto absolute = dir.write("b.toml", "mesh = \"/abs/m.fxm\"");
  CHECK(load_scene(absolute).objects[0].mesh == "/abs/m.fxm");
  CHECK(parse("mesh = \"sub/m.fxm\"").objects[0].mesh == "sub/m.fxm");  // no base_dir: left as written
}

TEST_CASE("the shipped demo scene is valid: three textured objects of meshes/, two lights, a text line, moving") {
  const Scene s = load_scene(FIXEL_SOURCE_DIR "/scenes/demo.toml");
  const fs::path meshes = fs::path(FIXEL_SOURCE_DIR "/meshes").lexically_normal();
  const char* const mesh_names[] = {"floor.fxm", "uv-sphere.fxm", "cube.fxm"};
  REQUIRE(s.objects.size() == std::size(mesh_names));
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const SceneObject& o = s.objects[i];
    CHECK(fs::path(o.mesh).lexically_normal() == meshes / mesh_names[i]);
    CHECK(fs::path(o.texture.file).lexically_normal().parent_path() == meshes);
    CHECK(fs::is_regular_file(o.mesh));  // the files it names are there: the package and the emulated board copy them
    CHECK(fs::is_regular_file(o.texture.file));
  }
  CHECK(s.lights.size() == 2);
  CHECK(s.texts.size() == 1);
  // Successive frames differ: the emulated board's test tells frame N-1 from N-2.
  CHECK(s.frames > 1);
  CHECK(std::any_of(s.objects.begin(), s.objects.end(), [](const SceneObject& o) { return o.spin_y_degrees != 0; }));
}

TEST_CASE("each broken rule is a SceneError naming the file and the key") {
  struct Case {
    const char* text;
    const char* key;  // must appear in the message
  };
  const Case cases[] = {
      {"width = 0", "width"},
      {"width = 4097", "width"},
      {"width = 1.5", "width"},
      {"width = 99999999999", "width"},
      {"height = 0", "height"},
      {"height = 5000", "height"},
      {"background = [1.5, 0, 0]", "background"},
      {"background = [0, -0.1, 0]", "background"},
      {"background = [0, 0]", "background"},
      {"background = \"red\"", "background"},
      {"background = [nan, 0, 0]", "background"},
      {"background = [0, inf, 0]", "background"},
      {"background = [0, \"x\", 0]", "background"},
      {"shading = \"gourad\"", "shading"},
      {"shading = 1", "shading"},
      {"culling = \"both\"", "culling"},
      {"pixel_format = \"rgb555\"", "pixel_format"},
      {"pixel_format = 565", "pixel_format"},
      {"dither = 1", "dither"},
      {"band_height = -1", "band_height"},
      {"band_height = 241", "band_height"},
      {"height = 50\nband_height = 51", "band_height"},
      {"frames = 0", "frames"},
      {"frames = 100001", "frames"},
      {"spin_y = inf", "spin_y"},
      {"spin_y = \"fast\"", "spin_y"},
      {"[camera]\nfovy = 0", "camera.fovy"},
      {"[camera]\nfovy = 180", "camera.fovy"},
      {"[camera]\nfovy = -10", "camera.fovy"},
      {"[camera]\nfovy = nan", "camera.fovy"},
      {"[camera]\nnear = 0", "camera.near"},
      {"[camera]\nnear = -1", "camera.near"},
      {"[camera]\nnear = \"1\"", "camera.near"},
      {"[camera]\nfar = 1", "camera.far"},
      {"[camera]\nnear = 2\nfar = 1.5", "camera.far"},
      {"[camera]\nnear = 0.001\nfar = 10000", "camera.far"},
      {"[camera]\nup = [0, 0, 0]", "camera.up"},
      {"[camera]\nup = [0, 0, 3]", "camera.up"},  // parallel to the default view direction (0, 0, -1)
      {"[camera]\neye = [1, 2, 3]\ntarget = [1, 2, 3]", "camera.target"},
      {"[camera]\neye = [0, 0, inf]", "camera.eye"},
      {"[camera]\ntarget = [0, 0]", "camera.target"},
      {"[model]\nscale = [1, 0, 1]", "model.scale"},
      {"[model]\nscale = 0", "model.scale"},
      {"[model]\nscale = \"big\"", "model.scale"},
      {"[model]\nrotate = [0, nan, 0]", "model.rotate"},
      {"[model]\ntranslate = [0, 0, -inf]", "model.translate"},
      {"[material]\nshininess = 16.5", "material.shininess"},
      {"[material]\nshininess = -1", "material.shininess"},
      {"[material]\nshininess = 1025", "material.shininess"},
      {"[material]\ndiffuse = [0, 2, 0]", "material.diffuse"},
      {"[material]\nambient = [0, 0, -1]", "material.ambient"},
      {"[material]\nspecular = [0, 0, 1.01]", "material.specular"},
      {"[[light]]\n[[light]]\n[[light]]\n[[light]]\n[[light]]", "light"},
      {"[[light]]\ndirection = [0, 0, 0]", "light[0].direction"},
      {"[[light]]\ntype = \"spot\"", "light[0].type"},
      {"[[light]]\n[[light]]\nambient = [0, 0, 2]", "light[1].ambient"},
      {"[[light]]\ntype = \"point\"\nposition = [nan, 0, 0]", "light[0].position"},
      {"[[light]]\ndiffuse = [1, 1]", "light[0].diffuse"},
      {"[light]\ntype = \"point\"", "light"},
      {"light = [1, 2]", "light"},
      {"camera = 5", "camera"},
      {"[model]\n[model.extra]\nx = 1", "model.extra"},
  };
  for (const auto& c : cases) {
    INFO(c.text);
    CHECK_THAT(error_of(c.text), StartsWith(file_name + ": ") && Contains(c.key));
  }
}

// full_scene's object written as an [[object]] table, and a second object after it.
const char* const two_objects = R"(
width = 200
height = 100

[[object]]
mesh = "../meshes/cube.fxm"
shading = "flat"
culling = "none"
spin_y = 7.5
[object.model]
scale = [2, 3, 4]
rotate = [10, 20, 30]
translate = [-1, -2, -3]
[object.material]
ambient = [0.1, 0.2, 0.3]
diffuse = [0.4, 0.5, 0.6]
specular = [0.7, 0.8, 0.9]
shininess = 100

[[object]]
mesh = "/abs/torus.fxm"
[object.model]
translate = [0, 0, -5]
)";

TEST_CASE("object tables hold each object's keys in file order, and a one-mesh file is one object") {
  const Scene s = parse_scene(two_objects, file_name, "scenes");
  REQUIRE(s.objects.size() == 2);
  const Scene one = parse_scene(full_scene, file_name, "scenes");
  REQUIRE(one.objects.size() == 1);
  const SceneObject &a = s.objects[0], &b = s.objects[1];
  // The first object is exactly full_scene's top-level one.
  Scene first = s;
  first.objects.resize(1);
  Scene top = one;
  top.width = first.width, top.height = first.height;
  top.camera = first.camera, top.lights = first.lights, top.background = first.background;
  top.pixel_format = first.pixel_format, top.dither = first.dither, top.band_height = first.band_height;
  top.frames = first.frames;
  CHECK(describe(first) == describe(top));
  CHECK(a.mesh == fs::path("scenes/../meshes/cube.fxm").lexically_normal().string());
  // The second keeps scene.h's defaults but for what it sets, and an absolute path.
  const SceneObject defaults;
  CHECK(b.mesh == "/abs/torus.fxm");
  CHECK(b.shading == defaults.shading);
  CHECK(b.model.translate == Vec3d{0, 0, -5});
  CHECK(b.model.scale == defaults.model.scale);
  CHECK(b.material.diffuse == defaults.material.diffuse);
}

TEST_CASE("object errors name the object and the key") {
  const std::string object = "[[object]]\nmesh = \"a.fxm\"\n";
  struct Case {
    std::string text;
    const char* key;  // must appear in the message
  };
  const Case cases[] = {
      {"mesh = \"a.fxm\"\n" + object, "[[object]]"},  // both forms
      {"width = 10\n[[object]]\nshading = \"flat\"", "object[0].mesh"},
      {object + "[[object]]\nmesh = \"\"", "object[1].mesh"},
      {object + "[[object]]\nmesh = 3", "object[1].mesh"},
      {object + "colour = [0, 0, 0]", "object[0].colour"},
      {"shading = \"flat\"\n" + object, "shading"},  // an object's key at the top level of an [[object]] file
      {object + "[object.model]\nscale = 0", "object[0].model.scale"},
      {object + object + "[object.model]\nrotation = [0, 0, 0]", "object[1].model.rotation"},
      {object + object + "[object.material]\nshininess = 2000", "object[1].material.shininess"},
      {object + object + "[object.material]\ndiffuse = [0, 2, 0]", "object[1].material.diffuse"},
      {object + "spin_y = inf", "object[0].spin_y"},
      {object + "shading = \"gourad\"", "object[0].shading"},
      {"object = 5", "object"},
      {"[object]\nmesh = \"a.fxm\"", "object"},
      {"object = []", "object"},
  };
  for (const auto& c : cases) {
    INFO(c.text);
    CHECK_THAT(scene_error([&] { parse(c.text); }), StartsWith(file_name + ": ") && Contains(c.key));
  }
  std::string many;
  for (std::size_t i = 0; i <= scene_max_objects; ++i) many += object;
  CHECK_THAT(scene_error([&] { parse(many); }),
             Contains(std::to_string(scene_max_objects + 1) + " objects given, at most " +
                      std::to_string(scene_max_objects)));
  std::string most;
  for (std::size_t i = 0; i < scene_max_objects; ++i) most += object;
  CHECK(parse(most).objects.size() == scene_max_objects);
}

TEST_CASE("an object's override sets it in every object") {
  const Scene base = parse_scene(two_objects, file_name, "");
  const Scene s = override_scene(base, {"--shading", "phong", "--translate", "1,2,3", "--shininess", "7"});
  for (const SceneObject& o : s.objects) {
    CHECK(o.shading == Shading::phong);
    CHECK(o.model.translate == Vec3d{1, 2, 3});
    CHECK(o.material.shininess == 7);
  }
  CHECK(s.objects[0].model.scale == base.objects[0].model.scale);  // what was not given stays each object's own
  CHECK(s.objects[1].model.scale == base.objects[1].model.scale);
}

TEST_CASE("an object's texture table: its keys, defaults and path, in both forms") {
  const Scene top = parse_scene("mesh = \"m.fxm\"\n[texture]\nfile = \"../t/brick.fxt\"\nfilter = \"nearest\"\n"
                                "wrap = \"clamp\"\nmipmaps = false\n",
                                file_name, "scenes");
  const SceneTexture& t = top.objects[0].texture;
  CHECK(t.file == "t/brick.fxt");  // resolved against base_dir as the mesh path is
  CHECK(t.filter == fixel::TextureFilter::nearest);
  CHECK(t.wrap == fixel::TextureWrap::clamp);
  CHECK_FALSE(t.mipmaps);

  const Scene objects = parse_scene(std::string(two_objects) + "[object.texture]\nfile = \"/abs/t.fxt\"\n", file_name,
                                    "scenes");
  CHECK(objects.objects[0].texture.file.empty());  // untextured
  const SceneTexture& second = objects.objects[1].texture;
  const SceneTexture defaults;
  CHECK(second.file == "/abs/t.fxt");
  CHECK(second.filter == defaults.filter);
  CHECK(second.wrap == defaults.wrap);
  CHECK(second.mipmaps == defaults.mipmaps);
  CHECK(defaults.filter == fixel::TextureFilter::bilinear);
  CHECK(defaults.wrap == fixel::TextureWrap::repeat);
  CHECK(defaults.mipmaps);
  CHECK(parse("mesh = \"m.fxm\"\n[texture]\nfile = \"sub/t.fxt\"").objects[0].texture.file == "sub/t.fxt");
}

TEST_CASE("texture errors name the object and the key") {
  const std::string object = "[[object]]\nmesh = \"a.fxm\"\n";
  const std::string texture = object + "[object.texture]\nfile = \"t.fxt\"\n";
  struct Case {
    std::string text;
    const char* message;  // must appear in it
  };
  const Case cases[] = {
      {texture + "filter = \"trilinear\"", "object[0].texture.filter must be one of nearest | bilinear (got \"trilinear\")"},
      {texture + "filter = 1", "object[0].texture.filter must be one of nearest | bilinear"},
      {object + texture + "wrap = \"mirror\"", "object[1].texture.wrap must be one of repeat | clamp (got \"mirror\")"},
      {texture + "mipmaps = 1", "object[0].texture.mipmaps must be true or false"},
      {texture + "mipmaps = \"yes\"", "object[0].texture.mipmaps must be true or false"},
      {object + "[object.texture]\nfilter = \"nearest\"", "object[0].texture.file is missing"},
      {object + "[object.texture]\nfile = \"\"", "object[0].texture.file must not be empty"},
      {object + "[object.texture]\nfile = 3", "object[0].texture.file must be a string"},
      {texture + "filtr = \"nearest\"", "object[0].texture.filtr is not a known key (valid here: file, filter, wrap, mipmaps)"},
      {object + "texture = \"t.fxt\"", "object[0].texture must be a table ([object[0].texture])"},
      {"mesh = \"a.fxm\"\n[texture]\nwrap = \"clamp\"", "texture.file is missing"},
      {"mesh = \"a.fxm\"\n[texture]\nfile = \"t.fxt\"\nfilter = \"linear\"", "texture.filter must be one of"},
  };
  for (const auto& c : cases) {
    INFO(c.text);
    CHECK_THAT(scene_error([&] { parse(c.text); }), StartsWith(file_name + ": ") && Contains(c.message));
  }
}

TEST_CASE("each textured object's texture file is read and validated, after its mesh is checked for coordinates") {
  TempDir dir;
  const fixel::test::TestTexture texture = fixel::test::make_texture(1, 0, fixel::TexelFormat::rgb565, {{1, 2}});
  const std::string bytes(reinterpret_cast<const char*>(texture.words.data()), texture.words.size() * 4);
  dir.write("t.fxt", bytes);
  dir.write("bad.fxt", bytes.substr(0, bytes.size() - 4));
  Scene scene = parse_scene(two_objects, file_name, "");
  scene.objects[0].mesh = FIXEL_SOURCE_DIR "/meshes/cube.fxm";   // with texture coordinates
  scene.objects[1].mesh = FIXEL_SOURCE_DIR "/meshes/torus.fxm";  // without
  const std::vector<fixel::host::SceneMesh> meshes = fixel::host::load_scene_meshes(scene);
  const std::vector<fixel::host::SceneTexture> none = fixel::host::load_scene_textures(scene, meshes, "s.toml");
  CHECK(texture_views(none) == std::vector<const fixel::TextureView*>{nullptr, nullptr});
  scene.objects[0].texture.file = dir.file("t.fxt");
  const std::vector<fixel::host::SceneTexture> one = fixel::host::load_scene_textures(scene, meshes, "s.toml");
  REQUIRE(one[0].has_value());
  CHECK_FALSE(one[1].has_value());
  CHECK(one[0]->view().header->width_bits == 1);
  CHECK(one[0]->view().levels[0][0] == 1);
  scene.objects[0].texture.file = dir.file("bad.fxt");
  CHECK_THROWS_WITH(fixel::host::load_scene_textures(scene, meshes, "s.toml"),
                    dir.file("bad.fxt") + ": size in header differs from the data's size");
  scene.objects[0].texture.file = dir.file("t.fxt");
  scene.objects[1].texture.file = dir.file("t.fxt");
  CHECK_THROWS_WITH(fixel::host::load_scene_textures(scene, meshes, "s.toml"),
                    StartsWith("s.toml: object[1].texture.file") && Contains("has none"));
}

TEST_CASE("invalid names list the valid ones") {
  CHECK_THAT(error_of("shading = \"gourad\""), Contains("flat | gouraud | phong"));
  CHECK_THAT(error_of("culling = \"both\""), Contains("back | front | none"));
  CHECK_THAT(error_of("pixel_format = \"rgb555\""), Contains("rgb565_be") && Contains("xbgr8888"));
  CHECK_THAT(error_of("[[light]]\ntype = \"spot\""), Contains("directional | point"));
}

TEST_CASE("the mesh key is required, a string, and not empty") {
  CHECK_THAT(scene_error([] { parse("width = 10"); }), StartsWith(file_name + ": ") && Contains("mesh"));
  CHECK_THAT(scene_error([] { parse("mesh = 5"); }), StartsWith(file_name + ": ") && Contains("mesh"));
  CHECK_THAT(scene_error([] { parse("mesh = \"\""); }), StartsWith(file_name + ": ") && Contains("mesh"));
}

TEST_CASE("unknown keys are rejected in every table, with the valid keys listed") {
  struct Case {
    const char* text;
    const char* key;
  };
  const Case cases[] = {
      {"colour = [0, 0, 0]", "colour"},
      {"[camera]\nfovx = 60", "camera.fovx"},
      {"[model]\nrotation = [0, 0, 0]", "model.rotation"},
      {"[material]\nshine = 3", "material.shine"},
      {"[[light]]\ndir = [1, 0, 0]", "light[0].dir"},
      {"[[light]]\nposition = [1, 0, 0]", "light[0].position"},  // a directional light has a direction
      {"[[light]]\ntype = \"point\"\ndirection = [1, 0, 0]", "light[0].direction"},
      {"[lights]\ntype = \"point\"", "lights"},
  };
  for (const auto& c : cases) {
    INFO(c.text);
    CHECK_THAT(error_of(c.text), StartsWith(file_name + ": ") && Contains(c.key) && Contains("not a known key"));
  }
  CHECK_THAT(error_of("[camera]\nfovx = 60"), Contains("fovy"));  // the list of valid keys helps fix the typo
}

TEST_CASE("text quoted from the file is kept to one short line") {
  const auto key = error_of(R"("bad\nkey" = 1)");
  CHECK_THAT(key, Contains("bad\\x0akey"));
  CHECK(key.find('\n') == std::string::npos);
  const auto value = error_of("shading = \"" + std::string(1000, 'x') + "\"");
  CHECK_THAT(value, Contains("..."));
  CHECK(value.size() < 200);
}

TEST_CASE("a TOML syntax error gives its line and column") {
  const auto message = scene_error([] { parse("mesh = \"m.fxm\"\nwidth = = 3\n"); });
  CHECK_THAT(message, StartsWith(file_name + ": ") && Contains("line 2") && Contains("column"));
  CHECK_THAT(scene_error([] { parse("mesh = \"m.fxm\"\nmesh = \"n.fxm\"\n"); }), Contains("line 2"));
  CHECK_THAT(scene_error([] { parse("mesh = \"\xff\"\n"); }), StartsWith(file_name + ": "));
}

TEST_CASE("empty, oversized, missing and directory scene files") {
  TempDir dir;
  CHECK_THAT(scene_error([] { parse(""); }), StartsWith(file_name + ": ") && Contains("empty"));
  CHECK_THAT(scene_error([] { parse(" \n\t\n"); }), Contains("empty"));

  const auto empty = dir.write("empty.toml", "");
  CHECK_THAT(scene_error([&] { load_scene(empty); }), StartsWith(empty + ": ") && Contains("empty"));

  // Over 1 MiB, even though it is valid TOML.
  const std::string big = "mesh = \"m.fxm\"\n" + std::string(scene_max_file_bytes, '#') + "\n";
  CHECK_THAT(scene_error([&] { parse(big); }), Contains("1 MiB"));
  const auto big_file = dir.write("big.toml", big);
  CHECK_THAT(scene_error([&] { load_scene(big_file); }), StartsWith(big_file + ": ") && Contains("1 MiB"));

  const auto missing = dir.file("missing.toml");
  CHECK_THAT(scene_error([&] { load_scene(missing); }), StartsWith(missing + ": ") && Contains("cannot open"));
  const auto folder = dir.path;
  CHECK_THAT(scene_error([&] { load_scene(folder); }), StartsWith(folder + ": ") && Contains("directory"));

  const auto syntax = dir.write("syntax.toml", "mesh = \"m.fxm\"\n[camera\n");
  CHECK_THAT(scene_error([&] { load_scene(syntax); }), StartsWith(syntax + ": ") && Contains("line 2"));
}

TEST_CASE("default_scene is valid and is the documented scene") {
  const Scene s = default_scene();
  REQUIRE_NOTHROW(validate_scene(s, "default"));
  CHECK(s.objects[0].mesh.empty());
  CHECK(s.camera.eye == Vec3d{0, 0, 0});
  CHECK(s.camera.target == Vec3d{0, 0, -1});
  CHECK(s.objects[0].model.translate == Vec3d{0, 0, -3});
  CHECK(s.objects[0].shading == Shading::gouraud);
  CHECK(s.pixel_format == "rgb565");
  CHECK(s.width == 320);
  CHECK(s.height == 240);
  REQUIRE(s.lights.size() == 1);
  const Light l = default_light();
  CHECK(s.lights[0].kind == l.kind);
  CHECK(s.lights[0].vector == l.vector);
  CHECK(s.lights[0].ambient == l.ambient);
  CHECK(s.lights[0].diffuse == l.diffuse);
  CHECK(s.lights[0].specular == l.specular);
  CHECK(s.camera.near == 1);
  CHECK(s.camera.far == 10);
  CHECK(s.camera.fovy_degrees == 60);
  CHECK(s.objects[0].material.ambient == Rgb{1, 0.75, 0.45});
  CHECK(s.objects[0].material.diffuse == Rgb{1, 0.75, 0.45});
  CHECK(s.objects[0].spin_y_degrees == 2);
}

TEST_CASE("overrides change exactly the fields given") {
  const Scene base = parse_scene(full_scene, file_name, "scenes");
  {
    Scene expected = base;
    expected.camera.eye = {1, 2, 4};
    expected.objects[0].shading = Shading::phong;
    CHECK(describe(override_scene(base, {"--eye", "1,2,4", "--shading", "phong"})) == describe(expected));
  }
  {
    Scene expected = base;
    expected.camera.eye = {-1, -2, 3};
    expected.objects[0].model.translate = {-0.5, 0, 0};
    CHECK(describe(override_scene(base, {"--eye", "-1,-2,3", "--translate=-0.5,0,0"})) == describe(expected));
  }
  CHECK(describe(override_scene(base, {})) == describe(base));
  CHECK_FALSE(override_scene(base, {"--no-dither"}).dither);
  CHECK(override_scene(default_scene(), {"--dither"}).dither);
}

TEST_CASE("every scene value can be set on the command line") {
  const Scene s = override_scene(default_scene(),
                                 {"--mesh", "a/b.fxm", "--width", "64", "--height", "48", "--background", "0.1,0.2,0.3",
                                  "--shading", "flat", "--culling", "front", "--pixel-format", "bgr888", "--dither",
                                  "--band-height", "8", "--frames", "5", "--spin-y", "-3.5", "--eye", "0,1,2",
                                  "--target", "0,0,-5", "--up", "1,0,0", "--fovy", "30", "--near", "0.25", "--far",
                                  "100", "--scale", "3", "--rotate", "1,2,3", "--translate", "4,5,6", "--ambient",
                                  "0.1,0.1,0.2", "--diffuse", "0.3,0.3,0.4", "--specular", "0.5,0.5,0.6",
                                  "--shininess", "64", "--light", "point:1,2,3", "--light",
                                  "directional:0,1,0:0.1,0.2,0.3:0.4,0.5,0.6:0.7,0.8,0.9"});
  Scene expected;
  expected.objects[0].mesh = "a/b.fxm";
  expected.width = 64;
  expected.height = 48;
  expected.background = {0.1, 0.2, 0.3};
  expected.objects[0].shading = Shading::flat;
  expected.objects[0].culling = Culling::front;
  expected.pixel_format = "bgr888";
  expected.dither = true;
  expected.band_height = 8;
  expected.frames = 5;
  expected.objects[0].spin_y_degrees = -3.5;
  expected.camera = {{0, 1, 2}, {0, 0, -5}, {1, 0, 0}, 30, 0.25, 100};
  expected.objects[0].model = {{3, 3, 3}, {1, 2, 3}, {4, 5, 6}};
  expected.objects[0].material = {{0.1, 0.1, 0.2}, {0.3, 0.3, 0.4}, {0.5, 0.5, 0.6}, 64};
  Light point;
  point.kind = LightKind::point;
  point.vector = {1, 2, 3};
  const Light directional{LightKind::directional, {0, 1, 0}, {0.1, 0.2, 0.3}, {0.4, 0.5, 0.6}, {0.7, 0.8, 0.9}};
  expected.lights = {point, directional};
  CHECK(describe(s) == describe(expected));
}

TEST_CASE("malformed override values are CLI11 parse errors") {
  const std::vector<std::vector<const char*>> bad = {
      {"--eye", "1,2"},          {"--eye", "1,2,3,4"},        {"--eye", "1,x,3"},
      {"--background", ""},      {"--scale", "1,2"},          {"--shading", "gourad"},
      {"--culling", "both"},     {"--pixel-format", "rgb555"}, {"--width", "2.5"},
      {"--shininess", "big"},    {"--mesh", ""},              {"--light", "spot:1,1,1"},
      {"--light", "directional:1,1"}, {"--light", "point:1,2,3:0,0,0"}, {"--near", "abc"},
  };
  for (const auto& args : bad) {
    INFO(args[0] << " " << args[1]);
    CHECK_THROWS_AS(override_scene(default_scene(), args), CLI::ParseError);
  }
}

TEST_CASE("overrides are validated with the scene rules") {
  struct Case {
    std::vector<const char*> args;
    const char* key;
  };
  const std::vector<Case> cases = {
      {{"--near", "0"}, "camera.near"},
      {{"--near", "nan"}, "camera.near"},
      {{"--near", "20"}, "camera.far"},  // the default far is 10
      {{"--far", "1e7"}, "camera.far"},
      {{"--fovy", "180"}, "camera.fovy"},
      {{"--width", "5000"}, "width"},
      {{"--height", "0"}, "height"},
      {{"--band-height", "300"}, "band_height"},
      {{"--frames", "0"}, "frames"},
      {{"--shininess", "2000"}, "material.shininess"},
      {{"--background", "2,0,0"}, "background"},
      {{"--specular", "0,0,-1"}, "material.specular"},
      {{"--scale", "0"}, "model.scale"},
      {{"--eye", "0,0,-1"}, "camera.target"},  // the default target
      {{"--up", "0,0,5"}, "camera.up"},
      {{"--up", "0,0,0"}, "camera.up"},
      {{"--spin-y", "inf"}, "spin_y"},
      {{"--light", "directional:0,0,0"}, "light[0].direction"},
      {{"--light", "point:0,0,0:0,0,0:1,1,2:0,0,0"}, "light[0].diffuse"},
      {{"--light", "point:1,1,1", "--light", "point:1,1,1", "--light", "point:1,1,1", "--light", "point:1,1,1",
        "--light", "point:1,1,1"},
       "light"},
  };
  for (const auto& c : cases) {
    INFO(c.args[0] << " " << c.args[1]);
    CHECK_THAT(scene_error([&] { override_scene(default_scene(), c.args); }),
               StartsWith("command line: ") && Contains(c.key));
  }
}

TEST_CASE("the option group is registered with help for every option") {
  CLI::App app{"test"};
  SceneOverrides o;
  add_scene_options(app, o);
  const std::string help = app.help();
  for (const char* flag : {"--mesh", "--width", "--height", "--background", "--shading", "--culling",
                           "--pixel-format", "--dither", "--band-height", "--frames", "--spin-y", "--eye", "--target",
                           "--up", "--fovy", "--near", "--far", "--scale", "--rotate", "--translate", "--ambient",
                           "--diffuse", "--specular", "--shininess", "--light"}) {
    INFO(flag);
    CHECK_THAT(help, Contains(flag));
  }
  CHECK_THAT(help, Contains("Scene overrides") && Contains("camera.near, default 1]") && Contains("degrees"));
}

TEST_CASE("vector and colour overrides: their syntax and default in the help, the syntax in the error") {
  CLI::App app{"test"};
  SceneOverrides o;
  add_scene_options(app, o);
  const std::string help = app.help();
  const Scene d, b = default_scene();  // a scene file's defaults, and the built-in scene's
  const auto text = [](const Vec3d& v) {
    char t[64];
    std::snprintf(t, sizeof t, "%g,%g,%g", v[0], v[1], v[2]);
    return std::string(t);
  };
  struct Case {
    const char* flag;
    const char* syntax;
    const char* key;
    Vec3d default_value;
    Vec3d built_in;
  };
  const Case cases[] = {
      {"--background", "R,G,B", "background", d.background, b.background},
      {"--eye", "X,Y,Z", "camera.eye", d.camera.eye, b.camera.eye},
      {"--target", "X,Y,Z", "camera.target", d.camera.target, b.camera.target},
      {"--up", "X,Y,Z", "camera.up", d.camera.up, b.camera.up},
      {"--rotate", "X,Y,Z", "model.rotate", d.objects[0].model.rotate_degrees, b.objects[0].model.rotate_degrees},
      {"--translate", "X,Y,Z", "model.translate", d.objects[0].model.translate, b.objects[0].model.translate},
      {"--ambient", "R,G,B", "material.ambient", d.objects[0].material.ambient, b.objects[0].material.ambient},
      {"--diffuse", "R,G,B", "material.diffuse", d.objects[0].material.diffuse, b.objects[0].material.diffuse},
      {"--specular", "R,G,B", "material.specular", d.objects[0].material.specular, b.objects[0].material.specular},
  };
  for (const Case& c : cases) {
    INFO(c.flag);
    const size_t at = help.find(std::string(c.flag) + " " + c.syntax + " ");
    REQUIRE(at != std::string::npos);
    const std::string line = help.substr(at, help.find('\n', at) - at);
    const std::string built_in =
        text(c.built_in) == text(c.default_value) ? "" : "; without a scene file " + text(c.built_in);
    CHECK_THAT(line, Contains("[" + std::string(c.key) + ", default " + text(c.default_value) + built_in + "]"));
    std::string message;
    try {
      override_scene(default_scene(), {c.flag, "1,2"});
    } catch (const CLI::ParseError& e) {
      message = e.what();
    }
    CHECK_THAT(message, Contains(std::string("expected three numbers ") + c.syntax + ", got \"1,2\""));
  }
}

TEST_CASE("values the fixed-point setup cannot hold are refused at load, naming the key and the range") {
  struct Case {
    const char* text;
    const char* key;
    const char* range;  // must appear in the message too
  };
  const Case cases[] = {
      {"[camera]\nfovy = 1e-300", "camera.fovy", "[0.01, 179]"},  // rounded to a zero angle: "bad camera" at frame 0
      {"[camera]\nfovy = 179.5", "camera.fovy", "[0.01, 179]"},
      {"width = 10\nheight = 4000\n[camera]\nfovy = 1", "camera.fovy", "10x4000"},  // x scale beyond Q15.16
      {"[camera]\neye = [0, 0, 1e300]", "camera.eye", "32767"},  // said "camera.up must not be parallel"
      {"[camera]\neye = [-30000, 0, 0]\ntarget = [30000, 0, 0]", "camera.target - camera.eye", "32767"},
      {"[camera]\ntarget = [0, 0, 1e-9]\neye = [0, 0, 0]", "camera.target", "2^-16"},
      {"[camera]\nnear = 1e-9", "camera.near", "2^-16"},
      {"[camera]\nnear = 1\nfar = 1.000000001", "camera.far", "2^-16"},
      {"[camera]\nnear = 100\nfar = 40000", "camera.far", "32767"},
      {"[model]\ntranslate = [0, 0, 1e6]", "model.translate", "32767"},  // said "scene model: ..." at frame 0
      {"[model]\nscale = 1e-9", "model.scale", "2^-16"},
      {"[model]\nscale = [1, 40000, 1]", "model.scale", "32767"},
      {"[model]\nrotate = [0, 1e300, 0]", "model.rotate", "1e7"},  // fixed point and the reference disagreed
      {"frames = 3\nspin_y = 1e300", "spin_y", "1e7"},
      {"[[light]]\ntype = \"point\"\nposition = [0, 1e5, 0]", "light[0].position", "32767"},
  };
  for (const auto& c : cases) {
    INFO(c.text);
    CHECK_THAT(error_of(c.text), StartsWith(file_name + ": ") && Contains(c.key) && Contains(c.range) &&
                                     !Contains("parallel"));
  }
  // The bounds themselves are accepted.
  CHECK_NOTHROW(parse("mesh = \"m.fxm\"\n[camera]\nfovy = 0.01\n"));
  CHECK_NOTHROW(parse("mesh = \"m.fxm\"\n[camera]\nfovy = 179\n"));
  CHECK_NOTHROW(parse("mesh = \"m.fxm\"\nframes = 11\nspin_y = 1e6\n[model]\nrotate = [-1e7, 1e7, 0]\n"));
}

TEST_CASE("up and light directions of any non-zero length mean their direction") {
  const Scene tiny = parse(
      "mesh = \"m.fxm\"\n[camera]\nup = [0, 1e-300, 0]\n[[light]]\ndirection = [1e-6, 0, 0]\n");  // up: "parallel"
  const SceneSetup setup = make_scene_setup(tiny, file_name);
  const fixel::vec3 up = setup.frame.camera.up, light = setup.lights[0].vector;
  CHECK((up.x.raw == 0 && up.y.raw >= 65536 && up.z.raw == 0));  // along +y with 16 bits or more
  CHECK((light.x.raw >= 65536 && light.y.raw == 0 && light.z.raw == 0));  // rounded to zero: the light lit nothing
  // Exactly zero is no direction at all.
  CHECK_THAT(error_of("[[light]]\ndirection = [0, 0, 0]"), Contains("light[0].direction") && Contains("zero"));
  CHECK_THAT(error_of("[camera]\nup = [0, 0, 0]"), Contains("camera.up") && Contains("zero"));
}

TEST_CASE("a scene path in a symlink loop is reported as one, not as missing") {
  TempDir dir;
  const std::string loop = dir.file("a.toml");
  REQUIRE(symlink("b.toml", loop.c_str()) == 0);
  REQUIRE(symlink("a.toml", dir.file("b.toml").c_str()) == 0);
  CLI::App app;
  fixel::host::SceneCommandOptions options;
  fixel::host::add_scene_command_options(app, options);
  app.parse(loop + " -o out.png", false);
  CHECK_THAT(scene_error([&] { fixel::host::resolve_scene(options); }),
             StartsWith(loop + ": ") && Contains(std::strerror(ELOOP)));
}
