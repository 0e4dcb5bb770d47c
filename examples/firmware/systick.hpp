#pragma once
/// @file systick.hpp
/// The ARMv7-M SysTick timer as a free-running 24-bit down-counter on the processor clock.
///
/// On hardware one tick is one CPU cycle. Under QEMU it is not: QEMU does not model cycles (nor the DWT
/// cycle counter), but with `-icount shift=0` its virtual clock advances exactly 1 ns per executed
/// instruction, and SysTick is clocked from the board's 25 MHz SYSCLK, so one tick = 40 instructions.
/// main.cpp measures that ratio at run time (calibrate_instructions_per_tick) instead of assuming it.
#include <cstdint>

namespace systick {

inline volatile std::uint32_t& reg(std::uintptr_t address) noexcept {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}
inline volatile std::uint32_t& csr() noexcept { return reg(0xE000E010); }  ///< control and status
inline volatile std::uint32_t& rvr() noexcept { return reg(0xE000E014); }  ///< reload value
inline volatile std::uint32_t& cvr() noexcept { return reg(0xE000E018); }  ///< current value

constexpr std::uint32_t kMask = 0x00FFFFFF;

/// Free-running from 0xFFFFFF, processor clock (CLKSOURCE = 1), no interrupt (TICKINT = 0).
inline void start() noexcept {
  rvr() = kMask;
  cvr() = 0;  // any write clears it and reloads on the next tick
  csr() = (1u << 2) | (1u << 0);
}
inline std::uint32_t now() noexcept { return cvr(); }
/// Ticks elapsed from `before` to `after` (a down-counter; correct across one wrap).
inline std::uint32_t elapsed(std::uint32_t before, std::uint32_t after) noexcept { return (before - after) & kMask; }

}  // namespace systick
