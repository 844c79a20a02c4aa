// SPDX-License-Identifier: MIT
// Shared by the mesh importers (mesh_io.cpp, mesh_obj.cpp, mesh_off.cpp, mesh_ply.cpp, mesh_stl.cpp,
// mesh_openmesh.cpp); not part of the public interface (mesh_io.h). Text is scanned in memory the way OpenMesh's
// readers tokenize it.
#pragma once
#include <cstddef>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "host_mesh.h"

namespace fixel::host::meshio {

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }
inline bool is_digit(char c) { return c >= '0' && c <= '9'; }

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
std::string shown(std::string_view token);

std::optional<uint64_t> parse_unsigned(std::string_view s);
std::optional<int64_t> parse_signed(std::string_view s);

// A decimal number, [+-](digits[.digits] | .digits)[(e|E)[+-]digits], the whole token: what `stream >> float`
// reads completely. Anything else (hex, nan, inf, trailing junk) would leave the reader's stream misaligned.
std::optional<double> parse_real(std::string_view s);

// A number the reader reads with `stream >> float`: a float overflow would fail its stream. Returns it.
double expect_float(const std::string& path, std::string_view token, const std::string& what);

// Counts declared by a header, checked before any reader allocates for them.
void check_counts(const std::string& path, uint64_t vertices, uint64_t faces, uint64_t min_bytes, size_t file_bytes);

// Why bytes that must be text are not: "UTF-16 text ..." (a byte-order mark, or NUL in every other byte), "only NUL
// bytes", "NUL bytes ..."; nothing when they hold no NUL and no UTF-16 mark.
std::optional<std::string> not_text(std::string_view bytes);

// Imports an OBJ, PLY, OFF or STL file held in memory (bytes: the whole file, read once) through the checks of
// its format and OpenMesh (mesh_openmesh.cpp).
HostMesh import_mesh(const std::string& path, const std::string& ext, std::string bytes, bool* had_normals);

// The format checks, each on the whole file in memory, each refusing (ToolError "path: problem") what the reader
// would mishandle. prescan_stl tells whether the file is a binary STL.
bool prescan_stl(const std::string& path, std::string_view bytes);
// Renames texture_u/texture_v (texture_s/texture_t) in the header to u/v (s/t), the names OpenMesh's reader takes.
void prescan_ply(const std::string& path, std::string& bytes);

// An OBJ file's texture coordinates as the pre-scan read them: the vt records (u, v), and for each face the reader
// adds (three or more distinct vertices) its corners as the reader passes them on (a repeated vertex dropped), each
// a 0-based (v, vt) pair. Empty when no face corner names a texture coordinate.
struct ObjTexcoords {
  std::vector<std::array<double, 2>> records;
  std::vector<std::array<uint32_t, 2>> corners;
  std::vector<uint32_t> face_starts;  // each added face's first corner, and one past the last
};
// Returns the text to hand to the reader (mtllib lines commented out); *corner_normals: every corner names a normal.
std::string prescan_obj(const std::string& path, std::string text, bool* corner_normals, ObjTexcoords* texcoords);

// What the first bytes of an STL file are, given the file's size: binary, ASCII, or neither (refused by
// refuse_stl, which names what is wrong).
enum class StlKind : uint8_t { binary, ascii, neither };
StlKind stl_kind(std::string_view head, size_t file_bytes);
[[noreturn]] void refuse_stl(const std::string& path, std::string_view head, size_t file_bytes);

}  // namespace fixel::host::meshio
