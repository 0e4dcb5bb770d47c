// Negative check of the no-heap guard: this program allocates, so linking it with the guard's flags
// MUST fail ("undefined reference to `__wrap_malloc'"). It is EXCLUDE_FROM_ALL; the ctest firmware
// build (tests/firmware_qemu/build_firmware.cmake) builds it and expects the failure. If it ever links,
// the guard proves nothing.
#include <cstdlib>

volatile std::size_t g_size = 16;

int main() {
  void* p = std::malloc(g_size);
  const bool ok = p != nullptr;
  std::free(p);
  return ok ? 0 : 1;
}
