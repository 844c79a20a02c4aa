// SPDX-License-Identifier: MIT
// Startup for the Cortex-M4F board: the vector table, the reset handler (FPU on, .data copied, .bss zeroed, stack
// painted, static constructors run, board::run() called) and fault handlers that report through semihosting
// instead of hanging.
#include <cstdint>

#include "semihosting.h"
#include "startup.h"

// Symbols of the linker script (mps2_an386.ld).
extern "C" {
extern uint32_t __data_load[], __data_start[], __data_end[], __bss_start[], __bss_end[];
extern uint32_t __stack_limit[], __stack_top[];
extern void (*__init_array_start[])(), (*__init_array_end[])();
[[noreturn]] void Reset_Handler();
}

namespace {

constexpr uint32_t stack_paint = 0x5AC3A55Cu;

[[noreturn]] void fault() {
  fixel::board::semihosting::write0("fault: the firmware stopped on a processor exception\n");
  fixel::board::semihosting::exit(false);
}

using Handler = void (*)();

// The first 16 entries (the core's own exceptions); the board's interrupts are never enabled.
struct VectorTable {
  uint32_t* initial_stack;
  Handler handlers[15];
};

[[gnu::used, gnu::section(".isr_vector")]] constexpr VectorTable vectors = {
    __stack_top,
    {Reset_Handler, fault /* NMI */, fault /* HardFault */, fault /* MemManage */, fault /* BusFault */,
     fault /* UsageFault */, nullptr, nullptr, nullptr, nullptr, fault /* SVCall */, fault /* DebugMonitor */,
     nullptr, fault /* PendSV */, fault /* SysTick */}};

}  // namespace

namespace fixel::board {

size_t stack_bytes() { return size_t(__stack_top - __stack_limit) * sizeof(uint32_t); }

size_t stack_peak_bytes() {
  const uint32_t* p = __stack_limit;
  while (p < __stack_top && *p == stack_paint) ++p;
  return size_t(__stack_top - p) * sizeof(uint32_t);
}

}  // namespace fixel::board

void Reset_Handler() {
  // Full access to CP10/CP11 (CPACR): the hard-float ABI may use FPU registers anywhere.
  *reinterpret_cast<volatile uint32_t*>(0xE000ED88u) |= 0xFu << 20;
  asm volatile("dsb\n\tisb" ::: "memory");

  for (uint32_t *src = __data_load, *dst = __data_start; dst < __data_end;) *dst++ = *src++;
  for (uint32_t* p = __bss_start; p < __bss_end; ++p) *p = 0;

  // Paint what lies below this function's frame, so stack_peak_bytes() can see how deep run() went.
  uint32_t* sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (volatile uint32_t* p = __stack_limit; p < sp - 16; ++p) *p = stack_paint;

  for (auto* init = __init_array_start; init < __init_array_end; ++init) (*init)();

  fixel::board::semihosting::exit(fixel::board::run());
}
