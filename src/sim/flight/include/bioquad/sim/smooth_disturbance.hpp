#pragma once
/// @file smooth_disturbance.hpp
/// A Disturbance's smooth part (sinusoids and gusts) as the right-hand side asks for it: Disturbance::smooth_at
/// inside the window where a gust can act, and outside it the value smooth_at has there, the zero vector,
/// without the call. The same numbers as Disturbance::smooth_at, bit for bit, at any time (test_simulator).
/// The single-drone simulator's right-hand side (plant_model.hpp) and the batched engine's use it.

#include <bioquad/sim/scenario.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace bioquad::sim {

class SmoothDisturbance {
 public:
  /// d must outlive this.
  explicit SmoothDisturbance(const Disturbance& d) noexcept : d_(d) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    if (!d.sinusoids.empty()) return;  // a sinusoid acts at every t: always smooth_at
    double from = inf, until = -inf;   // no term at all: smooth_at is zero everywhere
    for (const DisturbanceGust& g : d.gusts) {
      // smooth_at's gust phase (t - t_s) / duration_s is non-decreasing in t for a duration > 0 (each
      // rounding is), so with a finite peak the gust adds a non-zero term only for t in [t_s, end), end any
      // time whose phase is already above 1. Before t_s the phase is negative (or -0, where the term is
      // peak * 0, which leaves smooth_at's +0 sum as it is).
      const double end = g.t_s + 2 * g.duration_s;
      if (!(g.duration_s > 0) || !std::isfinite(g.t_s) || !std::isfinite(end) || !g.peak.allFinite() ||
          !((end - g.t_s) / g.duration_s > 1))
        return;  // not provably zero anywhere: always smooth_at
      from = std::min(from, g.t_s);
      until = std::max(until, end);
    }
    always_ = false;
    from_s_ = from;
    until_s_ = until;
  }

  /// Disturbance::smooth_at(t_s).
  Vec3<double> at(double t_s) const noexcept {
    return always_ || (t_s >= from_s_ && t_s < until_s_) ? d_.smooth_at(t_s) : Vec3<double>::Zero();
  }
  /// at() is the zero vector for every t outside [from_s(), until_s()) (the interval is empty when the
  /// disturbance has no smooth term, and every t when it is not provably zero anywhere).
  double from_s() const noexcept { return always_ ? -std::numeric_limits<double>::infinity() : from_s_; }
  double until_s() const noexcept { return always_ ? std::numeric_limits<double>::infinity() : until_s_; }

 private:
  const Disturbance& d_;
  /// Unless always_ (a sinusoid, or a gust not provably zero outside a window), smooth_at is called for t
  /// in [from_s_, until_s_) only; elsewhere (NaN and +-infinity included) it is the zero vector.
  bool always_ = true;
  double from_s_ = 0, until_s_ = 0;
};

}  // namespace bioquad::sim
