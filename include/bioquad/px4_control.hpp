#pragma once
/// @file px4_control.hpp
/// A cascade with the structure of PX4's multicopter controllers, written from its documented structure and
/// from the attitude law of D. Brescianini, M. Hehn and R. D'Andrea, "Nonlinear quadrocopter attitude
/// control", Technical Report, ETH Zurich, 2013, cited [B] (docs/controllers.md):
///   position P -> velocity PID (acceleration feed-forward, anti-windup) -> thrust vector
///   -> attitude P on quaternions, tilt (reduced attitude) before yaw, [B] Sec. 3
///   -> rate PID, derivative on the measurement through a low-pass, integrator frozen while the mixer saturates.
/// Every default is a PX4 default parameter (MPC_*, MC_*, IMU_*), scaled to [P]'s vehicle where its unit
/// depends on the vehicle; each field says which and how (the table is in docs/controllers.md).
/// Frames: types.hpp (W z up; PX4 itself works in NED, which flips the sign of every z quantity).

#include <Eigen/Geometry>

#include <bioquad/mixer.hpp>
#include <bioquad/thrust_vector.hpp>

#include <type_traits>

namespace bioquad {

/// Position and velocity loops. Gains in 1/s and m/s^2 per m/s do not depend on the vehicle: PX4's
/// values are used as they are.
template <typename Scalar> struct Px4PositionParams {
  Vec3<Scalar> k_p = Vec3<Scalar>(Scalar(0.95), Scalar(0.95), Scalar(1.0));  ///< [1/s]: MPC_XY_P, MPC_XY_P, MPC_Z_P
  Vec3<Scalar> k_v_p =
      Vec3<Scalar>(Scalar(1.8), Scalar(1.8), Scalar(4.0));  ///< [1/s]: MPC_XY_VEL_P_ACC, MPC_Z_VEL_P_ACC
  Vec3<Scalar> k_v_i =
      Vec3<Scalar>(Scalar(0.4), Scalar(0.4), Scalar(2.0));  ///< [1/s^2]: MPC_XY_VEL_I_ACC, MPC_Z_VEL_I_ACC
  Vec3<Scalar> k_v_d = Vec3<Scalar>(Scalar(0.2), Scalar(0.2), Scalar(0.0));  ///< [1]: MPC_XY_VEL_D_ACC, MPC_Z_VEL_D_ACC
  Scalar velocity_derivative_cutoff_hz = Scalar(5);                          ///< low-pass on dv/dt [Hz]: MPC_VELD_LP
  Scalar max_speed_xy_mps = Scalar(12);                                      ///< |v_c| horizontal [m/s]: MPC_XY_VEL_MAX
  Scalar max_climb_mps = Scalar(3);                                          ///< [m/s]: MPC_Z_VEL_MAX_UP
  Scalar max_descent_mps = Scalar(1.5);                                      ///< [m/s]: MPC_Z_VEL_MAX_DN
  /// Tilt limit (MPC_TILTMAX_AIR = 45 deg) and least vertical specific thrust: MPC_THR_MIN = 0.12 of the
  /// full thrust, here 0.12 x 4 b w_max^2 / m = 3.79 m/s^2 on [P]'s vehicle.
  ThrustVectorLimits<Scalar> limits{Scalar(0.78539816339744831), Scalar(3.7893)};
  /// Vertical integrator bound [m/s^2] (PX4 bounds it by one g).
  Scalar max_vertical_integral_mps2 = Scalar(9.81);
};

template <typename Scalar> struct Px4PositionState {
  Vec3<Scalar> velocity_integral = Vec3<Scalar>::Zero();  ///< integral term [m/s^2]
  Vec3<Scalar> v_prev_W = Vec3<Scalar>::Zero();           ///< previous measured velocity [m/s]
  Vec3<Scalar> dv_filtered_W = Vec3<Scalar>::Zero();      ///< low-passed dv/dt [m/s^2]
  bool primed = false;                                    ///< v_prev_W holds a measurement
};

template <typename Scalar> struct Px4PositionOutput {
  Vec3<Scalar> v_c_W = Vec3<Scalar>::Zero();  ///< velocity command after its limits [m/s]
  Vec3<Scalar> e_v_W = Vec3<Scalar>::Zero();  ///< v_c - v [m/s]
  Vec3<Scalar> a_c_W = Vec3<Scalar>::Zero();  ///< PID output before the thrust-vector limits [m/s^2]
  ThrustVector<Scalar> thrust;                ///< specific thrust after the limits [m/s^2]
  Mask<Scalar> integral_limited = false;      ///< the vertical integral is at its bound after this step
};

namespace detail {
/// px4_position_step()'s arithmetic, on inputs the caller has checked: `next` from `st` (every member) and
/// the output; the finite_residue() of what the step checks. Branch-free (select), `primed` one value for a
/// lane group (lane_pair.hpp).
template <typename Scalar>
Scalar px4_position_update(const Px4PositionParams<Scalar>& prm, const VehicleParams<Scalar>& model,
                           const Px4PositionState<Scalar>& st, Px4PositionState<Scalar>& next,
                           const Vec3<Scalar>& p_d_W, const Vec3<Scalar>& v_d_W, const Vec3<Scalar>& a_d_W,
                           const Vec3<Scalar>& p_W, const Vec3<Scalar>& v_W, Scalar dt_s,
                           Px4PositionOutput<Scalar>& o) noexcept {
  using std::abs;
  next = st;
  o.v_c_W = v_d_W + prm.k_p.cwiseProduct(p_d_W - p_W);
  const Scalar horiz = elementary::sqrt(o.v_c_W.x() * o.v_c_W.x() + o.v_c_W.y() * o.v_c_W.y());
  const Mask<Scalar> too_fast = horiz > prm.max_speed_xy_mps;
  o.v_c_W.x() = select(too_fast, o.v_c_W.x() * (prm.max_speed_xy_mps / horiz), o.v_c_W.x());
  o.v_c_W.y() = select(too_fast, o.v_c_W.y() * (prm.max_speed_xy_mps / horiz), o.v_c_W.y());
  o.v_c_W.z() = select(o.v_c_W.z() > prm.max_climb_mps, prm.max_climb_mps,
                       select(o.v_c_W.z() < -prm.max_descent_mps, -prm.max_descent_mps, o.v_c_W.z()));
  o.e_v_W = o.v_c_W - v_W;
  // derivative on the measurement, low-passed (exact first-order step with the input held)
  const Vec3<Scalar> dv = st.primed ? ((v_W - st.v_prev_W) / dt_s).eval() : Vec3<Scalar>::Zero().eval();
  const Scalar alpha =
      elementary::chosen::one_minus_exp_neg(Scalar(2) * pi<Scalar>() * prm.velocity_derivative_cutoff_hz * dt_s);
  next.dv_filtered_W = st.dv_filtered_W + alpha * (dv - st.dv_filtered_W);
  next.v_prev_W = v_W;
  next.primed = true;
  o.a_c_W = a_d_W + prm.k_v_p.cwiseProduct(o.e_v_W) + st.velocity_integral - prm.k_v_d.cwiseProduct(next.dv_filtered_W);
  o.thrust = limit_thrust_vector(prm.limits, o.a_c_W, model.gravity_mps2);
  const Vec3<Scalar> a_produced = o.thrust.f_W - Vec3<Scalar>(Scalar(0), Scalar(0), model.gravity_mps2);
  const Vec3<Scalar> e_v_limited = o.e_v_W - (Scalar(2) * prm.k_v_p.cwiseInverse()).cwiseProduct(o.a_c_W - a_produced);
  next.velocity_integral += prm.k_v_i.cwiseProduct(e_v_limited) * dt_s;
  const Scalar lim = prm.max_vertical_integral_mps2;
  next.velocity_integral.z() = select(next.velocity_integral.z() > lim, lim,
                                      select(next.velocity_integral.z() < -lim, -lim, next.velocity_integral.z()));
  o.integral_limited = abs(next.velocity_integral.z()) >= lim;
  return finite_residue(o.thrust.f_W) + finite_residue(next.velocity_integral) + finite_residue(next.dv_filtered_W);
}
}  // namespace detail

/// v_c = v_d + k_p (p_d - p), limited;  e_v = v_c - v;
/// a_c = a_d + k_v_p e_v + I - k_v_d LP(dv/dt);  f = limit(a_c + g e3);
/// I += k_v_i (e_v - (2 / k_v_p) (a_c - (f - g e3))) dt     (tracking anti-windup: the part of a_c that the
/// limits removed is fed back, so the integral stops growing where the thrust vector is saturated); the
/// vertical integral is bounded by max_vertical_integral_mps2.
template <typename Scalar>
StepResult px4_position_step(const Px4PositionParams<Scalar>& prm, const VehicleParams<Scalar>& model,
                             Px4PositionState<Scalar>& st, const NoDeduce<Vec3<Scalar>>& p_d_W,
                             const NoDeduce<Vec3<Scalar>>& v_d_W, const NoDeduce<Vec3<Scalar>>& a_d_W,
                             const NoDeduce<Vec3<Scalar>>& p_W, const NoDeduce<Vec3<Scalar>>& v_W,
                             NoDeduce<Scalar> dt_s, Px4PositionOutput<Scalar>& out) noexcept {
  if (!valid_dt(dt_s)) return StepResult::invalid_dt;
  if (!all_finite(p_d_W) || !all_finite(v_d_W) || !all_finite(a_d_W) || !all_finite(p_W) || !all_finite(v_W))
    return StepResult::invalid_input;
  Px4PositionState<Scalar> next;
  Px4PositionOutput<Scalar> o;
  if (!(detail::px4_position_update(prm, model, st, next, p_d_W, v_d_W, a_d_W, p_W, v_W, dt_s, o) == Scalar(0)))
    return StepResult::invalid_input;
  st = next;
  out = o;
  return StepResult::ok;
}

/// Attitude P on quaternions with tilt before yaw ([B] Sec. 3; PX4's MC_*_P, MC_YAW_WEIGHT, MC_*RATE_MAX).
/// The gains are in (rad/s) per rad: vehicle-independent, PX4's values unchanged.
template <typename Scalar> struct Px4AttitudeParams {
  Vec3<Scalar> k_att = Vec3<Scalar>(Scalar(4.0), Scalar(4.0), Scalar(2.8));  ///< [1/s]: MC_ROLL_P, MC_PITCH_P, MC_YAW_P
  Scalar yaw_weight = Scalar(0.4);  ///< [1]: MC_YAW_WEIGHT, the share of the yaw error commanded at once
  /// Rate-command limits [rad/s]: MC_ROLLRATE_MAX, MC_PITCHRATE_MAX = 220 deg/s, MC_YAWRATE_MAX = 200 deg/s.
  Vec3<Scalar> max_rate_radps =
      Vec3<Scalar>(Scalar(3.8397243543875251), Scalar(3.8397243543875251), Scalar(3.4906585039886591));
};

template <typename Scalar> struct Px4AttitudeOutput {
  Eigen::Quaternion<Scalar> q_c;              ///< the attitude actually commanded (yaw weighted), W <- B
  Vec3<Scalar> e_att = Vec3<Scalar>::Zero();  ///< 2 sgn(q_e,w) q_e,xyz [rad], q_e = q^-1 q_c
  Vec3<Scalar> w_c_B = Vec3<Scalar>::Zero();  ///< rate command [rad/s]
};

namespace detail {
/// The unit quaternion of a rotation matrix: Eigen's Quaternion(R) (its choice, trace > 0 or else the
/// largest diagonal entry, and its operations) for float and double; for lanes every candidate is formed
/// and each lane takes the one Eigen would take (select).
template <typename Scalar> Eigen::Quaternion<Scalar> quaternion_of(const Mat3<Scalar>& m) noexcept {
  if constexpr (std::is_floating_point_v<Scalar>) {
    return Eigen::Quaternion<Scalar>(m);
  } else {
    const Scalar half(0.5), one(1);
    // trace > 0
    const Scalar t = m.trace(), tw = elementary::sqrt(t + one), sw = half / tw;
    Vec4<Scalar> w(half * tw, (m(2, 1) - m(1, 2)) * sw, (m(0, 2) - m(2, 0)) * sw, (m(1, 0) - m(0, 1)) * sw);
    // the largest diagonal entry i, with j = i + 1 and k = j + 1 (mod 3); as (w, x, y, z)
    const auto largest = [&](int i) {
      const int j = (i + 1) % 3, k = (j + 1) % 3;
      const Scalar ti = elementary::sqrt(m(i, i) - m(j, j) - m(k, k) + one), si = half / ti;
      Vec4<Scalar> q;
      q[0] = (m(k, j) - m(j, k)) * si;
      q[1 + i] = half * ti;
      q[1 + j] = (m(j, i) + m(i, j)) * si;
      q[1 + k] = (m(k, i) + m(i, k)) * si;
      return q;
    };
    const Mask<Scalar> one_over_zero = m(1, 1) > m(0, 0);
    const Scalar d = select(one_over_zero, m(1, 1), m(0, 0));
    const Mask<Scalar> two = m(2, 2) > d, trace_positive = t > Scalar(0);
    const Vec4<Scalar> q0 = largest(0), q1 = largest(1), q2 = largest(2);
    for (int a = 0; a < 4; ++a)
      w[a] = select(trace_positive, w[a], select(two, q2[a], select(one_over_zero, q1[a], q0[a])));
    return Eigen::Quaternion<Scalar>(w[0], w[1], w[2], w[3]);
  }
}
}  // namespace detail

/// [B] Sec. 3 with the yaw weight: with the body z axes z = R e3 and z_c = R_c e3,
///   q_tilt = the shortest rotation taking z to z_c (in W),  q_red = q_tilt q      (same heading, tilt of R_c)
///   q_yaw = q_red^-1 q_c (a rotation about z_B by alpha),  q_c' = q_red (alpha w_y about z_B)
///   q_e = q^-1 q_c',  e = 2 sgn(q_e,w) q_e,xyz,  w_c = diag(k_r, k_p, k_y / w_y) e, clamped to max_rate.
/// So a small yaw error gets the gain k_y, and a large one is commanded only as a share w_y of itself while
/// the tilt is corrected at once. Inputs must be finite unit rotations (checked by the caller). Branch-free
/// (select), so it also steps lanes.
template <typename Scalar>
Px4AttitudeOutput<Scalar> px4_attitude_step(const Px4AttitudeParams<Scalar>& prm, const NoDeduce<Mat3<Scalar>>& R_WB_c,
                                            const NoDeduce<Mat3<Scalar>>& R_WB) noexcept {
  using Quat = Eigen::Quaternion<Scalar>;
  Px4AttitudeOutput<Scalar> o;
  const Quat q = detail::quaternion_of(R_WB), q_c = detail::quaternion_of(R_WB_c);
  const Vec3<Scalar> z = R_WB.col(2), z_c = R_WB_c.col(2);
  const Scalar c = z.dot(z_c);
  // half-angle form of the rotation from z to z_c: (1 + c, z x z_c) normalised (Eigen's coefficient order:
  // x, y, z, w); for opposite axes a turn about the body x axis
  const Vec3<Scalar> axis = z.cross(z_c), x = R_WB.col(0);
  const Vec4<Scalar> half_angle(axis.x(), axis.y(), axis.z(), Scalar(1) + c);
  const Vec4<Scalar> tilt = half_angle / elementary::sqrt(half_angle.squaredNorm());
  const Mask<Scalar> apart = c > Scalar(-1) + Constants<Scalar>::epsilon();
  Quat q_tilt;
  q_tilt.coeffs() << select(apart, tilt[0], x.x()), select(apart, tilt[1], x.y()), select(apart, tilt[2], x.z()),
      select(apart, tilt[3], Scalar(0));
  const Quat q_red = q_tilt * q;
  Quat q_yaw = q_red.conjugate() * q_c;  // about z_B of q_red
  const Mask<Scalar> flip = q_yaw.w() < Scalar(0);
  for (int a = 0; a < 4; ++a) q_yaw.coeffs()[a] = select(flip, -q_yaw.coeffs()[a], q_yaw.coeffs()[a]);
  const Scalar alpha = Scalar(2) * elementary::chosen::atan2(q_yaw.z(), q_yaw.w());
  const SinCos<Scalar> half = elementary::chosen::sincos(prm.yaw_weight * alpha / Scalar(2));
  o.q_c = q_red * Quat(half.cos, Scalar(0), Scalar(0), half.sin);
  const Quat q_e = q.conjugate() * o.q_c;
  o.e_att = select(q_e.w() < Scalar(0), Scalar(-2), Scalar(2)) * q_e.vec();
  Vec3<Scalar> k = prm.k_att;
  k.z() = select(prm.yaw_weight > Constants<Scalar>::epsilon(), k.z() / prm.yaw_weight, k.z());
  o.w_c_B = k.cwiseProduct(o.e_att).cwiseMax(-prm.max_rate_radps).cwiseMin(prm.max_rate_radps);
  return o;
}

/// Rate PID. PX4's rate gains act on a normalised torque in [-1, 1]; the DEVIATION is the scale that turns
/// it into N m for [P]'s vehicle: the torque of a full differential about hover (one rotor pair from hover
/// to idle and the other to twice hover thrust), l_b m g about x and y and k_tau m g / b about z
/// (px4_torque_scale()). With it, PX4's MC_ROLLRATE_P = 0.15 gives a rate-loop bandwidth of
/// 0.15 l_b m g / I_xx = 238 rad/s on [P]'s vehicle.
template <typename Scalar> struct Px4RateParams {
  Vec3<Scalar> k_p = Vec3<Scalar>(Scalar(0.15), Scalar(0.15), Scalar(0.2));  ///< [1/(rad/s)]: MC_*RATE_P
  Vec3<Scalar> k_i = Vec3<Scalar>(Scalar(0.2), Scalar(0.2), Scalar(0.1));    ///< [1/rad]: MC_*RATE_I
  Vec3<Scalar> k_d = Vec3<Scalar>(Scalar(0.003), Scalar(0.003), Scalar(0));  ///< [1/(rad/s^2)]: MC_*RATE_D
  Vec3<Scalar> integral_limit = Vec3<Scalar>::Constant(Scalar(0.3));         ///< [1]: MC_RR_INT_LIM, MC_PR_, MC_YR_
  Scalar derivative_cutoff_hz = Scalar(20);  ///< low-pass on dw/dt [Hz]: IMU_DGYRO_CUTOFF
  /// Normalised torque 1 in N m: px4_torque_scale() of [P] Table 1 (0.2250 x 0.18 x 9.81, 1.779e-7 x 0.18 x
  /// 9.81 / 2.9e-6).
  Vec3<Scalar> torque_scale_Nm = Vec3<Scalar>(Scalar(0.397305), Scalar(0.397305), Scalar(0.1083227));
};

/// The normalised-torque scale of Px4RateParams for a vehicle [N m].
template <typename Scalar> Vec3<Scalar> px4_torque_scale(const VehicleParams<Scalar>& v) noexcept {
  const Scalar weight = v.mass_kg * v.gravity_mps2;
  return {v.arm_m * weight, v.arm_m * weight, v.drag_coeff * weight / v.thrust_coeff};
}

template <typename Scalar> struct Px4RateState {
  Vec3<Scalar> integral = Vec3<Scalar>::Zero();       ///< integral term [normalised torque]
  Vec3<Scalar> w_prev_B = Vec3<Scalar>::Zero();       ///< previous measured rate [rad/s]
  Vec3<Scalar> dw_filtered_B = Vec3<Scalar>::Zero();  ///< low-passed dw/dt [rad/s^2]
  bool primed = false;
};

template <typename Scalar> struct Px4RateOutput {
  Vec3<Scalar> e_w = Vec3<Scalar>::Zero();    ///< w_c - w [rad/s]
  Vec3<Scalar> u = Vec3<Scalar>::Zero();      ///< normalised torque
  Vec3<Scalar> tau_B = Vec3<Scalar>::Zero();  ///< torque command [N m]
  Mask<Scalar> integral_limited = false;      ///< the integral is at its bound on an axis after this step
};

namespace detail {
/// px4_rate_step()'s arithmetic, on inputs the caller has checked: `next` from `st` (every member) and the
/// output; the finite_residue() of what the step checks. Branch-free (select), `primed` one value for a lane
/// group (lane_pair.hpp).
template <typename Scalar>
Scalar px4_rate_update(const Px4RateParams<Scalar>& prm, const Px4RateState<Scalar>& st, Px4RateState<Scalar>& next,
                       const Vec3<Scalar>& w_c_B, const Vec3<Scalar>& w_B,
                       const MixerSaturationOf<Mask<Scalar>>& saturated, Scalar dt_s,
                       Px4RateOutput<Scalar>& o) noexcept {
  using std::abs;
  next = st;
  o.e_w = w_c_B - w_B;
  const Vec3<Scalar> dw = st.primed ? ((w_B - st.w_prev_B) / dt_s).eval() : Vec3<Scalar>::Zero().eval();
  const Scalar alpha =
      elementary::chosen::one_minus_exp_neg(Scalar(2) * pi<Scalar>() * prm.derivative_cutoff_hz * dt_s);
  next.dw_filtered_B = st.dw_filtered_B + alpha * (dw - st.dw_filtered_B);
  next.w_prev_B = w_B;
  next.primed = true;
  o.u = prm.k_p.cwiseProduct(o.e_w) + st.integral - prm.k_d.cwiseProduct(next.dw_filtered_B);
  o.tau_B = prm.torque_scale_Nm.cwiseProduct(o.u);
  const Mask<Scalar> frozen[3] = {saturated.roll_pitch, saturated.roll_pitch, saturated.yaw};
  for (int i = 0; i < 3; ++i) {
    const Scalar v = st.integral[i] + prm.k_i[i] * o.e_w[i] * dt_s, lim = prm.integral_limit[i];
    next.integral[i] = select(frozen[i], st.integral[i], select(v > lim, lim, select(v < -lim, -lim, v)));
  }
  for (int i = 0; i < 3; ++i) o.integral_limited = o.integral_limited || abs(next.integral[i]) >= prm.integral_limit[i];
  return finite_residue(o.tau_B) + finite_residue(next.integral) + finite_residue(next.dw_filtered_B);
}
}  // namespace detail

/// u = k_p e + I - k_d LP(dw/dt), tau = diag(torque_scale) u; then I += k_i e dt, bounded by the integral
/// limit, except on the axes the mixer saturated at the previous step (roll/pitch together, yaw alone).
template <typename Scalar>
StepResult px4_rate_step(const Px4RateParams<Scalar>& prm, Px4RateState<Scalar>& st,
                         const NoDeduce<Vec3<Scalar>>& w_c_B, const NoDeduce<Vec3<Scalar>>& w_B,
                         const MixerSaturation& saturated, NoDeduce<Scalar> dt_s, Px4RateOutput<Scalar>& out) noexcept {
  if (!valid_dt(dt_s)) return StepResult::invalid_dt;
  if (!all_finite(w_c_B) || !all_finite(w_B)) return StepResult::invalid_input;
  Px4RateState<Scalar> next;
  Px4RateOutput<Scalar> o;
  if (!(detail::px4_rate_update(prm, st, next, w_c_B, w_B, saturated, dt_s, o) == Scalar(0)))
    return StepResult::invalid_input;
  st = next;
  out = o;
  return StepResult::ok;
}

}  // namespace bioquad
