// SPDX-License-Identifier: MIT
// Font: the project's own bitmap font, ASCII 32..126 in 8x8 cells, for the overlay (overlay.h).
//
// The cell: every glyph is drawn in columns 1..5 and rows 0..6, row 6 being the baseline (capitals and digits fill
// rows 0..6, lower case starts at row 2); row 7 holds only the descenders of g j p q y , ; and the underscore.
// Columns 0, 6 and 7 stay blank in every glyph: the space between letters, so text needs no extra advance.
#pragma once
#include <cstdint>

namespace fixel {

inline constexpr int glyph_width = 8;   // pixels a character advances; bits in a row byte
inline constexpr int glyph_height = 8;  // rows of a glyph, top row first
inline constexpr int first_glyph = 32;  // ' ', the first character the font draws
inline constexpr int last_glyph = 126;  // '~', the last

// The glyph_height row bytes of c's glyph, bit 7 the leftmost pixel. Characters outside 32..126 (control
// characters, the bytes of UTF-8 sequences) get the box glyph, the outline of a 5x7 rectangle, which is no printable
// character's glyph. The table is constant data (flash on a microcontroller).
const uint8_t* glyph(char c);

}  // namespace fixel
