// SPDX-License-Identifier: MIT
// Text without stdio, for the board programs and the lines they share with the host (bench_scene.h): each appends a
// string, a decimal or an 8-digit hexadecimal number at `out` and returns the new end, NUL-terminated.
#pragma once
#include <cstdint>

namespace fixel::board {

inline char* append(char* out, const char* text) {
  while (*text) *out++ = *text++;
  *out = '\0';
  return out;
}

inline char* append_decimal(char* out, uint64_t value) {
  char digits[20];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + value % 10);
    value /= 10;
  } while (value != 0);
  while (n > 0) *out++ = digits[--n];
  *out = '\0';
  return out;
}

inline char* append_hex32(char* out, uint32_t value) {
  for (int shift = 28; shift >= 0; shift -= 4) *out++ = "0123456789abcdef"[(value >> shift) & 0xFu];
  *out = '\0';
  return out;
}

}  // namespace fixel::board
