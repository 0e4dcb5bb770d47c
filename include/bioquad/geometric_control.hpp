#pragma once
/// @file geometric_control.hpp
/// Geometric tracking control on SE(3): T. Lee, M. Leok and N. H. McClamroch, "Geometric tracking control
/// of a quadrotor UAV on SE(3)", Proc. 49th IEEE Conference on Decision and Control (CDC), Atlanta, 2010,
/// pp. 5420-5425, cited [L] (docs/controllers.md). The thrust is the position and velocity errors projected
/// on the body z axis, the moment comes from the attitude error on SO(3) and the rate error, with the
/// feed-forward terms; no Euler angles anywhere, so no singularity.
///
/// Frames: [L] has its z axis **down** (x'' = g e3 - f R e3 / m, f > 0 along -b3). bioquad's W has z up and
/// the thrust along +b3 (types.hpp): x'' = -g e3 + f R e3 / m. Flipping e3 in [L] Eq. (12) and (15) gives
///   f = (-k_x e_x - k_v e_v + m g e3 + m x''_d) . R e3            ([L] Eq. (15), z up)
///   b3c = (-k_x e_x - k_v e_v + m g e3 + m x''_d) / |...|         ([L] Sec. IV-A, z up)
/// with e_x = x - x_d, e_v = v - v_d ([L] Eq. (6)-(7): the opposite sign of [P]'s e_P = P_d - P). The
/// attitude part, [L] Eq. (10), (11), (16), does not depend on which way e3 points.

#include <bioquad/so3.hpp>
#include <bioquad/thrust_vector.hpp>
#include <bioquad/vehicle.hpp>

namespace bioquad {

/// Gains of [L] Eq. (15). [L] uses scalars k_x, k_v; per-axis gains (diagonal matrices) are the
/// DEVIATION that lets the vertical axis differ. Defaults (docs/controllers.md, "Gains"): [L] Sec. V's
/// example normalised by its mass (k_x/m = 16/4.34 1/s^2), with the damping raised from [L]'s 0.34 to
/// 1 (k_v/m = 2 sqrt(k_x/m)), then multiplied by [P]'s 0.18 kg.
template <typename Scalar> struct GeometricPositionParams {
  Vec3<Scalar> k_x = Vec3<Scalar>::Constant(Scalar(0.6636));  ///< k_x [N/m], [L] Eq. (15)
  Vec3<Scalar> k_v = Vec3<Scalar>::Constant(Scalar(0.6912));  ///< k_v [N s/m], [L] Eq. (15)
  ThrustVectorLimits<Scalar> limits;                          ///< DEVIATION: [L] has no saturation
};

template <typename Scalar> struct GeometricPositionOutput {
  Vec3<Scalar> e_x_W = Vec3<Scalar>::Zero();  ///< x - x_d [m], [L] Eq. (6)
  Vec3<Scalar> e_v_W = Vec3<Scalar>::Zero();  ///< v - v_d [m/s], [L] Eq. (7)
  Vec3<Scalar> a_c_W = Vec3<Scalar>::Zero();  ///< commanded acceleration (-k_x e_x - k_v e_v) / m + x''_d [m/s^2]
  ThrustVector<Scalar> thrust;                ///< f_W = a_c + g e3 after the limits [m/s^2]; m f_W is [L]'s force
};

namespace detail {
/// geometric_position_step()'s arithmetic, on inputs the caller has checked: the output, and the
/// finite_residue() of the thrust vector (what the step checks).
template <typename Scalar>
Scalar geometric_position_update(const GeometricPositionParams<Scalar>& prm, const VehicleParams<Scalar>& model,
                                 const Vec3<Scalar>& p_d_W, const Vec3<Scalar>& v_d_W, const Vec3<Scalar>& a_d_W,
                                 const Vec3<Scalar>& p_W, const Vec3<Scalar>& v_W,
                                 GeometricPositionOutput<Scalar>& o) noexcept {
  // [L] Eq. (6)-(7)
  o.e_x_W = p_W - p_d_W;
  o.e_v_W = v_W - v_d_W;
  // [L] Eq. (15), z up: the force -k_x e_x - k_v e_v + m g e3 + m x''_d, here divided by m
  o.a_c_W = (-prm.k_x.cwiseProduct(o.e_x_W) - prm.k_v.cwiseProduct(o.e_v_W)) / model.mass_kg + a_d_W;
  o.thrust = limit_thrust_vector(prm.limits, o.a_c_W, model.gravity_mps2);
  return finite_residue(o.thrust.f_W);
}
}  // namespace detail

/// [L] Eq. (15) up to the force vector (z up, see the file comment): m a_c = -k_x e_x - k_v e_v + m x''_d,
/// then the thrust vector m (a_c + g e3) with the limits. The thrust magnitude along the current body axis
/// and the attitude command are geometric_attitude_step()'s. Rejects a bad dt or a non-finite input.
template <typename Scalar>
StepResult geometric_position_step(const GeometricPositionParams<Scalar>& prm, const VehicleParams<Scalar>& model,
                                   const NoDeduce<Vec3<Scalar>>& p_d_W, const NoDeduce<Vec3<Scalar>>& v_d_W,
                                   const NoDeduce<Vec3<Scalar>>& a_d_W, const NoDeduce<Vec3<Scalar>>& p_W,
                                   const NoDeduce<Vec3<Scalar>>& v_W, GeometricPositionOutput<Scalar>& out) noexcept {
  if (!all_finite(p_d_W) || !all_finite(v_d_W) || !all_finite(a_d_W) || !all_finite(p_W) || !all_finite(v_W))
    return StepResult::invalid_input;
  GeometricPositionOutput<Scalar> o;
  detail::geometric_position_update(prm, model, p_d_W, v_d_W, a_d_W, p_W, v_W, o);
  if (!all_finite(o.thrust.f_W)) return StepResult::invalid_input;
  out = o;
  return StepResult::ok;
}

/// Gains of [L] Eq. (16), per body axis (DEVIATION: [L] uses scalars). Defaults (docs/controllers.md):
/// [L] Sec. V's k_R = 8.81, k_Omega = 2.54 for J = diag(0.0820, 0.0845, 0.1377) kg m^2, scaled axis by axis
/// by [P]'s inertia over [L]'s, which keeps [L]'s attitude poles (k_R/J = 107 1/s^2, k_Omega/J = 31 1/s in
/// roll) on [P]'s vehicle.
template <typename Scalar> struct GeometricAttitudeParams {
  Vec3<Scalar> k_R = Vec3<Scalar>(Scalar(2.686e-2), Scalar(2.607e-2), Scalar(2.392e-2));      ///< k_R [N m/rad]
  Vec3<Scalar> k_Omega = Vec3<Scalar>(Scalar(7.744e-3), Scalar(7.515e-3), Scalar(6.895e-3));  ///< k_Omega [N m s/rad]
  /// DEVIATION: [L] differentiates R_c analytically (it needs the reference's jerk and snap and the
  /// derivatives of the feedback terms). We difference the commands backward instead: u = vee(R_prev^T R_c)
  /// / T, the rotation vector between two commands over their period T, primed on the first step so that
  /// there is no spike at start. R_c is built from the measured state, so a raw difference multiplies its
  /// sensor noise by 1/T and the second difference by 1/T^2 (10^6 at 1 kHz): under the noise of
  /// docs/campaign.md that moment noise saturates the rotors and the vehicle flips within seconds
  /// (paper-notes C18). So u goes through a critically damped second-order filter of natural frequency w_f
  /// (the second-order command filter of J. A. Farrell, M. Polycarpou, M. Sharma and W. Dong, "Command
  /// filtered backstepping", IEEE Trans. Automatic Control 54(6), 2009, with damping 1, here on the
  /// command's rate), stepped exactly over T for u held:
  ///   Omega_c' = dOmega_c,  dOmega_c' = w_f^2 (u - Omega_c) - 2 w_f dOmega_c
  /// dOmega_c is the filter's second state (no second difference), and Omega_c its output with the lag of
  /// a ramp put back, Omega_c + (2 / w_f) dOmega_c: from u to it, (w_f^2 + 2 w_f s) / (s + w_f)^2, so both
  /// follow a command turning at a constant angular acceleration without a steady lag (the lag of the bare
  /// output costs [P]'s bio-inspired outer loops, paper-notes C6 and C18). The noise reaching dOmega_c falls
  /// from ~sigma / T^2 to ~w_f^2 sigma. w_f = 0 keeps the raw backward differences (Omega_c = u, dOmega_c =
  /// (u - u_prev) / T).
  bool command_rate_feedforward = true;   ///< Omega_c in e_Omega and in the moment
  bool command_accel_feedforward = true;  ///< dOmega_c in the moment
  /// w_f [rad/s], paper-notes C18: above the fastest attitude pole of the default gains (k_Omega / J = 31
  /// 1/s), and 2.5x the 20 rad/s at which cb-lee's first second (its 60 degree tilt command) faulted in
  /// the campaign; the lower w_f, the less noise gets through (w_f T = 0.05 at 1 kHz).
  Scalar command_filter_radps = Scalar(50);
};

template <typename Scalar> struct GeometricAttitudeState {
  Mat3<Scalar> R_c_prev = Mat3<Scalar>::Identity();  ///< previous attitude command R_WB_c
  Vec3<Scalar> w_c = Vec3<Scalar>::Zero();           ///< the filter's output; Omega_c without w_f [rad/s]
  Vec3<Scalar> dw_c = Vec3<Scalar>::Zero();          ///< dOmega_c/dt: the filter's second state [rad/s^2]
  int primed = 0;                                    ///< commands seen so far (saturates at 2)
};

template <typename Scalar> struct GeometricAttitudeOutput {
  Vec3<Scalar> w_c_B = Vec3<Scalar>::Zero();   ///< Omega_c [rad/s], in the commanded body frame
  Vec3<Scalar> dw_c_B = Vec3<Scalar>::Zero();  ///< dOmega_c/dt [rad/s^2]
  Vec3<Scalar> e_R = Vec3<Scalar>::Zero();     ///< [L] Eq. (10) [rad]
  Vec3<Scalar> e_w = Vec3<Scalar>::Zero();     ///< e_Omega, [L] Eq. (11) [rad/s]
  Scalar thrust_N = Scalar(0);                 ///< f, [L] Eq. (15) [N]
  Vec3<Scalar> tau_B = Vec3<Scalar>::Zero();   ///< M, [L] Eq. (16) [N m]
};

namespace detail {
/// geometric_attitude_step()'s arithmetic, on inputs the caller has checked: `next` from `st` (every member)
/// and the output; the finite_residue() of what the step checks (the moment, the thrust, the filter's
/// states). The paths chosen by the parameters (the flags, w_f > 0) and by `primed` and `new_command` are one
/// for every lane of a lane group (lane.hpp: lane_pair.hpp's same_paths); the values are lane by lane.
template <typename Scalar>
Scalar geometric_attitude_update(const GeometricAttitudeParams<Scalar>& prm, const VehicleParams<Scalar>& model,
                                 const GeometricAttitudeState<Scalar>& st, GeometricAttitudeState<Scalar>& next,
                                 const Mat3<Scalar>& R_c, const Vec3<Scalar>& f_W, const Mat3<Scalar>& R_WB,
                                 const Vec3<Scalar>& w_B, bool new_command, Scalar command_period_s,
                                 GeometricAttitudeOutput<Scalar>& o) noexcept {
  next = st;
  const Vec3<Scalar>& J = model.inertia_kgm2;
  const bool filtered = all(prm.command_filter_radps > Scalar(0));
  if (new_command) {
    // DEVIATION (see GeometricAttitudeParams): hat(Omega_c) = R_c^T dR_c/dt by a backward difference;
    // vee(R_prev^T R_c) / h is the rotation vector between the two commands to second order.
    const Vec3<Scalar> w_c = prm.command_rate_feedforward && st.primed >= 1
                                 ? (vee(Mat3<Scalar>(st.R_c_prev.transpose() * R_c)) / command_period_s).eval()
                                 : Vec3<Scalar>::Zero().eval();
    if (filtered) {
      // DEVIATION (see GeometricAttitudeParams): the command filter, exact for u held over T. With a double
      // pole at -w_f, exp(A T) = exp(-w_f T) [[1 + w_f T, T], [-w_f^2 T, 1 - w_f T]], about the rest point
      // (u, 0). Started at the first difference (Omega_c = u, dOmega_c = 0): no step at start.
      const Scalar wf = prm.command_filter_radps, T = command_period_s;
      if (st.primed < 2) {
        next.w_c = w_c;
        next.dw_c = Vec3<Scalar>::Zero();
      } else {
        const Scalar e = elementary::chosen::exp_neg(wf * T);
        const Vec3<Scalar> d = st.w_c - w_c;
        next.w_c = w_c + e * ((Scalar(1) + wf * T) * d + T * st.dw_c);
        next.dw_c = e * (-wf * wf * T * d + (Scalar(1) - wf * T) * st.dw_c);
      }
    } else {
      next.dw_c = prm.command_accel_feedforward && st.primed >= 2 ? ((w_c - st.w_c) / command_period_s).eval()
                                                                  : Vec3<Scalar>::Zero().eval();
      next.w_c = w_c;
    }
    next.R_c_prev = R_c;
    next.primed = st.primed < 2 ? st.primed + 1 : 2;
  }
  // DEVIATION (see GeometricAttitudeParams): the filter's ramp lag 2 dOmega_c / w_f put back into Omega_c
  o.w_c_B = filtered ? (next.w_c + next.dw_c * (Scalar(2) / prm.command_filter_radps)).eval() : next.w_c;
  o.dw_c_B = prm.command_accel_feedforward ? next.dw_c : Vec3<Scalar>::Zero();
  // [L] Eq. (15), z up
  o.thrust_N = model.mass_kg * f_W.dot(R_WB.col(2));
  // [L] Eq. (10)-(11)
  const Mat3<Scalar> RtRc = R_WB.transpose() * R_c;
  o.e_R = vee(Mat3<Scalar>(R_c.transpose() * R_WB - RtRc)) / Scalar(2);
  const Vec3<Scalar> w_c_in_B = RtRc * o.w_c_B;
  o.e_w = w_B - w_c_in_B;
  // [L] Eq. (16)
  o.tau_B = -prm.k_R.cwiseProduct(o.e_R) - prm.k_Omega.cwiseProduct(o.e_w) + w_B.cross(J.cwiseProduct(w_B)) -
            J.cwiseProduct(w_B.cross(w_c_in_B) - RtRc * o.dw_c_B);
  return finite_residue(o.tau_B) + finite_residue(o.thrust_N) + finite_residue(next.w_c) + finite_residue(next.dw_c);
}
}  // namespace detail

/// [L] Eq. (10), (11), (15), (16) for the measured attitude R_WB and rate w_B, the attitude command R_c
/// (attitude_from_thrust_vector(), [L] Sec. IV-A, for [L]'s own construction) and the specific thrust
/// vector f_W [m/s^2] it was built from:
///   f = m f_W . R e3                                                                 [L] Eq. (15)
///   e_R = 1/2 vee(R_c^T R - R^T R_c),  e_Omega = Omega - R^T R_c Omega_c            [L] Eq. (10), (11)
///   M = -k_R e_R - k_Omega e_Omega + Omega x J Omega - J (hat(Omega) R^T R_c Omega_c - R^T R_c dOmega_c)
///                                                                                    [L] Eq. (16)
/// The moment law closes the attitude and the rate loop at once, so it runs at the fastest rate. The
/// command may come at a slower rate: `new_command` says whether R_c is new at this step, and
/// `command_period_s` how long after the previous one. Omega_c and dOmega_c are differenced over that
/// period and held in between (with every loop at one rate: every step, over dt_s).
/// Rejects a bad dt or period, or a non-finite input (state untouched).
template <typename Scalar>
StepResult geometric_attitude_step(const GeometricAttitudeParams<Scalar>& prm, const VehicleParams<Scalar>& model,
                                   GeometricAttitudeState<Scalar>& st, const NoDeduce<Mat3<Scalar>>& R_c,
                                   const NoDeduce<Vec3<Scalar>>& f_W, const NoDeduce<Mat3<Scalar>>& R_WB,
                                   const NoDeduce<Vec3<Scalar>>& w_B, bool new_command,
                                   NoDeduce<Scalar> command_period_s, GeometricAttitudeOutput<Scalar>& out) noexcept {
  if (!valid_dt(command_period_s)) return StepResult::invalid_dt;
  if (!all_finite(R_c) || !all_finite(f_W) || !all_finite(R_WB) || !all_finite(w_B)) return StepResult::invalid_input;
  GeometricAttitudeState<Scalar> next;
  GeometricAttitudeOutput<Scalar> o;
  if (!(detail::geometric_attitude_update(prm, model, st, next, R_c, f_W, R_WB, w_B, new_command, command_period_s,
                                          o) == Scalar(0)))
    return StepResult::invalid_input;
  st = next;
  out = o;
  return StepResult::ok;
}

}  // namespace bioquad
