#pragma once
/// @file schema.hpp
/// The scenario schema's numeric keys, addressed by their paths in scenario files (docs/scenarios.md):
/// what campaign distributions and parameter sweeps set. The tables behind it (key, member, unit, range,
/// description) are src/sim/scenario/include/bioquad/sim/schema_tables.hpp, the same ones the loader, validate(), the
/// CSV metadata,
/// --dump-scenario and the key tables of docs/scenarios.md use.

#include <bioquad/sim/scenario.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bioquad::sim {

/// What a numeric scenario key is: its canonical path as written in scenario files, its SI unit
/// ("" when dimensionless), the valid range of each element and how many elements the path addresses.
struct KeyInfo {
  std::string path;          ///< e.g. "vehicle.mass_kg", "vehicle.inertia_kgm2", "vehicle.inertia_kgm2[2]"
  std::string unit;          ///< e.g. "kg", "kg m^2", "1/s"
  double lo = 0, hi = 0;     ///< valid range of each element (validate() enforces the same numbers)
  std::size_t elements = 1;  ///< 1 for a scalar or an indexed element, 3 / 4 for a whole vector
  bool lo_open = false;      ///< lo itself is excluded (e.g. "> 0")
  bool hi_open = false;      ///< hi itself is excluded
  bool whole = false;        ///< a whole number (a seed, integrator.substeps): set_numeric() truncates others
  std::string description;   ///< one line, as in docs/scenarios.md
  /// True when x is a valid value of one element by the range alone (validate() may add rules that
  /// relate keys, e.g. rotor_speed_max_radps > rotor_speed_min_radps).
  bool contains(double x) const noexcept;
};

/// Resolve a numeric key path against scenario s. Accepts vector keys whole ("initial_state.p_W") or by
/// element ("initial_state.p_W[1]"), and entries of arrays of tables that exist in s
/// ("disturbance.force_W.gusts[0].peak[2]", "reference.waypoints[1].t_s"). Unknown or non-numeric path:
/// nullopt, and *why (if given) holds a ScenarioError naming the path. The optional sections [noise] and
/// [motor] resolve even when s has none (with their defaults), and so do the keys of [limits].
std::optional<KeyInfo> numeric_key(const Scenario& s, std::string_view path, ScenarioError* why = nullptr);
/// Element i (0 for a scalar or an indexed element) of the key at path. false if the path does not resolve,
/// or names a limit that is not set.
bool get_numeric(const Scenario& s, std::string_view path, std::size_t i, double& out);
/// Set element i; no range check here (validate(s) and KeyInfo give the range). false if it does not resolve.
/// An absent [noise] or [motor] section is created with its defaults first (motor: the rotors at the
/// plant's hover speed); setting a key of [limits] sets that limit. noise.seed is numeric too (a whole
/// number; the value is truncated).
bool set_numeric(Scenario& s, std::string_view path, std::size_t i, double value);
/// One set_numeric() call's arguments.
struct NumericSetting {
  std::string_view path;
  std::size_t element = 0;
  double value = 0;
};
/// set_numeric() for each setting in order, with the same result as calling it for each, but indexing
/// the scenario's keys once (and again only after a setting creates a section): a campaign sets dozens
/// per flight. The number of settings made; it stops at the first that does not resolve.
std::size_t set_numerics(Scenario& s, const std::vector<NumericSetting>& settings);
/// Every numeric key path of s (whole vectors, not elements), in schema order, for --help-style listings.
std::vector<KeyInfo> numeric_keys(const Scenario& s);

/// The key tables of docs/scenarios.md, generated from the schema: the text between each
/// `<!-- schema:NAME -->` and `<!-- /schema -->` marker pair of `doc` replaced by the table NAME. Unknown
/// names or unbalanced markers: nullopt, with *error saying which.
std::optional<std::string> regenerate_key_tables(const std::string& doc, std::string* error = nullptr);

/// The scenario as a complete scenario file: every key of the schema with its value, and the key's unit
/// and description as a comment. Parsing it gives s back (tested).
std::string scenario_toml(const Scenario& s);

}  // namespace bioquad::sim
