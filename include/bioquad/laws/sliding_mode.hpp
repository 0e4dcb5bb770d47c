#pragma once
/// @file laws/sliding_mode.hpp
/// [P]'s attitude path as a law of the cascade (law.hpp): the angle loop (DEVIATION, paper-notes C6) at
/// the attitude loop's rate, then a sliding-mode rate law at every control step: "smc" [P] Eq. (19), "sat"
/// Eq. (20), "bsmc" Eq. (21), or the firmware-rate "fbsmc" (DEVIATION, C14); attitude_control.hpp holds
/// the equations.

#include <bioquad/law.hpp>

namespace bioquad {

/// [P]'s attitude laws' parameters and state: the angle loop's and the rate loop's.
template <typename Scalar> struct SlidingModeParams {
  AngleParams<Scalar> angle;
  RateParams<Scalar> rate;
};
template <typename Scalar> struct SlidingModeState {
  AngleState<Scalar> angle;
  RateState<Scalar> rate;
};

template <typename Scalar_, RateLaw Law> struct SlidingMode {
  using Scalar = Scalar_;
  using Params = SlidingModeParams<Scalar>;
  using State = SlidingModeState<Scalar>;
  /// What the angle loop keeps between its steps when it runs slower than the rate loop.
  struct Held {
    Vec3<Scalar> feedforward = Vec3<Scalar>::Zero();  ///< dTheta_c of the last command [rad/s]
    Mask<Scalar> feedforward_valid = false;           ///< feedforward comes from two commands
    Vec3<Scalar> w_c_B = Vec3<Scalar>::Zero();        ///< the angle loop's last rate command [rad/s]
  };
  static constexpr const char* name = Law == RateLaw::sliding_mode_sign         ? "smc"
                                      : Law == RateLaw::sliding_mode_saturation ? "sat"
                                      : Law == RateLaw::bio_sliding_mode        ? "bsmc"
                                                                                : "fbsmc";
  static constexpr RateLaw rate_law = Law;
  static constexpr bool on_so3 = false;
  static constexpr bool branch_free = true;  ///< its step compiles for lanes (lane_pair.hpp)

  template <class All> static Params params_of(const All& all) noexcept { return {all.angle, all.rate}; }

  static Scalar update(const Params& prm, const VehicleParams<Scalar>& model, const State& st, State& next, Held& held,
                       const AttitudeInput<Scalar>& in, AttitudeOutput<Scalar>& out) noexcept {
    const PlantState<Scalar>& x = in.measured.x;
    next.angle = st.angle;
    if (in.attitude_ran) {
      // a command held over several attitude steps is differenced over the position loop's period
      const unsigned every = in.loops.position > in.loops.attitude ? in.loops.position : in.loops.attitude;
      held.w_c_B = angle_step_held(prm.angle, next.angle, held.feedforward, held.feedforward_valid,
                                   in.outer.position.target.euler_c, x.euler, in.fresh, in.dt_s * Scalar(every));
    }
    out.w_c_B = held.w_c_B;
    Scalar residue;
    out.rate = detail::rate_update(Law, prm.rate, model, st.rate, next.rate, out.w_c_B, x.w_B, in.dt_s, residue);
    out.command = {in.outer.position.target.thrust_N, out.rate.tau_B};
    return residue;
  }
  static void commit(State& st, const State& next, const MixerOutput<Scalar>&) noexcept { st = next; }
};

}  // namespace bioquad
