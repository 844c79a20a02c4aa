/* SPDX-License-Identifier: MIT */
/* Linker script for the Arm MPS2 AN386 board (Cortex-M4F), as QEMU's -machine mps2-an386 models it: code in the
   4 MB ZBT SSRAM1 at 0 (standing in for flash: only code and constants go there), data in the 4 MB SSRAM2/3.
   No heap section: nothing may allocate. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

/* The firmware prints its measured peak (2,344 bytes, streaming the 20,000-triangle torus in Phong shading). */
STACK_BYTES = 6K;

ENTRY(Reset_Handler)

SECTIONS
{
  .text :
  {
    KEEP(*(.isr_vector))
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  /* Unwind index entries that come with libgcc's helpers; nothing reads them (there are no exceptions). */
  .ARM.exidx :
  {
    *(.ARM.exidx .ARM.exidx.* .gnu.linkonce.armexidx.*)
  } > FLASH

  /* Constructors of static objects (the Renderer's default member initializers): the reset handler runs them. */
  .init_array :
  {
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  .data :
  {
    . = ALIGN(4);
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) :
  {
    . = ALIGN(8);
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(8);
    __bss_end = .;
  } > RAM

  /* The stack, below the end of the reserved block; startup.cpp paints it so main() can report its peak. */
  .stack (NOLOAD) :
  {
    . = ALIGN(8);
    __stack_limit = .;
    . += STACK_BYTES;
    __stack_top = .;
  } > RAM
}
