#pragma once
// The non-ASCII guard in front of toml++ (scenario files are ASCII).

#include <bioquad/sim/scenario_file.hpp>

#include <optional>
#include <string_view>

namespace bioquad::sim::detail {

/// Scenario files are ASCII. toml++ 3.3.0 (Debian 12) reaches __builtin_unreachable, i.e. undefined
/// behaviour, when it classifies some non-ASCII characters (U+02FF in a number, U+FEBF after a backslash,
/// U+0462 after a broken number: found by tests/fuzz); refusing every byte above 0x7F before toml++ reads
/// the text keeps it on its ASCII paths. Returns where the first such byte is.
inline std::optional<SourceLocation> first_non_ascii(std::string_view text) {
  SourceLocation at{1, 1};
  for (const char c : text) {
    if (static_cast<unsigned char>(c) >= 0x80) return at;
    at = c == '\n' ? SourceLocation{at.line + 1, 1} : SourceLocation{at.line, at.column + 1};
  }
  return std::nullopt;
}

}  // namespace bioquad::sim::detail
