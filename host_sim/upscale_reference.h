// SPDX-License-Identifier: MIT
// Upscaling in double precision: firmware_core's three filters (upscale.h) computed exactly, the reference the
// fixed-point upscaler is held to (within one level; tests/test_core_upscale.cpp).
//
// The same filter, not a look-alike: the positions p = (x + 0.5) · in / out − 0.5 exactly, Lanczos-2 from sin, the
// direction's unit vector from cos and sin, the weighted mean divided exactly. The filter's discrete choices are
// the core's own, taken from integers both compute alike: the equal-pixels and contrast tests on the integer luma,
// and the direction bin (fixel::upscale_direction of the integer gradient).
#pragma once
#include <fixel/target.h>
#include <fixel/upscale.h>

#include <string>
#include <vector>

namespace fixel::host {

// "nearest", "bilinear", "edge"; false for anything else.
bool parse_upscale_filter(const std::string& name, UpscaleFilter& out);
const char* upscale_filter_name(UpscaleFilter f);

// The levels of `in` (any pixel format) upscaled to out_width × out_height, row by row, each channel rounded to
// the nearest level of in.format. The sizes as UpscaleConfig takes them (throws ToolError otherwise).
std::vector<Levels> upscale_reference(const Target& in, int32_t out_width, int32_t out_height, UpscaleFilter filter);

}  // namespace fixel::host
