// SPDX-License-Identifier: MIT
// The double-precision reference renderer: docs/pipeline.md's "exact rules" computed plainly in double, the oracle that
// firmware_core's fixed-point output is measured against. It shares no code with firmware_core on purpose.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include <fixel/texture.h>
#include <glm/glm.hpp>

#include "host_mesh.h"
#include "scene.h"

namespace fixel::host {

struct ReferenceFrame {
  int width = 0, height = 0;
  std::vector<std::array<int, 3>> levels;  // per pixel r, g, b levels in the target format (0..31/63/255)
  std::vector<uint8_t> rgb;                // RGB8 for PNG: round(level * 255 / max)
  std::vector<double> w;                   // per pixel eye depth w of the visible surface, +inf where background
  std::vector<uint16_t> depth_code;        // docs/pipeline.md depth code of w (65535 where background)
  std::vector<uint8_t> covered;            // 1 where a triangle covered the pixel
  std::vector<uint8_t> overlaid;           // 1 where a scene text drew the pixel (over a triangle or not)
};

// Renders frame `frame_index` of the scene, each object (meshes[i] for scene.objects[i]) in order with one depth rule:
// on a tie the object drawn first stays. An object's y rotation grows by frame_index * its spin_y_degrees.
// `textures`: empty when no object is textured, or one per object, the texture an object with a texture file samples
// (as its SceneTexture says; its mesh needs texture coordinates) and nullptr for one without. Throws ToolError on a
// mesh, texture or scene it cannot draw (bad indices, counts, sizes, unknown pixel format, a texture missing).
ReferenceFrame render_reference(const platform::Scene& scene, const std::vector<const HostMesh*>& meshes,
                                int frame_index, const std::vector<const TextureView*>& textures = {});
// A scene of one object, textured when `texture` is given.
ReferenceFrame render_reference(const platform::Scene& scene, const HostMesh& mesh, int frame_index,
                                const TextureView* texture = nullptr);

// docs/pipeline.md "Model matrix": M = T(translate) · Rz · Ry · Rx · S(scale), with extra_y_degrees added to the y
// rotation.
glm::dmat4 reference_model_matrix(const platform::ModelTransform& model, double extra_y_degrees);

// docs/pipeline.md depth code of eye depth w: 65535 for w > far (or NaN); w below near (rounding after clipping) counts
// as near.
uint16_t reference_depth_code(double w, double near, double far);

// docs/pipeline.md mantissa width M of the depth code: the largest M with 2^(16-M) - 1 > e(far).
int reference_depth_mantissa_bits(double near, double far);

// One pixel centre covered by a screen triangle, with the triangle's screen-space barycentrics there.
struct CoveredPixel {
  int x = 0, y = 0;
  std::array<double, 3> barycentric{};
};

// The pixel centres of a width x height screen that the screen triangle covers under docs/pipeline.md's coverage rule
// (strictly inside, or on a top or left edge; either winding; zero area covers nothing). Screen coordinates: x
// right, y down, pixel (i, j) sampled at (i + 0.5, j + 0.5). The renderer rasterizes through this function.
std::vector<CoveredPixel> reference_covered_pixels(const std::array<std::array<double, 2>, 3>& screen, int width,
                                                   int height);

}  // namespace fixel::host
