#pragma once
/// @file laws/indi.hpp
/// "indi": incremental nonlinear dynamic inversion of the rate loop, an attitude law of the cascade
/// (law.hpp), after
///   [S] E. J. J. Smeur, Q. Chu and G. C. H. E. de Croon, "Adaptive Incremental Nonlinear Dynamic Inversion
///       for Attitude Control of Micro Air Vehicles", Journal of Guidance, Control, and Dynamics 39(3),
///       450-461, 2016, doi:10.2514/1.G001490.
/// [S] Sec. III: the rotational dynamics I dOmega/dt = M - Omega x I Omega (+ the rotors' momentum) is
/// written as dOmega/dt = F(Omega) + G u, expanded about the state of the previous sample (the increment),
/// and inverted for the input increment only:
///   u = u_0 + G^-1 (nu - dOmega_0/dt)
/// where dOmega_0/dt is the measured angular acceleration and u_0 the input applied, both passed through the
/// same low-pass filter so that they are synchronised ([S] Sec. III.B). Everything F(Omega) holds (the
/// gyroscopic term, aerodynamic moments, a disturbance torque) is in the measured acceleration: the law
/// needs the control effectiveness only. Here the input is the body torque, so G^-1 = I (the model's
/// inertia):
///   tau_c = tau_f + I (nu - dOmega_f/dt).
/// The virtual control nu is [S]'s cascaded attitude P and rate P: Omega_c = K_att e_att, nu = K_rate
/// (Omega_c - Omega), with the attitude error of SO(3), e_att = -1/2 vee(R_c^T R - R^T R_c) (Lee et al.
/// 2010 Eq. (10) with the opposite sign, so that a positive error asks for a positive rate).
/// DEVIATION from [S]: (1) first-order low-pass filters (one cutoff, the same on both signals) instead of
/// [S]'s second-order ones; (2) the applied torque u_0 is the one the mixer's rotor speeds give (what the
/// controller commanded after the rotor limits), not a measured rotor speed, since bioquad's controllers
/// do not measure rotor speeds; (3) no online estimation of G ([S] Sec. IV's adaptive part): G is the
/// model's inertia. docs/paper-notes.md C20.

#include <bioquad/law.hpp>

namespace bioquad {

template <typename Scalar> struct IndiParams {
  Vec3<Scalar> k_att = Vec3<Scalar>(Scalar(6), Scalar(6), Scalar(3));  ///< K_att [1/s]: e_att -> Omega_c, [S] Sec. III
  Vec3<Scalar> k_rate = Vec3<Scalar>(Scalar(30), Scalar(30), Scalar(20));  ///< K_rate [1/s]: rate error -> nu
  /// Cutoff of the low-pass filter on the measured angular acceleration and on the applied torque [Hz],
  /// [S] Sec. III.B (one filter for both, DEVIATION: first order).
  Scalar filter_cutoff_hz = Scalar(30);
};

template <typename Scalar> struct IndiState {
  Vec3<Scalar> w_prev_B = Vec3<Scalar>::Zero();        ///< measured rate at the previous step [rad/s]
  Vec3<Scalar> dw_filtered_B = Vec3<Scalar>::Zero();   ///< dOmega_f/dt [rad/s^2]
  Vec3<Scalar> tau_filtered_B = Vec3<Scalar>::Zero();  ///< tau_f [N m]
  Vec3<Scalar> tau_applied_B = Vec3<Scalar>::Zero();   ///< u_0: the torque the rotors gave at the previous step [N m]
  bool primed = false;                                 ///< w_prev_B and tau_applied_B hold a step
};

template <typename Scalar> struct IndiOutput {
  Vec3<Scalar> e_att = Vec3<Scalar>::Zero();  ///< attitude error [rad]
  Vec3<Scalar> w_c_B = Vec3<Scalar>::Zero();  ///< Omega_c [rad/s]
  Vec3<Scalar> nu = Vec3<Scalar>::Zero();     ///< virtual control: angular acceleration wanted [rad/s^2]
  Vec3<Scalar> tau_B = Vec3<Scalar>::Zero();  ///< tau_c [N m]
};

/// The attitude P: e_att and Omega_c = K_att e_att for the command R_c and the measured R_WB.
template <typename Scalar>
Vec3<Scalar> indi_attitude_error(const Mat3<Scalar>& R_c, const Mat3<Scalar>& R_WB) noexcept {
  return vee(Mat3<Scalar>(R_WB.transpose() * R_c - R_c.transpose() * R_WB)) / Scalar(2);
}

/// One step of the INDI rate law for the rate command w_c_B: into `next` (every member) and `out`.
/// Returns the finite_residue() of the torque and the filters' states.
template <typename Scalar>
Scalar indi_rate_update(const IndiParams<Scalar>& prm, const VehicleParams<Scalar>& model, const IndiState<Scalar>& st,
                        IndiState<Scalar>& next, const Vec3<Scalar>& w_c_B, const Vec3<Scalar>& w_B, Scalar dt_s,
                        IndiOutput<Scalar>& out) noexcept {
  const Scalar alpha = elementary::chosen::one_minus_exp_neg(Scalar(2) * pi<Scalar>() * prm.filter_cutoff_hz * dt_s);
  const Vec3<Scalar> dw = st.primed ? ((w_B - st.w_prev_B) / dt_s).eval() : Vec3<Scalar>::Zero().eval();
  // [S] Sec. III.B: the same filter on the measured acceleration and on the applied input
  next.dw_filtered_B = st.dw_filtered_B + alpha * (dw - st.dw_filtered_B);
  next.tau_filtered_B = st.tau_filtered_B + alpha * (st.tau_applied_B - st.tau_filtered_B);
  next.w_prev_B = w_B;
  next.tau_applied_B = st.tau_applied_B;  // the mixer's, set by the commit
  next.primed = true;
  // [S] Sec. III: nu = K_rate (Omega_c - Omega), then u = u_f + G^-1 (nu - dOmega_f/dt) with G^-1 = I
  out.w_c_B = w_c_B;
  out.nu = prm.k_rate.cwiseProduct(w_c_B - w_B);
  out.tau_B = next.tau_filtered_B + model.inertia_kgm2.cwiseProduct(out.nu - next.dw_filtered_B);
  return finite_residue(out.tau_B) + finite_residue(next.dw_filtered_B) + finite_residue(next.tau_filtered_B);
}

/// The INDI law on SO(3): the attitude P at the attitude loop's rate (its rate command held in between),
/// the INDI rate law at every control step.
template <typename Scalar_> struct Indi {
  using Scalar = Scalar_;
  using Params = IndiParams<Scalar>;
  using State = IndiState<Scalar>;
  struct Held {
    Vec3<Scalar> w_c_B = Vec3<Scalar>::Zero();  ///< the attitude P's last rate command [rad/s]
  };
  static constexpr const char* name = "indi";
  static constexpr RateLaw rate_law = RateLaw::bio_sliding_mode;  // not read: the law brings its own
  static constexpr bool on_so3 = true;
  static constexpr bool branch_free = true;  ///< its step compiles for lanes (lane_pair.hpp)

  template <class All> static Params params_of(const All& all) noexcept { return all.indi; }

  static Scalar update(const Params& prm, const VehicleParams<Scalar>& model, const State& st, State& next, Held& held,
                       const AttitudeInput<Scalar>& in, AttitudeOutput<Scalar>& out) noexcept {
    const Vec3<Scalar> e_att = indi_attitude_error(in.outer.R_c, in.measured.R_WB);
    if (in.attitude_ran) held.w_c_B = prm.k_att.cwiseProduct(e_att);
    IndiOutput<Scalar> o;
    const Scalar residue = indi_rate_update(prm, model, st, next, held.w_c_B, in.measured.x.w_B, in.dt_s, o);
    out.w_c_B = o.w_c_B;
    out.rate.w_c_B = o.w_c_B;
    out.rate.e_Omega = o.w_c_B - in.measured.x.w_B;
    out.rate.tau_B = o.tau_B;
    out.command = {model.mass_kg * in.outer.f_W.norm(), o.tau_B};
    return residue;
  }
  static void commit(State& st, const State& next, const MixerOutput<Scalar>& mixer) noexcept {
    st = next;
    st.tau_applied_B = mixer.achieved.tau_B;
  }
};

}  // namespace bioquad
