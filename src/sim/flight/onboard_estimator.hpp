#pragma once
/// @file onboard_estimator.hpp
/// The flight computer's view of the state when the scenario sets estimator = "complementary": the IMU and
/// the position sensor of sensors.hpp sample the true state at their own rates and deliver their samples
/// after their latencies, and bioquad::StateEstimator (estimator.hpp) fuses what has arrived. Private to
/// src/sim.
///
/// Timing: the simulator calls update() at every control sample t_k with the true state and the specific
/// force the plant feels just before t_k (its acceleration under the command held over the last period).
/// Each IMU sample delivered by t_k propagates the estimate from the previous IMU sample's time to its own
/// (the first one only starts the clock), so the estimate refers to the time of the newest IMU sample. A
/// position sample is fused with the age it has at that time (its delay plus the IMU's latency minus the
/// position sensor's; an age below zero, a position sample newer than the newest IMU sample, counts as 0).

#include <bioquad/sim/scenario.hpp>
#include <bioquad/sim/sensors.hpp>

#include <algorithm>

namespace bioquad::sim {

class OnboardEstimator {
 public:
  /// IMU samples of past estimates kept for delayed position samples (validate() requires the position
  /// sensor's delay plus the IMU's latency to fit: estimator_history / imu.rate_hz).
  static constexpr int estimator_history = bioquad::sim::estimator_history;
  /// The estimator's gravity is the controller model's.
  static EstimatorParams<double> gains(const Scenario& s) noexcept {
    EstimatorParams<double> g = s.estimator_gains;
    g.attitude.gravity_mps2 = s.controller.model.gravity_mps2;
    g.translation.gravity_mps2 = s.controller.model.gravity_mps2;
    return g;
  }

  explicit OnboardEstimator(const Scenario& s)
      : imu_(s.imu), position_(s.position_sensor), estimator_(gains(s)), gravity_mps2_(s.vehicle.gravity_mps2) {
    estimator_.reset(s.initial_state);
  }

  /// Feeds both sensors the truth at t_s and runs the estimator on every sample delivered by t_s.
  /// False when the estimator rejected a sample (a non-finite reading).
  bool update(double t_s, const PlantState<double>& x, const Vec3<double>& specific_force_B) {
    SensedTruth truth;
    truth.p_W = x.p_W;
    truth.v_W = x.v_W;
    truth.psi = x.euler.z();
    truth.w_B = x.w_B;
    truth.specific_force_B = specific_force_B;
    imu_.observe(t_s, truth);
    position_.observe(t_s, truth);
    Delivered<ImuSample<double>> imu;
    while (imu_.poll(t_s, imu)) {
      if (started_ && estimator_.predict(imu.sample, imu.taken_s - last_imu_taken_s_) != StepResult::ok) return false;
      started_ = true;
      last_imu_taken_s_ = imu.taken_s;
    }
    Delivered<PositionSample<double>> z;
    while (position_.poll(t_s, z)) {
      z.sample.age_s = std::max(0.0, last_imu_taken_s_ - z.taken_s);
      if (estimator_.correct(z.sample) != StepResult::ok) return false;
    }
    return true;
  }

  /// The specific force a vehicle at rest reads, R_WB^T g e3 (for the sample at t = 0, before any command
  /// has been held).
  Vec3<double> resting_specific_force_B(const PlantState<double>& x) const noexcept {
    return rotation_W_B(x.attitude()).transpose() * Vec3<double>(0, 0, gravity_mps2_);
  }

  PlantState<double> estimate() const noexcept { return estimator_.estimate(); }

 private:
  ImuModel imu_;
  PositionSensorModel position_;
  StateEstimator<double, estimator_history> estimator_;
  double gravity_mps2_;
  double last_imu_taken_s_ = 0;
  bool started_ = false;
};

}  // namespace bioquad::sim
