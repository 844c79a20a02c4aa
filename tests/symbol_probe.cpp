// SPDX-License-Identifier: MIT
// A deliberate heap user: core_symbols_check_catches_new expects check_core_symbols.cmake to reject it.
int* fixel_symbol_probe(int n) { return new int[static_cast<unsigned>(n)]; }
