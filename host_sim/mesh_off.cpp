// SPDX-License-Identifier: MIT
// OFF: the project's own reader of ASCII OFF, which checks each value as it goes and hands the mesh to OpenMesh's
// importer (the same calls, and so the same mesh, as OpenMesh's OFF reader makes).
#include "mesh_openmesh.h"  // first: it opens a diagnostic region before any standard header

#include <algorithm>
#include <vector>

#include "mesh_scan.h"
#include "tool_error.h"

namespace fixel::host::meshio {

namespace {

struct OffHeader {
  bool texcoords = false, colors = false, normals = false;
  size_t body = 0;  // where the counts start
};

// The header line [ST][C][N]OFF, alone on the first line.
OffHeader off_header(const std::string& path, std::string_view text) {
  const size_t eol = text.find('\n');
  std::string_view keyword = text.substr(0, eol);
  while (!keyword.empty() && is_space(keyword.back())) keyword.remove_suffix(1);
  OffHeader header;
  auto flag = [&](std::string_view letters) {
    const bool present = keyword.starts_with(letters);
    if (present) keyword.remove_prefix(letters.size());
    return present;
  };
  header.texcoords = flag("ST");
  header.colors = flag("C");
  header.normals = flag("N");
  if (keyword.substr(0, 3) == "OFF" && keyword.find("BINARY") != std::string_view::npos)
    fail(path, "binary OFF is not supported; use ASCII OFF, PLY or OBJ");
  if (keyword != "OFF")
    fail(path, "not an OFF header: the first line must be [ST][C][N]OFF alone, the counts on the next line");
  if (eol == std::string_view::npos) fail(path, "no vertex and face counts after the OFF line");
  header.body = eol + 1;
  return header;
}

// A vertex colour from the rest of a COFF vertex line (less two texture coordinates with ST): three or four
// integer channels 0..255, or three or four numbers in [0, 1]. The importer converts them as OpenMesh's reader does.
void read_off_colour(const std::string& path, const std::string& where, std::string_view rest, bool texcoords,
                     OpenMesh::IO::ImporterT<OmMesh>& importer, OpenMesh::VertexHandle vertex) {
  std::vector<std::string_view> channels;
  Scanner scanner(rest);
  for (std::string_view t = scanner.token(); !t.empty(); t = scanner.token()) channels.push_back(t);
  if (texcoords) channels.resize(channels.size() >= 2 ? channels.size() - 2 : 0);
  if (channels.size() != 3 && channels.size() != 4)
    fail(path, where + ": a colour of 3 or 4 channels is expected, not " + std::to_string(channels.size()) + " items");
  const bool integers =
      std::all_of(channels.begin(), channels.end(), [](std::string_view c) { return parse_signed(c).has_value(); });
  OpenMesh::Vec4f real(0, 0, 0, 1);
  OpenMesh::Vec4uc byte(0, 0, 0, 255);
  for (size_t k = 0; k < channels.size(); ++k) {
    if (integers) {
      const int64_t c = *parse_signed(channels[k]);
      if (c < 0 || c > 255) fail(path, where + ": integer colour channels must be 0..255");
      byte[k] = static_cast<unsigned char>(c);
      continue;
    }
    const auto c = parse_real(channels[k]);
    if (!c || !(*c >= 0 && *c <= 1)) fail(path, where + ": float colour channels must be numbers in [0, 1]");
    real[k] = static_cast<float>(*c);
  }
  if (integers)
    importer.set_color(vertex, byte);
  else
    importer.set_color(vertex, real);
}

std::vector<OpenMesh::VertexHandle> read_off_face(const std::string& path, Scanner& in, uint64_t f, uint64_t vertices) {
  const std::string where = "face " + std::to_string(f);
  const std::string_view count_token = in.token();
  const auto count = parse_unsigned(count_token);
  if (!count) fail(path, where + ": bad vertex count " + shown(count_token));
  if (*count < 3) fail(path, where + " has " + std::to_string(*count) + " vertices");
  if (*count > vertices) fail(path, where + " has " + std::to_string(*count) + " vertices, more than the file");
  std::vector<OpenMesh::VertexHandle> corners;
  for (uint64_t k = 0; k < *count; ++k) {
    const std::string_view token = in.token();
    const auto index = parse_unsigned(token);
    if (token.empty()) fail(path, "unexpected end of file in " + where);
    if (!index || *index >= vertices)
      fail(path, where + " refers to vertex " + shown(token) + "; there are " + std::to_string(vertices));
    corners.emplace_back(static_cast<int>(*index));
  }
  return corners;
}

}  // namespace

// Counts "V F E" after the header; per vertex 3 numbers (6 with N) then the rest of the line (a colour with C);
// per face "k i1 .. ik" (then the rest of the line with C: a face colour, not used).
OpenMesh::IO::Options read_off(const std::string& path, std::string_view text, OmMesh& om) {
  const OffHeader header = off_header(path, text);
  Scanner in(text, header.body);
  const auto vertices = parse_unsigned(in.token());
  const auto faces = parse_unsigned(in.token());
  const auto edges = parse_unsigned(in.token());
  if (!vertices || !faces || !edges) fail(path, "bad vertex, face and edge counts after the OFF line");
  // Each vertex takes at least "0 0 0\n", each face "3 0 1 2\n".
  check_counts(path, *vertices, *faces, *vertices * 6 + *faces * 8, text.size());

  OpenMesh::IO::ImporterT<OmMesh> importer(om);
  importer.reserve(static_cast<unsigned>(*vertices), static_cast<unsigned>(3 * *vertices),
                   static_cast<unsigned>(*faces));
  for (uint64_t v = 0; v < *vertices; ++v) {
    const std::string where = "vertex " + std::to_string(v);
    auto number = [&] { return static_cast<float>(expect_float(path, in.token(), where)); };
    const float x = number(), y = number(), z = number();
    const auto vertex = importer.add_vertex(OpenMesh::Vec3f(x, y, z));
    if (header.normals) {
      const float nx = number(), ny = number(), nz = number();
      importer.set_normal(vertex, OpenMesh::Vec3f(nx, ny, nz));
    }
    const std::string_view rest = in.skip_line();
    if (header.colors) read_off_colour(path, where, rest, header.texcoords, importer, vertex);
  }
  for (uint64_t f = 0; f < *faces; ++f) {
    importer.add_face(read_off_face(path, in, f, *vertices));
    if (header.colors) in.skip_line();
  }
  OpenMesh::IO::Options given;
  if (header.normals) given += OpenMesh::IO::Options::VertexNormal;
  if (header.colors) given += OpenMesh::IO::Options::VertexColor;
  return given;
}

}  // namespace fixel::host::meshio
