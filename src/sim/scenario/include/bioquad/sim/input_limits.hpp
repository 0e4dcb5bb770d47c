#pragma once
/// @file input_limits.hpp
/// Bounds on a scenario file checked before toml++ parses it (docs/scenarios.md, "Rules"). toml++ 3.3.0
/// recurses once per part of a dotted key (a 100 KB `[a.a.a...]` header overflows the stack) and
/// allocates one node per value: a file within these bounds cannot crash it or exhaust memory.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace bioquad::sim {

struct InputLimits {
  std::size_t max_bytes = std::size_t(1) << 20;  ///< 1 MiB; the built-in scenarios are about 4 KB
  unsigned max_nesting = 32;                     ///< arrays and inline tables inside each other
  unsigned max_key_parts = 32;                   ///< parts of one dotted key, a.b.c is 3
};
inline constexpr InputLimits input_limits{};

/// What exceeds a limit, and where (1-based; line 0 for the size).
struct InputLimitError {
  unsigned line = 0, column = 0;
  std::string message;
};

/// "the file has N bytes, more than the limit of M".
std::string size_limit_message(std::uintmax_t bytes, const InputLimits& limits = input_limits);

/// Scans TOML text (strings and comments skipped) for the limits; nullopt when within all of them.
std::optional<InputLimitError> check_input_limits(std::string_view text, const InputLimits& limits = input_limits);

}  // namespace bioquad::sim
