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
  PlantState<double> measure(const PlantState<double>& x) noexcept {
    if (!noise_) return x;
    double n[12];  // the 12 numbers of this sample at once: the same as 12 calls of next(), fewer calls
    normal_.fill(n, 12);
    PlantState<double> m = x;
    for (int i = 0; i < 3; ++i) {
      m.p_W[i] += noise_->position_m[i] * n[i];
      m.v_W[i] += noise_->velocity_mps[i] * n[3 + i];
      m.euler[i] += noise_->attitude_rad[i] * n[6 + i];
      m.w_B[i] += noise_->rate_radps[i] * n[9 + i];
    }
    return m;
  }

 private:
  std::optional<SensorNoise> noise_;
  NormalSource normal_;
};

}  // namespace bioquad::sim
