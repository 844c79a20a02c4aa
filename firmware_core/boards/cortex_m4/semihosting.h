// SPDX-License-Identifier: MIT
// Arm semihosting, the calls the firmwares need: the debugger (here QEMU's -semihosting) prints, passes a command
// line and stops.
// Written directly (a `bkpt 0xAB` trap) rather than through newlib's librdimon, which brings stdio and a heap.
#pragma once

namespace fixel::board::semihosting {

void write0(const char* text);  // SYS_WRITE0: print a NUL-terminated string on the host's console

// SYS_GET_CMDLINE: the command line (QEMU: -semihosting-config arg=...,arg=..., joined by spaces) into `buffer`,
// NUL-terminated; false when the debugger has none or it does not fit in `size` bytes.
bool get_cmdline(char* buffer, int size);

// SYS_EXIT: end the program; QEMU exits with status 0 on success and 1 otherwise.
[[noreturn]] void exit(bool success);

}  // namespace fixel::board::semihosting
