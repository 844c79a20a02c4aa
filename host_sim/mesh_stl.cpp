// SPDX-License-Identifier: MIT
// STL: OpenMesh reads a file as binary exactly when 84 + 50·n equals its size (n: the count after the 80-byte
// header), and as ASCII otherwise; a broken binary file must not be read as text.
#include <strings.h>  // strncasecmp

#include <cmath>
#include <cstring>

#include "mesh_scan.h"
#include "tool_error.h"

namespace fixel::host::meshio {

namespace {

uint64_t stl_count(std::string_view head) {
  uint32_t n = 0;
  if (head.size() >= 84) std::memcpy(&n, head.data() + 80, 4);
  return n;
}

}  // namespace

StlKind stl_kind(std::string_view head, size_t file_bytes) {
  if (head.size() >= 84 && 84 + 50 * stl_count(head) == file_bytes) return StlKind::binary;
  const size_t first = head.find_first_not_of(" \t\r\n");
  const bool solid =
      first != std::string_view::npos && head.size() - first >= 5 && strncasecmp(head.data() + first, "solid", 5) == 0;
  return solid && head.find('\0') == std::string_view::npos ? StlKind::ascii : StlKind::neither;
}

void refuse_stl(const std::string& path, std::string_view head, size_t file_bytes) {
  // NULs among other bytes are what a damaged binary STL holds; UTF-16 text or nothing but NULs is no STL at all.
  if (const auto problem = not_text(head.substr(0, head.find('\n'))); problem && !problem->starts_with("NUL"))
    fail(path, "not an STL file (" + *problem + ")");
  if (file_bytes < 84) fail(path, "not an STL file (too short for a binary STL and not an ASCII STL)");
  const uint64_t triangles = stl_count(head);
  fail(path, "not an STL file (no ASCII 'solid' line, and the binary header says " + std::to_string(triangles) +
                 " triangles, " + std::to_string(84 + 50 * triangles) + " bytes, but the file has " +
                 std::to_string(file_bytes) + ": truncated or corrupt)");
}

bool prescan_stl(const std::string& path, std::string_view bytes) {
  const StlKind kind = stl_kind(bytes, bytes.size());
  if (kind == StlKind::neither) refuse_stl(path, bytes, bytes.size());
  if (kind == StlKind::ascii) return false;
  // The reader merges vertices by position with a comparison NaN defeats, so NaN is caught here.
  const uint64_t triangles = stl_count(bytes);
  for (uint64_t t = 0; t < triangles; ++t)
    for (size_t k = 0; k < 9; ++k) {
      float c = 0;
      std::memcpy(&c, bytes.data() + 84 + 50 * t + 12 + 4 * k, 4);
      if (!std::isfinite(c)) fail(path, "triangle " + std::to_string(t) + " has a non-finite coordinate");
    }
  return true;
}

}  // namespace fixel::host::meshio
