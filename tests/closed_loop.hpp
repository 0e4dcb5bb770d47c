#pragma once
// Test-only closed loop: the cascade at a fixed control rate with zero-order hold, the plant integrated
// by rk4_step with a few substeps per control step. Independent of the CVODE simulator on purpose.
#include <bioquad/bioquad.hpp>

namespace bioquad::test {

/// The control rate a pair is tested at: [P]'s literal rate laws need the paper preset's 10 kHz
/// (paper-notes C11); every other pair flies at a firmware rate, 1 kHz.
inline double test_rate_hz(ControllerKind kind) {
  const bool literal =
      kind.attitude == AttitudeLaw::euler_angle_loop && kind.rate != RateLaw::bio_sliding_mode_firmware;
  return literal ? 10000.0 : 1000.0;
}

template <typename Scalar> struct ClosedLoopResult {
  bool finite = true;
  Scalar final_error_m = 0;      // |P_d - P| at the end
  Scalar rms_error_after_m = 0;  // RMS |P_d - P| after t_transient
  Scalar max_tilt_rad = 0;
  Scalar max_abs_v_c = 0;
  Scalar torque_total_variation = 0;  // sum over steps of |delta tau| (all axes)
  PlantState<Scalar> final_state;
};

/// Runs `duration_s` of closed loop. `dv_W(t)` gives the disturbance force.
template <typename Scalar, typename Disturbance>
ClosedLoopResult<Scalar> run_closed_loop(ControllerKind kind, const Preset<Scalar>& preset,
                                         const Reference<Scalar>& ref, PlantState<Scalar> x, Scalar duration_s,
                                         Scalar rate_hz, Scalar t_transient_s, Disturbance dv_W, int substeps = 2) {
  Controller<Scalar> ctl(kind, preset.controller);
  const RotorAllocation<Scalar> plant_mixer = RotorAllocation<Scalar>::make(preset.vehicle);
  const Scalar h = Scalar(1) / rate_hz;
  const long steps = static_cast<long>(duration_s * rate_hz + Scalar(0.5));
  ClosedLoopResult<Scalar> r;
  Scalar sum_sq = 0;
  long n_after = 0;
  Vec3<Scalar> tau_prev = Vec3<Scalar>::Zero();
  for (long k = 0; k < steps; ++k) {
    const Scalar t = Scalar(k) * h;
    const ReferenceSample<Scalar> s = ref.sample(t);
    if (ctl.update(s, x, h) != StepResult::ok) {
      r.finite = false;
      break;
    }
    const auto& o = ctl.output();
    const Scalar err = (s.p_W - x.p_W).norm();
    if (t >= t_transient_s) {
      sum_sq += err * err;
      ++n_after;
    }
    const Scalar tilt = std::acos(std::min(Scalar(1), std::cos(x.euler.x()) * std::cos(x.euler.y())));
    r.max_tilt_rad = std::max(r.max_tilt_rad, tilt);
    r.max_abs_v_c = std::max(r.max_abs_v_c, o.position.v_c_W.norm());
    if (k > 0) r.torque_total_variation += (o.rate.tau_B - tau_prev).cwiseAbs().sum();
    tau_prev = o.rate.tau_B;
    PlantInput<Scalar> u;
    u.rotor_speed_radps = o.mixer.rotor_speed_radps;
    u.dv_W = dv_W(t);
    for (int i = 0; i < substeps; ++i) x = rk4_step(preset.vehicle, plant_mixer, x, u, h / Scalar(substeps));
    if (!all_finite(x.pack()) || euler_singular(x.euler.y())) {
      r.finite = false;
      break;
    }
  }
  r.final_state = x;
  r.final_error_m = (ref.sample(duration_s).p_W - x.p_W).norm();
  r.rms_error_after_m = n_after > 0 ? std::sqrt(sum_sq / Scalar(n_after)) : Scalar(0);
  return r;
}

/// [P]'s laws' states inside a Controller of one of [P]'s pairs (cb or bb with a sliding-mode rate law);
/// all zero for another pair.
template <typename S> struct PaperStates {
  PositionState<S> position;
  AngleState<S> angle;
  RateState<S> rate;
};
template <typename S> PaperStates<S> paper_states(const Controller<S>& ctl) {
  PaperStates<S> out;
  detail::visit_cascade(ctl.cascade(), [&](const auto& c) {
    using C = std::decay_t<decltype(c)>;
    if constexpr (std::is_same_v<typename C::OuterLaw::State, PositionState<S>> && !C::AttitudeLaw::on_so3)
      out = {c.state().outer, c.state().attitude.angle, c.state().attitude.rate};
  });
  return out;
}

}  // namespace bioquad::test
