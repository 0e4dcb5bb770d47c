#pragma once
// Error messages of the scenario loader: "origin:line:column: key: message", located at the key or at the
// nearest enclosing table the file sets (LoadedScenario::locate).

#include <bioquad/sim/scenario_file.hpp>

#include <toml++/toml.h>

#include <optional>
#include <string>
#include <string_view>

namespace bioquad::sim::detail {

std::string format_error(const std::string& origin, const SourceLocation& at, const std::string& key,
                         const std::string& message);
/// The one-line description of a failed parse: toml++ gives the position of the syntax error. An integer
/// that does not fit TOML's signed 64 bits is named by its key instead (integer_overflow).
std::string syntax_error(const std::string& origin, std::string_view text, const toml::parse_error& e);

/// An integer literal beyond TOML's range [-2^63, 2^63 - 1], which toml++ refuses as a syntax error
/// ("... is not representable in 64 bits"): its key path ("noise.seed", from the last table header above
/// it; an entry of an array of tables as "gusts[1]"), the literal and where it starts.
struct IntegerOverflow {
  std::string key;
  std::string literal;
  SourceLocation at;
  /// "must be a whole number in [0, 2^63 - 1] (got N)" for a seed key, else that it is no TOML integer.
  std::string message() const;
};
std::optional<IntegerOverflow> integer_overflow(std::string_view text, const toml::parse_error& e);

}  // namespace bioquad::sim::detail
