/* Linker script for QEMU's mps2-an386 (Arm MPS2 with the AN386 FPGA image, Cortex-M4F).
 * QEMU's board (hw/arm/mps2.c, AN385/AN386 layout): ZBT SSRAM1 at 0x00000000 (4 MiB, holds the vector
 * table and code, i.e. the "flash"), ZBT SSRAM2&3 at 0x20000000 (4 MiB). We use only 1 MiB and 128 KiB
 * of them, the flash and SRAM of an STM32F405, so an image that links here fits that part too. */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 1024K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

STACK_SIZE = 16K;

SECTIONS
{
  .text :
  {
    KEEP(*(.isr_vector))
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  /* Unwind tables: empty with -fno-exceptions in our code, but prebuilt libraries may carry some. */
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

  .data : ALIGN(4)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  /* The stack is not counted in .bss: `size` reports .data + .bss, the stack is STACK_SIZE on top. */
  .stack (NOLOAD) : ALIGN(8)
  {
    __stack_limit = .;
    . += STACK_SIZE;
    __stack_top = .;
  } > RAM

  /* No heap section and no _sbrk: nothing may call malloc (the link wraps it to an undefined symbol). */
}
