// SPDX-License-Identifier: MIT
// Command-line overrides of scene values, shared by fixel-run and fixel-sim: every Scene field has an option (CLI11).
//
// Vectors and colours are written X,Y,Z (no spaces; `--eye=-1,2,3` or `--eye -1,2,3`). A light is
//   directional:DX,DY,DZ[:AR,AG,AB:DR,DG,DB:SR,SG,SB]   or   point:PX,PY,PZ[:AR,AG,AB:DR,DG,DB:SR,SG,SB]
// (direction toward the light, or position; then ambient, diffuse, specular colours, which default to scene.h's
// Light defaults 0 / 1 / 0). --light is repeatable and, if given, replaces all of the scene's lights.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "scene.h"

namespace CLI {
class App;
}

namespace fixel::platform {

// What the command line set; an empty optional (or no lights) leaves the scene's value alone.
struct SceneOverrides {
  std::optional<std::string> mesh;  // relative to the working directory, not to the scene file
  std::optional<int> width;
  std::optional<int> height;
  std::optional<Rgb> background;
  std::optional<Shading> shading;
  std::optional<Culling> culling;
  std::optional<std::string> pixel_format;
  std::optional<bool> dither;
  std::optional<int> band_height;
  std::optional<double> render_scale;
  std::optional<std::string> upscale_filter;
  std::optional<int> scratch;
  std::optional<int> frames;
  std::optional<double> spin_y_degrees;
  std::optional<Vec3d> eye;
  std::optional<Vec3d> target;
  std::optional<Vec3d> up;
  std::optional<double> fovy_degrees;
  std::optional<double> near;
  std::optional<double> far;
  std::optional<Vec3d> scale;
  std::optional<Vec3d> rotate_degrees;
  std::optional<Vec3d> translate;
  std::optional<Rgb> ambient;  // material
  std::optional<Rgb> diffuse;
  std::optional<Rgb> specular;
  std::optional<int> shininess;
  std::vector<Light> lights;  // non-empty: replaces the scene's lights
};

// Registers the options, in the option group "Scene overrides" of `cmd`, writing into `o` (which must outlive the
// parse). Malformed values (not X,Y,Z, unknown names) are CLI11 parse errors; range rules wait for apply_overrides.
void add_scene_options(CLI::App& cmd, SceneOverrides& o);

// `scene` with every set override applied (an object's value in every object), validated with validate_scene under
// the name "command line".
Scene apply_overrides(Scene scene, const SceneOverrides& o);

}  // namespace fixel::platform
