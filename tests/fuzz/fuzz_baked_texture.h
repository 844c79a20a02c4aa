// SPDX-License-Identifier: MIT
// Fuzz target (f): a baked texture (.fxt) through BakedTextureFile and validate_texture, and whatever they accept
// read back by the host tools and drawn on a small textured mesh under watch (render_check.h).
//
// Input: 14 bytes of render parameters, then the blob.
//   0: shading (mod 3), filter, wrap and mipmaps (/3: render_check.h's texturing_of), dither (/24 mod 2)
//   1: pixel format (mod 7), stride padding (>> 5)
//   2, 3: width - 1, height - 1                            4: band height (mod height, + 1)
//   5: mesh (mod 3: a quad, a cube, a UV sphere), distance (/3: 1.5 to 65 radii, from magnified to minified)
//   6: texture coordinates' multiplier (int8)              7..10: then their offset (int32, Q16.16)
//   11, 12, 13: the model's rotation about x, y, z (1/256 turn)
// The meshes are built in code (host_sim/mesh_gen.h); their coordinates s, t become s · multiplier + offset,
// saturated to int32, so that repeat and clamp see coordinates anywhere, up to the format's limits.
#pragma once
#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "baked_mesh_file.h"
#include "baked_texture_file.h"
#include "fuzz_common.h"
#include "mesh_gen.h"
#include "render_check.h"
#include "texture_bake.h"

namespace fixel::fuzz {

namespace detail {

// The meshes a texture is drawn on, each with texture coordinates over the whole image.
inline const platform::BakedMeshFile& textured_mesh(int which) {
  static const std::array<platform::BakedMeshFile, 3> meshes{bake_in_memory(host::make_grid_quad(2.0, 1), "quad"),
                                                               bake_in_memory(host::make_cube(1.0), "cube"),
                                                               bake_in_memory(host::make_uv_sphere(1.0, 8, 4), "uv-sphere")};
  return meshes[size_t(which)];
}

// The accepted texture as the host tools read it: every level an image of its size, and level 0 baked again alone
// in the same format gives the same texels (rgb565 widens by bit replication, which rounds back exactly).
inline void check_host_view(const TextureView& view, size_t size) {
  const TextureHeader& h = *view.header;
  const uint32_t texel = texel_bytes(view.format());
  size_t end = sizeof(TextureHeader);  // where the level before ends: levels are in order and do not overlap
  for (int l = 0; l < texture_max_levels; ++l) {
    if (l >= view.level_count()) {
      FIXEL_FUZZ_CHECK(view.levels[l] == nullptr && h.level_offset[l] == 0);
      continue;
    }
    const size_t bytes = (size_t{1} << (view.width_bits(l) + view.height_bits(l))) * texel;
    FIXEL_FUZZ_CHECK(view.levels[l] == reinterpret_cast<const uint8_t*>(&h) + h.level_offset[l]);
    FIXEL_FUZZ_CHECK(h.level_offset[l] % 4 == 0 && h.level_offset[l] >= end && h.level_offset[l] + bytes <= size);
    end = h.level_offset[l] + bytes;
    const host::Image image = host::texture_level_image(view, l);
    FIXEL_FUZZ_CHECK(image.width == 1 << view.width_bits(l) && image.height == 1 << view.height_bits(l) &&
                     image.rgb.size() == 3 * (bytes / texel));
    if (l > 0) continue;
    const std::vector<uint8_t> again = host::bake_texture(image, view.format(), false, "fuzz");
    const TextureView rebaked = host::texture_view(again, "fuzz");
    FIXEL_FUZZ_CHECK(rebaked.level_count() == 1 && std::memcmp(rebaked.levels[0], view.levels[0], bytes) == 0);
  }
}

}  // namespace detail

inline int baked_texture(const uint8_t* data, size_t size) {
  Bytes in(data, size);
  const uint8_t modes = in.u8(), format = in.u8();
  const int32_t width = 1 + in.u8(), height = 1 + in.u8();
  const int32_t band_height = 1 + in.u8() % height;
  const uint8_t shape = in.u8();
  const auto multiplier = static_cast<int8_t>(in.u8());
  const int32_t offset = in.i32();
  const std::array<uint8_t, 3> angles = {in.u8(), in.u8(), in.u8()};
  const std::span<const uint8_t> blob = in.rest();

  check_refused_misaligned(blob, [](const uint8_t* bytes, size_t n) {
    TextureView ignored;
    return validate_texture(bytes, n, &ignored) == TextureError::ok;
  });
  std::optional<platform::BakedTextureFile> file;
  try {
    file.emplace(blob.data(), blob.size(), "fuzz.fxt");
  } catch (const platform::TextureFileError& e) {
    const std::string message = e.what();
    FIXEL_FUZZ_CHECK(message.starts_with("fuzz.fxt: ") && message.find('\n') == std::string::npos);
    return 0;
  }
  const TextureView& texture = file->view();
  const TextureHeader& h = *texture.header;
  FIXEL_FUZZ_CHECK(h.total_bytes == blob.size() &&
                   baked_texture_size(h.width_bits, h.height_bits, h.level_count, texture.format()) == blob.size());
  detail::check_host_view(texture, blob.size());

  // The mesh, its texture coordinates remapped in a copy of its blob (validation recomputes how far they reach).
  const MeshView& base = detail::textured_mesh(shape % 3).view();
  const size_t mesh_bytes = base.header->total_bytes;
  std::vector<uint32_t> words(mesh_bytes / 4);
  std::memcpy(words.data(), base.header, mesh_bytes);
  const size_t uv_at = size_t(base.uvs - reinterpret_cast<const int32_t*>(base.header));
  for (size_t i = 0; i < 2 * size_t{base.vertex_count()}; ++i) {
    const int64_t uv = int64_t(static_cast<int32_t>(words[uv_at + i])) * multiplier + offset;
    words[uv_at + i] = uint32_t(int32_t(std::clamp<int64_t>(uv, std::numeric_limits<int32_t>::min(),
                                                            std::numeric_limits<int32_t>::max())));
  }
  MeshView mesh;
  FIXEL_FUZZ_CHECK(validate_mesh(words.data(), mesh_bytes, &mesh) == MeshError::ok && mesh.uvs != nullptr);

  FrameCase c;
  c.width = width;
  c.height = height;
  c.band_height = band_height;
  c.format = static_cast<PixelFormat>(format % pixel_format_count);
  c.stride_padding = format >> 5;
  c.setup.dither = (modes / 24) % 2 != 0;
  const int32_t quarter_radii = 6 + 3 * (shape / 3);
  DrawCall d = mesh_in_view(c, mesh, angles, int32_t(int64_t{mesh.header->bound_radius} * quarter_radii / 4));
  d.shading = static_cast<Shading>(modes % 3);
  d.culling = Culling::none;  // the quad's back too
  d.material.texture = texturing_of(&texture, modes / 3);
  c.draws.push_back(d);
  const FrameOutcome out = check_frame(c);
  FIXEL_FUZZ_CHECK(out.begin == Status::ok && out.draws[0] == Status::ok);
  return 0;
}

}  // namespace fixel::fuzz
