#pragma once
/// @file shunting.hpp
/// The shunting model of neural dynamics, [P] Eq. (7)-(8), as a bounded filter on three channels.

#include <bioquad/elementary.hpp>
#include <bioquad/types.hpp>

namespace bioquad {

/// [P] Eq. (8) parameters. D is the *signed* lower bound (docs/paper-notes.md, E2): the output lives in (D, B).
template <typename Scalar> struct ShuntingParams {
  Vec3<Scalar> A = Vec3<Scalar>::Constant(Scalar(1));   ///< passive decay rate A_i [1/s], > 0 (paper-notes E1)
  Vec3<Scalar> B = Vec3<Scalar>::Constant(Scalar(1));   ///< upper bound B_i [unit of E]
  Vec3<Scalar> D = Vec3<Scalar>::Constant(Scalar(-1));  ///< signed lower bound D_i = -B_i in [P]

  /// Symmetric filter, the only form [P] uses (|B_i| = |D_i|, Sec. 3.1).
  static ShuntingParams symmetric(const Vec3<Scalar>& A, const Vec3<Scalar>& B) noexcept { return {A, B, -B}; }
};

template <typename Scalar> struct ShuntingState {
  Vec3<Scalar> E = Vec3<Scalar>::Zero();  ///< neural activity E_i; [P] starts it at 0 (paper-notes E2)
};

/// [P] Eq. (8): dE/dt = -A E + (B - E) f(e) - (E - D) g(e), f = max(e, 0), g = max(-e, 0).
template <typename Scalar>
Vec3<Scalar> shunting_derivative(const ShuntingParams<Scalar>& prm, const NoDeduce<Vec3<Scalar>>& E,
                                 const NoDeduce<Vec3<Scalar>>& e) noexcept {
  const Vec3<Scalar> f = e.cwiseMax(Scalar(0));
  const Vec3<Scalar> g = (-e).cwiseMax(Scalar(0));
  return (-prm.A.cwiseProduct(E) + (prm.B - E).cwiseProduct(f) - (E - prm.D).cwiseProduct(g)).eval();
}

/// (1 - exp(-x)) / lambda with x = lambda dt_s, the factor of the held-input step below (dt_s as lambda -> 0).
/// With bioquad's own elementary functions (elementary::use_own: float, the firmware; double on request,
/// paper-notes C19), for |x| <= 1/4, the common case at control rates, dt_s phi1(-x) by phi1's series
/// (elementary.hpp: 3 to 12 terms, cut below half an ulp; the same value as -expm1(-x) / lambda up to
/// rounding, without expm1: nine calls a step, 39 instructions each on the host, 46 in float on a
/// Cortex-M4). Beyond, and in double by default, -expm1(-x) / lambda (docs/results.md's arithmetic).
template <typename Scalar> Scalar relaxation_factor(Scalar x, Scalar lambda, Scalar dt_s) noexcept {
  if constexpr (elementary::use_own<Scalar>) {
    if (std::abs(x) <= elementary::detail::phi1_series_limit<Scalar>())
      return dt_s * elementary::detail::phi1_series(-x);
  }
  return std::abs(x) > Constants<Scalar>::epsilon() ? -std::expm1(-x) / lambda : dt_s;
}

namespace detail {

/// [P] Eq. (8), integrated exactly over dt_s with e held constant (shunting_step() below), from E to the
/// returned next E, without the checks: the caller checks dt_s, and e and the result with
/// finite_residue() (shunting_step() does; position_step() and rate_step() add them to their own).
template <typename Scalar>
Vec3<Scalar> shunting_update(const ShuntingParams<Scalar>& prm, const Vec3<Scalar>& E_prev, const Vec3<Scalar>& e,
                             Scalar dt_s) noexcept {
  Vec3<Scalar> next;
  for (int i = 0; i < 3; ++i) {
    // float and double: the branches as written (the firmware's code); lanes (lane.hpp): selects
    Scalar f, g;
    if constexpr (std::is_floating_point_v<Scalar>) {
      f = e[i] > Scalar(0) ? e[i] : Scalar(0);
      g = e[i] < Scalar(0) ? -e[i] : Scalar(0);
    } else {
      f = select(e[i] > Scalar(0), e[i], Scalar(0));
      g = select(e[i] < Scalar(0), -e[i], Scalar(0));
    }
    const Scalar lambda = prm.A[i] + f + g;
    const Scalar r = prm.B[i] * f + prm.D[i] * g;
    const Scalar x = lambda * dt_s;
    // (1 - exp(-x)) / lambda, with its limit dt_s as lambda -> 0; -expm1 keeps full precision for small x
    const Scalar phi = relaxation_factor(x, lambda, dt_s);
    Scalar E = E_prev[i] + (r - lambda * E_prev[i]) * phi;
    // Rounding can land a hair outside for |e| >> A; the exact solution cannot (only when A >= 0: with
    // A = 0, the bounded integral of bio_integral_control.hpp, it is still a convex combination).
    if constexpr (std::is_floating_point_v<Scalar>) {
      if (prm.A[i] >= Scalar(0)) E = E > prm.B[i] ? prm.B[i] : (E < prm.D[i] ? prm.D[i] : E);
    } else {
      assign_if(prm.A[i] >= Scalar(0), E, select(E > prm.B[i], prm.B[i], select(E < prm.D[i], prm.D[i], E)));
    }
    next[i] = E;
  }
  return next;
}

}  // namespace detail

/// [P] Eq. (8), integrated exactly over dt_s with e held constant. With e held, Eq. (8) is linear in E:
///   dE/dt = -lambda E + r,  lambda = A + |e|,  r = B f(e) + D g(e),
/// so E(t + h) = E + (r - lambda E) (1 - exp(-lambda h)) / lambda. For lambda > 0 this is a convex
/// combination of E and E_inf = r / lambda, both inside [D, B], so the output is bounded for every h
/// (forward Euler is not: it overshoots once h lambda > 1 and diverges past 2). The step itself is
/// detail::shunting_update().
/// Rejects a non-finite e or a bad dt (state untouched).
template <typename Scalar>
StepResult shunting_step(const ShuntingParams<Scalar>& prm, ShuntingState<Scalar>& st, const NoDeduce<Vec3<Scalar>>& e,
                         NoDeduce<Scalar> dt_s) noexcept {
  if (!valid_dt(dt_s)) return StepResult::invalid_dt;
  if (!all_finite(e)) return StepResult::invalid_input;
  const Vec3<Scalar> next = detail::shunting_update(prm, st.E, e, dt_s);
  if (!all_finite(next)) return StepResult::invalid_input;
  st.E = next;
  return StepResult::ok;
}

/// Equilibrium of Eq. (8) for a constant input: E_inf = (B f + D g) / (A + |e|) (= B e / (A + |e|) for D = -B).
template <typename Scalar>
Vec3<Scalar> shunting_equilibrium(const ShuntingParams<Scalar>& prm, const NoDeduce<Vec3<Scalar>>& e) noexcept {
  const Vec3<Scalar> f = e.cwiseMax(Scalar(0));
  const Vec3<Scalar> g = (-e).cwiseMax(Scalar(0));
  return (prm.B.cwiseProduct(f) + prm.D.cwiseProduct(g)).cwiseQuotient(prm.A + f + g);
}

}  // namespace bioquad
