// Mesh import, inspection, simplification and OBJ output.
//
// OpenMesh's readers trust their input: a huge count in a header makes them reserve gigabytes or loop for hours,
// an out-of-range OBJ index makes them write out of bounds, a PLY header without end_header makes them spin. So
// every file is read into memory and pre-scanned here, mirroring how the OpenMesh reader will tokenize it, and
// only a file the reader will handle sanely is handed on.

// OpenMesh's vectors leave their elements uninitialized by design, and GCC flags the copies OpenMesh makes of
// them inside the standard library; the region has to open before the first standard header is read.
#pragma GCC diagnostic push
#if defined(__GNUC__) && !defined(__clang__)  // clang has no such warning, and warns about the unknown name
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "mesh_io.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <algorithm>
#include <cctype>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include "bake.h"
#include "fixel/mesh.h"
#include "output_files.h"
#include "tool_error.h"
#pragma GCC diagnostic pop

namespace fixel::host {

namespace {

// --- The OpenMesh side ----------------------------------------------------------------------------------------

struct OmTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  using Color = OpenMesh::Vec4uc;
  // Status on vertices also lets the importer mark the vertices it duplicates to split non-manifold faces.
  VertexAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::Color | OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status);
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<OmTraits>;

// OpenMesh reports through its own streams and, in places, std::cerr; a tool's only output on failure is its one
// ToolError line. The OpenMesh streams are silenced for good, std::cerr while a reader runs.
class QuietOpenMesh {
 public:
  QuietOpenMesh() {
    static const bool silenced = [] {
      omerr().disable();
      omout().disable();
      omlog().disable();
      return true;
    }();
    (void)silenced;
    saved_ = std::cerr.rdbuf(nullptr);
  }
  ~QuietOpenMesh() { std::cerr.rdbuf(saved_); }
  QuietOpenMesh(const QuietOpenMesh&) = delete;
  QuietOpenMesh& operator=(const QuietOpenMesh&) = delete;

 private:
  std::streambuf* saved_;
};

// --- Reading the file --------------------------------------------------------------------------------------

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// The whole file, after checking it is a regular, non-empty file under the size limit.
std::string read_mesh_file(const std::string& path) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (error || !std::filesystem::exists(status)) fail(path, "no such file");
  if (std::filesystem::is_directory(status)) fail(path, "is a directory, not a mesh file");
  if (!std::filesystem::is_regular_file(status)) fail(path, "not a regular file");
  const auto size = std::filesystem::file_size(path, error);
  if (error) fail(path, "cannot read: " + error.message());
  if (size == 0) fail(path, "empty file");
  if (size >= kMaxMeshFileBytes)
    fail(path, "file is " + std::to_string(size) + " bytes; mesh files must be under 512 MiB");
  std::ifstream in(path, std::ios::binary);
  std::string bytes(static_cast<size_t>(size), '\0');
  if (!in.read(bytes.data(), static_cast<std::streamsize>(size))) fail(path, "cannot read the file");
  return bytes;
}

// --- Scanning text as an istream does --------------------------------------------------------------------------

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

// Whitespace-separated tokens and lines of text held in memory, split the way `in >> token` and getline split.
class Scanner {
 public:
  explicit Scanner(std::string_view text, size_t position = 0) : text_(text), pos_(position) {}

  // The next token, skipping any whitespace including newlines; empty at the end of the text.
  std::string_view token() {
    while (pos_ < text_.size() && is_space(text_[pos_])) ++pos_;
    const size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  // The rest of the current line, through its '\n'; returns it without the '\n'.
  std::string_view skip_line() {
    const size_t eol = text_.find('\n', pos_);
    const std::string_view rest = text_.substr(pos_, eol == std::string_view::npos ? std::string_view::npos : eol - pos_);
    pos_ = eol == std::string_view::npos ? text_.size() : eol + 1;
    return rest;
  }

 private:
  std::string_view text_;
  size_t pos_;
};

// A token for a message: at most 24 characters, unprintable bytes as '?'.
std::string shown(std::string_view token) {
  std::string out = "'";
  for (char c : token.substr(0, 24)) out += (c >= 32 && c < 127) ? c : '?';
  return out + (token.size() > 24 ? "...'" : "'");
}

std::optional<uint64_t> parse_unsigned(std::string_view s) {
  if (s.empty() || s.size() > 18) return std::nullopt;
  uint64_t value = 0;
  for (char c : s) {
    if (!is_digit(c)) return std::nullopt;
    value = value * 10 + static_cast<uint64_t>(c - '0');
  }
  return value;
}

std::optional<int64_t> parse_signed(std::string_view s) {
  const bool negative = !s.empty() && s[0] == '-';
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) s.remove_prefix(1);
  const auto magnitude = parse_unsigned(s);
  if (!magnitude) return std::nullopt;
  return negative ? -static_cast<int64_t>(*magnitude) : static_cast<int64_t>(*magnitude);
}

// A decimal number, [+-](digits[.digits] | .digits)[(e|E)[+-]digits], the whole token: what `stream >> float`
// reads completely. Anything else (hex, nan, inf, trailing junk) would leave the reader's stream misaligned.
std::optional<double> parse_real(std::string_view s) {
  size_t i = 0, digits = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  for (; i < s.size() && is_digit(s[i]); ++i) ++digits;
  if (i < s.size() && s[i] == '.')
    for (++i; i < s.size() && is_digit(s[i]); ++i) ++digits;
  if (digits == 0) return std::nullopt;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    size_t exponent_digits = 0;
    for (; i < s.size() && is_digit(s[i]); ++i) ++exponent_digits;
    if (exponent_digits == 0) return std::nullopt;
  }
  if (i != s.size()) return std::nullopt;
  const char* first = s.data() + (s[0] == '+' ? 1 : 0);
  double value = 0;
  const auto result = std::from_chars(first, s.data() + s.size(), value);
  if (result.ec != std::errc{} || result.ptr != s.data() + s.size()) return std::nullopt;
  return value;
}

// A number the reader reads with `stream >> float`: a float overflow would fail its stream.
void expect_float(const std::string& path, std::string_view token, const std::string& what) {
  if (token.empty()) fail(path, "unexpected end of file in " + what);
  const auto value = parse_real(token);
  if (!value) fail(path, what + ": " + shown(token) + " is not a number");
  if (!(std::fabs(*value) <= FLT_MAX)) fail(path, what + ": " + shown(token) + " is out of range");
}

// Counts declared by a header, checked before any reader allocates for them.
void check_counts(const std::string& path, uint64_t vertices, uint64_t faces, uint64_t min_bytes, size_t file_bytes) {
  if (vertices > mesh_max_vertices)
    fail(path, "declares " + std::to_string(vertices) + " vertices; at most " + std::to_string(mesh_max_vertices) +
                   " are supported");
  if (faces > mesh_max_triangles)
    fail(path, "declares " + std::to_string(faces) + " faces; at most " + std::to_string(mesh_max_triangles) +
                   " are supported");
  if (min_bytes > file_bytes)
    fail(path, "declares " + std::to_string(vertices) + " vertices and " + std::to_string(faces) +
                   " faces, more than its " + std::to_string(file_bytes) + " bytes can hold");
}

// --- STL -------------------------------------------------------------------------------------------------------

// OpenMesh reads an STL as binary exactly when 84 + 50·n equals the file size, and as ASCII otherwise; a broken
// binary file must not be read as text.
void prescan_stl(const std::string& path, std::string_view bytes) {
  uint64_t triangles = 0;
  if (bytes.size() >= 84) {
    uint32_t n = 0;
    std::memcpy(&n, bytes.data() + 80, 4);
    triangles = n;
    if (84 + 50 * triangles == bytes.size()) {
      // The reader merges vertices by position with a comparison NaN defeats, so NaN is caught here.
      for (uint64_t t = 0; t < triangles; ++t)
        for (size_t k = 0; k < 9; ++k) {
          float c = 0;
          std::memcpy(&c, bytes.data() + 84 + 50 * t + 12 + 4 * k, 4);
          if (!std::isfinite(c)) fail(path, "triangle " + std::to_string(t) + " has a non-finite coordinate");
        }
      return;
    }
  }
  const size_t first = bytes.find_first_not_of(" \t\r\n");
  const bool solid = first != std::string_view::npos && bytes.size() - first >= 5 &&
                     strncasecmp(bytes.data() + first, "solid", 5) == 0;
  if (solid && bytes.find('\0') == std::string_view::npos) return;
  if (bytes.size() < 84) fail(path, "too short for a binary STL and not an ASCII STL");
  fail(path, "binary STL header says " + std::to_string(triangles) + " triangles (" +
                 std::to_string(84 + 50 * triangles) + " bytes) but the file has " + std::to_string(bytes.size()) +
                 " bytes: truncated or corrupt");
}

// --- OFF -------------------------------------------------------------------------------------------------------

// The colour OpenMesh's OFF reader takes from the rest of a vertex line (its getColorType): the items counted by
// their single spaces after trimming, less two texture coordinates with ST. Three or four items are integer channels
// unless the first holds a '.'; five or six (sic) are read as three or four float channels. Float channels become
// bytes as (unsigned char)(c · 255 + 0.5): undefined behaviour outside about [0, 1], and for what the stream leaves
// after a failed read. Integer channels convert without harm.
void check_off_colour(const std::string& path, const std::string& where, std::string_view rest, bool texcoords) {
  while (!rest.empty() && is_space(rest.front())) rest.remove_prefix(1);  // is_space: std::isspace's set
  while (!rest.empty() && is_space(rest.back())) rest.remove_suffix(1);
  if (rest.empty()) return;
  const int items = 1 + int(std::count(rest.begin(), rest.end(), ' ')) - (texcoords ? 2 : 0);
  const bool point = rest.substr(0, rest.find(' ')).find('.') != std::string_view::npos;
  const int floats = (items == 3 || items == 4) ? (point ? items : 0) : (items == 5 || items == 6) ? items - 2 : 0;
  std::istringstream channels{std::string(rest)};
  for (int k = 0; k < floats; ++k) {
    float c = 0;
    channels >> c;
    if (channels.fail() || !(c >= 0 && c <= 1)) fail(path, where + ": float colour channels must be numbers in [0, 1]");
  }
}

// OpenMesh's ASCII OFF reader: header line [ST][C][N]OFF; counts "V F E" after it; per vertex 3 numbers (6 with
// N) then the rest of the line; per face "k i1 .. ik" (then the rest of the line with C). It checks none of the
// counts against the data, so this does.
void prescan_off(const std::string& path, std::string_view text) {
  const size_t eol = text.find('\n');
  std::string_view header = text.substr(0, eol);
  while (!header.empty() && is_space(header.back())) header.remove_suffix(1);
  std::string_view keyword = header;
  const bool texcoords = keyword.substr(0, 2) == "ST";
  if (texcoords) keyword.remove_prefix(2);
  const bool colors = !keyword.empty() && keyword[0] == 'C';
  if (colors) keyword.remove_prefix(1);
  const bool normals = !keyword.empty() && keyword[0] == 'N';
  if (normals) keyword.remove_prefix(1);
  if (keyword.substr(0, 3) == "OFF" && keyword.find("BINARY") != std::string_view::npos)
    fail(path, "binary OFF is not supported; use ASCII OFF, PLY or OBJ");
  if (keyword != "OFF")
    fail(path, "not an OFF header: the first line must be [ST][C][N]OFF alone, the counts on the next line");
  if (eol == std::string_view::npos) fail(path, "no vertex and face counts after the OFF line");

  Scanner in(text, eol + 1);
  const auto vertices = parse_unsigned(in.token());
  const auto faces = parse_unsigned(in.token());
  const auto edges = parse_unsigned(in.token());
  if (!vertices || !faces || !edges) fail(path, "bad vertex, face and edge counts after the OFF line");
  // Each vertex takes at least "0 0 0\n", each face "3 0 1 2\n".
  check_counts(path, *vertices, *faces, *vertices * 6 + *faces * 8, text.size());

  const int coordinates = normals ? 6 : 3;
  for (uint64_t v = 0; v < *vertices; ++v) {
    const std::string where = "vertex " + std::to_string(v);
    for (int k = 0; k < coordinates; ++k) expect_float(path, in.token(), where);
    const std::string_view rest = in.skip_line();
    if (colors) check_off_colour(path, where, rest, texcoords);
  }
  for (uint64_t f = 0; f < *faces; ++f) {
    const std::string_view count_token = in.token();
    const auto count = parse_unsigned(count_token);
    if (!count) fail(path, "face " + std::to_string(f) + ": bad vertex count " + shown(count_token));
    if (*count < 3) fail(path, "face " + std::to_string(f) + " has " + std::to_string(*count) + " vertices");
    for (uint64_t k = 0; k < *count; ++k) {
      const std::string_view token = in.token();
      const auto index = parse_unsigned(token);
      if (token.empty()) fail(path, "unexpected end of file in face " + std::to_string(f));
      if (!index || *index >= *vertices)
        fail(path, "face " + std::to_string(f) + " refers to vertex " + shown(token) + "; there are " +
                       std::to_string(*vertices));
    }
    if (colors) in.skip_line();
  }
}

// --- PLY -------------------------------------------------------------------------------------------------------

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

PlyRole ply_role(const std::string& element, const PlyProperty& p) {
  const bool list = p.count_type != PlyType::none;
  if (element == "vertex") {
    if (list) return PlyRole::skipped;
    if (p.name == "x" || p.name == "y" || p.name == "z") return PlyRole::coordinate;
    if (p.name == "nx" || p.name == "ny" || p.name == "nz" || p.name == "u" || p.name == "v" || p.name == "s" ||
        p.name == "t")
      return PlyRole::real;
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
      // The only list counts OpenMesh reads.
      if (tokens[2] != "uchar" && tokens[2] != "uint8" && tokens[2] != "uint16" && tokens[2] != "int")
        fail(path, where + ": list count type " + shown(tokens[2]) + " is not supported");
    } else if (tokens.size() == 3) {
      property.type = ply_type(tokens[1]);
      property.name = tokens[2];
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

void prescan_ply(const std::string& path, std::string_view bytes) {
  const PlyHeader header = parse_ply_header(path, bytes);
  check_ply_elements(path, header, bytes.size());
  uint64_t vertices = 0;
  for (const auto& e : header.elements)
    if (e.name == "vertex") vertices = e.count;
  if (header.binary)
    scan_ply_binary(path, header, bytes, vertices);
  else
    scan_ply_ascii(path, header, bytes, vertices);
}

// --- OBJ -------------------------------------------------------------------------------------------------------

// References from faces to one kind of OBJ record (v or vn): 1-based, or negative, counted back from the last
// record so far. Forward references are allowed (the reader reads all records first), so the largest positive
// index is checked at the end.
struct ObjReferences {
  const char* what;
  uint64_t count = 0, largest = 0, largest_line = 0;

  void use(const std::string& path, const std::string& where, int64_t index, uint64_t line_no) {
    if (index < 0 && static_cast<uint64_t>(-index) > count)
      fail(path, where + ": relative " + what + " index " + std::to_string(index) + " reaches before the first");
    if (index > 0 && static_cast<uint64_t>(index) > largest) {
      largest = static_cast<uint64_t>(index);
      largest_line = line_no;
    }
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

// OpenMesh's OBJ reader writes through any face index it is given, so every face corner is checked here. Returns
// the text to hand to the reader with mtllib lines commented out: the reader would open whatever file they name,
// and materials are not used. *corner_normals says whether every corner names a normal (if not, some vertices get
// none from the file).
std::string prescan_obj(const std::string& path, std::string text, bool* corner_normals) {
  ObjReferences positions{"vertex"}, normals{"normal"};
  uint64_t faces = 0;
  bool all_corners_have_normals = true;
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
    } else if (keyword == "vc") {
      const size_t after = static_cast<size_t>(keyword.data() + keyword.size() - line.data());
      std::istringstream colour{std::string(line.substr(after))};
      check_obj_colour(path, where, colour);
    } else if (keyword == "f") {
      if (++faces > mesh_max_triangles) fail(path, "more than " + std::to_string(mesh_max_triangles) + " faces");
      int corners = 0;
      for (std::string_view corner = scanner.token(); !corner.empty(); corner = scanner.token(), ++corners) {
        // v, v/t, v//n or v/t/n; the texture coordinate is not read.
        const size_t slash = corner.find('/');
        const auto vertex = parse_signed(corner.substr(0, slash));
        if (!vertex || *vertex == 0) fail(path, where + ": bad face corner " + shown(corner));
        positions.use(path, where, *vertex, line_no);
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
    }
  }
  positions.check(path);
  normals.check(path);
  *corner_normals = all_corners_have_normals;
  return text;
}

// --- From OpenMesh to HostMesh ---------------------------------------------------------------------------------

// The importer splits a face it cannot add to the half-edge structure (a non-manifold one) onto fresh copies of
// its vertices, which carry no normal or colour. A copy is folded back onto the vertex it copies when that is
// unambiguous (one unmarked vertex at that position), so the mesh keeps the file's connectivity; any other copy
// stays a vertex of its own, with a computed normal and the colour of a vertex at its position.
HostMesh from_openmesh(const std::string& path, OmMesh& om, bool file_normals, bool file_colors) {
  struct Original {
    uint32_t vertex;  // index in the HostMesh
    bool unique;
  };
  const size_t n = om.n_vertices();
  auto handle = [](size_t i) { return OmMesh::VertexHandle(static_cast<int>(i)); };
  auto position = [&](size_t i) {
    const auto& p = om.point(handle(i));
    return std::array<double, 3>{p[0], p[1], p[2]};
  };
  HostMesh mesh;
  std::vector<bool> file_normal;  // per HostMesh vertex: the normal is the file's
  std::vector<uint32_t> remap(n);
  std::map<std::array<double, 3>, Original> originals;
  auto add_vertex = [&](size_t i, bool normal_from_file) {
    remap[i] = static_cast<uint32_t>(mesh.positions.size());
    mesh.positions.push_back(position(i));
    const auto& normal = om.normal(handle(i));
    const double length = normal.norm();
    const bool usable = normal_from_file && std::isfinite(length) && length > 0;
    file_normal.push_back(usable);
    mesh.normals.push_back(usable ? std::array<double, 3>{normal[0] / length, normal[1] / length, normal[2] / length}
                                  : std::array<double, 3>{0, 0, 1});
    if (file_colors) {
      const auto& c = om.color(handle(i));
      mesh.colors.push_back({c[0], c[1], c[2], c[3]});
    }
  };
  for (size_t i = 0; i < n; ++i) {
    const auto p = position(i);
    for (double c : p)
      if (!std::isfinite(c)) fail(path, "vertex " + std::to_string(i) + " has a non-finite coordinate");
    if (om.status(handle(i)).fixed_nonmanifold()) continue;
    add_vertex(i, file_normals);
    const auto [it, inserted] = originals.try_emplace(p, Original{remap[i], true});
    if (!inserted) it->second.unique = false;
  }
  for (size_t i = 0; i < n; ++i) {
    if (!om.status(handle(i)).fixed_nonmanifold()) continue;
    const auto it = originals.find(position(i));
    if (it != originals.end() && it->second.unique) {
      remap[i] = it->second.vertex;
      continue;
    }
    add_vertex(i, false);
    if (file_colors && it != originals.end()) mesh.colors.back() = mesh.colors[it->second.vertex];
  }
  for (const auto& fh : om.faces()) {
    std::array<uint32_t, 3> t{};
    size_t k = 0;
    for (const auto& v : om.fv_range(fh)) t[k++] = remap[static_cast<size_t>(v.idx())];
    mesh.triangles.push_back(t);
  }
  if (mesh.triangles.empty()) fail(path, "no faces");
  // Area-weighted normals wherever the file gave none.
  if (std::find(file_normal.begin(), file_normal.end(), false) != file_normal.end()) {
    HostMesh computed = mesh;
    compute_vertex_normals(computed);
    for (size_t i = 0; i < mesh.normals.size(); ++i)
      if (!file_normal[i]) mesh.normals[i] = computed.normals[i];
  }
  return mesh;
}

HostMesh load_with_openmesh(const std::string& path, const std::string& ext, std::string bytes, bool* had_normals) {
  bool corner_normals = true;
  if (ext == ".stl") prescan_stl(path, bytes);
  if (ext == ".off") prescan_off(path, bytes);
  if (ext == ".ply") prescan_ply(path, bytes);
  if (ext == ".obj") bytes = prescan_obj(path, std::move(bytes), &corner_normals);

  OmMesh om;
  OpenMesh::IO::Options options = OpenMesh::IO::Options::VertexNormal | OpenMesh::IO::Options::VertexColor;
  bool read = false;
  try {
    QuietOpenMesh quiet;
    if (ext == ".obj") {
      std::istringstream stream(std::move(bytes));
      read = OpenMesh::IO::read_mesh(om, stream, ".obj", options);
    } else {
      bytes = {};  // the reader opens the file again (the OFF reader keeps header state only a file read sets)
      read = OpenMesh::IO::read_mesh(om, path, options);
    }
  } catch (const std::exception& e) {
    fail(path, std::string("cannot read: ") + e.what());
  }
  if (!read) fail(path, "cannot read: OpenMesh rejected the file");
  // The STL reader hands back the options it was given; STL has no vertex normals or colours.
  const bool stl = ext == ".stl";
  const bool normals = !stl && options.vertex_has_normal() && corner_normals;
  HostMesh mesh = from_openmesh(path, om, normals, !stl && options.vertex_has_color());
  if (had_normals) *had_normals = normals;
  return mesh;
}

HostMesh load_baked(const std::string& path, const std::string& bytes, bool* had_normals) {
  HostMesh mesh = unbake(bytes.data(), bytes.size(), path);
  if (had_normals) *had_normals = true;
  return mesh;
}

std::array<double, 3> cross(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
std::array<double, 3> operator-(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
double dot(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

}  // namespace

HostMesh load_mesh(const std::string& path, bool* had_normals) {
  const std::string ext = lower_extension(path);
  if (ext != ".obj" && ext != ".ply" && ext != ".off" && ext != ".stl" && ext != ".fxm")
    fail(path, "unknown mesh format " + shown(ext) + " (expected .obj, .ply, .off, .stl or .fxm)");
  std::string bytes = read_mesh_file(path);
  if (ext == ".fxm") return load_baked(path, bytes, had_normals);
  return load_with_openmesh(path, ext, std::move(bytes), had_normals);
}

void compute_vertex_normals(HostMesh& mesh) {
  std::vector<std::array<double, 3>> sum(mesh.positions.size(), {0, 0, 0});
  for (const auto& t : mesh.triangles) {
    const auto n = cross(mesh.positions[t[1]] - mesh.positions[t[0]], mesh.positions[t[2]] - mesh.positions[t[0]]);
    for (uint32_t v : t)
      for (int k = 0; k < 3; ++k) sum[v][static_cast<size_t>(k)] += n[static_cast<size_t>(k)];
  }
  mesh.normals.resize(mesh.positions.size());
  for (size_t i = 0; i < sum.size(); ++i) {
    const double length = std::sqrt(dot(sum[i], sum[i]));
    mesh.normals[i] = length > 0 && std::isfinite(length)
                          ? std::array<double, 3>{sum[i][0] / length, sum[i][1] / length, sum[i][2] / length}
                          : std::array<double, 3>{0, 0, 1};
  }
}

MeshReport inspect_mesh(const HostMesh& mesh, bool had_normals) {
  MeshReport report;
  report.vertices = mesh.positions.size();
  report.triangles = mesh.triangles.size();
  report.had_normals = had_normals;
  if (!mesh.positions.empty()) report.min = report.max = mesh.positions[0];
  for (const auto& p : mesh.positions)
    for (size_t k = 0; k < 3; ++k) {
      report.min[k] = std::min(report.min[k], p[k]);
      report.max[k] = std::max(report.max[k], p[k]);
    }
  std::vector<bool> used(mesh.positions.size(), false);
  std::unordered_map<uint64_t, uint32_t> edge_faces;  // undirected edge (low << 32 | high) → faces using it
  for (const auto& t : mesh.triangles) {
    for (uint32_t v : t) used[v] = true;
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      ++report.degenerate_faces;
      continue;
    }
    const auto& a = mesh.positions[t[0]];
    const auto& b = mesh.positions[t[1]];
    const auto& c = mesh.positions[t[2]];
    // Zero area relative to the triangle's size: sin(angle) below 1e-12 is as good as collinear.
    const auto n = cross(b - a, c - a);
    const double longest = std::max({dot(b - a, b - a), dot(c - b, c - b), dot(a - c, a - c)});
    if (std::sqrt(dot(n, n)) <= 1e-12 * longest) ++report.degenerate_faces;
    for (int k = 0; k < 3; ++k) {
      const uint32_t u = t[static_cast<size_t>(k)], w = t[static_cast<size_t>((k + 1) % 3)];
      ++edge_faces[(uint64_t{std::min(u, w)} << 32) | std::max(u, w)];
    }
  }
  report.unused_vertices = static_cast<size_t>(std::count(used.begin(), used.end(), false));
  for (const auto& [edge, faces] : edge_faces) {
    if (faces == 1) ++report.boundary_edges;
    if (faces > 2) ++report.non_manifold_edges;
  }
  return report;
}

HostMesh simplify_mesh(const HostMesh& mesh, size_t target_faces) {
  if (target_faces >= mesh.triangles.size()) return mesh;
  const bool colors = !mesh.colors.empty();
  OmMesh om;
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const auto& p = mesh.positions[i];
    const auto vh = om.add_vertex(OmMesh::Point(p[0], p[1], p[2]));
    if (colors)
      om.set_color(vh, OmMesh::Color(mesh.colors[i][0], mesh.colors[i][1], mesh.colors[i][2], mesh.colors[i][3]));
  }
  {
    QuietOpenMesh quiet;  // add_face reports non-manifold faces on omerr
    for (const auto& t : mesh.triangles) {
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
      std::array<OmMesh::VertexHandle, 3> v;
      for (size_t k = 0; k < 3; ++k) v[k] = OmMesh::VertexHandle(static_cast<int>(t[k]));
      if (om.add_face(v[0], v[1], v[2]).is_valid()) continue;
      // A non-manifold face goes onto its own copies of the vertices: a seam the decimater will not cross.
      for (auto& vh : v) {
        const OmMesh::Point point = om.point(vh);  // a copy: add_vertex may move the point it would refer to
        const auto copy = om.add_vertex(point);
        if (colors) om.set_color(copy, om.color(vh));
        vh = copy;
      }
      om.add_face(v[0], v[1], v[2]);
    }
  }
  OpenMesh::Decimater::DecimaterT<OmMesh> decimater(om);
  OpenMesh::Decimater::ModQuadricT<OmMesh>::Handle quadric;
  decimater.add(quadric);
  decimater.module(quadric).unset_max_err();
  if (!decimater.initialize()) throw ToolError("simplify: the decimater could not be set up");
  decimater.decimate_to_faces(0, target_faces);
  om.garbage_collection();
  HostMesh out;
  for (const auto& vh : om.vertices()) {
    const auto& p = om.point(vh);
    out.positions.push_back({p[0], p[1], p[2]});
    if (colors) {
      const auto& c = om.color(vh);
      out.colors.push_back({c[0], c[1], c[2], c[3]});
    }
  }
  for (const auto& fh : om.faces()) {
    std::array<uint32_t, 3> t{};
    size_t k = 0;
    for (const auto& v : om.fv_range(fh)) t[k++] = static_cast<uint32_t>(v.idx());
    out.triangles.push_back(t);
  }
  compute_vertex_normals(out);
  return out;
}

std::string obj_text(const HostMesh& mesh) {
  std::string text = "# " + std::to_string(mesh.positions.size()) + " vertices, " +
                     std::to_string(mesh.triangles.size()) + " triangles\n";
  char line[160];
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const auto& p = mesh.positions[i];
    int n = std::snprintf(line, sizeof line, "v %.9g %.9g %.9g", p[0], p[1], p[2]);
    if (!mesh.colors.empty()) {
      const auto& c = mesh.colors[i];
      n += std::snprintf(line + n, sizeof line - static_cast<size_t>(n), " %.9g %.9g %.9g", c[0] / 255.0, c[1] / 255.0,
                         c[2] / 255.0);
    }
    text.append(line, static_cast<size_t>(n)).push_back('\n');
  }
  for (const auto& nrm : mesh.normals) {
    const int n = std::snprintf(line, sizeof line, "vn %.9g %.9g %.9g\n", nrm[0], nrm[1], nrm[2]);
    text.append(line, static_cast<size_t>(n));
  }
  for (const auto& t : mesh.triangles) {
    const int n = std::snprintf(line, sizeof line, "f %u//%u %u//%u %u//%u\n", t[0] + 1, t[0] + 1, t[1] + 1, t[1] + 1,
                                t[2] + 1, t[2] + 1);
    text.append(line, static_cast<size_t>(n));
  }
  return text;
}

void write_obj(const std::string& path, const HostMesh& mesh) { write_file(path, obj_text(mesh)); }

}  // namespace fixel::host
