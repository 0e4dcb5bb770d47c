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
    add_noise(x, n, m);
  }
  /// measure() in two halves, for an engine that makes many drones' numbers at once (the batched engine:
  /// Box-Muller in lanes): the uniforms of this sample's six Box-Muller pairs (a model with noise only), then
  /// x plus the noise of the 12 numbers box_muller() made of them. (normal_ is only ever filled by 12
  /// numbers, so it never holds a spare: NormalSource::pair_uniforms.)
  void draw_uniforms(double u[12]) noexcept { normal_.pair_uniforms(u, 6); }
  void add_noise(const PlantState<double>& x, const double n[12], PlantState<double>& m) const noexcept {
    const SensorNoise& s = *noise_;
    for (int i = 0; i < 3; ++i) {
      m.p_W[i] = x.p_W[i] + s.position_m[i] * n[i];
      m.v_W[i] = x.v_W[i] + s.velocity_mps[i] * n[3 + i];
      m.euler[i] = x.euler[i] + s.attitude_rad[i] * n[6 + i];
      m.w_B[i] = x.w_B[i] + s.rate_radps[i] * n[9 + i];
    }
  }
  bool has_noise() const noexcept { return noise_.has_value(); }

 private:
  std::optional<SensorNoise> noise_;
  NormalSource normal_;
};

}  // namespace bioquad::sim
