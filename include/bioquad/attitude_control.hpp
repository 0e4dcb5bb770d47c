#pragma once
/// @file attitude_control.hpp
/// Inner loop: the angle loop (not designed in [P]: a documented DEVIATION) and the sliding-mode rate loop,
/// [P] Eq. (13)-(21): equivalent control with sign (SMC), saturation (SAT) or a shunting filter (BSMC).

#include <bioquad/rotation.hpp>
#include <bioquad/shunting.hpp>
#include <bioquad/vehicle.hpp>

namespace bioquad {

enum class RateLaw {
  sliding_mode_sign,        ///< "smc",  [P] Eq. (19)
  sliding_mode_saturation,  ///< "sat",  [P] Eq. (20)
  bio_sliding_mode,         ///< "bsmc", [P] Eq. (21)
  /// "fbsmc": DEVIATION, a firmware-rate bio-inspired sliding mode (see rate_step): the surface without
  /// its torque-dependent derivative term, a model-based equivalent control, the same shunting filter.
  bio_sliding_mode_firmware,
};

/// DEVIATION from [P]: [P] never designs the angle loop u_theta (docs/paper-notes.md, C6). We use the form Eq. (5)
/// suggests, u_theta = dTheta_c + K_Theta e_Theta and w_c = R_Theta^-1 u_theta. dTheta_c has no analytic
/// form (the angle commands come from the outer loop), so it is a backward difference of the commands,
/// primed on the first step (no spike at start). Without it the angle loop's lag destabilises [P]'s
/// lightly damped outer loop (docs/paper-notes.md, C6).
template <typename Scalar> struct AngleParams {
  Vec3<Scalar> k_Theta = Vec3<Scalar>(Scalar(8), Scalar(8), Scalar(4));  ///< K_Theta [1/s]; not in [P]
  bool command_rate_feedforward = true;                                  ///< include dTheta_c in u_theta
};

template <typename Scalar> struct AngleState {
  Vec3<Scalar> euler_c_prev = Vec3<Scalar>::Zero();  ///< previous angle command [rad]
  Mask<Scalar> primed = false;                       ///< euler_c_prev holds a command (per drone with lanes)
};

/// [P] Eq. (13)'s sliding surface S = de_Omega + a1 e_Omega + a2 int e_Omega, and the k_e of Eq. (17):
/// shared by the three literal laws (SMC, SAT, BSMC). FBSMC has its own surface (FbsmcGains).
template <typename Scalar> struct SlidingSurfaceParams {
  Vec3<Scalar> a1 = Vec3<Scalar>::Constant(Scalar(0.1));   ///< a_1 [1/s], [P] Eq. (13), Table 2
  Vec3<Scalar> a2 = Vec3<Scalar>::Constant(Scalar(0.01));  ///< a_2 [1/s^2], [P] Eq. (13), Table 2
  /// dd(e_Omega) ~ k_e d(e_Omega) [1/s], [P] Sec. 3.3; not given: 0 (docs/paper-notes.md, C9)
  Scalar k_e = Scalar(0);
};

/// SMC, RateLaw::sliding_mode_sign: u_Omega = u_q + k_s sgn(S), [P] Eq. (19).
template <typename Scalar> struct SmcGains {
  /// k_s [N m]. Not given in [P]: chosen (docs/paper-notes.md, C9).
  Vec3<Scalar> k_s = Vec3<Scalar>::Constant(Scalar(0.01));
};

/// SAT, RateLaw::sliding_mode_saturation: u_Omega = u_q + clip(k_s S, -bound, bound), [P] Eq. (20) as
/// corrected (docs/paper-notes.md, E10).
template <typename Scalar> struct SatGains {
  /// k_s [N m s^2/rad = kg m^2]. Not given in [P]: half the inertia, so the relative-degree-0 loop
  /// tau = k_s S (S contains -tau/I) has loop gain 1/2 in its linear zone (C9).
  Vec3<Scalar> k_s = Vec3<Scalar>(Scalar(1.25e-4), Scalar(1.25e-4), Scalar(1.869e-4));
  /// The clamp B_S = -D_S [N m], [P] Eq. (20), Table 2.
  Vec3<Scalar> bound = Vec3<Scalar>::Constant(Scalar(1.8));
};

/// BSMC, RateLaw::bio_sliding_mode: u_Omega = u_q + E_S, E_S the shunting filter on S, [P] Eq. (8), (21).
template <typename Scalar> struct BsmcGains {
  /// A_S [1/s], B_S = -D_S [N m], [P] Table 2.
  ShuntingParams<Scalar> filter =
      ShuntingParams<Scalar>::symmetric(Vec3<Scalar>::Constant(Scalar(0.825)), Vec3<Scalar>::Constant(Scalar(1.8)));
};

/// FBSMC, RateLaw::bio_sliding_mode_firmware (DEVIATION, not in [P]; choices in docs/paper-notes.md, C14):
/// S_f = e_Omega + c int e_Omega, rate feedback k_w e_Omega in the equivalent control, and the shunting
/// filter on lambda S_f.
template <typename Scalar> struct FbsmcGains {
  /// k_w [1/s]: rate-error feedback in the equivalent control. 5x the angle loop's K_Theta for cascade
  /// separation, and k_w h <= 0.08 at 500 Hz, far from the discrete limit 2.
  Vec3<Scalar> rate_gain = Vec3<Scalar>::Constant(Scalar(40));
  /// c [1/s] in S_f: [P]'s surface divided by a1 without its de_Omega / a1 term (c = a2 / a1).
  Vec3<Scalar> integral_gain = Vec3<Scalar>::Constant(Scalar(0.1));
  /// lambda [N m s/rad]: S_f is scaled by lambda before the shunting filter (input in N m like [P]'s E_S).
  Vec3<Scalar> surface_gain = Vec3<Scalar>::Constant(Scalar(0.05));
  /// The shunting filter on lambda S_f: [P]'s A_S, B_S (Table 2) by default, tuned apart from BSMC's.
  ShuntingParams<Scalar> filter =
      ShuntingParams<Scalar>::symmetric(Vec3<Scalar>::Constant(Scalar(0.825)), Vec3<Scalar>::Constant(Scalar(1.8)));
};

/// The rate loop's parameters: what every law shares (the input gain, the bounds of the moment model, the
/// command slew limit), then each law's own gains (one struct per law, as PX4 has one class per
/// controller). The Omega in names is [P]'s name for this loop's body rate, not a frame.
template <typename Scalar> struct RateParams {
  /// tau_B = k_sigma u_Omega, G_Omega = I^-1 diag(k_sigma), [P] Eq. (5), Table 2 (E11).
  Vec3<Scalar> k_sigma = Vec3<Scalar>::Constant(Scalar(1));
  /// delta_U, delta_L: bounds of the aerodynamic moment (as angular acceleration, [rad/s^2]) for D_Omega,
  /// [P] Eq. (18), in every law's equivalent control. Not given in [P]: 0 (C9).
  Vec3<Scalar> delta_upper = Vec3<Scalar>::Zero();
  Vec3<Scalar> delta_lower = Vec3<Scalar>::Zero();
  /// DEVIATION: not in [P]. Slew limit on the rate command [rad/s^2], below the torque authority
  /// (about 1589 rad/s^2 in roll/pitch, 290 in yaw at hover thrust with the default rotor limits, C8). The
  /// literal surface S = de + a1 e + a2 int e only drives de towards -a1 e: a rate step the rotors cannot
  /// deliver within one step is never made up faster than a1 = 0.1 1/s allows. Limiting dw_c keeps the
  /// step deliverable. Applies to every law.
  Vec3<Scalar> max_command_accel_radps2 = Vec3<Scalar>(Scalar(200), Scalar(200), Scalar(50));
  SlidingSurfaceParams<Scalar> surface;  ///< [P] Eq. (13), for smc, sat and bsmc
  SmcGains<Scalar> smc;
  SatGains<Scalar> sat;
  BsmcGains<Scalar> bsmc;
  FbsmcGains<Scalar> fbsmc;
};

template <typename Scalar> struct RateState {
  Vec3<Scalar> e_prev = Vec3<Scalar>::Zero();      ///< e_Omega at the previous step (zero: at rest before start)
  Vec3<Scalar> w_c_prev = Vec3<Scalar>::Zero();    ///< w_c at the previous step
  Vec3<Scalar> e_integral = Vec3<Scalar>::Zero();  ///< integral of e_Omega [rad]
  ShuntingState<Scalar> sliding_filter;            ///< E_S (the bsmc or fbsmc filter, whichever law runs)
};

template <typename Scalar> struct RateOutput {
  Vec3<Scalar> w_c_B = Vec3<Scalar>::Zero();          ///< rate command after the slew limit [rad/s]
  Vec3<Scalar> e_Omega = Vec3<Scalar>::Zero();        ///< body-rate error w_c_B - w_B [rad/s]
  Vec3<Scalar> S = Vec3<Scalar>::Zero();              ///< sliding surface [rad/s^2], Eq. (13) (S_f for fbsmc)
  Vec3<Scalar> u_q = Vec3<Scalar>::Zero();            ///< equivalent control [N m / k_sigma], Eq. (17)
  Vec3<Scalar> reaching_term = Vec3<Scalar>::Zero();  ///< added to u_q: k_s sgn(S), clip(k_s S, -B_S, B_S) or E_S
  Vec3<Scalar> E_S = Vec3<Scalar>::Zero();            ///< shunting output on S (zero unless bsmc or fbsmc)
  Vec3<Scalar> tau_B = Vec3<Scalar>::Zero();          ///< torque command k_sigma u_Omega [N m]
};

/// [P] Eq. (5) angle loop (see AngleParams) when its command may come at a slower rate than the loop runs:
///   w_c = R_Theta^-1 (dTheta_c + K_Theta (Theta_c - Theta)), yaw errors wrapped.
/// dTheta_c is differenced over the command's own period `command_period_s` when the command is new
/// (`new_command`), and held in `feedforward` in between. Inputs are checked by the caller (the cascade).
template <typename Scalar>
Vec3<Scalar> angle_step_held(const AngleParams<Scalar>& prm, AngleState<Scalar>& st, Vec3<Scalar>& feedforward,
                             Mask<Scalar>& feedforward_valid, const Vec3<Scalar>& euler_c, const Vec3<Scalar>& euler,
                             bool new_command, Scalar command_period_s) noexcept {
  Vec3<Scalar> e = euler_c - euler;
  e.z() = wrap_pi(e.z());
  Vec3<Scalar> u_theta = prm.k_Theta.cwiseProduct(e);
  if (new_command) {
    feedforward_valid = prm.command_rate_feedforward && st.primed;
    if (any(feedforward_valid)) {
      Vec3<Scalar> d = euler_c - st.euler_c_prev;
      d.z() = wrap_pi(d.z());
      if constexpr (std::is_floating_point_v<Scalar>) {
        feedforward = d / command_period_s;
      } else {  // lanes (lane.hpp): in the drones whose feedforward is valid
        assign_if(feedforward_valid, feedforward, d / command_period_s);
      }
    }
    st.euler_c_prev = euler_c;
    st.primed = true;
  }
  if constexpr (std::is_floating_point_v<Scalar>) {
    if (feedforward_valid) u_theta += feedforward;
  } else {
    assign_if(feedforward_valid, u_theta, u_theta + feedforward);
  }
  return euler_rate_matrix_inverse(euler.x(), euler.y()) * u_theta;
}

/// The angle loop with a new command at every step, dt_s after the previous one.
template <typename Scalar>
Vec3<Scalar> angle_step(const AngleParams<Scalar>& prm, AngleState<Scalar>& st, const Vec3<Scalar>& euler_c,
                        const Vec3<Scalar>& euler, Scalar dt_s) noexcept {
  Vec3<Scalar> feedforward;
  Mask<Scalar> feedforward_valid = false;
  return angle_step_held(prm, st, feedforward, feedforward_valid, euler_c, euler, true, dt_s);
}

namespace detail {

/// rate_step() below without its checks, for a caller that checks (cascade_step() checks dt_s and w_B once,
/// and w_c_B with the rest of its step). `st` is the state before the step; `next` receives the stepped
/// state (every member). `residue` receives the finite_residue() of every value rate_step() checks beyond
/// its inputs: the shunting filter's input and output (bsmc, fbsmc), the torque and the integral of
/// e_Omega; rate_step() rejects the step exactly when it is not 0.
template <typename Scalar>
RateOutput<Scalar> rate_update(RateLaw law, const RateParams<Scalar>& prm, const VehicleParams<Scalar>& model,
                               const RateState<Scalar>& st, RateState<Scalar>& next, const Vec3<Scalar>& w_c_B,
                               const Vec3<Scalar>& w_B, Scalar dt_s, Scalar& residue) noexcept {
  RateOutput<Scalar> o;
  const Vec3<Scalar>& I = model.inertia_kgm2;
  const bool firmware = law == RateLaw::bio_sliding_mode_firmware;
  const SlidingSurfaceParams<Scalar>& sf = prm.surface;
  const FbsmcGains<Scalar>& fb = prm.fbsmc;
  const Vec3<Scalar> max_change = prm.max_command_accel_radps2 * dt_s;
  o.w_c_B = st.w_c_prev + (w_c_B - st.w_c_prev).cwiseMax(-max_change).cwiseMin(max_change);
  o.e_Omega = o.w_c_B - w_B;
  const Vec3<Scalar> de = (o.e_Omega - st.e_prev) / dt_s;
  const Vec3<Scalar> dw_c = (o.w_c_B - st.w_c_prev) / dt_s;
  next.e_integral = st.e_integral + o.e_Omega * dt_s;
  next.e_prev = o.e_Omega;
  next.w_c_prev = o.w_c_B;
  // [P] Eq. (13); the firmware variant's S_f
  o.S = firmware ? (o.e_Omega + fb.integral_gain.cwiseProduct(next.e_integral)).eval()
                 : (de + sf.a1.cwiseProduct(o.e_Omega) + sf.a2.cwiseProduct(next.e_integral)).eval();
  // [P] Eq. (18), corrected
  const Vec3<Scalar> D_Omega = (prm.delta_upper + prm.delta_lower) / Scalar(2) -
                               ((prm.delta_upper - prm.delta_lower) / Scalar(2)).cwiseProduct(sgn(o.S));
  // [P] Eq. (17) with dd(e_Omega) = k_e de_Omega; the firmware variant's rate feedback k_w e_Omega
  const Vec3<Scalar> gyro_acc = (-w_B.cross(I.cwiseProduct(w_B))).cwiseQuotient(I);
  const Vec3<Scalar> feedback = firmware ? fb.rate_gain.cwiseProduct(o.e_Omega).eval()
                                         : (sf.k_e * de + sf.a2.cwiseProduct(o.e_Omega)).cwiseQuotient(sf.a1).eval();
  o.u_q = I.cwiseProduct(feedback + dw_c - gyro_acc - D_Omega).cwiseQuotient(prm.k_sigma);
  residue = Scalar(0);
  next.sliding_filter = st.sliding_filter;  // stepped by bsmc and fbsmc only
  switch (law) {
    case RateLaw::sliding_mode_sign:  // [P] Eq. (19)
      o.reaching_term = prm.smc.k_s.cwiseProduct(sgn(o.S));
      break;
    case RateLaw::sliding_mode_saturation:  // [P] Eq. (20), corrected (E10)
      o.reaching_term = prm.sat.k_s.cwiseProduct(o.S).cwiseMax(-prm.sat.bound).cwiseMin(prm.sat.bound);
      break;
    case RateLaw::bio_sliding_mode:             // [P] Eq. (8) on S, then Eq. (21)
    case RateLaw::bio_sliding_mode_firmware: {  // [P] Eq. (8) on lambda S_f (C14)
      const ShuntingParams<Scalar>& filter = firmware ? fb.filter : prm.bsmc.filter;
      const Vec3<Scalar> filter_input = firmware ? fb.surface_gain.cwiseProduct(o.S).eval() : o.S;
      next.sliding_filter.E = shunting_update(filter, st.sliding_filter.E, filter_input, dt_s);
      o.E_S = next.sliding_filter.E;
      o.reaching_term = o.E_S;
      residue = finite_residue(filter_input) + finite_residue(o.E_S);  // what shunting_step() checks
      break;
    }
  }
  // [P] Eq. (19)-(21), then tau = k_sigma u_Omega ([P] Eq. (5))
  o.tau_B = prm.k_sigma.cwiseProduct(o.u_q + o.reaching_term);
  residue += finite_residue(o.tau_B) + finite_residue(next.e_integral);
  return o;
}

}  // namespace detail

/// One step of the sliding-mode rate loop, literally as [P] writes it (Omega is [P]'s body-rate loop):
///   w_c slew-limited (RateParams::max_command_accel_radps2, a DEVIATION)
///   e_Omega = w_c - w_B, de_Omega by backward difference,
///   S = de_Omega + a1 e_Omega + a2 int e_Omega                                                 Eq. (13)
///   u_q = G_Omega^-1 ((k_e de_Omega + a2 e_Omega) / a1 + dw_c - I^-1 [G_a - w_B x I w_B] - D_Omega)  Eq. (17)
///   D_Omega = (dU + dL)/2 - ((dU - dL)/2) sgn(S)                                                Eq. (18)
///   u_Omega = u_q + k_s sgn(S) | u_q + clip(k_s S, -B_S, B_S) | u_q + E_S                      Eq. (19)-(21)
/// DEVIATION: Eq. (18) as printed swaps centre and half-width (docs/paper-notes.md, E9); Eq. (20)'s sat
/// already contains k_s and its lower clamp -D_S = +B_S flips sign (E10); G_a is taken as 0 in the
/// controller (its rotor speeds are not measured). dw_c is a backward difference too (C7). S contains
/// de_Omega, in which the torque itself appears (relative degree 0, C11): this loop needs a control step
/// well below 2 I / B_S (~2.8e-4 s with Table 2) to stay smooth; see docs/paper-notes.md.
///
/// The firmware-rate variant (RateLaw::bio_sliding_mode_firmware, DEVIATION, paper-notes C14) drops the
/// torque-dependent term from the surface and moves rate feedback into the equivalent control:
///   S_f = e_Omega + c int e_Omega,  u_q = G_Omega^-1 (k_w e_Omega + dw_c - I^-1 [G_a - w_B x I w_B] - D_Omega),
///   u_Omega = u_q + E_S with E_S the shunting filter, [P] Eq. (8), on lambda S_f.
/// S_f has relative degree 1, so there is no fast algebraic S - E_S loop to bound the control step.
/// The step itself is detail::rate_update(); this function checks its inputs and outputs (state and out
/// untouched on any result but ok).
template <typename Scalar>
StepResult rate_step(RateLaw law, const RateParams<Scalar>& prm, const VehicleParams<Scalar>& model,
                     RateState<Scalar>& st, const Vec3<Scalar>& w_c_B, const Vec3<Scalar>& w_B, Scalar dt_s,
                     RateOutput<Scalar>& out) noexcept {
  if (!valid_dt(dt_s)) return StepResult::invalid_dt;
  if (!all_finite(w_c_B) || !all_finite(w_B)) return StepResult::invalid_input;
  RateState<Scalar> next;
  Scalar residue;
  const RateOutput<Scalar> o = detail::rate_update(law, prm, model, st, next, w_c_B, w_B, dt_s, residue);
  if (!(residue == Scalar(0))) return StepResult::invalid_input;
  st = next;
  out = o;
  return StepResult::ok;
}

}  // namespace bioquad
