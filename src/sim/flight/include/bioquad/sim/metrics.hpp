#pragma once
/// @file metrics.hpp
/// Summary metrics of a run, accumulated on the control grid as the samples stream by (definitions:
/// docs/simulator.md, "Summary metrics").

#include <bioquad/sim/simulator.hpp>

#include <optional>

namespace bioquad::sim {

struct MetricsConfig {
  double control_period_s = 0;       ///< length of the interval each sample's commands are held [s]
  double transient_s = 20;           ///< "after the transient" means t >= transient_s [s]
  double settle_radius_m = 0.1;      ///< radius of the tracking tube [m]
  double rotor_speed_min_radps = 0;  ///< limits the mixer clips to (the controller's model)
  double rotor_speed_max_radps = 0;
  double rotor_limit_tolerance_radps = bioquad::sim::rotor_limit_tolerance_radps;
  double drag_coeff = 0;                            ///< the plant's k_tau, for the rotor power [N m s^2/rad^2]
  double torque_deadband_Nm = 1e-9;                 ///< torque increments at or below this are not counted as reversals
  Vec3<double> v_initial_W = Vec3<double>::Zero();  ///< velocity before t = 0, the command "before" the first
  /// bbi's disturbance bound B_d per axis [m/s^2] (zero: the law has no such integral). Its estimate counts
  /// as at the bound from bio_integral_limit_share B_d on: the shunting integral's gain towards the bound,
  /// (B_d - |d_hat|) / B_d of its gain at zero ([P] Eq. (8) with A = 0), has fallen to a tenth there.
  Vec3<double> bio_integral_bound_mps2 = Vec3<double>::Zero();
  double bio_integral_limit_share = 0.9;
};

/// The configuration for a scenario (its rate, its controller's rotor limits, its plant's k_tau).
MetricsConfig metrics_config(const Scenario& s) noexcept;

struct Metrics {
  long long samples = 0;
  double duration_s = 0;  ///< time between the first and the last sample [s]
  double rms_position_error_m = 0;
  double max_position_error_m = 0;
  std::optional<double> rms_position_error_after_transient_m;  ///< none if no sample has t >= transient_s
  std::optional<double> max_position_error_after_transient_m;
  std::optional<double> first_within_radius_s;       ///< first t with |e_P| <= radius
  std::optional<double> settled_within_radius_s;     ///< first t after which |e_P| <= radius at every sample
  double peak_velocity_command_mps = 0;              ///< max |v_c|
  double peak_velocity_command_error_mps = 0;        ///< max |v_c - dP_d/dt|
  double max_velocity_command_jump_mps = 0;          ///< max |v_c,k - v_c,k-1|, v_c,-1 = v_initial_W
  double velocity_command_total_variation_mps2 = 0;  ///< sum_{k>=1} |v_c,k - v_c,k-1|_1 / duration_s
  double peak_tilt_rad = 0;                          ///< max acos(cos phi cos theta)
  double torque_total_variation_Nmps = 0;            ///< sum_k |tau_k - tau_k-1|_1 / duration_s
  double torque_reversals_per_s = 0;                 ///< sign reversals of tau increments, all axes, / duration_s
  double torque_effort_N2m2s = 0;                    ///< integral of |tau|^2 dt
  double thrust_effort_N2s = 0;                      ///< integral of thrust^2 dt
  double mean_rotor_power_W = 0;                     ///< (1 / duration_s) integral of k_tau sum w_i^3 dt
  double time_at_rotor_limits_s = 0;                 ///< time with a rotor at a limit or the mixer saturated
  double time_at_tilt_limit_s = 0;                   ///< time with the commanded thrust direction at the tilt limit
  double time_at_position_integral_limit_s = 0;      ///< time with the outer loop's integral at its bound
  double time_at_rate_integral_limit_s = 0;          ///< time with the rate loop's integral at its bound
};

/// A sum of squares that overflows only where its result would: the sum is scale^2 ssq with scale a power
/// of two, 1 until a square would overflow (so every sum that fits is the plain sum, bit for bit).
struct SumOfSquares {
  double scale = 1, ssq = 0;
  void add(double x) noexcept;
  /// sqrt(sum / n), n > 0.
  double rms(long long n) const noexcept;
};

class MetricsAccumulator final : public SampleObserver {
 public:
  explicit MetricsAccumulator(const MetricsConfig& config) noexcept;
  bool on_sample(const Sample& s) override;
  Metrics result() const noexcept;

 private:
  /// What a sample's commands cost per second while they are held (until the next sample): the previous
  /// sample's, in pending_cost_, is added once its interval has been flown.
  struct IntervalCost {
    double torque_sq = 0, thrust_sq = 0, rotor_power_W = 0;
    bool at_limit = false, tilt_limited = false, position_integral_limited = false, rate_integral_limited = false;
  };
  IntervalCost interval_cost(const Sample& s) const noexcept;
  void add_torque_increment(const Vec3<double>& tau_B) noexcept;

  MetricsConfig config_;
  Metrics m_;
  double t_first_s_ = 0, t_last_s_ = 0;
  SumOfSquares sum_sq_error_, sum_sq_error_after_;
  long long samples_after_ = 0;
  double rotor_energy_J_ = 0;
  double torque_variation_Nm_ = 0;
  double velocity_command_variation_mps_ = 0;
  long long torque_reversals_ = 0;
  Vec3<double> tau_prev_ = Vec3<double>::Zero();
  Vec3<double> last_increment_sign_ = Vec3<double>::Zero();  ///< sign of the last increment above the deadband
  Vec3<double> v_c_prev_ = Vec3<double>::Zero();
  /// least cos(phi) cos(theta) so far: acos is decreasing, so the peak tilt is its acos (one acos a run,
  /// not one a sample)
  double min_cos_tilt_ = 1;
  IntervalCost pending_cost_;  ///< the previous sample's cost rates, not yet added
};

}  // namespace bioquad::sim
