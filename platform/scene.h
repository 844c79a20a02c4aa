// SPDX-License-Identifier: MIT
// Scene files: what to draw and how, shared by fixel-run (on the board) and fixel-sim (on the host).
//
// A scene is one TOML file (read with toml++). Values here are the exact, real-valued scene; the conversion to
// firmware_core's fixed-point setup is scene_setup.h's job, and the float reference renders these values directly.
#pragma once
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include <fixel/texture.h>

#include "vec3d.h"

namespace fixel::platform {

using Rgb = std::array<double, 3>;  // linear 0..1 per channel

enum class Shading { flat, gouraud, phong };
enum class Culling { back, front, none };  // which faces are dropped; counter-clockwise faces are front
enum class LightKind { directional, point };

struct Light {
  LightKind kind = LightKind::directional;
  Vec3d vector{0, 0, 1};  // directional: direction toward the light (normalized on use); point: position. World space.
  Rgb ambient{0, 0, 0};
  Rgb diffuse{1, 1, 1};
  Rgb specular{0, 0, 0};
};

struct Material {
  Rgb ambient{1, 1, 1};
  Rgb diffuse{1, 1, 1};
  Rgb specular{0, 0, 0};
  int shininess = 16;  // Phong exponent, 0..1024
};

struct Camera {
  Vec3d eye{0, 0, 0};
  Vec3d target{0, 0, -1};
  Vec3d up{0, 1, 0};
  double fovy_degrees = 60;
  double near = 1;
  double far = 10;
};

// model matrix = translate(translation) * rotate_z * rotate_y * rotate_x * scale(scale)  (rotations in degrees)
struct ModelTransform {
  Vec3d scale{1, 1, 1};
  Vec3d rotate_degrees{0, 0, 0};
  Vec3d translate{0, 0, 0};
};

// An object's texture and how it is sampled (fixel/texture.h); the mesh must have texture coordinates.
struct SceneTexture {
  std::string file;  // baked texture (.fxt), resolved as the mesh path is; empty: the object is not textured
  TextureFilter filter = TextureFilter::bilinear;
  TextureWrap wrap = TextureWrap::repeat;
  bool mipmaps = true;
};

// One drawn mesh: what a one-mesh scene file holds at its top level, or one [[object]] table.
struct SceneObject {
  std::string mesh;  // path, resolved against the scene file's folder; empty: the built-in mesh (default scene)
  ModelTransform model;
  Material material;
  SceneTexture texture;
  Shading shading = Shading::gouraud;
  Culling culling = Culling::back;
  double spin_y_degrees = 0;  // added to model.rotate_degrees[1] each frame
};

// A line of text drawn over the frame (firmware_core's overlay.h and font.h: 8x8 pixel cells, scaled).
struct SceneText {
  std::string text;              // drawn as written, characters outside ASCII 32..126 as the font's box
  std::array<int, 2> position{0, 0};  // top-left corner in pixels from the frame's top left; may be off the frame
  Rgb color{1, 1, 1};
  int scale = 1;                 // each font pixel becomes scale x scale pixels, 1..16
};

struct Scene {
  int width = 320;
  int height = 240;
  Rgb background{0, 0, 0};
  Camera camera;
  std::vector<SceneObject> objects{1};  // drawn in this order: at a tie in depth the one drawn first stays
  std::vector<Light> lights;  // at most fixel::max_lights
  std::vector<SceneText> texts;  // over the 3D frame, in order (later over earlier)
  std::string pixel_format = "rgb565";  // rgb565 rgb565_be bgr565 rgb888 bgr888 xrgb8888 xbgr8888
  bool dither = false;                  // ordered dithering when reducing to 565
  int band_height = 0;                  // 0: render the whole frame at once
  double render_scale = 1;              // 0.5..1: rendered at this fraction of width and height, then upscaled
  std::string upscale_filter = "edge";  // nearest | bilinear | edge (fixel/upscale.h)
  int scratch = 0;  // bytes: the geometry streamed through this much (Geometry::streamed); 0: stored, as it needs
  int frames = 1;                       // animation length
};

// "FILE: problem" for any scene that cannot be used.
struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace fixel::platform
