// SPDX-License-Identifier: MIT
// Font: the glyphs drawn as ASCII art below, packed into row bytes at compile time.
#include "fixel/font.h"

namespace fixel {

namespace {

constexpr int printable_count = last_glyph - first_glyph + 1;  // 95 glyphs, ' ' to '~'
constexpr int box_index = printable_count;                     // the box glyph follows them in the table
constexpr int table_glyphs = printable_count + 1;
constexpr int strip_glyphs = 12;  // glyphs side by side in one strip of the art: 96 columns, within 120
constexpr int strip_count = table_glyphs / strip_glyphs;
static_assert(strip_count * strip_glyphs == table_glyphs, "the art's strips hold the table exactly");

// Strips of 12 cells, each cell glyph_width columns of glyph_height rows ('#' a set pixel, ' ' a clear one), in
// character order, named in the comment above the strip. Only read at compile time.
constexpr const char* art[strip_count * glyph_height] = {
    // ' '     '!'     '"'     '#'     '$'     '%'     '&'     "'"     '('     ')'     '*'     '+'
    "           #      # #     # #      #     ##       ##       #        #     #                     ",
    "           #      # #     # #     ####   ##  #   #  #      #       #       #       #       #    ",
    "           #             #####   # #        #    # #              #         #    # # #     #    ",
    "           #              # #     ###      #      #               #         #     ###    #####  ",
    "           #             #####     # #    #      # # #            #         #    # # #     #    ",
    "                          # #    ####    #  ##   #  #              #       #       #       #    ",
    "           #              # #      #        ##    ## #              #     #                     ",
    "                                                                                                ",
    // ','     '-'     '.'     '/'     '0'     '1'     '2'     '3'     '4'     '5'     '6'     '7'
    "                             #    ###      #      ###    #####      #    #####     ##    #####  ",
    "                            #    #   #    ##     #   #      #      ##    #        #          #  ",
    "                            #    #  ##     #         #     #      # #    ####    #          #   ",
    "         #####             #     # # #     #        #       #    #  #        #   ####      #    ",
    "                          #      ##  #     #       #         #   #####       #   #   #    #     ",
    "   #                      #      #   #     #      #      #   #      #    #   #   #   #    #     ",
    "   #               #     #        ###     ###    #####    ###       #     ###     ###     #     ",
    "  #                                                                                             ",
    // '8'     '9'     ':'     ';'     '<'     '='     '>'     '?'     '@'     'A'     'B'     'C'
    "  ###     ###                        #           #        ###     ###     ###    ####     ###   ",
    " #   #   #   #                      #             #      #   #   #   #   #   #   #   #   #   #  ",
    " #   #   #   #     #       #       #     #####     #         #   # ###   #   #   #   #   #      ",
    "  ###     ####                    #                 #       #    # # #   #####   ####    #      ",
    " #   #       #                     #     #####     #       #     # ##    #   #   #   #   #      ",
    " #   #      #      #       #        #             #              #       #   #   #   #   #   #  ",
    "  ###     ##               #         #           #         #      ####   #   #   ####     ###   ",
    "                          #                                                                     ",
    // 'D'     'E'     'F'     'G'     'H'     'I'     'J'     'K'     'L'     'M'     'N'     'O'
    " ###     #####   #####    ###    #   #    ###      ###   #   #   #       #   #   #   #    ###   ",
    " #  #    #       #       #   #   #   #     #        #    #  #    #       ## ##   #   #   #   #  ",
    " #   #   #       #       #       #   #     #        #    # #     #       # # #   ##  #   #   #  ",
    " #   #   ####    ####    # ###   #####     #        #    ##      #       # # #   # # #   #   #  ",
    " #   #   #       #       #   #   #   #     #        #    # #     #       #   #   #  ##   #   #  ",
    " #  #    #       #       #   #   #   #     #     #  #    #  #    #       #   #   #   #   #   #  ",
    " ###     #####   #        ####   #   #    ###     ##     #   #   #####   #   #   #   #    ###   ",
    "                                                                                                ",
    // 'P'     'Q'     'R'     'S'     'T'     'U'     'V'     'W'     'X'     'Y'     'Z'     '['
    " ####     ###    ####     ####   #####   #   #   #   #   #   #   #   #   #   #   #####    ###   ",
    " #   #   #   #   #   #   #         #     #   #   #   #   #   #   #   #   #   #       #    #     ",
    " #   #   #   #   #   #   #         #     #   #   #   #   #   #    # #     # #       #     #     ",
    " ####    #   #   ####     ###      #     #   #   #   #   # # #     #       #       #      #     ",
    " #       # # #   # #         #     #     #   #   #   #   # # #    # #      #      #       #     ",
    " #       #  #    #  #        #     #     #   #    # #    # # #   #   #     #     #        #     ",
    " #        ## #   #   #   ####      #      ###      #      # #    #   #     #     #####    ###   ",
    "                                                                                                ",
    // '\\'    ']'     '^'     '_'     '`'     'a'     'b'     'c'     'd'     'e'     'f'     'g'
    " #        ###      #              #              #                   #             ###          ",
    "  #         #     # #              #             #                   #            #             ",
    "  #         #    #   #                    ###    ####     ####    ####    ###    ####     ####  ",
    "   #        #                                #   #   #   #       #   #   #   #    #      #   #  ",
    "    #       #                             ####   #   #   #       #   #   #####    #      #   #  ",
    "    #       #                            #   #   #   #   #       #   #   #        #       ####  ",
    "     #    ###                             ####   ####     ####    ####    ###     #          #  ",
    "                         #####                                                            ###   ",
    // 'h'     'i'     'j'     'k'     'l'     'm'     'n'     'o'     'p'     'q'     'r'     's'
    " #         #        #    #        ##                                                            ",
    " #                       #         #                                                            ",
    " # ##     ##       ##    #  #      #     ## #    # ##     ###    ####     ####   # ##     ####  ",
    " ##  #     #        #    # #       #     # # #   ##  #   #   #   #   #   #   #   ##  #   #      ",
    " #   #     #        #    ##        #     # # #   #   #   #   #   #   #   #   #   #        ###   ",
    " #   #     #        #    # #       #     #   #   #   #   #   #   ####     ####   #           #  ",
    " #   #    ###    #  #    #  #       ##   #   #   #   #    ###    #           #   #       ####   ",
    "                  ##                                             #           #                  ",
    // 't'     'u'     'v'     'w'     'x'     'y'     'z'     '{'     '|'     '}'     '~'     box
    "  #                                                        ##      #     ##              #####  ",
    "  #                                                       #        #       #             #   #  ",
    " ####    #   #   #   #   #   #   #   #   #   #   #####    #        #       #      ## #   #   #  ",
    "  #      #   #   #   #   #   #    # #    #   #      #    #         #        #    #  #    #   #  ",
    "  #      #   #   #   #   # # #     #     #   #     #      #        #       #             #   #  ",
    "  #  #   #  ##    # #    # # #    # #     ####    #       #        #       #             #   #  ",
    "   ##     ## #     #      # #    #   #       #   #####     ##      #     ##              #####  ",
    "                                          ###                                                   ",
};

struct Table {
  uint8_t rows[table_glyphs][glyph_height];
};

// Every art line exactly strip_glyphs cells wide and made of '#' and ' ' only: a slip in editing fails the build.
constexpr bool art_is_well_formed() {
  for (const char* line : art) {
    int n = 0;
    for (; line[n] != '\0'; ++n)
      if (line[n] != '#' && line[n] != ' ') return false;
    if (n != strip_glyphs * glyph_width) return false;
  }
  return true;
}
static_assert(art_is_well_formed(), "font art: each line 96 columns of '#' and ' '");

constexpr Table pack() {
  Table t{};
  for (int s = 0; s < strip_count; ++s)
    for (int row = 0; row < glyph_height; ++row)
      for (int column = 0; column < strip_glyphs * glyph_width; ++column)
        if (art[s * glyph_height + row][column] == '#')
          t.rows[s * strip_glyphs + column / glyph_width][row] |= uint8_t(0x80u >> (column % glyph_width));
  return t;
}

constexpr Table table = pack();

}  // namespace

const uint8_t* glyph(char c) {
  const int code = static_cast<unsigned char>(c);
  return table.rows[code >= first_glyph && code <= last_glyph ? code - first_glyph : box_index];
}

}  // namespace fixel
