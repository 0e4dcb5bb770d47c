// The scenario's small helpers: method names, the reference behind the variant, the attitude checks the
// simulator shares with validate() (validate.cpp), the step counts and the controller a run uses.
// Disturbances: disturbance.cpp.
#include <bioquad/sim/scenario.hpp>

#include <bioquad/sim/schema_tables.hpp>

#include <algorithm>
#include <cmath>

namespace bioquad::sim {

// The names are the schema's (schema::methods), the ones scenario files use.
const char* method_name(Method m) noexcept {
  for (const auto& n : schema::methods)
    if (n.value == m) return n.name;
  return "unknown";
}

std::optional<Method> parse_method(std::string_view name) noexcept {
  for (const auto& n : schema::methods)
    if (name == n.name) return n.value;
  return std::nullopt;
}

std::vector<std::string_view> method_names() {
  std::vector<std::string_view> names;
  for (const auto& n : schema::methods) names.emplace_back(n.name);
  return names;
}

std::vector<std::string_view> controller_names() {
  std::vector<std::string_view> names;
  for (const auto& k : controller_kinds) names.emplace_back(k.name);
  return names;
}

const Reference<double>& as_reference(const ReferenceVariant& r) noexcept {
  return std::visit([](const auto& ref) -> const Reference<double>& { return ref; }, r);
}

double tilt_rad(const Vec3<double>& euler) noexcept {
  return std::acos(std::clamp(std::cos(euler.x()) * std::cos(euler.y()), -1.0, 1.0));
}

bool attitude_singular(const SafetyLimits& limits, double theta) noexcept {
  // The common case without a libm call: for |theta| <= 1, cos(theta) >= cos(1) = 0.54 > 0.5, above the
  // default floor and above sin(margin) for every margin below 0.5 rad (sin(m) <= m).
  if (theta * theta <= 1 && (!limits.euler_margin_rad || *limits.euler_margin_rad < 0.5)) return false;
  const double floor =
      limits.euler_margin_rad ? std::sin(*limits.euler_margin_rad) : Constants<double>::singularity_cos();
  return !(std::cos(theta) > floor);
}

long long control_steps(const Scenario& s) noexcept { return std::llround(s.duration_s * s.control_rate_hz); }

ControllerParams<double> controller_params(const Scenario& s) noexcept {
  ControllerParams<double> p = s.controller;
  const auto divisor = [&s](const std::optional<double>& hz) {
    return hz ? unsigned(std::max(1LL, std::llround(s.control_rate_hz / *hz))) : 1U;
  };
  p.loops = LoopDivisors{divisor(s.loop_rates.position_rate_hz), divisor(s.loop_rates.attitude_rate_hz)};
  return p;
}

long long log_decimation(const Scenario& s) noexcept { return std::llround(s.control_rate_hz / s.log_rate_hz); }

}  // namespace bioquad::sim
