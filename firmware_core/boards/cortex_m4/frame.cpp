// SPDX-License-Identifier: MIT
// The firmware's frame (frame.h): scene, static memory, CRC-32 sink. Built for the board and for the host alike.
// The mesh is chosen at build time: FIXEL_MESH_HEADER is the header `fixel-sim mesh --header` wrote and
// FIXEL_MESH_SYMBOL its array (board_frame.cmake sets both).
#include "frame.h"

#include FIXEL_MESH_HEADER

#define FIXEL_PASTE(a, b) a##b
#define FIXEL_SIZE_OF(symbol) FIXEL_PASTE(symbol, _size)
#define FIXEL_STRING(x) FIXEL_STRING_(x)
#define FIXEL_STRING_(x) #x

namespace fixel::board {
namespace {

constexpr const unsigned char* mesh_data = FIXEL_MESH_SYMBOL;
constexpr size_t mesh_size = FIXEL_SIZE_OF(FIXEL_MESH_SYMBOL);
constexpr const char* mesh_name = FIXEL_STRING(FIXEL_MESH_SYMBOL);

constexpr uint32_t mesh_vertices = baked_vertex_count(mesh_data);
constexpr uint32_t mesh_triangles = baked_triangle_count(mesh_data);

alignas(4) uint8_t color_band[frame_width * band_rows * bytes_per_pixel(frame_format)];
uint16_t depth_band[frame_width * band_rows];
alignas(8) uint8_t scratch[scratch_size];
Renderer renderer;

constexpr Angle degrees(int32_t d) { return Angle{static_cast<uint32_t>((int64_t{d} << 32) / 360)}; }
constexpr q16 units(int32_t n, int32_t d = 1) { return q16::ratio(n, d); }
constexpr q30 level(int32_t percent) { return q30::ratio(percent, 100); }
constexpr Rgb grey(int32_t percent) { return {level(percent), level(percent), level(percent)}; }

// A sun above and to the right, and a blue point light to the left, both with highlights.
constexpr Light lights[2] = {
    {LightKind::directional, {units(1), units(2), units(1)}, grey(10), grey(70), grey(40)},
    {LightKind::point, {units(-2), units(1), units(-1)}, grey(0), {level(20), level(30), level(60)}, grey(50)},
};
constexpr Material material{{level(90), level(55), level(25)}, {level(90), level(55), level(25)}, grey(60), 24};

// Looking slightly down at the mesh 3 units ahead, turned so that no edge lines up with the pixel grid.
constexpr FrameSetup setup() {
  FrameSetup s;
  s.camera = {{units(0), units(1), units(0)}, {units(0), units(0), units(-3)}, {units(0), units(1), units(0)},
              degrees(60), units(1), units(10)};
  s.lights = lights;
  s.light_count = 2;
  s.background = {level(5), level(5), level(12)};
  s.dither = true;
  return s;
}
constexpr Affine model = translate({units(0), units(0), units(-3)}) * rotate_x(degrees(25)) * rotate_y(degrees(30));

struct CrcTable {
  uint32_t entry[256];
};
constexpr CrcTable make_crc_table() {
  CrcTable t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t.entry[i] = c;
  }
  return t;
}
constexpr CrcTable crc_table = make_crc_table();  // CRC-32 (IEEE 802.3, as zlib's crc32), in flash

}  // namespace

// The running CRC is kept inverted, as zlib does: start at ~0, invert at the end.
void fold_band(void* user, const Band& band) {
  uint32_t& crc = *static_cast<uint32_t*>(user);
  const Target& t = *band.color;
  const size_t row_bytes = size_t(t.width) * size_t(bytes_per_pixel(t.format));
  for (int32_t y = 0; y < band.y_end - band.y_begin; ++y) {
    const uint8_t* row = t.pixels + size_t(y) * size_t(t.stride);
    for (size_t i = 0; i < row_bytes; ++i) crc = crc_table.entry[(crc ^ row[i]) & 0xFFu] ^ (crc >> 8);
  }
}

FrameResult render_frame(Shading shading) {
  FrameResult result;
  MeshView mesh;
  if (const MeshError e = validate_mesh(mesh_data, mesh_size, &mesh); e != MeshError::ok) {
    result.error = mesh_error_text(e);
    return result;
  }
  RendererConfig config;
  config.width = frame_width;
  config.height = frame_height;
  config.format = frame_format;
  config.band_height = band_rows;
  config.color = color_band;
  config.color_stride = frame_width * bytes_per_pixel(frame_format);
  config.depth = depth_band;
  config.scratch = scratch;
  config.scratch_bytes = sizeof scratch;
  config.geometry = Geometry::streamed;

  uint32_t crc = ~0u;
  Status s = renderer.init(config);
  if (s == Status::ok) s = renderer.begin_frame(setup());
  if (s == Status::ok) s = renderer.draw(mesh, model, material, shading, Culling::back);
  if (s == Status::ok) s = renderer.end_frame(fold_band, &crc);
  if (s != Status::ok) {
    result.error = status_text(s);
    return result;
  }
  result.crc32 = ~crc;
  result.stats = renderer.stats();
  return result;
}

FrameMemory frame_memory() {
  return {band_bytes(frame_width, band_rows, frame_format), sizeof scratch, sizeof(Renderer), mesh_vertices,
          mesh_triangles, uint32_t(mesh_size)};
}

void format_result(char* out, Shading shading, const FrameResult& result) {
  constexpr const char* shading_names[] = {"flat", "gouraud", "phong"};
  out = append(append(append(out, mesh_name), " "), shading_names[static_cast<int>(shading)]);
  if (result.error) {
    append(append(append(out, ": error: "), result.error), "\n");
    return;
  }
  out = append_hex32(append(out, ": crc32 0x"), result.crc32);
  out = append_decimal(append(out, ", "), result.stats.rasterized);
  out = append_decimal(append(out, " triangles rasterized, "), result.stats.pixels_written);
  append(out, " pixels written\n");
}

}  // namespace fixel::board
