// SPDX-License-Identifier: MIT
// OBJ: every record and face corner checked as OpenMesh's OBJ reader will read them.
#include <algorithm>
#include <array>
#include <sstream>
#include <vector>

#include "fixel/mesh.h"
#include "mesh_scan.h"
#include "tool_error.h"

namespace fixel::host::meshio {

namespace {

// References from faces to one kind of OBJ record (v, vt or vn): 1-based, or negative, counted back from the last
// record so far. Forward references are allowed (the reader reads all records first), so the largest positive
// index is checked at the end.
struct ObjReferences {
  const char* what;
  uint64_t count = 0, largest = 0, largest_line = 0;

  // The record's 0-based number (checked against the count by check()).
  uint64_t use(const std::string& path, const std::string& where, int64_t index, uint64_t line_no) {
    if (index < 0 && static_cast<uint64_t>(-index) > count)
      fail(path, where + ": relative " + what + " index " + std::to_string(index) + " reaches before the first");
    if (index > 0 && static_cast<uint64_t>(index) > largest) {
      largest = static_cast<uint64_t>(index);
      largest_line = line_no;
    }
    return index < 0 ? count - static_cast<uint64_t>(-index) : static_cast<uint64_t>(index) - 1;
  }
  void check(const std::string& path) const {
    if (largest > count)
      fail(path, "line " + std::to_string(largest_line) + ": " + what + " index " + std::to_string(largest) +
                     " is beyond the " + std::to_string(count) + " in the file");
  }
};

// The vertex colour the rest of an OBJ line holds, if it holds three more numbers: the reader turns each channel c
// into a byte as (unsigned char)(c · 255 + 0.5), which is undefined behaviour outside about [0, 1].
void check_obj_colour(const std::string& path, const std::string& where, std::istream& rest) {
  double r = 0, g = 0, b = 0;
  rest >> r >> g >> b;
  if (rest.fail()) return;
  for (const double c : {r, g, b})
    if (!(c >= 0 && c <= 1)) fail(path, where + ": vertex colour channels must be in [0, 1]");
}

// "vt u v [w]": the reader fails the whole file on a line whose u and v it cannot read.
std::array<double, 2> read_vt(const std::string& path, const std::string& where, Scanner& scanner) {
  std::vector<double> numbers;
  for (std::string_view t = scanner.token(); !t.empty() && numbers.size() < 4; t = scanner.token())
    numbers.push_back(expect_float(path, t, where));
  if (numbers.size() < 2 || numbers.size() > 3) fail(path, where + ": vt needs two or three numbers");
  return {numbers[0], numbers[1]};
}

// The texture coordinate a face corner names (v/t or v/t/n): 0 when it names none.
int64_t corner_texcoord(const std::string& path, const std::string& where, std::string_view corner) {
  const size_t slash = corner.find('/');
  if (slash == std::string_view::npos) return 0;
  const size_t second = corner.find('/', slash + 1);
  const std::string_view token =
      corner.substr(slash + 1, second == std::string_view::npos ? std::string_view::npos : second - slash - 1);
  if (token.empty()) return 0;
  const auto index = parse_signed(token);
  if (!index || *index == 0) fail(path, where + ": bad face corner " + shown(corner));
  return *index;
}

// One face's corners as the reader adds the face: a repeated vertex dropped, nothing for under three vertices.
void add_textured_face(ObjTexcoords& out, const std::vector<std::array<uint32_t, 2>>& corners) {
  const size_t start = out.corners.size();
  for (const auto& c : corners)
    if (std::none_of(out.corners.begin() + static_cast<std::ptrdiff_t>(start), out.corners.end(),
                     [&](const auto& kept) { return kept[0] == c[0]; }))
      out.corners.push_back(c);
  if (out.corners.size() - start < 3) {
    out.corners.resize(start);
    return;
  }
  out.face_starts.push_back(static_cast<uint32_t>(start));
}

}  // namespace

// OpenMesh's OBJ reader writes through any face index it is given, so every face corner is checked here. Returns
// the text to hand to the reader with mtllib lines commented out: the reader would open whatever file they name,
// and materials are not used. *corner_normals says whether every corner names a normal (if not, some vertices get
// none from the file).
std::string prescan_obj(const std::string& path, std::string text, bool* corner_normals, ObjTexcoords* texcoords) {
  ObjReferences positions{"vertex"}, normals{"normal"}, uvs{"texture coordinate"};
  uint64_t faces = 0, textured_corners = 0, plain_corners = 0;
  bool all_corners_have_normals = true;
  ObjTexcoords found;
  std::vector<std::array<uint32_t, 2>> face;  // (v, vt) of the face being read
  size_t pos = 0;
  for (uint64_t line_no = 1; pos < text.size(); ++line_no) {
    const size_t eol = std::min(text.find('\n', pos), text.size());
    const size_t line_start = pos;
    const std::string_view line(text.data() + pos, eol - pos);
    pos = eol + 1;
    Scanner scanner(line);
    const std::string_view keyword = scanner.token();
    if (keyword.empty() || keyword[0] == '#') continue;
    const std::string where = "line " + std::to_string(line_no);
    if (keyword == "mtllib") {
      text[line_start + static_cast<size_t>(keyword.data() - line.data())] = '#';
    } else if (keyword == "v" || keyword == "vn") {
      // Read as the reader reads them (OpenMesh 9 into floats, later versions into doubles), so that both agree
      // on which lines are records: a line the reader would skip is refused.
      const std::string rest(line.substr(static_cast<size_t>(keyword.data() + keyword.size() - line.data())));
      std::istringstream as_float(rest), as_double(rest);
      float x = 0, y = 0, z = 0;
      double dx = 0, dy = 0, dz = 0;
      as_float >> x >> y >> z;
      as_double >> dx >> dy >> dz;
      if (as_double.fail()) fail(path, where + ": " + std::string(keyword) + " needs three numbers");
      if (as_float.fail()) fail(path, where + ": a coordinate is out of range (beyond single precision)");
      ObjReferences& records = keyword == "v" ? positions : normals;
      if (++records.count > mesh_max_vertices)
        fail(path, "more than " + std::to_string(mesh_max_vertices) + " " + std::string(keyword) + " records");
      if (keyword == "v") check_obj_colour(path, where, as_double);  // "v x y z r g b"
    } else if (keyword == "vt") {
      found.records.push_back(read_vt(path, where, scanner));
      if (++uvs.count > mesh_max_vertices)
        fail(path, "more than " + std::to_string(mesh_max_vertices) + " vt records");
    } else if (keyword == "vc") {
      const size_t after = static_cast<size_t>(keyword.data() + keyword.size() - line.data());
      std::istringstream colour{std::string(line.substr(after))};
      check_obj_colour(path, where, colour);
    } else if (keyword == "f") {
      if (++faces > mesh_max_triangles) fail(path, "more than " + std::to_string(mesh_max_triangles) + " faces");
      face.clear();
      int corners = 0;
      for (std::string_view corner = scanner.token(); !corner.empty(); corner = scanner.token(), ++corners) {
        // v, v/t, v//n or v/t/n.
        const size_t slash = corner.find('/');
        const auto vertex = parse_signed(corner.substr(0, slash));
        if (!vertex || *vertex == 0) fail(path, where + ": bad face corner " + shown(corner));
        const uint64_t v = positions.use(path, where, *vertex, line_no);
        if (const int64_t uv = corner_texcoord(path, where, corner); uv != 0) {
          ++textured_corners;
          face.push_back({static_cast<uint32_t>(v), static_cast<uint32_t>(uvs.use(path, where, uv, line_no))});
        } else {
          ++plain_corners;
        }
        const size_t second = slash == std::string_view::npos ? slash : corner.find('/', slash + 1);
        const std::string_view normal_token =
            second == std::string_view::npos ? std::string_view{} : corner.substr(second + 1);
        if (normal_token.empty()) {
          all_corners_have_normals = false;
          continue;
        }
        const auto normal = parse_signed(normal_token);
        if (!normal || *normal == 0) fail(path, where + ": bad face corner " + shown(corner));
        normals.use(path, where, *normal, line_no);
      }
      if (corners < 3) fail(path, where + ": a face needs at least three corners");
      if (static_cast<int>(face.size()) == corners) add_textured_face(found, face);
    }
  }
  positions.check(path);
  normals.check(path);
  uvs.check(path);
  if (textured_corners > 0 && plain_corners > 0)
    fail(path, "some face corners have texture coordinates and some do not");
  *corner_normals = all_corners_have_normals;
  if (textured_corners > 0) {
    found.face_starts.push_back(static_cast<uint32_t>(found.corners.size()));
    *texcoords = std::move(found);
  }
  return text;
}

}  // namespace fixel::host::meshio
