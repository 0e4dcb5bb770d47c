#pragma once
/// @file scenario.hpp
/// A simulation scenario: plant, controller, initial state, reference, disturbance, durations and the
/// integrator settings, as one plain struct. The built-in scenarios reproduce [P] Sec. 4.1 and 4.2.

#include <bioquad/bioquad.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace bioquad::sim {

/// From t_s on (until the next step), the disturbance force is dv_W [N].
struct DisturbanceStep {
  double t_s = 0;
  Vec3<double> dv_W = Vec3<double>::Zero();
};

/// dv(t) of [P] Eq. (1): piecewise constant, zero before the first step, right-continuous at each step.
struct Disturbance {
  std::vector<DisturbanceStep> steps;  ///< strictly increasing t_s

  Vec3<double> at(double t_s) const noexcept;
  /// The first breakpoint strictly after t_s, or +infinity.
  double next_breakpoint_after(double t_s) const noexcept;
  /// One line for the CSV metadata and --list, e.g. "none" or "dv_W [N] from t [s]: 20 (0.2 0.2 0.15); ...".
  std::string describe() const;
};

/// CVODE linear multistep family (docs/simulator.md, "Integrator").
enum class Method { bdf, adams };
const char* method_name(Method m) noexcept;

using ReferenceVariant = std::variant<Helix<double>, Hover<double>>;
const Reference<double>& as_reference(const ReferenceVariant& r) noexcept;

struct Scenario {
  std::string name;
  std::string description;               ///< one line, shown by --list
  VehicleParams<double> vehicle;         ///< the simulated plant
  ControllerParams<double> controller;   ///< gains and the controller's own model of the plant
  ControllerKind kind;
  PlantState<double> initial_state;
  ReferenceVariant reference;
  Disturbance disturbance;
  double duration_s = 0;
  double control_rate_hz = 0;
  double log_rate_hz = 0;
  Method method = Method::adams;
  double rtol = 0;
  double atol = 0;
};

/// Default CSV rate [Hz]; a 100 s run writes 10,001 rows.
inline constexpr double default_log_rate_hz = 100;
/// Integrator defaults, chosen by measurement (docs/simulator.md, "Integrator").
inline constexpr Method default_method = Method::adams;
inline constexpr double default_rtol = 1e-8;
inline constexpr double default_atol = 1e-10;

/// The names of the built-in scenarios, in --list order.
std::vector<std::string_view> scenario_names();
/// A built-in scenario by name, or nullopt.
std::optional<Scenario> builtin_scenario(std::string_view name);

/// Why a scenario cannot run (first problem found), or nullopt when it can.
std::optional<std::string> validate(const Scenario& s);

/// Number of control periods: duration_s * control_rate_hz, rounded (validate() ensures it is whole).
long long control_steps(const Scenario& s) noexcept;
/// Control periods per log row: control_rate_hz / log_rate_hz, rounded (validate() ensures it is whole).
long long log_decimation(const Scenario& s) noexcept;

}  // namespace bioquad::sim
