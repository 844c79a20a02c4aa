// SPDX-License-Identifier: MIT
// libFuzzer entry of fuzz target (c), the scene-file parser; the body, shared with tests/test_fuzz_regressions.cpp, is
// fuzz_scene_file.h.
#include "fuzz_scene_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) { return fixel::fuzz::scene_file(data, size); }
