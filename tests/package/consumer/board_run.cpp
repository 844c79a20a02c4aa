// SPDX-License-Identifier: MIT
// The README's example (tests/readme_example.cpp, its main renamed example_main) as the board's program.
#include "startup.h"

int example_main();

bool fixel::board::run() { return example_main() == 0; }
