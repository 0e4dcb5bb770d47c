#pragma once
/// @file semihosting.hpp
/// A tiny hand-written Arm semihosting layer (BKPT 0xAB on M-profile), so the firmware reaches the host's
/// files and console without newlib's stdio: stdio would pull in malloc (its FILE buffers) and ~20 KiB of
/// code. Operation numbers are from Arm's "Semihosting for AArch32 and AArch64", version 3.
/// Under QEMU: -semihosting-config enable=on,target=native,arg=...
#include <cstddef>
#include <cstdint>

namespace semihosting {

/// Open a file: mode "rb" or "wb". Returns a handle, or -1.
int open(const char* path, bool write) noexcept;
bool close(int handle) noexcept;
/// Read up to `bytes`; returns the number of bytes read (0 at end of file), or -1 on error.
long read(int handle, void* buffer, std::size_t bytes) noexcept;
/// Write all `bytes`; false on a short write.
bool write(int handle, const void* buffer, std::size_t bytes) noexcept;
/// Length of an open file in bytes, or -1.
long file_length(int handle) noexcept;
/// The command line QEMU passes (-semihosting-config arg=...), NUL-terminated, split on spaces by the caller.
bool command_line(char* buffer, std::size_t bytes) noexcept;
/// Text to the host console (SYS_WRITE0).
void print(const char* text) noexcept;
void print(std::int64_t value) noexcept;  ///< decimal
/// Stop the machine: QEMU exits with status 0 for success, 1 otherwise (SYS_EXIT, ADP_Stopped_*).
[[noreturn]] void exit(bool success) noexcept;

}  // namespace semihosting
