// SPDX-License-Identifier: MIT
// Semihosting calls (semihosting.h). On M-profile cores the trap is `bkpt 0xAB`, the operation in r0 and its
// argument in r1 (for SYS_EXIT on a 32-bit core, the reason code itself rather than a pointer to a block).
#include "semihosting.h"

#include <cstdint>

namespace fixel::board::semihosting {
namespace {

constexpr uint32_t sys_write0 = 0x04;
constexpr uint32_t sys_get_cmdline = 0x15;
constexpr uint32_t sys_exit = 0x18;
constexpr uintptr_t application_exit = 0x20026;  // ADP_Stopped_ApplicationExit: QEMU exits with 0
constexpr uintptr_t run_time_error = 0x20023;    // ADP_Stopped_RunTimeErrorUnknown: QEMU exits with 1

uint32_t call(uint32_t operation, uintptr_t argument) {
  register uint32_t r0 asm("r0") = operation;
  register uintptr_t r1 asm("r1") = argument;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

void write0(const char* text) { call(sys_write0, reinterpret_cast<uintptr_t>(text)); }

bool get_cmdline(char* buffer, int size) {
  struct {
    char* buffer;
    int size;  // in: the buffer's size; out: the command line's length
  } block{buffer, size};
  return call(sys_get_cmdline, reinterpret_cast<uintptr_t>(&block)) == 0;
}

void exit(bool success) {
  call(sys_exit, success ? application_exit : run_time_error);
  for (;;) asm volatile("wfi");  // no debugger answered: stay stopped
}

}  // namespace fixel::board::semihosting
