#pragma once
/// @file held_disturbance.hpp
/// A Disturbance's held part (constant plus step level) and its next breakpoint as the simulator's loop
/// asks for them, at times that only move forward: a cursor into the steps instead of a scan of them at
/// every segment, and the sums constant + step value formed once. The same numbers as
/// Disturbance::held_at and Disturbance::next_breakpoint_after, bit for bit, at any time (test_simulator).
/// Private to src/sim.

#include <bioquad/sim/scenario.hpp>

#include <cstddef>
#include <limits>
#include <vector>

namespace bioquad::sim {

class HeldDisturbance {
 public:
  /// d must outlive this.
  explicit HeldDisturbance(const Disturbance& d) : d_(d) {
    level_.reserve(d.steps.size() + 1);
    level_.push_back(d.constant + Vec3<double>::Zero());  // held_at before the first step: constant + 0
    for (const DisturbanceStep& step : d.steps) level_.push_back(d.constant + step.value);
  }

  /// Moves to t_s: the steps at or before it (up to the first later one, as held_at scans them) have
  /// happened. Forward from the last time in O(1) per step passed; back in time it starts over.
  void seek(double t_s) noexcept {
    // Every step passed at the last time is passed at a later one; earlier (or NaN), scan from the start.
    if (!(t_s >= t_last_s_)) passed_ = 0;
    while (passed_ < d_.steps.size() && !(d_.steps[passed_].t_s > t_s)) ++passed_;
    t_last_s_ = t_s;
  }
  /// Disturbance::held_at at the time of the last seek().
  const Vec3<double>& held() const noexcept { return level_[passed_]; }
  /// Disturbance::next_breakpoint_after at the time of the last seek().
  double next_breakpoint() const noexcept {
    return passed_ < d_.steps.size() ? d_.steps[passed_].t_s : std::numeric_limits<double>::infinity();
  }

 private:
  const Disturbance& d_;
  std::vector<Vec3<double>> level_;  ///< level_[i]: constant + the value of step i - 1 (constant + 0 for i = 0)
  std::size_t passed_ = 0;           ///< steps before the first with t_s > the last time sought
  double t_last_s_ = -std::numeric_limits<double>::infinity();  ///< the last time sought
};

}  // namespace bioquad::sim
