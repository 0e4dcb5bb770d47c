#pragma once
/// @file scenario_file.hpp
/// Scenario files: TOML (toml++), schema version 2, documented in docs/scenarios.md. The built-in
/// scenarios are embedded files read by the same loader.

#include <bioquad/sim/scenario.hpp>

#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace bioquad::sim {

/// The schema version this loader reads (the file's required `schema_version` key).
inline constexpr long long scenario_schema_version = 2;

struct SourceLocation {
  unsigned line = 0;  ///< 1-based; 0 when unknown
  unsigned column = 0;
};

/// A scenario read from a file, with where each key it read was written.
struct LoadedScenario {
  Scenario scenario;
  std::string origin;                          ///< the path, or "builtin:NAME"
  std::map<std::string, SourceLocation> keys;  ///< schema path -> location, for every key the file sets

  /// One line "origin:line:column: key: message". A key the file does not set is located at the nearest
  /// enclosing table the file does set (or at the file itself).
  std::string locate(const ScenarioError& e) const;
};

/// What a file does not set: the `paper` preset ([P] Table 1 and 2), bb-bsmc, at rest at the origin, no
/// disturbance, noise, lag or limit, and the measured integrator defaults; named `name`.
Scenario default_scenario(const std::string& name);
/// What a file with `preset = "..."` does not set: default_scenario() for paper, crazyflie_default_scenario()
/// (crazyflie_scenario.hpp) for crazyflie.
Scenario preset_scenario(ScenarioPreset preset, const std::string& name);

/// Parses TOML text and validates the scenario it describes. `origin` names it in messages and
/// `default_name` is the scenario's name unless the file sets `name`. On failure returns nullopt and
/// sets `error` to one line "origin:line:column: key: message". Never throws on bad input.
std::optional<LoadedScenario> parse_scenario(std::string_view toml, const std::string& origin,
                                             const std::string& default_name, std::string& error);

/// Reads a regular file and parses it; the default name is the file name without its extension.
std::optional<LoadedScenario> load_scenario_file(const std::string& path, std::string& error);

/// A built-in scenario as a complete scenario file (what --dump-scenario prints; schema.hpp's
/// scenario_toml()), or nullopt. Its built-in definition is an embedded file read by the same loader.
std::optional<std::string> builtin_scenario_text(std::string_view name);

}  // namespace bioquad::sim
