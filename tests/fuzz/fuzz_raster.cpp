// SPDX-License-Identifier: MIT
// libFuzzer entry of fuzz target (d), the rasterizer; the body, shared with tests/test_fuzz_regressions.cpp, is
// fuzz_raster.h.
#include "fuzz_raster.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) { return fixel::fuzz::raster(data, size); }
