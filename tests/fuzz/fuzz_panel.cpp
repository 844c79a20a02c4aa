// SPDX-License-Identifier: MIT
// libFuzzer entry of fuzz target (e), the SPI panel driver and emulator; the body, shared with tests/test_fuzz_regressions.cpp, is
// fuzz_panel.h.
#include "fuzz_panel.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) { return fixel::fuzz::panel(data, size); }
