// Minimal Cortex-M4F startup for QEMU's mps2-an386 (and any ARMv7E-M part with the same layout):
// vector table, FPU enable, .data copy, .bss zero, static constructors, main(), semihosting exit.
// Memory map: mps2_an386.ld.
#include <cstdint>

#include "semihosting.hpp"

extern "C" {
// Provided by the linker script.
extern std::uint32_t __stack_top;
extern std::uint32_t __data_load, __data_start, __data_end, __bss_start, __bss_end;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();

int main();
void Reset_Handler();
void reset_continue();
void Default_Handler();
}

namespace {
using Handler = void (*)();
}

// ARMv7-M: initial SP, then the 15 system exception vectors. Nothing here enables an interrupt, so no
// device vectors are needed; a fault ends the run with a failure status instead of hanging the test.
extern "C" __attribute__((section(".isr_vector"), used)) const Handler vector_table[16] = {
    reinterpret_cast<Handler>(&__stack_top),
    Reset_Handler,
    Default_Handler,  // NMI
    Default_Handler,  // HardFault
    Default_Handler,  // MemManage
    Default_Handler,  // BusFault
    Default_Handler,  // UsageFault
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    Default_Handler,  // SVCall
    Default_Handler,  // DebugMonitor
    nullptr,
    Default_Handler,  // PendSV
    Default_Handler,  // SysTick
};

// The FPU must be on before the first floating-point instruction, and the compiler may schedule one
// anywhere in a C++ function (e.g. a VMOV for a struct copy), so it is enabled in assembly first:
// CPACR (0xE000ED88) bits 20-23 = full access to CP10 and CP11, then DSB/ISB so the next instruction sees it.
extern "C" __attribute__((naked, noreturn)) void Reset_Handler() {
  asm volatile(
      "ldr r0, =0xE000ED88\n"
      "ldr r1, [r0]\n"
      "orr r1, r1, #(0xF << 20)\n"
      "str r1, [r0]\n"
      "dsb\n"
      "isb\n"
      "b reset_continue\n");
}

extern "C" __attribute__((noreturn, used)) void reset_continue() {
  const std::uint32_t* src = &__data_load;
  for (std::uint32_t* dst = &__data_start; dst < &__data_end;) *dst++ = *src++;
  for (std::uint32_t* dst = &__bss_start; dst < &__bss_end;) *dst++ = 0;
  for (auto* ctor = __init_array_start; ctor < __init_array_end; ++ctor) (*ctor)();
  semihosting::exit(main() == 0);
}

extern "C" void Default_Handler() {
  semihosting::print("firmware: unexpected exception (fault)\n");
  semihosting::exit(false);
}
