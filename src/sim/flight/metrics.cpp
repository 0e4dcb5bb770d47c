#include <bioquad/sim/metrics.hpp>

#include <algorithm>
#include <cmath>

namespace bioquad::sim {

MetricsConfig metrics_config(const Scenario& s) noexcept {
  MetricsConfig c;
  c.control_period_s = 1.0 / s.control_rate_hz;
  c.rotor_speed_min_radps = s.controller.model.rotor_speed_min_radps;
  c.rotor_speed_max_radps = s.controller.model.rotor_speed_max_radps;
  c.drag_coeff = s.vehicle.drag_coeff;
  c.v_initial_W = s.initial_state.v_W;
  if (s.kind.position == PositionLaw::bio_backstepping_integral)
    c.bio_integral_bound_mps2 = s.controller.bio_integral.disturbance_bound_mps2;
  return c;
}

MetricsAccumulator::MetricsAccumulator(const MetricsConfig& config) noexcept
    : config_(config), v_c_prev_(config.v_initial_W) {}

MetricsAccumulator::IntervalCost MetricsAccumulator::interval_cost(const Sample& s) const noexcept {
  const Vec4<double>& w = s.control.mixer.rotor_speed_radps;
  const double tol = config_.rotor_limit_tolerance_radps;
  IntervalCost h;
  h.torque_sq = s.control.command.tau_B.squaredNorm();
  h.thrust_sq = s.control.command.thrust_N * s.control.command.thrust_N;
  h.rotor_power_W = config_.drag_coeff * w.array().cube().sum();
  h.at_limit = rotors_at_limits(s.control.mixer, config_.rotor_speed_min_radps, config_.rotor_speed_max_radps, tol);
  h.tilt_limited = s.control.position.target.tilt_limited;
  bool bio_limited = false;
  for (int i = 0; i < 3; ++i) {
    const double limit = config_.bio_integral_limit_share * config_.bio_integral_bound_mps2[i];
    bio_limited = bio_limited || (limit > 0 && std::abs(s.control.d_hat_W[i]) >= limit);
  }
  h.position_integral_limited = s.control.position.integral_limited || bio_limited;
  h.rate_integral_limited = s.control.rate_integral_limited;
  return h;
}

void MetricsAccumulator::add_torque_increment(const Vec3<double>& tau_B) noexcept {
  const Vec3<double> d = tau_B - tau_prev_;
  torque_variation_Nm_ += d.cwiseAbs().sum();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) <= config_.torque_deadband_Nm) continue;
    const double sign = d[i] > 0 ? 1.0 : -1.0;
    if (sign == -last_increment_sign_[i]) ++torque_reversals_;
    last_increment_sign_[i] = sign;
  }
}

void SumOfSquares::add(double x) noexcept {
  double y = x / scale;                        // exact: scale is a power of two
  if (std::isfinite(x) && std::isfinite(ssq))  // a non-finite sum stays so
    while (!std::isfinite(ssq + y * y)) {      // |x| above ~1e154: rescale by 2^512 (exact) until it fits
      scale *= 0x1p512;
      ssq *= 0x1p-1024;
      y = x / scale;
    }
  ssq += y * y;
}

double SumOfSquares::rms(long long n) const noexcept { return scale * std::sqrt(ssq / double(n)); }

namespace {

/// |v| without spurious overflow: the plain norm where it is finite (bit for bit as before), else Eigen's
/// scaled stableNorm() of v / 2 (the halving keeps a difference of two finite vectors finite too).
double norm_of_difference(const Vec3<double>& a, const Vec3<double>& b) noexcept {
  const double n = (a - b).norm();
  if (std::isfinite(n) || !a.allFinite() || !b.allFinite()) return n;
  return 2 * (a / 2 - b / 2).stableNorm();
}

/// True when cos(phi) cos(theta) is certainly above `min_cos`, so the sample cannot lower the least
/// cos-tilt and its two cos calls would change nothing: cos x >= 1 - x^2 / 2 for every x, and both
/// bounds are >= 0 for x^2 <= 2, so their product bounds the product of the cosines from below. The
/// margin of 1e-12 is far above the rounding of either side (a few units of 1e-16). False for NaN.
bool tilt_above_minimum(double phi, double theta, double min_cos) noexcept {
  const double phi2 = phi * phi, theta2 = theta * theta;
  if (!(phi2 <= 2 && theta2 <= 2)) return false;
  return (1 - phi2 / 2) * (1 - theta2 / 2) - 1e-12 > min_cos;
}

}  // namespace

bool MetricsAccumulator::on_sample(const Sample& s) {
  const double e = norm_of_difference(s.reference.p_W, s.state.p_W);
  const Vec3<double>& v_c = s.control.position.v_c_W;
  const Vec3<double>& tau = s.control.command.tau_B;
  const bool first = m_.samples == 0;
  if (first) t_first_s_ = s.t_s;
  t_last_s_ = s.t_s;
  ++m_.samples;

  // Position error
  sum_sq_error_.add(e);
  m_.max_position_error_m = std::max(m_.max_position_error_m, e);
  if (s.t_s >= config_.transient_s) {
    sum_sq_error_after_.add(e);
    ++samples_after_;
    m_.max_position_error_after_transient_m = std::max(m_.max_position_error_after_transient_m.value_or(0), e);
  }
  if (e <= config_.settle_radius_m) {
    if (!m_.first_within_radius_s) m_.first_within_radius_s = s.t_s;
    if (!m_.settled_within_radius_s) m_.settled_within_radius_s = s.t_s;
  } else {
    m_.settled_within_radius_s.reset();
  }

  // Velocity command and attitude
  m_.peak_velocity_command_mps = std::max(m_.peak_velocity_command_mps, norm_of_difference(v_c, Vec3<double>::Zero()));
  m_.peak_velocity_command_error_mps =
      std::max(m_.peak_velocity_command_error_mps, norm_of_difference(v_c, s.reference.v_W));
  m_.max_velocity_command_jump_mps = std::max(m_.max_velocity_command_jump_mps, norm_of_difference(v_c, v_c_prev_));
  if (!first) velocity_command_variation_mps_ += (v_c - v_c_prev_).cwiseAbs().sum();
  v_c_prev_ = v_c;
  if (!tilt_above_minimum(s.state.euler.x(), s.state.euler.y(), min_cos_tilt_)) {
    const double cos_tilt = std::cos(s.state.euler.x()) * std::cos(s.state.euler.y());
    min_cos_tilt_ = std::min(min_cos_tilt_, std::clamp(cos_tilt, -1.0, 1.0));
  }

  // Torque chattering: increments between consecutive samples
  if (!first) add_torque_increment(tau);
  tau_prev_ = tau;

  // Costs of the commands held over the interval just flown
  if (!first) {
    const double dt = config_.control_period_s;
    m_.torque_effort_N2m2s += pending_cost_.torque_sq * dt;
    m_.thrust_effort_N2s += pending_cost_.thrust_sq * dt;
    rotor_energy_J_ += pending_cost_.rotor_power_W * dt;
    if (pending_cost_.at_limit) m_.time_at_rotor_limits_s += dt;
    if (pending_cost_.tilt_limited) m_.time_at_tilt_limit_s += dt;
    if (pending_cost_.position_integral_limited) m_.time_at_position_integral_limit_s += dt;
    if (pending_cost_.rate_integral_limited) m_.time_at_rate_integral_limit_s += dt;
  }
  pending_cost_ = interval_cost(s);
  return true;
}

Metrics MetricsAccumulator::result() const noexcept {
  Metrics m = m_;
  m.duration_s = t_last_s_ - t_first_s_;
  m.peak_tilt_rad = std::acos(min_cos_tilt_);
  if (m.samples > 0) m.rms_position_error_m = sum_sq_error_.rms(m.samples);
  if (samples_after_ > 0) m.rms_position_error_after_transient_m = sum_sq_error_after_.rms(samples_after_);
  if (m.duration_s > 0) {
    m.torque_total_variation_Nmps = torque_variation_Nm_ / m.duration_s;
    m.velocity_command_total_variation_mps2 = velocity_command_variation_mps_ / m.duration_s;
    m.torque_reversals_per_s = double(torque_reversals_) / m.duration_s;
    m.mean_rotor_power_W = rotor_energy_J_ / m.duration_s;
  }
  return m;
}

}  // namespace bioquad::sim
