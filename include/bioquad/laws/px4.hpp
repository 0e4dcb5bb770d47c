#pragma once
/// @file laws/px4.hpp
/// "px4" as laws of the cascade (law.hpp), after PX4's multicopter controllers (px4_control.hpp holds the
/// equations): the position P and velocity PID, and the quaternion attitude P with the rate PID.

#include <bioquad/laws/thrust_vector_target.hpp>
#include <bioquad/px4_control.hpp>

namespace bioquad {

template <typename Scalar_> struct Px4Position {
  using Scalar = Scalar_;
  using Params = Px4PositionParams<Scalar>;
  using State = Px4PositionState<Scalar>;
  static constexpr const char* name = "px4";
  static constexpr PositionLaw position_law = PositionLaw::px4;
  static constexpr bool estimates_disturbance = false;
  static constexpr bool branch_free = true;  ///< its step compiles for lanes (lane_pair.hpp)

  template <class All> static Params params_of(const All& all) noexcept { return all.px4_position; }

  static Scalar update(const Params& prm, const VehicleParams<Scalar>& model, const State& st, State& next,
                       const ReferenceSample<Scalar>& ref, const Measured<Scalar>& m, Scalar period_s,
                       OuterOutput<Scalar>& out) noexcept {
    // the cascade has checked dt, the divisors, the reference and the measured state: the period is > 0
    Px4PositionOutput<Scalar> x;
    const Scalar residue =
        finite_residue(period_s) +
        detail::px4_position_update(prm, model, st, next, ref.p_W, ref.v_W, ref.a_W, m.x.p_W, m.x.v_W, period_s, x);
    PositionOutput<Scalar>& po = out.position;
    po.e_P = ref.p_W - m.x.p_W;
    po.v_c_W = x.v_c_W;
    po.e_V = x.e_v_W;
    po.a_c_W = x.a_c_W;
    po.target.tilt_limited = x.thrust.tilt_limited;
    po.integral_limited = x.integral_limited;
    out.f_W = x.thrust.f_W;
    thrust_vector_target(model, ref, out);
    return residue;
  }
  static void to_so3(const Params&, const VehicleParams<Scalar>&, const ReferenceSample<Scalar>&,
                     OuterOutput<Scalar>&) noexcept {}
  static void commit(State& st, const State& next, bool ran, const Measured<Scalar>&,
                     const MixerOutput<Scalar>&) noexcept {
    if (ran) st = next;
  }
};

/// PX4's attitude law's parameters and state: the attitude P's and the rate PID's, and the mixer's
/// saturation at the previous step.
template <typename Scalar> struct Px4AttitudeLawParams {
  Px4AttitudeParams<Scalar> attitude;
  Px4RateParams<Scalar> rate;
};
template <typename Scalar> struct Px4AttitudeLawState {
  Px4RateState<Scalar> rate;
  MixerSaturationOf<Mask<Scalar>> saturation_prev;  ///< the mixer's saturation at the previous step
};

/// The attitude P at the attitude loop's rate (its rate command held in between), the rate PID at every
/// control step; the PID's integrator stops on the axes the mixer saturated at the previous step.
template <typename Scalar_> struct Px4Attitude {
  using Scalar = Scalar_;
  using Params = Px4AttitudeLawParams<Scalar>;
  using State = Px4AttitudeLawState<Scalar>;
  struct Held {
    Vec3<Scalar> w_c_B = Vec3<Scalar>::Zero();  ///< the attitude P's last rate command [rad/s]
  };
  static constexpr const char* name = "px4";
  static constexpr RateLaw rate_law = RateLaw::bio_sliding_mode;  // not read: the law brings its own
  static constexpr bool on_so3 = true;
  static constexpr bool branch_free = true;  ///< its step compiles for lanes (lane_pair.hpp)

  template <class All> static Params params_of(const All& all) noexcept { return {all.px4_attitude, all.px4_rate}; }

  static Scalar update(const Params& prm, const VehicleParams<Scalar>& model, const State& st, State& next, Held& held,
                       const AttitudeInput<Scalar>& in, AttitudeOutput<Scalar>& out) noexcept {
    if (in.attitude_ran) held.w_c_B = px4_attitude_step(prm.attitude, in.outer.R_c, in.measured.R_WB).w_c_B;
    out.w_c_B = held.w_c_B;
    // the cascade has checked dt and the measured state, and checks the rate command
    next.saturation_prev = st.saturation_prev;
    Px4RateOutput<Scalar> x;
    const Scalar residue = detail::px4_rate_update(prm.rate, st.rate, next.rate, out.w_c_B, in.measured.x.w_B,
                                                   st.saturation_prev, in.dt_s, x);
    out.rate.w_c_B = out.w_c_B;
    out.rate.e_Omega = x.e_w;
    out.rate.tau_B = x.tau_B;
    out.rate_integral_limited = x.integral_limited;
    out.command = {model.mass_kg * in.outer.f_W.norm(), x.tau_B};
    return residue;
  }
  static void commit(State& st, const State& next, const MixerOutput<Scalar>& mixer) noexcept {
    st.rate = next.rate;
    st.saturation_prev = mixer.saturation;
  }
};

}  // namespace bioquad
