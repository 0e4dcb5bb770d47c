#include "semihosting.hpp"

namespace semihosting {
namespace {

enum Operation : std::uint32_t {
  SYS_OPEN = 0x01,
  SYS_CLOSE = 0x02,
  SYS_WRITE0 = 0x04,
  SYS_WRITE = 0x05,
  SYS_READ = 0x06,
  SYS_FLEN = 0x0C,
  SYS_GET_CMDLINE = 0x15,
  SYS_EXIT = 0x18,
};
constexpr std::uint32_t ADP_Stopped_ApplicationExit = 0x20026;
constexpr std::uint32_t ADP_Stopped_RunTimeErrorUnknown = 0x20023;

// r0 = operation, r1 = argument (usually a parameter block); the host answers in r0.
std::int32_t call(std::uint32_t op, const void* arg) noexcept {
  register std::uint32_t r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return static_cast<std::int32_t>(r0);
}

std::size_t length(const char* s) noexcept {
  std::size_t n = 0;
  while (s[n] != '\0') ++n;
  return n;
}

}  // namespace

int open(const char* path, bool write) noexcept {
  // Modes of SYS_OPEN: 1 = "rb", 5 = "wb".
  const std::uint32_t block[3] = {reinterpret_cast<std::uint32_t>(path), write ? 5u : 1u,
                                  static_cast<std::uint32_t>(length(path))};
  return call(SYS_OPEN, block);
}

bool close(int handle) noexcept {
  const std::uint32_t block[1] = {static_cast<std::uint32_t>(handle)};
  return call(SYS_CLOSE, block) == 0;
}

long read(int handle, void* buffer, std::size_t bytes) noexcept {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(handle), reinterpret_cast<std::uint32_t>(buffer),
                                  static_cast<std::uint32_t>(bytes)};
  const std::int32_t not_read = call(SYS_READ, block);  // bytes *not* read
  if (not_read < 0 || static_cast<std::size_t>(not_read) > bytes) return -1;
  return static_cast<long>(bytes - static_cast<std::size_t>(not_read));
}

bool write(int handle, const void* buffer, std::size_t bytes) noexcept {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(handle), reinterpret_cast<std::uint32_t>(buffer),
                                  static_cast<std::uint32_t>(bytes)};
  return call(SYS_WRITE, block) == 0;  // bytes *not* written
}

long file_length(int handle) noexcept {
  const std::uint32_t block[1] = {static_cast<std::uint32_t>(handle)};
  return call(SYS_FLEN, block);
}

bool command_line(char* buffer, std::size_t bytes) noexcept {
  std::uint32_t block[2] = {reinterpret_cast<std::uint32_t>(buffer), static_cast<std::uint32_t>(bytes)};
  return call(SYS_GET_CMDLINE, block) == 0;
}

void print(const char* text) noexcept { call(SYS_WRITE0, text); }

void print(std::int64_t value) noexcept {
  char digits[24];
  int n = sizeof(digits) - 1;
  digits[n] = '\0';
  const bool negative = value < 0;
  // Work on the negative value so INT64_MIN needs no special case.
  std::int64_t v = negative ? value : -value;
  do {
    digits[--n] = static_cast<char>('0' - v % 10);
    v /= 10;
  } while (v != 0);
  if (negative) digits[--n] = '-';
  print(digits + n);
}

void exit(bool success) noexcept {
  // AArch32 SYS_EXIT takes the reason code itself in r1, not a parameter block.
  call(SYS_EXIT,
       reinterpret_cast<const void*>(success ? ADP_Stopped_ApplicationExit : ADP_Stopped_RunTimeErrorUnknown));
  for (;;) {}
}

}  // namespace semihosting
