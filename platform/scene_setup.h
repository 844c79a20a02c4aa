// SPDX-License-Identifier: MIT
// Scene setup: a Scene's real values converted once to firmware_core's fixed-point setup.
//
// This is where floating point stops: the device's render loop takes only what this produces. Values are rounded to
// nearest (Q15.16 positions, Q1.30 colours, angles in 2^-32 turns); anything beyond the formats' range is a
// SceneError naming the value.
#pragma once
#include <fixel/upscale.h>
#include <fixel/renderer.h>

#include <vector>

#include "scene.h"

namespace fixel::platform {

// What one object's draw() takes besides its mesh and model matrix.
struct ObjectSetup {
  fixel::Shading shading = fixel::Shading::gouraud;
  fixel::Culling culling = fixel::Culling::back;
  fixel::Material material;
};

struct SceneSetup {
  fixel::PixelFormat format = fixel::PixelFormat::rgb565;
  std::vector<ObjectSetup> objects;  // one per scene object, in order
  fixel::FrameSetup frame;  // frame.lights points into `lights` below (make_scene_setup sets it; a copy must too)
  fixel::Light lights[fixel::max_lights];
  std::vector<fixel::Rgb> text_colors;  // one per scene text, rounded to levels as the background is
  int band_height = 0;         // effective: the frame's height when the scene says 0
  // The 3D frame's size (the scene's, or scaled by render_scale) and its bands; upscaled to the scene's size when
  // smaller, with `upscale_filter`.
  int render_width = 0, render_height = 0, render_band_height = 0;
  fixel::UpscaleFilter upscale_filter = fixel::UpscaleFilter::edge;
  bool upscaled = false;
};

// `name` is used in messages ("scene.toml: camera.eye is beyond the fixed-point range").
SceneSetup make_scene_setup(const Scene& scene, const std::string& name);

// The model matrix of `object` for frame `frame` of the scene's animation (its spin about +Y added per frame).
Affine model_matrix(const SceneObject& object, int frame);

// `v` scaled by a power of two, exactly, so that its largest component is in [1, 2) (zero stays zero): a direction
// of any length, as precise as Q15.16 holds one. Up and light directions are converted through it (scene.h: their
// length does not matter), so a direction such as [1e-6, 0, 0] does not round to zero.
Vec3d scaled_direction(const Vec3d& v);

q16 to_q16(double v);           // rounded; |v| < 32768
q30 to_q30(double v);           // rounded; |v| < 2
Angle to_angle(double degrees);  // any real angle, wrapped to a turn

}  // namespace fixel::platform
