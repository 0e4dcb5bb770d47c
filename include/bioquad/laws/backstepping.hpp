#pragma once
/// @file laws/backstepping.hpp
/// [P]'s outer loops as laws of the cascade (law.hpp): conventional backstepping "cb", [P] Eq. (10), and
/// bio-inspired backstepping "bb", [P] Eq. (11)-(12), with the map to thrust and tilt, [P] Eq. (5)
/// (position_control.hpp holds the equations).

#include <bioquad/law.hpp>

namespace bioquad {

/// cb's and bb's parameters: the position loop's, and what is derived from them once.
template <typename Scalar> struct BacksteppingParams {
  PositionParams<Scalar> position;
  PositionDerived<Scalar> derived = PositionDerived<Scalar>::of(position);  ///< from `position`, once
};

template <typename Scalar_, PositionLaw Law> struct Backstepping {
  static_assert(Law == PositionLaw::conventional_backstepping || Law == PositionLaw::bio_backstepping,
                "Backstepping is [P]'s cb or bb");
  using Scalar = Scalar_;
  using Params = BacksteppingParams<Scalar>;
  using State = PositionState<Scalar>;  ///< E_P, E_V (bb); cb has none
  static constexpr const char* name = Law == PositionLaw::conventional_backstepping ? "cb" : "bb";
  static constexpr PositionLaw position_law = Law;
  static constexpr bool estimates_disturbance = false;
  static constexpr bool branch_free = true;  ///< its step compiles for lanes (lane_pair.hpp)

  template <class All> static Params params_of(const All& all) noexcept {
    return {all.position, PositionDerived<Scalar>::of(all.position)};
  }

  static Scalar update(const Params& prm, const VehicleParams<Scalar>& model, const State& st, State& next,
                       const ReferenceSample<Scalar>& ref, const Measured<Scalar>& m, Scalar period_s,
                       OuterOutput<Scalar>& out) noexcept {
    Scalar residue;
    out.position = detail::position_update(Law, prm.position, prm.derived, model, st, next, ref, m.x.p_W, m.x.v_W,
                                           period_s, residue);
    return residue;
  }

  /// [P]'s outer loops on SO(3): the same limits as their Euler map (paper-notes C4, C5).
  static void to_so3(const Params& prm, const VehicleParams<Scalar>& model, const ReferenceSample<Scalar>& ref,
                     OuterOutput<Scalar>& out) noexcept {
    const ThrustVectorLimits<Scalar> limits{prm.position.max_tilt_rad, prm.position.min_vertical_accel_mps2};
    out.f_W = limit_thrust_vector(limits, out.position.a_c_W, model.gravity_mps2).f_W;
    out.R_c = attitude_from_thrust_vector(out.f_W, ref.psi);
  }

  static void commit(State& st, const State& next, bool ran, const Measured<Scalar>&,
                     const MixerOutput<Scalar>&) noexcept {
    if (Law != PositionLaw::conventional_backstepping && ran) st = next;
  }
};

}  // namespace bioquad
