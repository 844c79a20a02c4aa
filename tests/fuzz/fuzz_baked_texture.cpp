// SPDX-License-Identifier: MIT
// libFuzzer entry of fuzz target (f), the baked-texture validator and textured rendering; the body, shared with
// tests/test_fuzz_regressions.cpp, is fuzz_baked_texture.h.
#include "fuzz_baked_texture.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return fixel::fuzz::baked_texture(data, size);
}
