#pragma once
/// @file overrides.hpp
/// What the front ends (bioquad_sim, the Python module) share: the scenario a name resolves to, and the
/// flag-like overrides of a scenario applied and validated, with a validation error mapped back to the
/// flag (or the --set) that caused it. docs/simulator.md, "Command line".

#include <bioquad/sim/scenario.hpp>
#include <bioquad/sim/scenario_file.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bioquad::sim {

/// A name that ends in ".toml" names a scenario file; any other, a built-in scenario.
bool is_scenario_file(const std::string& name);
/// The scenario `name` names (a file or a built-in); nullopt with one line in `error`.
std::optional<LoadedScenario> resolve_scenario(const std::string& name, std::string& error);

/// The exact whole number a decimal text writes ("42", "010" is 10, "1e3", "2.50e1"), or nullopt when it
/// is not one exactly ("0.99999999999999999", "1.5", "-1", "0x10") or exceeds 2^64 - 1.
std::optional<std::uint64_t> parse_whole(std::string_view text);

/// Applies "KEY=VALUE" to s. A whole-number key (a seed, integrator.substeps) reads VALUE as an integer
/// from the text, so a value is refused with the digits typed rather than rounded first; any other key
/// reads a finite double. false and why (one line) otherwise (set_scenario_value()'s checks).
bool apply_setting(Scenario& s, const std::string& assignment, std::string& why);

/// The overrides of a run, in the order they are applied.
struct ScenarioOverrides {
  std::optional<std::string> controller;  ///< a name of all_controller_names() (external_controller.hpp)
  std::optional<double> duration_s, control_rate_hz, log_rate_hz;
  std::optional<Method> method;
  std::optional<int> substeps;
  std::vector<std::string> sets;  ///< "KEY=VALUE", in order
  std::optional<double> rtol, atol;
  std::optional<std::uint64_t> seed;
};
/// How messages name each override: bioquad_sim's flags by default.
struct OverrideNames {
  const char *controller = "--controller", *duration = "--duration", *rate = "--rate", *log_rate = "--log-rate",
             *substeps = "--substeps", *set = "--set", *rtol = "--rtol", *atol = "--atol", *seed = "--seed";
};
/// The loaded scenario with the overrides applied, in `s`; or why it cannot run: "NAME: why" for a value
/// an override set, "origin:line:column: key: why" for a value of the file.
std::optional<std::string> apply_overrides(const LoadedScenario& loaded, const ScenarioOverrides& o, Scenario& s,
                                           const OverrideNames& names = {});

}  // namespace bioquad::sim
