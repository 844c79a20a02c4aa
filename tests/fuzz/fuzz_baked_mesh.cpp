// SPDX-License-Identifier: MIT
// libFuzzer entry of fuzz target (b), the baked-mesh validator and renderer; the body, shared with tests/test_fuzz_regressions.cpp, is
// fuzz_baked_mesh.h.
#include "fuzz_baked_mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) { return fixel::fuzz::baked_mesh(data, size); }
