#include <bioquad/sim/safety_limits.hpp>

#include <bioquad/sim/text.hpp>

namespace bioquad::sim {

std::optional<LimitBreach> check_state_limits(const SafetyLimits& l, const PlantState<double>& x) {
  const double z = x.p_W.z();
  if (l.altitude_min_m && z < *l.altitude_min_m)
    return LimitBreach{Fault::altitude_limit,
                       text::format("altitude z = %.9g m is below the limit %g m", z, *l.altitude_min_m)};
  if (l.altitude_max_m && z > *l.altitude_max_m)
    return LimitBreach{Fault::altitude_limit,
                       text::format("altitude z = %.9g m is above the limit %g m", z, *l.altitude_max_m)};
  if (!l.tilt_max_rad) return std::nullopt;  // the tilt (two cos and an acos) only where it is limited
  // The common case without libm: the tilt acos(cos phi cos theta) is the hypotenuse of a right spherical
  // triangle with legs |phi| and |theta|, never longer than the plane one sqrt(phi^2 + theta^2). Within
  // 1e-6 rad of the limit (far above the rounding of the acos, at most 1.5e-8 rad near 0) the tilt decides.
  const double phi = x.euler.x(), theta = x.euler.y(), below = *l.tilt_max_rad - 1e-6;
  if (below > 0 && phi * phi + theta * theta <= below * below) return std::nullopt;
  const double tilt = tilt_rad(x.euler);
  if (tilt > *l.tilt_max_rad)
    return LimitBreach{Fault::tilt_limit,
                       text::format("tilt %.9g rad exceeds the limit %g rad", tilt, *l.tilt_max_rad)};
  return std::nullopt;
}

std::optional<LimitBreach> check_tracking_limit(const SafetyLimits& l, const PlantState<double>& x,
                                                const ReferenceSample<double>& ref) {
  if (!l.tracking_error_max_m) return std::nullopt;
  const double e = (x.p_W - ref.p_W).norm();
  if (e > *l.tracking_error_max_m)
    return LimitBreach{
        Fault::tracking_error,
        text::format("the distance %.9g m from the reference exceeds the limit %g m", e, *l.tracking_error_max_m)};
  return std::nullopt;
}

std::optional<LimitBreach> SaturationTimer::update_limited(double t, const CascadeOutput<double>& u) {
  if (!rotors_at_limits(u.mixer, min_radps_, max_radps_, rotor_limit_tolerance_radps)) {
    running_ = false;
    return std::nullopt;
  }
  if (!running_) {
    running_ = true;
    since_s_ = t;
  }
  const double held_s = t + period_s_ - since_s_;
  if (held_s > *limit_s_)
    return LimitBreach{
        Fault::rotor_saturation,
        text::format("the rotors have been at their limits for %.9g s, longer than the limit %g s", held_s, *limit_s_)};
  return std::nullopt;
}

}  // namespace bioquad::sim
