// SPDX-License-Identifier: MIT
// PLY: the header and body checked as OpenMesh's PLY reader will read them (ASCII and binary), so only a file it
// handles sanely is handed on.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <vector>

#include "mesh_scan.h"
#include "tool_error.h"

namespace fixel::host::meshio {

namespace {

enum class PlyType : uint8_t { none, int8, uint8, int16, uint16, int32, uint32, float32, float64 };

PlyType ply_type(std::string_view name) {
  if (name == "char" || name == "int8") return PlyType::int8;
  if (name == "uchar" || name == "uint8") return PlyType::uint8;
  if (name == "short" || name == "int16") return PlyType::int16;
  if (name == "ushort" || name == "uint16") return PlyType::uint16;
  if (name == "int" || name == "int32") return PlyType::int32;
  if (name == "uint" || name == "uint32") return PlyType::uint32;
  if (name == "float" || name == "float32") return PlyType::float32;
  if (name == "double" || name == "float64") return PlyType::float64;
  return PlyType::none;
}

size_t ply_size(PlyType type) {
  switch (type) {
    case PlyType::int8:
    case PlyType::uint8: return 1;
    case PlyType::int16:
    case PlyType::uint16: return 2;
    case PlyType::int32:
    case PlyType::uint32:
    case PlyType::float32: return 4;
    case PlyType::float64: return 8;
    case PlyType::none: break;
  }
  return 0;
}

bool ply_is_float(PlyType type) { return type == PlyType::float32 || type == PlyType::float64; }

// What OpenMesh's PLY reader does with a property; anything it would misread is refused by the pre-scan.
enum class PlyRole : uint8_t { skipped, coordinate, real, color, integer, indices, texcoords };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::none;
  PlyType count_type = PlyType::none;  // none: a scalar, not a list
  PlyRole role = PlyRole::skipped;
  size_t name_at = 0;  // where the name is in the file
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

bool is_color_name(const std::string& name) {
  return name == "red" || name == "green" || name == "blue" || name == "alpha" || name == "diffuse_red" ||
         name == "diffuse_green" || name == "diffuse_blue";
}

// The texture coordinate a vertex property holds: 0 for u (s), 1 for v (t), -1 for neither.
int texcoord_axis(std::string_view name) {
  if (name.starts_with("texture_")) name.remove_prefix(8);
  if (name == "u" || name == "s") return 0;
  if (name == "v" || name == "t") return 1;
  return -1;
}

PlyRole ply_role(const std::string& element, const PlyProperty& p) {
  const bool list = p.count_type != PlyType::none;
  if (element == "vertex") {
    if (list) return PlyRole::skipped;
    if (p.name == "x" || p.name == "y" || p.name == "z") return PlyRole::coordinate;
    if (p.name == "nx" || p.name == "ny" || p.name == "nz" || texcoord_axis(p.name) >= 0) return PlyRole::real;
    if (is_color_name(p.name)) return PlyRole::color;
  } else if (element == "face") {
    if (list && (p.name == "vertex_indices" || p.name == "vertex_index")) return PlyRole::indices;
    if (list && p.name == "texcoord") return PlyRole::texcoords;
    if (!list && (p.name == "red" || p.name == "green" || p.name == "blue" || p.name == "alpha")) return PlyRole::color;
    if (!list && p.name == "texnumber") return PlyRole::integer;
  }
  return PlyRole::skipped;
}

// One header line's tokens.
std::vector<std::string_view> split_tokens(std::string_view line) {
  std::vector<std::string_view> tokens;
  Scanner scanner(line);
  for (std::string_view t = scanner.token(); !t.empty(); t = scanner.token()) tokens.push_back(t);
  return tokens;
}

struct PlyHeader {
  bool binary = false, big_endian = false;
  std::vector<PlyElement> elements;
  size_t body = 0;  // offset of the first byte after the end_header line
};

PlyHeader parse_ply_header(const std::string& path, std::string_view text) {
  PlyHeader header;
  size_t pos = 0;
  size_t last_token_end = 0;  // end of the last token of the last non-comment line
  bool last_was_comment = false;
  size_t end_header_at = std::string_view::npos;
  for (int line_no = 1; pos < text.size(); ++line_no) {
    const size_t eol = text.find('\n', pos);
    const size_t line_start = pos;
    std::string_view line = text.substr(pos, (eol == std::string_view::npos ? text.size() : eol) - pos);
    pos = eol == std::string_view::npos ? text.size() : eol + 1;
    const auto tokens = split_tokens(line);
    const std::string where = "PLY header line " + std::to_string(line_no);
    if (line_no == 1) {
      if (tokens.size() != 1 || (tokens[0] != "ply" && tokens[0] != "PLY")) fail(path, "not a PLY file");
      continue;
    }
    if (line_no == 2) {
      // A version `stream >> float` cannot read would leave the reader's header loop spinning forever.
      const auto version = tokens.size() == 3 ? parse_real(tokens[2]) : std::nullopt;
      if (!version || tokens[0] != "format" || !(std::fabs(*version) <= FLT_MAX))
        fail(path, where + ": expected 'format TYPE VERSION'");
      if (tokens[1] == "binary_little_endian" || tokens[1] == "binary_big_endian") {
        header.binary = true;
        header.big_endian = tokens[1] == "binary_big_endian";
      } else if (tokens[1] != "ascii") {
        fail(path, where + ": unknown format " + shown(tokens[1]));
      }
      last_token_end = static_cast<size_t>(tokens.back().data() + tokens.back().size() - text.data());
      continue;
    }
    if (tokens.empty()) fail(path, where + ": empty header line");
    if (tokens[0] == "comment") {
      last_was_comment = true;
      continue;
    }
    if (tokens[0] == "end_header") {
      if (tokens.size() != 1) fail(path, where + ": text after end_header");
      end_header_at = line_start + static_cast<size_t>(tokens[0].data() - line.data());
      break;
    }
    last_was_comment = false;
    last_token_end = static_cast<size_t>(tokens.back().data() + tokens.back().size() - text.data());
    if (tokens[0] == "element") {
      const auto count = tokens.size() == 3 ? parse_unsigned(tokens[2]) : std::nullopt;
      if (!count || *count > 0xFFFFFFFFu) fail(path, where + ": expected 'element NAME COUNT'");
      for (const auto& e : header.elements)
        if (e.name == tokens[1]) fail(path, where + ": a second element " + shown(tokens[1]));
      header.elements.push_back({std::string(tokens[1]), *count, {}});
      continue;
    }
    if (tokens[0] != "property") {
      // obj_info and the like: OpenMesh reads each word of such a line as a header keyword and ignores it, which
      // is harmless unless one of the words is a keyword it acts on.
      for (const auto& t : tokens)
        if (t == "element" || t == "property" || t == "comment" || t == "end_header")
          fail(path, where + ": " + shown(t) + " inside a line the reader does not understand");
      continue;
    }
    if (header.elements.empty()) fail(path, where + ": property before any element");
    PlyElement& element = header.elements.back();
    PlyProperty property;
    if (tokens.size() == 5 && tokens[1] == "list") {
      property.count_type = ply_type(tokens[2]);
      property.type = ply_type(tokens[3]);
      property.name = tokens[4];
      property.name_at = static_cast<size_t>(tokens[4].data() - text.data());
      // The only list counts OpenMesh reads.
      if (tokens[2] != "uchar" && tokens[2] != "uint8" && tokens[2] != "uint16" && tokens[2] != "int")
        fail(path, where + ": list count type " + shown(tokens[2]) + " is not supported");
    } else if (tokens.size() == 3) {
      property.type = ply_type(tokens[1]);
      property.name = tokens[2];
      property.name_at = static_cast<size_t>(tokens[2].data() - text.data());
    } else {
      fail(path, where + ": expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME'");
    }
    if (property.type == PlyType::none) fail(path, where + ": unknown property type");
    property.role = ply_role(element.name, property);
    const bool list = property.count_type != PlyType::none;
    if (list && property.role == PlyRole::skipped)
      fail(path, where + ": list property " + shown(property.name) + " of element " + shown(element.name) +
                     " is not supported");
    if (property.role == PlyRole::indices && ply_is_float(property.type))
      fail(path, where + ": vertex indices must be integers");
    if (property.role == PlyRole::indices && !element.properties.empty())
      fail(path, where + ": vertex_indices must be the first face property");
    if (property.role == PlyRole::texcoords && !ply_is_float(property.type))
      fail(path, where + ": texture coordinates must be float or double");
    if (property.role == PlyRole::integer && ply_is_float(property.type))
      fail(path, where + ": " + shown(property.name) + " must be an integer");
    if (header.binary && (property.role == PlyRole::coordinate || property.role == PlyRole::real) &&
        !ply_is_float(property.type))
      fail(path, where + ": " + shown(property.name) + " must be float or double in a binary PLY");
    element.properties.push_back(property);
  }
  if (end_header_at == std::string_view::npos) fail(path, "PLY header has no end_header");
  header.body = pos;
  if (header.binary) {
    // OpenMesh finds the binary data 12 bytes (14 with CRLF) after the last token it read before end_header;
    // a header where that is not where the data starts would be misread.
    const size_t from = last_was_comment ? end_header_at : last_token_end;
    const bool crlf = from + 1 < text.size() && text[from] == '\r' && text[from + 1] == '\n';
    if (from + (crlf ? 14 : 12) != header.body)
      fail(path, "PLY header ends in a way the reader misreads (a comment or spaces just before end_header)");
  }
  return header;
}

void check_ply_elements(const std::string& path, const PlyHeader& header, size_t file_bytes) {
  const PlyElement* vertex = nullptr;
  const PlyElement* face = nullptr;
  for (const auto& e : header.elements) {
    if (e.name == "vertex") vertex = &e;
    if (e.name == "face") {
      face = &e;
      if (!vertex) fail(path, "PLY face element comes before the vertex element");
    }
    if (e.count > 0 && e.properties.empty()) fail(path, "PLY element " + shown(e.name) + " has no properties");
    uint64_t min_bytes = 0;
    for (const auto& p : e.properties)
      min_bytes += header.binary ? ply_size(p.count_type == PlyType::none ? p.type : p.count_type) : 2;
    if (e.count > file_bytes / std::max<uint64_t>(min_bytes, 1))
      fail(path, "PLY element " + shown(e.name) + " declares " + std::to_string(e.count) +
                     " entries, more than the file can hold");
  }
  if (!vertex) fail(path, "PLY file has no vertex element");
  for (const char* axis : {"x", "y", "z"})
    if (std::count_if(vertex->properties.begin(), vertex->properties.end(),
                      [&](const PlyProperty& p) { return p.name == axis; }) != 1)
      fail(path, std::string("PLY vertex element needs exactly one property ") + axis);
  check_counts(path, vertex->count, face ? face->count : 0, 0, file_bytes);
}

// A binary integer of a PLY type at data (which has the bytes), in the file's byte order.
int64_t ply_integer(const char* data, PlyType type, bool big_endian) {
  uint8_t b[8] = {};
  const size_t n = ply_size(type);
  for (size_t i = 0; i < n; ++i) b[i] = static_cast<uint8_t>(data[big_endian ? n - 1 - i : i]);
  uint64_t u = 0;
  for (size_t i = n; i-- > 0;) u = (u << 8) | b[i];
  switch (type) {
    case PlyType::int8: return static_cast<int8_t>(u);
    case PlyType::int16: return static_cast<int16_t>(u);
    case PlyType::int32: return static_cast<int32_t>(u);
    default: return static_cast<int64_t>(u);
  }
}

// Walks the binary body up to the face element (where OpenMesh stops), checking every list against the file.
void scan_ply_binary(const std::string& path, const PlyHeader& header, std::string_view bytes, uint64_t vertices) {
  size_t at = header.body;
  for (const auto& e : header.elements) {
    for (uint64_t i = 0; i < e.count; ++i) {
      const std::string where = e.name + " " + std::to_string(i);
      auto take = [&](uint64_t n) {
        if (bytes.size() - at < n) fail(path, where + " runs past the end of the file");
        const char* p = bytes.data() + at;
        at += static_cast<size_t>(n);
        return p;
      };
      for (const auto& p : e.properties) {
        if (p.count_type == PlyType::none) {
          take(ply_size(p.type));
          continue;
        }
        const int64_t count = ply_integer(take(ply_size(p.count_type)), p.count_type, header.big_endian);
        if (count < 0) fail(path, where + ": negative list length");
        if (p.role == PlyRole::indices) {
          if (count < 3) fail(path, where + " has " + std::to_string(count) + " vertices");
          const char* data = take(static_cast<uint64_t>(count) * ply_size(p.type));
          for (int64_t k = 0; k < count; ++k) {
            const int64_t index =
                ply_integer(data + static_cast<size_t>(k) * ply_size(p.type), p.type, header.big_endian);
            if (index < 0 || static_cast<uint64_t>(index) >= vertices)
              fail(path,
                   where + " refers to vertex " + std::to_string(index) + "; there are " + std::to_string(vertices));
          }
        } else {
          take(static_cast<uint64_t>(count) * ply_size(p.type));
        }
      }
    }
    if (e.name == "face") break;
  }
}

// The ASCII body, token by token as OpenMesh reads it: numbers where it reads numbers, lists checked.
void scan_ply_ascii(const std::string& path, const PlyHeader& header, std::string_view text, uint64_t vertices) {
  Scanner in(text, header.body);
  for (const auto& e : header.elements) {
    for (uint64_t i = 0; i < e.count; ++i) {
      const std::string where = e.name + " " + std::to_string(i);
      auto next = [&] {
        const std::string_view t = in.token();
        if (t.empty()) fail(path, "unexpected end of file in " + where);
        return t;
      };
      auto expect_integer = [&](std::string_view t) {
        if (!parse_signed(t)) fail(path, where + ": " + shown(t) + " is not an integer");
      };
      for (const auto& p : e.properties) {
        if (p.count_type == PlyType::none) {
          const std::string_view t = next();
          if (p.role == PlyRole::coordinate || p.role == PlyRole::real ||
              (p.role == PlyRole::color && ply_is_float(p.type)))
            expect_float(path, t, where);
          else if (p.role == PlyRole::color || p.role == PlyRole::integer)
            expect_integer(t);
          continue;
        }
        const std::string_view count_token = next();
        const auto count = parse_unsigned(count_token);
        if (!count) fail(path, where + ": bad list length " + shown(count_token));
        if (p.role == PlyRole::indices && *count < 3)
          fail(path, where + " has " + std::to_string(*count) + " vertices");
        for (uint64_t k = 0; k < *count; ++k) {
          const std::string_view t = next();
          if (p.role != PlyRole::indices) continue;
          const auto index = parse_unsigned(t);
          if (!index || *index >= vertices)
            fail(path, where + " refers to vertex " + shown(t) + "; there are " + std::to_string(vertices));
        }
      }
    }
    if (e.name == "face") break;
  }
}

// OpenMesh 9's reader takes u or s, and v or t, as texture coordinates, but not texture_u and the like: those are
// renamed in place, right-aligned so that every later byte (the binary body above all) keeps its offset.
void rename_texcoords(const std::string& path, const PlyElement& vertex, std::string& bytes) {
  int count[2] = {0, 0};
  for (const auto& p : vertex.properties) {
    const int axis = texcoord_axis(p.name);
    if (axis < 0 || p.count_type != PlyType::none) continue;
    ++count[axis];
    if (!p.name.starts_with("texture_")) continue;
    bytes.replace(p.name_at, p.name.size(), std::string(p.name.size() - 1, ' ') + p.name.back());
  }
  if (count[0] > 1 || count[1] > 1) fail(path, "PLY vertex element has more than one u (s) or v (t) property");
  if (count[0] != count[1]) fail(path, "PLY vertex texture coordinates need both u and v (or s and t)");
}

}  // namespace

void prescan_ply(const std::string& path, std::string& bytes) {
  const PlyHeader header = parse_ply_header(path, bytes);
  check_ply_elements(path, header, bytes.size());
  uint64_t vertices = 0;
  for (const auto& e : header.elements)
    if (e.name == "vertex") vertices = e.count;
  if (header.binary)
    scan_ply_binary(path, header, bytes, vertices);
  else
    scan_ply_ascii(path, header, bytes, vertices);
  for (const auto& e : header.elements)
    if (e.name == "vertex") rename_texcoords(path, e, bytes);
}

}  // namespace fixel::host::meshio
