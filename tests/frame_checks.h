// SPDX-License-Identifier: MIT
// Checks shared by the tests that render one frame two ways (band threads, streamed geometry).
#pragma once
#include <catch2/catch.hpp>

#include "scene_renderer.h"

namespace fixel::test {

// The same pixels and depth, and the counts of the pixels and of the triangles that reached them.
inline void require_same_frame(const platform::FrameImage& got, const FrameStats& got_stats,
                               const platform::FrameImage& expected, const FrameStats& expected_stats) {
  REQUIRE(got.pixels == expected.pixels);
  REQUIRE(got.depth == expected.depth);
  REQUIRE(got_stats.pixels_tested == expected_stats.pixels_tested);
  REQUIRE(got_stats.pixels_written == expected_stats.pixels_written);
  REQUIRE(got_stats.pixels_depth_rejected == expected_stats.pixels_depth_rejected);
  REQUIRE(got_stats.rasterized == expected_stats.rasterized);
}

}  // namespace fixel::test
