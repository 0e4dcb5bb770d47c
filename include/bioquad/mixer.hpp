#pragma once
/// @file mixer.hpp
/// [P] Eq. (4): rotor speeds <-> collective thrust and body torques, with a saturation policy.

#include <bioquad/vehicle.hpp>

namespace bioquad {

/// Wrench produced by the rotors: collective thrust along +z_B and torque in B.
template <typename Scalar> struct Wrench {
  Scalar thrust_N = Scalar(0);
  Vec3<Scalar> tau_B = Vec3<Scalar>::Zero();
};

/// Derived once from VehicleParams (TinyMPC-style cache): the allocation matrix of Eq. (4), its inverse
/// and the squared speed limits.
template <typename Scalar> struct Mixer {
  Mat4<Scalar> allocation;          ///< [T, tau_x, tau_y, tau_z] = allocation * [w1^2 .. w4^2]
  Mat4<Scalar> allocation_inverse;
  Scalar speed_sq_min = Scalar(0);  ///< [rad^2/s^2]
  Scalar speed_sq_max = Scalar(0);

  /// DEVIATION from [P] Eq. (4): [P] writes l_b b (T_1 - ...) with T_i = b w_i^2 (b twice); we read
  /// tau_x = l_b b (w1^2 - w2^2 - w3^2 + w4^2), tau_y = l_b b (w1^2 + w2^2 - w3^2 - w4^2),
  /// tau_z = k_tau (w1^2 - w2^2 + w3^2 - w4^2), T = b sum w_i^2 (READING item 7).
  static Mixer make(const VehicleParams<Scalar>& v) noexcept {
    Mixer m;
    const Scalar b = v.thrust_coeff, lb = v.arm_m * v.thrust_coeff, k = v.drag_coeff;
    // [P] Eq. (4)
    m.allocation << b, b, b, b,   //
        lb, -lb, -lb, lb,         //
        lb, lb, -lb, -lb,         //
        k, -k, k, -k;
    // The rows are orthogonal: the inverse is the transpose scaled row by row (no general inversion).
    const Vec4<Scalar> row_sq(Scalar(4) * b * b, Scalar(4) * lb * lb, Scalar(4) * lb * lb, Scalar(4) * k * k);
    m.allocation_inverse = m.allocation.transpose() * row_sq.cwiseInverse().asDiagonal();
    m.speed_sq_min = v.rotor_speed_min_radps * v.rotor_speed_min_radps;
    m.speed_sq_max = v.rotor_speed_max_radps * v.rotor_speed_max_radps;
    return m;
  }

  /// [P] Eq. (4): the wrench the rotors produce at the given speeds [rad/s].
  Wrench<Scalar> wrench(const Vec4<Scalar>& rotor_speed_radps) const noexcept {
    const Vec4<Scalar> u = allocation * rotor_speed_radps.cwiseAbs2();
    return {u[0], u.template tail<3>()};
  }
};

/// Which parts of a command the saturation policy had to give up.
struct MixerSaturation {
  bool yaw = false;          ///< yaw torque reduced
  bool thrust = false;       ///< collective thrust moved
  bool roll_pitch = false;   ///< roll and pitch torques scaled down together
  bool any() const noexcept { return yaw || thrust || roll_pitch; }
};

template <typename Scalar> struct MixerOutput {
  Vec4<Scalar> rotor_speed_radps = Vec4<Scalar>::Zero();
  Wrench<Scalar> achieved;  ///< what the rotors produce at rotor_speed_radps (Eq. (4) forward)
  MixerSaturation saturation;
};

/// Inverse of [P] Eq. (4) with rotor limits. DEVIATION: [P] has no rotor limits. Policy, in order of
/// priority (what is kept longest): roll and pitch torque, then collective thrust, then yaw torque.
///  1. Roll/pitch: if their spread of w^2 exceeds the limits' span, scale tau_x, tau_y down together
///     (direction kept).
///  2. Thrust: move the collective w^2 to the nearest value that fits the roll/pitch spread.
///  3. Yaw: add the largest fraction k in [0, 1] of the yaw command that keeps every rotor in range.
/// So yaw gives way first, then thrust, then roll/pitch: tilt control keeps the vehicle flyable.
template <typename Scalar>
MixerOutput<Scalar> mix(const Mixer<Scalar>& m, const Wrench<Scalar>& cmd) noexcept {
  MixerOutput<Scalar> out;
  const Scalar lo = m.speed_sq_min, hi = m.speed_sq_max, span = hi - lo;
  const Vec4<Scalar> per_thrust = m.allocation_inverse.col(0);  // equal entries 1/(4b)
  Vec4<Scalar> rp = m.allocation_inverse.col(1) * cmd.tau_B.x() + m.allocation_inverse.col(2) * cmd.tau_B.y();
  const Vec4<Scalar> yaw = m.allocation_inverse.col(3) * cmd.tau_B.z();
  Scalar collective = per_thrust[0] * cmd.thrust_N;

  const Scalar spread = rp.maxCoeff() - rp.minCoeff();
  if (spread > span) {
    rp *= span / spread;
    out.saturation.roll_pitch = true;
  }
  const Scalar c_lo = lo - rp.minCoeff(), c_hi = hi - rp.maxCoeff();
  const Scalar c = collective < c_lo ? c_lo : (collective > c_hi ? c_hi : collective);
  out.saturation.thrust = c != collective;
  collective = c;

  Vec4<Scalar> base = rp.array() + collective;
  Scalar k = Scalar(1);
  for (int i = 0; i < 4; ++i) {
    if (yaw[i] > Scalar(0) && base[i] + yaw[i] > hi) k = std::min(k, (hi - base[i]) / yaw[i]);
    if (yaw[i] < Scalar(0) && base[i] + yaw[i] < lo) k = std::min(k, (lo - base[i]) / yaw[i]);
  }
  k = k < Scalar(0) ? Scalar(0) : k;
  out.saturation.yaw = k < Scalar(1);
  const Vec4<Scalar> speed_sq = (base + k * yaw).cwiseMax(lo).cwiseMin(hi);  // clamp only rounding
  out.rotor_speed_radps = speed_sq.cwiseSqrt();
  out.achieved = m.wrench(out.rotor_speed_radps);
  return out;
}

}  // namespace bioquad
