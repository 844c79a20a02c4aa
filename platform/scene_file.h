// SPDX-License-Identifier: MIT
// Scene files: reading a Scene (scene.h) from TOML, and the one set of rules every Scene must satisfy.
//
// Format (scenes/demo.toml is a complete, commented example). Every key is optional except `mesh`; a missing key
// keeps the default written in scene.h. A scene draws one object, whose keys (mesh, shading, culling, spin_y,
// [model], [material], [texture]) sit at the top level as below, or several: then each is an [[object]] table
// holding those keys (with [object.model], [object.material] and [object.texture]), drawn in file order, and none of
// them is at the top level.
// Integers are accepted wherever a number is expected, never the reverse.
// Vectors and colours are arrays of 3 numbers; colours are linear, each channel in [0, 1].
//
//   mesh = "../meshes/icosphere-3.fxm"  # required; relative to the scene file's folder (the parser never opens it)
//   width = 320                         # pixels, 1..4096
//   height = 240                        # pixels, 1..4096
//   background = [0.05, 0.05, 0.1]      # colour
//   shading = "gouraud"                 # flat | gouraud | phong
//   culling = "back"                    # back | front | none  (which faces are dropped)
//   pixel_format = "rgb565"             # rgb565 | rgb565_be | bgr565 | rgb888 | bgr888 | xrgb8888 | xbgr8888
//   dither = false                      # ordered dithering when reducing to 565
//   band_height = 0                     # rows per band, 0..height; 0 renders the whole frame at once
//   render_scale = 1.0                  # 0.5..1: the 3D frame is rendered at round(scale · width) × round(scale ·
//                                       # height) and upscaled to the frame (fixel/upscale.h); texts at full size
//   upscale_filter = "edge"             # nearest | bilinear | edge
//   scratch = 0                         # bytes of geometry memory, 0 or 1952..2^30: 0 stores the frame's geometry
//                                       # (as much as the mesh needs), else it is streamed through a vertex cache
//   frames = 1                          # animation length, 1..100000
//   spin_y = 0.0                        # degrees added to model.rotate[1] per frame; |spin_y| * (frames - 1) <= 1e7
//   [camera]
//   eye = [0, 0, 0]                     # world position of the camera
//   target = [0, 0, -1]                 # world point it looks at; at least 2^-16 from eye on some axis
//   up = [0, 1, 0]                      # not zero, not parallel to target - eye; any length
//   fovy = 60.0                         # vertical field of view, degrees, in [min_fovy_degrees(), 179]
//   near = 1.0                          # >= 2^-16
//   far = 10.0                          # >= near + 2^-16, far / near <= 1e6
//   [model]                             # model matrix = translate * Rz * Ry * Rx * scale
//   scale = [1, 1, 1]                   # or one number for all three axes; each |component| in [2^-16, 32767]
//   rotate = [0, 0, 0]                  # degrees about x, y, z, each within +-1e7
//   translate = [0, 0, 0]
//   [material]
//   ambient = [1, 1, 1]                 # colours
//   diffuse = [1, 1, 1]
//   specular = [0, 0, 0]
//   shininess = 16                      # integer Phong exponent, 0..1024
//   [texture]                           # optional: the object is textured (its mesh needs texture coordinates)
//   file = "../textures/brick.fxt"      # required in the table; a baked texture, relative as mesh is
//   filter = "bilinear"                 # nearest | bilinear
//   wrap = "repeat"                     # repeat | clamp
//   mipmaps = true                      # sample the texture's smaller levels where it is minified
//   [[object]]                          # instead of the top-level object keys: up to scene_max_objects of these
//   mesh = "../meshes/cube.fxm"         # required in each; then shading, culling, spin_y, [object.model],
//                                       # [object.material] and [object.texture] as above
//   [[text]]                            # up to scene_max_texts lines of text over the frame, in order
//   text = "fps"                        # required; at most scene_max_text_length characters (8x8 font, ASCII)
//   position = [4, 4]                   # integer pixels from the frame's top left to the text's, each within
//                                       # +-scene_max_text_offset (off the frame: clipped)
//   color = [1, 1, 1]                   # colour
//   scale = 1                           # 1..16: each font pixel as scale x scale pixels
//   [[light]]                           # up to scene_max_lights of these
//   type = "directional"                # directional | point
//   direction = [0, 0, 1]               # directional only: world direction toward the light, not zero, any length
//   position = [0, 0, 1]                # point only: world position (no attenuation)
//   ambient = [0, 0, 0]                 # colours
//   diffuse = [1, 1, 1]
//   specular = [0, 0, 0]
//
// A scene with no [[light]] gets default_light(): directional toward (1, 1, 1), ambient 0.15, diffuse 0.85,
// specular 0 (grey). Files larger than scene_max_file_bytes are rejected unread.
//
// Positions (eye, target, translate, light positions, near, far, and target - eye) are within +-scene_max_coordinate,
// the Q15.16 world of scene_setup.h. The ranges above are where firmware_core's fixed-point setup represents the
// scene as the float reference (host_sim/reference.cpp) draws it; the reference checks them too.
#pragma once
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include <fixel/overlay.h>
#include <fixel/renderer.h>
#include <fixel/shade.h>
#include <fixel/target.h>

#include "scene.h"

namespace fixel::platform {

inline constexpr int scene_max_lights = fixel::max_lights;
// One Renderer::draw() each, into a DrawRecord the scene's renderer allocates per object (about 1 KB).
inline constexpr std::size_t scene_max_objects = fixel::max_draws_limit;
inline constexpr std::size_t scene_max_texts = 64;          // [[text]] entries: a screenful of lines at scale 1
inline constexpr std::size_t scene_max_text_length = 1024;  // characters in one: 8,192 pixels at scale 1
inline constexpr int scene_max_text_offset = 1 << 20;       // position: far off any frame, and the overlay's text
                                                            // width limit (2^24) leaves room beside it
inline constexpr std::size_t scene_max_file_bytes = std::size_t{1} << 20;
inline constexpr double scene_max_coordinate = 32767.0;  // Q15.16
inline constexpr double scene_min_step = 1.0 / 65536;    // the Q15.16 step: smaller distances round to nothing
// Angles in 2^-32 turns (to_angle) and the reference's sin(degrees · pi / 180) agree to that step up to 1e7 degrees.
inline constexpr double scene_max_angle_degrees = 1e7;
inline constexpr double scene_max_fovy_degrees = 179;  // cot(fovy / 2) keeps 9 bits in Q15.16

// The narrowest field of view for a frame: 0.01 degrees, or more when the frame is over 2.86 times taller than wide,
// so that cot(fovy / 2) · height / width, the projection's x scale, stays within Q15.16.
double min_fovy_degrees(int width, int height);

// Names as written in scene files and on the command line, indexed by the enum's value.
inline constexpr std::array<std::string_view, 3> shading_names{"flat", "gouraud", "phong"};
inline constexpr std::array<std::string_view, 3> culling_names{"back", "front", "none"};
inline constexpr std::array<std::string_view, 2> light_kind_names{"directional", "point"};
inline constexpr std::array<std::string_view, 2> texture_filter_names{"nearest", "bilinear"};
inline constexpr std::array<std::string_view, 2> texture_wrap_names{"repeat", "clamp"};
// In fixel::UpscaleFilter order.
inline constexpr std::array<std::string_view, 3> upscale_filter_names{"nearest", "bilinear", "edge"};
// In fixel::PixelFormat order, so the index converts directly.
inline constexpr std::array<std::string_view, 7> pixel_format_names{"rgb565",  "rgb565_be", "bgr565",  "rgb888",
                                                                    "bgr888", "xrgb8888",  "xbgr8888"};
static_assert(pixel_format_names.size() == fixel::pixel_format_count);

// The value whose name is `name`, if any.
template <class Enum, std::size_t N>
std::optional<Enum> enum_from_name(const std::array<std::string_view, N>& names, std::string_view name) {
  for (std::size_t i = 0; i < N; ++i)
    if (names[i] == name) return static_cast<Enum>(i);
  return std::nullopt;
}

// "a | b | c", for messages and help text.
template <std::size_t N>
std::string name_list(const std::array<std::string_view, N>& names) {
  std::string out;
  for (auto n : names) out.append(out.empty() ? "" : " | ").append(n);
  return out;
}

// `text` made safe for a one-line message: control characters as \xNN, cut to 60 bytes with "..." after.
std::string printable(std::string_view text);

// The light a scene without [[light]] gets (see above).
Light default_light();

// A scene usable without any file: mesh is empty (the caller supplies a built-in mesh), camera at the origin looking
// down -Z, the model at (0, 0, -3) spinning 2 degrees per frame, material (1, 0.75, 0.45) ambient and diffuse.
Scene default_scene();

// Throws SceneError("NAME: problem") naming the offending key (as written in a scene file) if `scene` breaks any of
// the rules listed above. An empty mesh path is allowed here (it means "built-in mesh").
void validate_scene(const Scene& scene, const std::string& name);

// How messages name object i's keys: "object[i]." in a scene of several objects, nothing in a one-object scene.
std::string object_key(const Scene& scene, std::size_t i);

// Parses scene text; `name_for_messages` starts every error message, `base_dir` is what a relative mesh path is
// resolved against (empty: leave it relative). The result is validated.
Scene parse_scene(std::string_view text, const std::string& name_for_messages, const std::string& base_dir);

// Reads and parses the scene file at `path`; the mesh path is resolved against the file's folder.
Scene load_scene(const std::string& path);

}  // namespace fixel::platform
