#pragma once
/// @file laws/bio_integral.hpp
/// "bbi" as a law of the cascade (law.hpp): bio-inspired backstepping with a bounded disturbance integral
/// (DEVIATION, docs/paper-notes.md C15; the equations are in bio_integral_control.hpp). The observer needs
/// the acceleration the rotors gave since the last position step: this law's state sums the achieved
/// thrust along the measured thrust axis at every control step (trapezoid rule).

#include <bioquad/bio_integral_control.hpp>
#include <bioquad/law.hpp>
#include <bioquad/laws/backstepping.hpp>

namespace bioquad {

/// bbi's state as a law of the cascade: the observer's and what the rotors applied since the last position
/// step. With lanes (lane.hpp) `has_prev` and `applied_count` are one value for every drone of a lane
/// group: they all start at t = 0 and step together.
template <typename Scalar> struct BioIntegralLawState {
  BioIntegralState<Scalar> law;
  Scalar thrust_prev_N = Scalar(0);                         ///< thrust achieved at the previous step [N]
  Vec3<Scalar> thrust_axis_prev_W = Vec3<Scalar>::UnitZ();  ///< R e3 measured at the previous step
  bool has_prev = false;
  Vec3<Scalar> applied_sum_W =
      Vec3<Scalar>::Zero();  ///< sum of T (R e3 at both ends) / 2 since the last position step [N]
  unsigned applied_count = 0;
};

/// bbi's parameters: bb's part, the observer's, and what is derived from bb's once.
template <typename Scalar> struct BioIntegralLawParams {
  PositionParams<Scalar> position;  ///< bb's part
  BioIntegralParams<Scalar> bio_integral;
  PositionDerived<Scalar> derived = PositionDerived<Scalar>::of(position);  ///< from `position`, once
};

template <typename Scalar_> struct BioIntegralBackstepping {
  using Scalar = Scalar_;
  using Params = BioIntegralLawParams<Scalar>;
  using State = BioIntegralLawState<Scalar>;
  static constexpr const char* name = "bbi";
  static constexpr PositionLaw position_law = PositionLaw::bio_backstepping_integral;
  static constexpr bool estimates_disturbance = true;
  static constexpr bool branch_free = true;  ///< its step compiles for lanes (lane_pair.hpp)

  template <class All> static Params params_of(const All& all) noexcept {
    return {all.position, all.bio_integral, PositionDerived<Scalar>::of(all.position)};
  }

  static Scalar update(const Params& prm, const VehicleParams<Scalar>& model, const State& st, State& next,
                       const ReferenceSample<Scalar>& ref, const Measured<Scalar>& m, Scalar period_s,
                       OuterOutput<Scalar>& out) noexcept {
    Vec3<Scalar> sum;
    unsigned count;
    applied_since(st, thrust_axis(m), sum, count);
    Vec3<Scalar> a_applied = Vec3<Scalar>::Zero();
    if (count > 0)
      a_applied = sum / (model.mass_kg * Scalar(count)) - Vec3<Scalar>(Scalar(0), Scalar(0), model.gravity_mps2);
    BioIntegralOutput<Scalar> obs;
    Scalar residue;
    out.position = detail::bio_integral_update(prm.position, prm.derived, prm.bio_integral, model, st.law, next.law,
                                               ref, m.x.p_W, m.x.v_W, a_applied, period_s, obs, residue);
    out.d_hat_W = obs.d_hat_W;
    return residue;
  }

  static void to_so3(const Params& prm, const VehicleParams<Scalar>& model, const ReferenceSample<Scalar>& ref,
                     OuterOutput<Scalar>& out) noexcept {
    Backstepping<Scalar, PositionLaw::bio_backstepping>::to_so3({prm.position, prm.derived}, model, ref, out);
  }

  static void commit(State& st, const State& next, bool ran, const Measured<Scalar>& m,
                     const MixerOutput<Scalar>& mixer) noexcept {
    const Vec3<Scalar> z_W = thrust_axis(m);
    Vec3<Scalar> sum;
    unsigned count;
    applied_since(st, z_W, sum, count);
    if (ran) st.law = next.law;
    st.applied_sum_W = ran ? Vec3<Scalar>::Zero().eval() : sum;
    st.applied_count = ran ? 0u : count;
    st.thrust_prev_N = mixer.achieved.thrust_N;
    st.thrust_axis_prev_W = z_W;
    st.has_prev = true;
  }

 private:
  /// The measured thrust axis R e3.
  static Vec3<Scalar> thrust_axis(const Measured<Scalar>& m) noexcept {
    return m.has_rotation ? m.R_WB.col(2).eval() : thrust_axis_W(m.x.attitude());
  }
  /// The applied thrust summed up to this step: the last period by the trapezoid rule on the thrust axis.
  static void applied_since(const State& st, const Vec3<Scalar>& z_W, Vec3<Scalar>& sum, unsigned& count) noexcept {
    sum = st.applied_sum_W;
    count = st.applied_count;
    if (st.has_prev) {
      sum += st.thrust_prev_N * (st.thrust_axis_prev_W + z_W) / Scalar(2);
      ++count;
    }
  }
};

}  // namespace bioquad
