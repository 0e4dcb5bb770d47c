// Explicit Runge-Kutta integrators for the plant between control samples (docs/simulator.md,
// "Integrators"): the inputs are held over each segment, so a segment is a smooth initial-value problem
// that these methods step across exactly, ending on t1.
//   rk4:    the classical 4-stage method, order 4, with `substeps` equal steps per control period.
//   dopri5: Dormand and Prince's embedded 5(4) pair (J. R. Dormand, P. J. Prince, "A family of embedded
//           Runge-Kutta formulae", J. Comput. Appl. Math. 6(1), 19-26, 1980), local extrapolation (the
//           5th-order solution is kept), first-same-as-last within a segment, error control with
//           rtol/atol inside every segment. Step-size rule as in Hairer, Norsett and Wanner, "Solving
//           Ordinary Differential Equations I", Sec. II.4 (safety 0.9, growth in [0.2, 5], no growth right
//           after a rejection).
#include "integrator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace bioquad::sim {
namespace {

/// Steps within one segment before dopri5 gives up (as CVODE's mxstep).
constexpr long max_steps_per_segment = 100000;

template <int N> class RungeKutta final : public Integrator {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;

  explicit RungeKutta(const PlantModel& model)
      : model_(model),
        dopri5_(model.scenario().method == Method::dopri5),
        substep_s_(1.0 / (model.scenario().control_rate_hz * double(model.scenario().substeps))),
        rtol_(model.scenario().rtol),
        atol_(model.scenario().atol) {
    reset();
  }

  void reset() noexcept override {
    model_.template initial_state<lag>(y_.data());
    h_next_s_ = 0;
  }

  bool advance(double t0, double t1, SolverStats& stats, IntegratorFailure& why) override {
    ++stats.segments;
    return dopri5_ ? dopri5(t0, t1, stats, why) : rk4(t0, t1, stats);
  }

  const double* state() const noexcept override { return y_.data(); }

 private:
  static constexpr bool lag = N == PlantModel::plant_size + PlantModel::rotor_size;
  void f(double t, const Vec& y, Vec& dy) const noexcept { model_.template derivative<lag>(t, y.data(), dy.data()); }

  /// Equal steps no longer than the substep (a segment cut short by a breakpoint takes fewer). A step
  /// whose derivative is not finite leaves a state that is not: the simulator reports it.
  /// BIOQUAD_SIM_FLATTEN: the four right-hand sides inlined into the step (no call, no register saves per
  /// evaluation); the arithmetic is the same.
  BIOQUAD_SIM_FLATTEN bool rk4(double t0, double t1, SolverStats& stats) noexcept {
    const double span = t1 - t0;
    // The tolerance keeps a full period (t1 - t0 = 1/rate up to rounding) at exactly `substeps` steps.
    // Both follow from span alone: the last segment's are kept, and most segments have its span.
    if (!(span == last_span_)) {
      last_span_ = span;
      last_steps_ = std::max(1LL, (long long)std::ceil(span / substep_s_ * (1 - 1e-9)));
      last_h_ = span / double(last_steps_);
    }
    const long long steps = last_steps_;
    const double h = last_h_;
    Vec k1, k2, k3, k4;
    for (long long i = 0; i < steps; ++i) {
      const double t = i == 0 ? t0 : t0 + double(i) * h;
      f(t, y_, k1);
      f(t + h / 2, y_ + h / 2 * k1, k2);
      f(t + h / 2, y_ + h / 2 * k2, k3);
      f(i + 1 == steps ? t1 : t + h, y_ + h * k3, k4);
      y_ += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    stats.steps += steps;
    stats.rhs_evals += 4 * steps;
    return true;
  }

  /// Error estimate of a step scaled by the tolerances: RMS over the components; <= 1 accepts it.
  double error_norm(const Vec& y0, const Vec& y1, const Vec& e) const noexcept {
    const Vec scale = (atol_ + rtol_ * y0.cwiseAbs().cwiseMax(y1.cwiseAbs()).array()).matrix();
    const double sum = e.cwiseQuotient(scale).squaredNorm();
    return std::isfinite(sum) ? std::sqrt(sum / N) : std::numeric_limits<double>::infinity();
  }

  bool dopri5(double t0, double t1, SolverStats& stats, IntegratorFailure& why) noexcept {
    // Butcher tableau of Dormand and Prince (1980), Table 2 ("RK5(4)7M").
    constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
    constexpr double a21 = 1.0 / 5;
    constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
    constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
    constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729;
    constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                     a65 = -5103.0 / 18656;
    constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784, b6 = 11.0 / 84;
    // b - b_hat: the 5th- minus the 4th-order weights.
    constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200, e6 = 22.0 / 525,
                     e7 = -1.0 / 40;
    constexpr double safety = 0.9, grow_max = 5, shrink_max = 0.2;

    Vec k1, k2, k3, k4, k5, k6, k7, y1;
    double t = t0;
    double h = h_next_s_ > 0 ? h_next_s_ : t1 - t0;  // the first segment starts with a whole period
    f(t, y_, k1);  // the inputs jumped at t0: no first-same-as-last from the previous segment
    long evals = 1, steps = 0, rejected = 0;
    bool just_rejected = false;
    while (t < t1) {
      const double left = t1 - t;
      const bool last = h >= left * (1 - 1e-9);  // never leave a sliver of the segment for later
      const double step = last ? left : h;
      // The simulator merges breakpoints within 16 rounding units of a sample, so every segment is longer
      // than this; a step this short means the error control has failed.
      const double min_step = 16 * std::numeric_limits<double>::epsilon() * std::max(std::abs(t), 1e-3);
      if (!(step > min_step) || steps + rejected >= max_steps_per_segment) {
        stats.steps += steps;
        stats.rhs_evals += evals;
        stats.err_test_fails += rejected;
        char what[160];
        std::snprintf(what, sizeof what, "dopri5 could not meet rtol %g, atol %g (%s, step %.3g s)", rtol_, atol_,
                      steps + rejected >= max_steps_per_segment ? "too many steps" : "step size too small", step);
        why = {t, what};
        return false;
      }
      f(t + c2 * step, y_ + step * (a21 * k1), k2);
      f(t + c3 * step, y_ + step * (a31 * k1 + a32 * k2), k3);
      f(t + c4 * step, y_ + step * (a41 * k1 + a42 * k2 + a43 * k3), k4);
      f(t + c5 * step, y_ + step * (a51 * k1 + a52 * k2 + a53 * k3 + a54 * k4), k5);
      const double t_next = last ? t1 : t + step;
      f(t_next, y_ + step * (a61 * k1 + a62 * k2 + a63 * k3 + a64 * k4 + a65 * k5), k6);
      y1 = y_ + step * (b1 * k1 + b3 * k3 + b4 * k4 + b5 * k5 + b6 * k6);
      f(t_next, y1, k7);
      evals += 6;
      const double err = error_norm(y_, y1, step * (e1 * k1 + e3 * k3 + e4 * k4 + e5 * k5 + e6 * k6 + e7 * k7));
      const double factor = err > 0 ? safety * std::pow(err, -0.2) : grow_max;
      if (err <= 1) {
        ++steps;
        t = t_next;
        y_ = y1;
        k1 = k7;  // first same as last: f at the new point, same inputs
        h = step * std::clamp(factor, shrink_max, just_rejected ? 1.0 : grow_max);
        just_rejected = false;
      } else {
        ++rejected;
        h = step * std::clamp(factor, shrink_max, 1.0);
        just_rejected = true;
      }
    }
    // The next segment starts with what this one would have taken next (not the clipped last step).
    h_next_s_ = h;
    stats.steps += steps;
    stats.rhs_evals += evals;
    stats.err_test_fails += rejected;
    return true;
  }

  const PlantModel& model_;
  const bool dopri5_;
  const double substep_s_;  ///< rk4: the longest step, one control period / substeps
  const double rtol_, atol_;
  double h_next_s_ = 0;  ///< dopri5: the step proposed by the previous segment; 0 at the start
  /// rk4: the span of the last segment and its number of steps and step (NaN: none yet)
  double last_span_ = std::numeric_limits<double>::quiet_NaN(), last_h_ = 0;
  long long last_steps_ = 1;
  Vec y_;
};

}  // namespace

std::unique_ptr<Integrator> make_runge_kutta_integrator(const PlantModel& model) {
  if (model.motor_lag()) return std::make_unique<RungeKutta<PlantModel::plant_size + PlantModel::rotor_size>>(model);
  return std::make_unique<RungeKutta<PlantModel::plant_size>>(model);
}

}  // namespace bioquad::sim
