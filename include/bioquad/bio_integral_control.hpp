#pragma once
/// @file bio_integral_control.hpp
/// Bio-inspired backstepping with bounded integral action ("bbi"). DEVIATION from [P] (docs/paper-notes.md,
/// C15): [P]'s outer loop, Eq. (11)-(12), has no integral action, so a steady force leaves a steady error
/// (paper-notes, Findings). bbi keeps Eq. (11)-(12) as they are and subtracts a bounded estimate of the
/// disturbance acceleration from the commanded acceleration:
///   a_c = ddP_d + k_V E_V - d_hat,   |d_hat_i| < B_d,i
/// d_hat comes from a velocity observer whose integral state is a shunting neuron without passive decay
/// ([P] Eq. (8) with A = 0): near zero it integrates its input, and it can never leave (D_d, B_d).
///   predict  v_hat- = v_hat + h (a_m + d_hat),  a_m = T R e3 / m - g e3 over the last period, with T the
///            thrust the mixer achieved and R e3 the mean of the thrust axes measured at the period's ends
///   correct  e_o = v - v_hat-,  v_hat = v_hat- + h 2 w_o e_o,  E_d <- Eq. (8) on (w_o^2 / B_d) e_o,  d_hat = E_d
/// In its linear zone the observer error obeys s^2 + 2 w_o s + w_o^2 (a double pole at -w_o) for a step in d.
/// The velocity command is [P]'s, so bbi keeps what BB is for: v_c(0) = dP_d(0) (E_P starts at 0: no jump
/// beyond the reference's own speed) and |v_c - dP_d| = |k_P E_P| < k_P B_P, [P] Eq. (12). Its acceleration
/// command is bounded too: |a_c - ddP_d| < k_V B_V + B_d.

#include <bioquad/position_control.hpp>

namespace bioquad {

template <typename Scalar> struct BioIntegralParams {
  /// w_o [rad/s]: the observer's double pole. DEVIATION, not in [P]; choice in paper-notes C15.
  Vec3<Scalar> observer_rate_radps = Vec3<Scalar>::Constant(Scalar(30));
  /// B_d = -D_d [m/s^2]: the bound of the disturbance estimate, 1 g (paper-notes C15). The integral is the
  /// shunting neuron of [P] Eq. (8) with these bounds and no passive decay, A_d = 0 (no leak, so a constant
  /// d is estimated without error): disturbance_filter().
  Vec3<Scalar> disturbance_bound_mps2 = Vec3<Scalar>::Constant(Scalar(9.81));

  ShuntingParams<Scalar> disturbance_filter() const noexcept {
    return ShuntingParams<Scalar>::symmetric(Vec3<Scalar>::Zero(), disturbance_bound_mps2);
  }
};

template <typename Scalar> struct BioIntegralState {
  PositionState<Scalar> backstepping;           ///< E_P, E_V of [P] Eq. (11)
  Vec3<Scalar> v_hat_W = Vec3<Scalar>::Zero();  ///< observer velocity [m/s]
  ShuntingState<Scalar> disturbance_filter;     ///< E_d = d_hat [m/s^2]
  /// v_hat_W holds an estimate. One flag for every drone of a lane group (lane.hpp: they all start at
  /// t = 0 and step together), so it stays a bool with lanes too.
  bool primed = false;
};

template <typename Scalar> struct BioIntegralOutput {
  Vec3<Scalar> d_hat_W = Vec3<Scalar>::Zero();       ///< disturbance estimate [m/s^2]
  Vec3<Scalar> e_observer_W = Vec3<Scalar>::Zero();  ///< v - v_hat- [m/s]
};

namespace detail {

/// One step of bbi without its checks (bio_integral_position_step() below checks), for a caller that checks
/// dt_s and the inputs once (the cascade). `st` is the state before the step, `next` receives the stepped
/// state and `residue` the finite_residue() of every value bio_integral_position_step() checks, so that it
/// rejects the step exactly when the residue is not 0. It compiles for lanes (lane.hpp) too: `st.primed` is
/// one flag for every lane of a group, which all start at t = 0 and step together.
template <typename Scalar>
PositionOutput<Scalar> bio_integral_update(const PositionParams<Scalar>& bb, const PositionDerived<Scalar>& derived,
                                           const BioIntegralParams<Scalar>& prm, const VehicleParams<Scalar>& model,
                                           const BioIntegralState<Scalar>& st, BioIntegralState<Scalar>& next,
                                           const ReferenceSample<Scalar>& ref, const Vec3<Scalar>& p_W,
                                           const Vec3<Scalar>& v_W, const Vec3<Scalar>& a_applied_W, Scalar dt_s,
                                           BioIntegralOutput<Scalar>& b, Scalar& residue) noexcept {
  next = st;
  // [P] Eq. (8), (11): E_P, v_c, E_V exactly as BB
  PositionOutput<Scalar> o = position_update(PositionLaw::bio_backstepping, bb, derived, model, st.backstepping,
                                             next.backstepping, ref, p_W, v_W, dt_s, residue);
  residue += finite_residue(a_applied_W);
  b = BioIntegralOutput<Scalar>{};
  if (st.primed) {
    const Vec3<Scalar> v_pred = st.v_hat_W + dt_s * (a_applied_W + st.disturbance_filter.E);
    b.e_observer_W = v_W - v_pred;
    next.v_hat_W = v_pred + dt_s * Scalar(2) * prm.observer_rate_radps.cwiseProduct(b.e_observer_W);
    const Vec3<Scalar> input =
        prm.observer_rate_radps.cwiseAbs2().cwiseProduct(b.e_observer_W).cwiseQuotient(prm.disturbance_bound_mps2);
    // [P] Eq. (8) with A = 0: the bounded integral (what shunting_step() checks: its input and output)
    next.disturbance_filter.E = shunting_update(prm.disturbance_filter(), st.disturbance_filter.E, input, dt_s);
    residue += finite_residue(input) + finite_residue(next.disturbance_filter.E);
  } else {
    next.v_hat_W = v_W;
  }
  next.primed = true;
  b.d_hat_W = next.disturbance_filter.E;
  o.a_c_W -= b.d_hat_W;
  o.target = acceleration_to_attitude(bb, derived, model, o.a_c_W, ref.psi);
  residue += finite_residue(o.a_c_W) + finite_residue(o.target.euler_c) + finite_residue(o.target.thrust_N) +
             finite_residue(next.v_hat_W);
  return o;
}

}  // namespace detail

/// One step of bbi. `a_applied_W` is a_m above: the acceleration the rotors gave over the last control
/// period by the controller's model (cascade_step forms it); it is ignored on the first step, which only
/// primes the observer. `out` is [P]'s PositionOutput with a_c and the attitude target recomputed. The step
/// itself is detail::bio_integral_update(); this function checks its inputs and outputs (state, out and obs
/// untouched on any result but ok).
template <typename Scalar>
StepResult bio_integral_position_step(const PositionParams<Scalar>& bb, const BioIntegralParams<Scalar>& prm,
                                      const VehicleParams<Scalar>& model, BioIntegralState<Scalar>& st,
                                      const ReferenceSample<Scalar>& ref, const NoDeduce<Vec3<Scalar>>& p_W,
                                      const NoDeduce<Vec3<Scalar>>& v_W, const NoDeduce<Vec3<Scalar>>& a_applied_W,
                                      NoDeduce<Scalar> dt_s, PositionOutput<Scalar>& out,
                                      BioIntegralOutput<Scalar>& obs) noexcept {
  if (!valid_dt(dt_s)) return StepResult::invalid_dt;
  if (!ref.finite() || !all_finite(p_W) || !all_finite(v_W)) return StepResult::invalid_input;
  BioIntegralState<Scalar> next;
  BioIntegralOutput<Scalar> b;
  Scalar residue;
  const PositionOutput<Scalar> o = detail::bio_integral_update(bb, PositionDerived<Scalar>::of(bb), prm, model, st,
                                                               next, ref, p_W, v_W, a_applied_W, dt_s, b, residue);
  if (!(residue == Scalar(0))) return StepResult::invalid_input;
  st = next;
  out = o;
  obs = b;
  return StepResult::ok;
}

}  // namespace bioquad
