// SPDX-License-Identifier: MIT
// Between the startup code (startup.cpp) and the firmware (main.cpp): the entry point, and how much of the stack
// the program has used so far.
#pragma once
#include <cstddef>

namespace fixel::board {

bool run();  // the firmware, called after reset; true when it succeeded

size_t stack_bytes();       // the stack the linker script reserves
size_t stack_peak_bytes();  // the deepest the stack has been: the part no longer holding the paint pattern

}  // namespace fixel::board
