// SPDX-License-Identifier: MIT
// libFuzzer entry of fuzz target (a), mesh import; the body, shared with tests/test_fuzz_regressions.cpp, is
// fuzz_mesh_import.h.
#include "fuzz_mesh_import.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) { return fixel::fuzz::mesh_import(data, size); }
