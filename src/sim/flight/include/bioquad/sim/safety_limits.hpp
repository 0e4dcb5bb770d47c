#pragma once
/// @file safety_limits.hpp
/// The scenario's safety limits (SafetyLimits) checked at each control sample: altitude and tilt on the
/// state (check_state_limits) and how long the rotors have stayed saturated (SaturationTimer). Private to
/// src/sim.

#include <bioquad/sim/simulator.hpp>

#include <optional>
#include <string>

namespace bioquad::sim {

/// A safety limit the vehicle broke: the fault and one line saying which and by how much.
struct LimitBreach {
  Fault cause;
  std::string what;
};

/// The altitude and tilt limits on the state at a sample.
std::optional<LimitBreach> check_state_limits(const SafetyLimits& limits, const PlantState<double>& x);

/// The limit on the distance |p_W - p_d| from the reference at a sample (SafetyLimits::tracking_error_max_m).
std::optional<LimitBreach> check_tracking_limit(const SafetyLimits& limits, const PlantState<double>& x,
                                                const ReferenceSample<double>& ref);

/// How long the rotors have been at their limits without a break, on the control grid, against
/// SafetyLimits::saturation_max_s.
class SaturationTimer {
 public:
  explicit SaturationTimer(const Scenario& s) noexcept
      : limit_s_(s.limits.saturation_max_s),
        min_radps_(s.controller.model.rotor_speed_min_radps),
        max_radps_(s.controller.model.rotor_speed_max_radps),
        period_s_(1.0 / s.control_rate_hz) {}
  /// The commands of sample t, held over [t, t + period): a breach when, by the end of that period, the
  /// rotors will have been saturated longer than the limit.
  std::optional<LimitBreach> update(double t, const CascadeOutput<double>& u) {
    if (!limit_s_) return std::nullopt;  // no limit: nothing to time (inline: the common case)
    return update_limited(t, u);
  }

 private:
  std::optional<LimitBreach> update_limited(double t, const CascadeOutput<double>& u);

  std::optional<double> limit_s_;
  double min_radps_, max_radps_, period_s_;
  bool running_ = false;
  double since_s_ = 0;
};

}  // namespace bioquad::sim
