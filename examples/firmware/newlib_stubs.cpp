// Two newlib entry points replaced so the C library stays small and heap-free:
//
// __errno: newlib's libm reports domain and range errors through errno, i.e. through __errno(), which
// newlib implements as &_REENT->_errno. That drags in the whole reentrancy structure (impure_data,
// 1064 B of .data, mostly stdio state). A firmware with one thread and no stdio needs one int.
//
// __assert_func: assert() and Eigen's eigen_assert (on when NDEBUG is not defined, e.g. a Debug build)
// call it, and newlib's version prints with fiprintf: stdio, and through it malloc, which the no-heap
// guard refuses. This one reports through semihosting and stops instead.
#include "semihosting.hpp"

extern "C" int* __errno() {
  static int error_number;
  return &error_number;
}

extern "C" [[noreturn]] void __assert_func(const char* file, int line, const char* function, const char* expression) {
  semihosting::print("firmware: assertion failed: ");
  semihosting::print(expression);
  semihosting::print(" in ");
  semihosting::print(function != nullptr ? function : "?");
  semihosting::print(" at ");
  semihosting::print(file);
  semihosting::print(":");
  semihosting::print(static_cast<std::int64_t>(line));
  semihosting::print("\n");
  semihosting::exit(false);
}
