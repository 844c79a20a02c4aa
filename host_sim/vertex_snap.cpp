// SPDX-License-Identifier: MIT
// Vertex snap agreement: firmware_core's snapped screen positions against exact arithmetic from the same inputs.
#include "vertex_snap.h"

#include <cmath>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "bake.h"
#include "reference.h"
#include "scene_setup.h"

namespace fixel::host {

namespace {

using glm::dmat4, glm::dvec3, glm::dvec4;

double as_q16(double v) { return platform::to_q16(v).raw / 65536.0; }
dvec3 as_q16(const platform::Vec3d& v) { return {as_q16(v[0]), as_q16(v[1]), as_q16(v[2])}; }
double as_angle_degrees(double degrees) { return double(platform::to_angle(degrees).turns) / 4294967296.0 * 360; }

// View · model, exactly from the held inputs: R · (M · p − eye), the eye subtracted before turning, as
// firmware_core does (glm::lookAt's R · p − R · eye would cancel).
dmat4 exact_view_model(const platform::Scene& scene, const platform::SceneObject& object, int frame) {
  const platform::Camera& c = scene.camera;
  const dvec3 eye = as_q16(c.eye), target = as_q16(c.target), up = as_q16(platform::scaled_direction(c.up));
  const dmat4 turn(glm::dmat3(glm::lookAt(eye, target, up)));
  platform::ModelTransform held = object.model;
  for (size_t k = 0; k < 3; ++k) {
    held.translate[k] = as_q16(held.translate[k]);
    held.scale[k] = as_q16(held.scale[k]);
    held.rotate_degrees[k] = as_angle_degrees(held.rotate_degrees[k] + (k == 1 ? object.spin_y_degrees * frame : 0));
  }
  return turn * glm::translate(dmat4(1), -eye) * reference_model_matrix(held, 0);
}

}  // namespace

SnapCount count_exact_snaps(const platform::Scene& scene, size_t object, const MeshView& mesh,
                            const platform::SceneRenderer& rendered, int frame) {
  const dmat4 view_model = exact_view_model(scene, scene.objects.at(object), frame);
  const double cot = 1 / std::tan(glm::radians(as_angle_degrees(scene.camera.fovy_degrees)) / 2);
  const double width = scene.width, height = scene.height;
  auto step = [](double pixels) { return std::floor(pixels * 256 + 0.5); };
  const HostMesh exact = dequantize(mesh);
  SnapCount count;
  for (uint32_t i = 0; i < mesh.vertex_count(); ++i) {
    ScreenPos snapped;
    if (!rendered.renderer().projected_vertex(int(object), i, snapped)) continue;
    const auto& p = exact.positions[i];
    const dvec4 e = view_model * dvec4(p[0], p[1], p[2], 1);
    const double w = -e.z;
    const double x = (cot * height / width * e.x / w + 1) * width / 2, y = (1 - cot * e.y / w) * height / 2;
    count.coordinates += 2;
    count.exact += (snapped.x == step(x)) + (snapped.y == step(y));
  }
  return count;
}

SnapCount count_exact_snaps(const platform::Scene& scene, const std::vector<MeshView>& meshes,
                            const platform::SceneRenderer& rendered, int frame) {
  SnapCount count;
  for (size_t i = 0; i < meshes.size(); ++i) count += count_exact_snaps(scene, i, meshes[i], rendered, frame);
  return count;
}

}  // namespace fixel::host
