#pragma once
/// @file sensor_noise.hpp
/// The state the controller is given: the plant's, plus the scenario's sensor noise (SensorNoise), drawn
/// from one NormalSource per run in a fixed order (p_W, v_W, euler, w_B; x, y, z). Private to src/sim.

#include <bioquad/sim/noise.hpp>
#include <bioquad/sim/scenario.hpp>

#include <optional>

namespace bioquad::sim {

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
    const SensorNoise& s = *noise_;
    for (int i = 0; i < 3; ++i) {
      m.p_W[i] = x.p_W[i] + s.position_m[i] * n[i];
      m.v_W[i] = x.v_W[i] + s.velocity_mps[i] * n[3 + i];
      m.euler[i] = x.euler[i] + s.attitude_rad[i] * n[6 + i];
      m.w_B[i] = x.w_B[i] + s.rate_radps[i] * n[9 + i];
    }
  }

 private:
  std::optional<SensorNoise> noise_;
  NormalSource normal_;
};

}  // namespace bioquad::sim
