// SPDX-License-Identifier: MIT
// firmware_core's frames as host images: levels widened to RGB8 for PNGs and comparisons, and the background
// exactly as firmware_core clears a frame to it.
#pragma once
#include <array>
#include <cstdint>
#include <string>

#include "image.h"
#include "scene_renderer.h"
#include "scene_setup.h"

namespace fixel::host {

// A level of a channel whose largest level is `max`, widened to 8 bits: round(level · 255 / max) (docs/pipeline.md's
// rule).
uint8_t widen_level(uint32_t level, int32_t max);

// Every pixel of the frame, widened to RGB8.
Image to_image(const platform::FrameImage& frame);

// The background of a frame set up by `setup`, quantized by firmware_core itself (an empty 1×1 frame is rendered)
// and widened to RGB8. `name` starts the ToolError's message should firmware_core refuse the setup.
std::array<uint8_t, 3> firmware_background(const platform::SceneSetup& setup, const std::string& name);

}  // namespace fixel::host
