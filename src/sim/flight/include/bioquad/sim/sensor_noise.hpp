#pragma once
/// @file sensor_noise.hpp
/// The state the controller is given: the plant's, plus the scenario's sensor noise (SensorNoise), drawn
/// from one NormalSource per run in a fixed order (p_W, v_W, euler, w_B; x, y, z). Private to src/sim.

#include <bioquad/sim/noise.hpp>
#include <bioquad/sim/scenario.hpp>

#include <optional>

namespace bioquad::sim {

/// x plus sigma times a sample's 12 N(0, 1) numbers n, in the order they are drawn: p_W, v_W, euler, w_B;
/// x, y, z. `sigma` has SensorNoise's four standard deviations (SensorNoise itself, or lanes of them).
template <class S, class Sigma>
void add_sensor_noise(const PlantState<S>& x, const Sigma& sigma, const S* n, PlantState<S>& m) noexcept {
  for (int i = 0; i < 3; ++i) {
    m.p_W[i] = x.p_W[i] + sigma.position_m[i] * n[i];
    m.v_W[i] = x.v_W[i] + sigma.velocity_mps[i] * n[3 + i];
    m.euler[i] = x.euler[i] + sigma.attitude_rad[i] * n[6 + i];
    m.w_B[i] = x.w_B[i] + sigma.rate_radps[i] * n[9 + i];
  }
}

class SensorModel {
 public:
  explicit SensorModel(const std::optional<SensorNoise>& noise) noexcept
      : noise_(noise), normal_(noise ? noise->seed : 0) {}
  /// x plus this sample's noise, into m (not x itself).
  void measure(const PlantState<double>& x, PlantState<double>& m) noexcept {
    if (!noise_) {
      m = x;
      return;
    }
    double n[12];  // the 12 numbers of this sample at once: the same as 12 calls of next(), fewer calls
    normal_.fill(n, 12);
    add_sensor_noise(x, *noise_, n, m);
  }

 private:
  std::optional<SensorNoise> noise_;
  NormalSource normal_;
};

}  // namespace bioquad::sim
