#pragma once
/// @file laws/geometric.hpp
/// "lee" as laws of the cascade (law.hpp): T. Lee, M. Leok and N. H. McClamroch, "Geometric tracking
/// control of a quadrotor UAV on SE(3)", IEEE CDC 2010 ([L]; geometric_control.hpp holds the equations):
/// the position law, [L] Eq. (15), and the attitude law on SO(3), [L] Eq. (10)-(16).

#include <bioquad/geometric_control.hpp>
#include <bioquad/laws/thrust_vector_target.hpp>

namespace bioquad {

template <typename Scalar_> struct GeometricPosition {
  using Scalar = Scalar_;
  using Params = GeometricPositionParams<Scalar>;
  using State = Stateless;
  static constexpr const char* name = "lee";
  static constexpr PositionLaw position_law = PositionLaw::geometric;
  static constexpr bool estimates_disturbance = false;
  static constexpr bool branch_free = true;  ///< its step compiles for lanes (lane_pair.hpp)

  template <class All> static Params params_of(const All& all) noexcept { return all.geometric_position; }

  static Scalar update(const Params& prm, const VehicleParams<Scalar>& model, const State&, State&,
                       const ReferenceSample<Scalar>& ref, const Measured<Scalar>& m, Scalar,
                       OuterOutput<Scalar>& out) noexcept {
    GeometricPositionOutput<Scalar> g;  // the cascade has checked the reference and the measured state
    const Scalar residue =
        detail::geometric_position_update(prm, model, ref.p_W, ref.v_W, ref.a_W, m.x.p_W, m.x.v_W, g);
    PositionOutput<Scalar>& po = out.position;
    po.e_P = -g.e_x_W;
    po.v_c_W = ref.v_W;  // [L] tracks the reference velocity itself: it has no velocity command
    po.e_V = -g.e_v_W;
    po.a_c_W = g.a_c_W;
    po.target.tilt_limited = g.thrust.tilt_limited;
    out.f_W = g.thrust.f_W;
    thrust_vector_target(model, ref, out);
    return residue;
  }
  static void to_so3(const Params&, const VehicleParams<Scalar>&, const ReferenceSample<Scalar>&,
                     OuterOutput<Scalar>&) noexcept {}
  static void commit(State&, const State&, bool, const Measured<Scalar>&, const MixerOutput<Scalar>&) noexcept {}
};

/// [L]'s moment law closes the attitude and the rate loop at once: it runs at every control step, its
/// command differenced over the position loop's period (geometric_attitude_step()).
template <typename Scalar_> struct GeometricAttitude {
  using Scalar = Scalar_;
  using Params = GeometricAttitudeParams<Scalar>;
  using State = GeometricAttitudeState<Scalar>;
  using Held = NothingHeld;
  static constexpr const char* name = "lee";
  static constexpr RateLaw rate_law = RateLaw::bio_sliding_mode;  // not read: the law brings its own
  static constexpr bool on_so3 = true;
  static constexpr bool branch_free = true;  ///< its step compiles for lanes (lane_pair.hpp)

  template <class All> static Params params_of(const All& all) noexcept { return all.geometric_attitude; }

  static Scalar update(const Params& prm, const VehicleParams<Scalar>& model, const State& st, State& next, Held&,
                       const AttitudeInput<Scalar>& in, AttitudeOutput<Scalar>& out) noexcept {
    const Mat3<Scalar>& R_WB = in.measured.R_WB;
    const Mat3<Scalar>& R_c = in.outer.R_c;
    // the cascade has checked dt, the divisors and the measured state; the command period is then > 0
    const Scalar period_s = in.dt_s * Scalar(in.loops.position);
    GeometricAttitudeOutput<Scalar> g;
    const Scalar residue = finite_residue(R_c) + finite_residue(in.outer.f_W) + finite_residue(period_s) +
                           detail::geometric_attitude_update(prm, model, st, next, R_c, in.outer.f_W, R_WB,
                                                             in.measured.x.w_B, in.position_ran, period_s, g);
    out.w_c_B = R_WB.transpose() * R_c * g.w_c_B;
    out.rate.w_c_B = out.w_c_B;
    out.rate.e_Omega = -g.e_w;
    out.rate.tau_B = g.tau_B;
    out.command = {g.thrust_N, g.tau_B};
    return residue;
  }
  static void commit(State& st, const State& next, const MixerOutput<Scalar>&) noexcept { st = next; }
};

}  // namespace bioquad
