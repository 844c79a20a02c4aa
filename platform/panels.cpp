// SPDX-License-Identifier: MIT
// The panel types: init tables, rotation → MADCTL maps and RAM offsets, colour order and inversion.
//
// Tables follow Linux's drivers (drm/tiny/ili9341.c, staging fbtft fb_st7789v.c, drm/tiny/st7735r.c) with the
// datasheets' 120 ms after SLPOUT. They hold the controller-specific part; the driver sends SWRESET, MADCTL and
// INVON/INVOFF itself (panel.h). MADCTL semantics (datasheets' "memory data access control"): MX mirrors the RAM
// column address, MY the RAM row address, MV makes CASET address RAM rows and RASET RAM columns.
#include <algorithm>

#include "panel.h"

namespace fixel::platform {

namespace {

using madctl::mv;
using madctl::mx;
using madctl::my;

// ILI9341: 240×320 RAM, all of it visible. Modules wire the glass's columns right to left, so portrait needs MX.
constexpr PanelInit ili9341_init[] = {
    init_step(0xCF, {0x00, 0xC1, 0x30}),              // power control B
    init_step(0xED, {0x64, 0x03, 0x12, 0x81}),        // power on sequence
    init_step(0xE8, {0x85, 0x00, 0x78}),              // driver timing A
    init_step(0xCB, {0x39, 0x2C, 0x00, 0x34, 0x02}),  // power control A
    init_step(0xF7, {0x20}),                          // pump ratio
    init_step(0xEA, {0x00, 0x00}),                    // driver timing B
    init_step(0xC0, {0x23}),                          // power control 1
    init_step(0xC1, {0x10}),                          // power control 2
    init_step(0xC5, {0x3E, 0x28}),                    // VCOM 1
    init_step(0xC7, {0x86}),                          // VCOM 2
    init_step(dcs::colmod, {0x55}),                   // 16 bits per pixel
    init_step(0xB1, {0x00, 0x1B}),                    // frame rate 70 Hz
    init_step(0xF2, {0x00}),                          // 3-gamma off
    init_step(0x26, {0x01}),                          // gamma curve 1
    init_step(0xE0, {0x0F, 0x31, 0x2B, 0x0C, 0x0E, 0x08, 0x4E, 0xF1, 0x37, 0x07, 0x10, 0x03, 0x0E, 0x09, 0x00}),
    init_step(0xE1, {0x00, 0x0E, 0x14, 0x03, 0x11, 0x07, 0x31, 0xC1, 0x48, 0x08, 0x0F, 0x0C, 0x31, 0x36, 0x0F}),
    init_step(0xB7, {0x07}),                          // entry mode
    init_step(0xB6, {0x08, 0x82, 0x27, 0x00}),        // display function control
    init_step(dcs::slpout, {}, 120),
    init_step(dcs::dispon, {}, 100),
};

// ST7789: 240×320 RAM. IPS glass: true colours need INVON.
constexpr PanelInit st7789_init[] = {
    init_step(dcs::slpout, {}, 120),
    init_step(dcs::colmod, {0x05}),                    // 16 bits per pixel
    init_step(0xB2, {0x08, 0x08, 0x00, 0x22, 0x22}),   // porch control
    init_step(0xB7, {0x35}),                           // gate control: VGH 13.26 V, VGL -10.43 V
    init_step(0xC2, {0x01, 0xFF}),                     // VDV and VRH from the commands
    init_step(0xC3, {0x0B}),                           // VRH
    init_step(0xC4, {0x20}),                           // VDV 0 V
    init_step(0xBB, {0x20}),                           // VCOM 0.9 V
    init_step(0xC5, {0x20}),                           // VCOM offset 0 V
    init_step(0xD0, {0xA4, 0xA1}),                     // power control 1
    init_step(0xE0, {0x70, 0x2C, 0x2E, 0x15, 0x10, 0x09, 0x48, 0x33, 0x53, 0x0B, 0x19, 0x18, 0x20, 0x25}),
    init_step(0xE1, {0x70, 0x2C, 0x2E, 0x15, 0x10, 0x09, 0x48, 0x33, 0x53, 0x0B, 0x19, 0x18, 0x20, 0x25}),
    init_step(dcs::dispon, {}, 20),
};

// ST7735R: 132×162 RAM, of which a 128×160 glass shows 128×160 (red tab: the controller set to 128×160 RAM) or the
// middle 128×160 (green tab: columns 2..129, rows 1..160). The glass is mounted upside down: portrait needs MX and MY.
// Linux's st7735r.c has 90 and 270 the other way round from its ili9341.c; these follow the ILI9341's sense.
constexpr PanelInit st7735r_init[] = {
    init_step(dcs::slpout, {}, 120),
    init_step(0xB1, {0x01, 0x2C, 0x2D}),                    // frame rate, normal mode
    init_step(0xB2, {0x01, 0x2C, 0x2D}),                    // frame rate, idle mode
    init_step(0xB3, {0x01, 0x2C, 0x2D, 0x01, 0x2C, 0x2D}),  // frame rate, partial mode
    init_step(0xB4, {0x07}),                                // no column inversion
    init_step(0xC0, {0xA2, 0x02, 0x84}),                    // power control 1..5
    init_step(0xC1, {0xC5}),
    init_step(0xC2, {0x0A, 0x00}),
    init_step(0xC3, {0x8A, 0x2A}),
    init_step(0xC4, {0x8A, 0xEE}),
    init_step(0xC5, {0x0E}),                                // VCOM
    init_step(dcs::colmod, {0x05}),                         // 16 bits per pixel
    init_step(0xE0, {0x02, 0x1C, 0x07, 0x12, 0x37, 0x32, 0x29, 0x2D, 0x29, 0x25, 0x2B, 0x39, 0x00, 0x01, 0x03, 0x10}),
    init_step(0xE1, {0x03, 0x1D, 0x07, 0x06, 0x2E, 0x2C, 0x29, 0x2D, 0x2E, 0x2E, 0x37, 0x3F, 0x00, 0x00, 0x02, 0x10}),
    init_step(dcs::noron, {}, 10),
    init_step(dcs::dispon, {}, 100),
};

constexpr PanelType types[] = {
    {"ili9341", "ILI9341 240x320 TFT", 240, 320, ili9341_init,
     {{{mx, 0, 0}, {mv, 0, 0}, {my, 0, 0}, {my | mx | mv, 0, 0}}}, true, false},
    {"st7789", "ST7789 240x320 IPS", 240, 320, st7789_init,
     {{{0, 0, 0}, {mx | mv, 0, 0}, {mx | my, 0, 0}, {my | mv, 0, 0}}}, false, true},
    // The 240×240 glass shows RAM rows 0..239 of 320: mirrored row addressing (MY) starts it 80 rows in.
    {"st7789-240x240", "ST7789 240x240 IPS (rows 0..239 of the 240x320 RAM)", 240, 240, st7789_init,
     {{{0, 0, 0}, {mx | mv, 0, 0}, {mx | my, 0, 80}, {my | mv, 80, 0}}}, false, true},
    {"st7735r-redtab", "ST7735R 128x160 TFT, red tab (128x160 RAM)", 128, 160, st7735r_init,
     {{{mx | my, 0, 0}, {my | mv, 0, 0}, {0, 0, 0}, {mx | mv, 0, 0}}}, true, false},
    {"st7735r-greentab", "ST7735R 128x160 TFT, green tab (columns 2..129, rows 1..160 of 132x162 RAM)", 128, 160,
     st7735r_init, {{{mx | my, 2, 1}, {my | mv, 1, 2}, {0, 2, 1}, {mx | mv, 1, 2}}}, true, false},
};

}  // namespace

std::span<const PanelType> panel_types() { return types; }

const PanelType* find_panel_type(std::string_view name) {
  const auto it = std::find_if(std::begin(types), std::end(types), [&](const PanelType& t) { return t.name == name; });
  return it == std::end(types) ? nullptr : &*it;
}

}  // namespace fixel::platform
