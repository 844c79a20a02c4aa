// SPDX-License-Identifier: MIT
// The text scanning shared by the mesh importers.
#include "mesh_scan.h"

#include <algorithm>
#include <cfloat>
#include <charconv>
#include <cmath>

#include "fixel/mesh.h"
#include "tool_error.h"

namespace fixel::host::meshio {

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

double expect_float(const std::string& path, std::string_view token, const std::string& what) {
  if (token.empty()) fail(path, "unexpected end of file in " + what);
  const auto value = parse_real(token);
  if (!value) fail(path, what + ": " + shown(token) + " is not a number");
  if (!(std::fabs(*value) <= FLT_MAX)) fail(path, what + ": " + shown(token) + " is out of range");
  return *value;
}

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

std::optional<std::string> not_text(std::string_view bytes) {
  const std::string_view sample = bytes.substr(0, 512);
  size_t nul_at[2] = {0, 0};  // NULs at even and odd offsets
  for (size_t i = 0; i < sample.size(); ++i) nul_at[i % 2] += sample[i] == '\0';
  const size_t pairs = sample.size() / 2;
  const bool mark = sample.starts_with("\xFF\xFE") || sample.starts_with("\xFE\xFF");
  const bool wide = pairs > 0 && nul_at[0] + nul_at[1] < sample.size() &&
                    (nul_at[0] >= pairs || nul_at[1] >= pairs);  // ASCII as UTF-16: every other byte NUL
  if (mark || wide) return "UTF-16 text; save it as ASCII or UTF-8";
  if (nul_at[0] + nul_at[1] == sample.size() && !sample.empty()) return "only NUL bytes";
  if (bytes.find('\0') != std::string_view::npos) return "NUL bytes: binary data, not text";
  return std::nullopt;
}

}  // namespace fixel::host::meshio
