// SPDX-License-Identifier: MIT
// Fuzz target (b): a baked mesh (.fxm) through the validator, and whatever it accepts dequantized, baked again and
// rendered under watch (render_check.h).
//
// Input: 8 bytes of render parameters, then the blob.
//   0: shading (mod 3), culling (/3 mod 3), dither (/9 mod 2), the textured frame's filter, wrap and mipmaps (/18:
//      render_check.h's texturing_of)
//   1: pixel format (mod 7), stride padding (>> 5)
//   2, 3: width - 1, height - 1                                  4: band height (mod height, + 1)
//   5, 6, 7: the model's rotation about x, y, z (1/256 turn)
// The camera looks at the mesh's bounding sphere, as the header states it, from three radii away. The mesh is drawn
// twice: plain, then textured with render_check.h's test texture (refused, bad_texture, without coordinates).
#pragma once
#include <array>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "bake.h"
#include "baked_mesh_file.h"
#include "fuzz_common.h"
#include "render_check.h"
#include "tool_error.h"

namespace fixel::fuzz {

inline int baked_mesh(const uint8_t* data, size_t size) {
  Bytes in(data, size);
  const uint8_t modes = in.u8(), format = in.u8();
  const int32_t width = 1 + in.u8(), height = 1 + in.u8();
  const int32_t band_height = 1 + in.u8() % height;
  const std::array<uint8_t, 3> angles = {in.u8(), in.u8(), in.u8()};
  const std::span<const uint8_t> blob = in.rest();

  check_refused_misaligned(blob, [](const uint8_t* bytes, size_t n) {
    MeshView ignored;
    return validate_mesh(bytes, n, &ignored) == MeshError::ok;
  });
  std::optional<platform::BakedMeshFile> file;
  try {
    file.emplace(blob.data(), blob.size(), "fuzz.fxm");
  } catch (const platform::MeshFileError& e) {
    FIXEL_FUZZ_CHECK(std::string(e.what()).starts_with("fuzz.fxm: "));
    return 0;
  }
  const MeshView& mesh = file->view();
  const MeshHeader& h = *mesh.header;
  FIXEL_FUZZ_CHECK(h.total_bytes == blob.size() && (mesh.colors != nullptr) == ((h.flags & mesh_has_colors) != 0) &&
                   (mesh.uvs != nullptr) == ((h.flags & mesh_has_uvs) != 0));
  for (uint32_t i = 0; i < 3 * h.triangle_count; ++i) FIXEL_FUZZ_CHECK(mesh.index(i) < h.vertex_count);

  // The host's view of it: dequantized, and baked again when its values fit the format.
  const host::HostMesh host = host::dequantize(mesh);
  FIXEL_FUZZ_CHECK(host.positions.size() == h.vertex_count && host.normals.size() == h.vertex_count &&
                   host.triangles.size() == h.triangle_count &&
                   host.uvs.size() == (mesh.uvs != nullptr ? h.vertex_count : 0));
  try {
    const std::vector<uint8_t> again = host::bake_mesh(host, "fuzz");
    std::vector<uint32_t> words((again.size() + 3) / 4);
    std::memcpy(words.data(), again.data(), again.size());
    MeshView view;
    FIXEL_FUZZ_CHECK(validate_mesh(words.data(), again.size(), &view) == MeshError::ok);
    FIXEL_FUZZ_CHECK(view.vertex_count() == h.vertex_count && view.triangle_count() == h.triangle_count &&
                     (view.uvs != nullptr) == (mesh.uvs != nullptr));
  } catch (const host::ToolError& e) {
    FIXEL_FUZZ_CHECK(std::string(e.what()).starts_with("fuzz: "));
  }

  // The mesh drawn (render_check.h's mesh_in_view) from three radii away.
  FrameCase c;
  c.width = width;
  c.height = height;
  c.band_height = band_height;
  c.format = static_cast<PixelFormat>(format % pixel_format_count);
  c.stride_padding = format >> 5;
  c.setup.dither = (modes / 9) % 2 != 0;
  const int32_t distance = int32_t(std::clamp<int64_t>(3 * int64_t{h.bound_radius}, 1 << 10, int64_t{1} << 28));
  DrawCall d = mesh_in_view(c, mesh, angles, distance);
  d.shading = static_cast<Shading>(modes % 3);
  d.culling = static_cast<Culling>((modes / 3) % 3);
  c.draws.push_back(d);
  const FrameOutcome out = check_frame(c);
  FIXEL_FUZZ_CHECK(out.begin == Status::ok && out.draws[0] == Status::ok);

  // Textured, so that the blob's texture coordinates reach the rasterizer; a mesh without them is refused.
  c.draws[0].material.texture = texturing_of(&test_texture(), modes / 18);
  const FrameOutcome textured = check_frame(c);
  FIXEL_FUZZ_CHECK(textured.draws[0] == (mesh.uvs != nullptr ? Status::ok : Status::bad_texture));
  return 0;
}

}  // namespace fixel::fuzz
