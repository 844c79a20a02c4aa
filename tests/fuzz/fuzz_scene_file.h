// SPDX-License-Identifier: MIT
// Fuzz target (c): scene files (platform/scene_file.h) parsed from any text; a scene the parser accepts must pass
// validate_scene again, and, when its values fit the fixed-point formats (scene_setup.h), render: made at most
// 64 × 48 pixels, its first and last frames are drawn from a built-in icosphere under watch (render_check.h) and
// through SceneRenderer, which must agree bit for bit. A textured object ([texture] or [object.texture], whose file
// is never read) draws a UV sphere with render_check.h's test texture, sampled as the file says; SceneRenderer given
// no texture for it must refuse the scene.
//
// Input: the scene file's text.
#pragma once
#include <algorithm>
#include <string>
#include <string_view>

#include "fuzz_common.h"
#include "mesh_gen.h"
#include "render_check.h"
#include "scene_file.h"
#include "scene_renderer.h"
#include "scene_setup.h"

namespace fixel::fuzz {

namespace detail {

// What an object draws: a textured one (its texture file is never read) a UV sphere with render_check.h's test
// texture, any other an icosphere.
inline const MeshView& scene_mesh(const platform::SceneObject& object) {
  static const platform::BakedMeshFile plain = bake_in_memory(host::make_icosphere(1, 1.0), "icosphere-1");
  static const platform::BakedMeshFile uv = bake_in_memory(host::make_uv_sphere(1.0, 12, 6), "uv-sphere");
  return (object.texture.file.empty() ? plain : uv).view();
}
inline const TextureView* scene_texture(const platform::SceneObject& object) {
  return object.texture.file.empty() ? nullptr : &test_texture();
}

// Frame `frame` of the scene, through the watched renderer and through SceneRenderer.
inline void check_scene_frame(const platform::Scene& scene, const platform::SceneSetup& setup, int frame) {
  const std::string name = "fuzz.toml";
  FrameCase c;
  for (size_t i = 0; i < scene.objects.size(); ++i) {  // every object draws the one mesh
    DrawCall d;
    // Never throws for a scene the parser accepted: ranges are checked.
    d.model = platform::model_matrix(scene.objects[i], frame);
    d.mesh = scene_mesh(scene.objects[i]);
    d.material = setup.objects[i].material;
    const platform::SceneTexture& t = scene.objects[i].texture;
    d.material.texture = Texturing{scene_texture(scene.objects[i]), t.filter, t.wrap, t.mipmaps};
    d.shading = setup.objects[i].shading;
    d.culling = setup.objects[i].culling;
    c.draws.push_back(d);
  }
  c.width = scene.width;
  c.height = scene.height;
  c.band_height = setup.band_height;
  c.format = setup.format;
  c.setup = setup.frame;
  std::copy(std::begin(setup.lights), std::end(setup.lights), c.lights.begin());
  const FrameOutcome watched = check_frame(c);
  // A camera valid in real numbers can still break renderer.h's Camera contract once rounded to fixed point (a field
  // of view below the angle step, eye and target within 2^-16 of each other): begin_frame must then say so, and only
  // then.
  const Camera& cam = c.setup.camera;
  const bool degenerate = cam.fovy.turns == 0 || cam.fovy.turns >= 1u << 31 || cam.eye == cam.target ||
                          cam.near.raw <= 0 || cam.far <= cam.near || (int64_t{cam.far.raw} >> 20) > cam.near.raw;
  FIXEL_FUZZ_CHECK(watched.begin == (degenerate ? Status::bad_camera : Status::ok));
  if (degenerate) return;

  std::vector<MeshView> meshes;
  std::vector<const TextureView*> textures;
  for (const platform::SceneObject& o : scene.objects) {
    meshes.push_back(scene_mesh(o));
    textures.push_back(scene_texture(o));
  }
  if (std::any_of(textures.begin(), textures.end(), [](const TextureView* t) { return t != nullptr; })) {
    bool refused = false;  // rather than drawing the object plain
    try {
      const platform::SceneRenderer untextured(scene, meshes, name);
    } catch (const platform::SceneError& e) {
      refused = std::string(e.what()).find("texture.file") != std::string::npos;
    }
    FIXEL_FUZZ_CHECK(refused);
  }
  platform::SceneRenderer renderer(scene, meshes, textures, name);
  platform::FrameImage image;
  const Status status = renderer.render(frame, image);
  Status expected = watched.end;  // or the first draw's that failed
  for (auto it = watched.draws.rbegin(); it != watched.draws.rend(); ++it)
    if (*it != Status::ok) expected = *it;
  FIXEL_FUZZ_CHECK(status == expected);
  FIXEL_FUZZ_CHECK(image.pixels == watched.color && image.depth == watched.depth);
}

}  // namespace detail

inline int scene_file(const uint8_t* data, size_t size) {
  const std::string name = "fuzz.toml";
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  platform::Scene scene;
  try {
    scene = platform::parse_scene(text, name, "/fuzz/scenes");
  } catch (const platform::SceneError& e) {
    const std::string message = e.what();
    FIXEL_FUZZ_CHECK(message.starts_with(name + ": ") && message.find('\n') == std::string::npos);
    return 0;
  }
  platform::validate_scene(scene, name);  // what the parser returns is valid
  FIXEL_FUZZ_CHECK(!scene.objects.empty() && !scene.lights.empty());
  for (const platform::SceneObject& o : scene.objects) FIXEL_FUZZ_CHECK(!o.mesh.empty());

  // Small enough to render often; the camera, model, lights and material as the file says. Textures and texts,
  // parsed and validated above, are dropped: every object draws the built-in icosphere, which has no texture
  // coordinates (and SceneRenderer refuses an object whose texture was not loaded, as it must for the tools), and
  // the watched render checks that pixels nothing was drawn on show the background, which text covers
  // (tests/test_scene_text.cpp checks texts through SceneRenderer).
  for (platform::SceneObject& o : scene.objects) o.texture = {};
  scene.texts.clear();
  scene.width = std::min(scene.width, 64);
  scene.height = std::min(scene.height, 48);
  scene.band_height = std::min(scene.band_height, scene.height);
  platform::validate_scene(scene, name);
  platform::SceneSetup setup;
  try {
    setup = platform::make_scene_setup(scene, name);
  } catch (const platform::SceneError& e) {  // values beyond the fixed-point formats
    FIXEL_FUZZ_CHECK(std::string(e.what()).starts_with(name + ": "));
    return 0;
  }
  detail::check_scene_frame(scene, setup, 0);
  if (scene.frames > 1) detail::check_scene_frame(scene, setup, scene.frames - 1);
  return 0;
}

}  // namespace fixel::fuzz
