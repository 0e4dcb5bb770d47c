#pragma once
/// @file rotation.hpp
/// Attitude kinematics: [P] Eq. (2) (corrected) and Eq. (3). Frames: see types.hpp.

#include <bioquad/elementary.hpp>
#include <bioquad/types.hpp>

namespace bioquad {

/// ZYX Euler angles [rad]: roll phi, pitch theta, yaw psi.
template <typename Scalar> struct Euler {
  Scalar phi = Scalar(0);
  Scalar theta = Scalar(0);
  Scalar psi = Scalar(0);
  static Euler from(const Vec3<Scalar>& v) noexcept { return {v.x(), v.y(), v.z()}; }
  Vec3<Scalar> vec() const noexcept { return {phi, theta, psi}; }
};

/// sin and cos of the three Euler angles, each computed once: the plant derivative needs them for both
/// R_WB e3 and R_Theta (Eq. (2), (3)). One sincos per angle (elementary.hpp's choice, paper-notes C19).
template <typename Scalar> struct EulerTrig {
  Scalar cf, sf, ct, st, cp, sp;  ///< cos/sin of phi, theta, psi
  static EulerTrig of(const Euler<Scalar>& e) noexcept {
    const SinCos<Scalar> f = elementary::chosen::sincos(e.phi), t = elementary::chosen::sincos(e.theta),
                         p = elementary::chosen::sincos(e.psi);
    return {f.cos, f.sin, t.cos, t.sin, p.cos, p.sin};
  }
  /// phi and theta only (psi's entries 1 and 0): for R_Theta and its inverse, which do not depend on psi.
  static EulerTrig of(Scalar phi, Scalar theta) noexcept {
    const SinCos<Scalar> f = elementary::chosen::sincos(phi), t = elementary::chosen::sincos(theta);
    return {f.cos, f.sin, t.cos, t.sin, Scalar(1), Scalar(0)};
  }
};

/// [P] Eq. (2): R_WB = Rz(psi) Ry(theta) Rx(phi), maps body-frame vectors to the world frame.
/// DEVIATION from [P]: entry (1,2) is s(phi) s(theta) c(psi) - c(phi) s(psi); [P] drops the c(psi)
/// factor (docs/paper-notes.md, E4), which makes the printed matrix non-orthogonal.
template <typename Scalar> Mat3<Scalar> rotation_W_B(const EulerTrig<Scalar>& t) noexcept {
  const Scalar cf = t.cf, sf = t.sf, ct = t.ct, st = t.st, cp = t.cp, sp = t.sp;
  Mat3<Scalar> R;
  R << ct * cp, sf * st * cp - cf * sp, sf * sp + cf * st * cp,  //
      ct * sp, cf * cp + sf * st * sp, cf * st * sp - cp * sf,   //
      -st, sf * ct, cf * ct;
  return R;
}
template <typename Scalar> Mat3<Scalar> rotation_W_B(const Euler<Scalar>& e) noexcept {
  return rotation_W_B(EulerTrig<Scalar>::of(e));
}

/// Third column of R_WB (thrust direction in W), without forming the whole matrix.
template <typename Scalar> Vec3<Scalar> thrust_axis_W(const EulerTrig<Scalar>& t) noexcept {
  const Scalar cf = t.cf, sf = t.sf, st = t.st, ct = t.ct, cp = t.cp, sp = t.sp;
  return {sf * sp + cf * st * cp, cf * st * sp - cp * sf, cf * ct};
}
template <typename Scalar> Vec3<Scalar> thrust_axis_W(const Euler<Scalar>& e) noexcept {
  return thrust_axis_W(EulerTrig<Scalar>::of(e));
}

/// True where the ZYX parametrisation is singular (|theta| = pi/2): R_Theta, Eq. (3), is unbounded there.
template <typename Scalar> bool euler_singular(Scalar theta) noexcept {
  return !(std::abs(elementary::chosen::sincos(theta).cos) > Constants<Scalar>::singularity_cos());
}

/// [P] Eq. (3): Euler-angle rates = R_Theta(phi, theta) w_B. Undefined at |theta| = pi/2 (see euler_singular).
/// With bioquad's own elementary functions (elementary::use_own, paper-notes C19), tan(theta) = sin(theta) /
/// cos(theta) from the sines and cosines at hand, with the one division by cos(theta) shared by the four
/// entries that need it (the same values as std::tan up to rounding). Otherwise std::tan(theta) of `theta`
/// itself and two divisions, the C library's arithmetic bit for bit.
template <typename Scalar> Mat3<Scalar> euler_rate_matrix(const EulerTrig<Scalar>& t, Scalar theta) noexcept {
  const Scalar cf = t.cf, sf = t.sf, ct = t.ct;
  Scalar tt, sf_ct, cf_ct;  // tan(theta), sin(phi) / cos(theta), cos(phi) / cos(theta)
  if constexpr (elementary::use_own<Scalar>) {
    (void)theta;
    const Scalar sec = Scalar(1) / ct;
    tt = t.st * sec;
    sf_ct = sf * sec;
    cf_ct = cf * sec;
  } else {
    tt = std::tan(theta);
    sf_ct = sf / ct;
    cf_ct = cf / ct;
  }
  Mat3<Scalar> M;
  M << Scalar(1), sf * tt, cf * tt,  //
      Scalar(0), cf, -sf,            //
      Scalar(0), sf_ct, cf_ct;
  return M;
}
template <typename Scalar> Mat3<Scalar> euler_rate_matrix(Scalar phi, Scalar theta) noexcept {
  return euler_rate_matrix(EulerTrig<Scalar>::of(phi, theta), theta);
}

/// Inverse of [P] Eq. (3): w_B = R_Theta^-1 Euler rates. Defined for every angle (no division).
template <typename Scalar> Mat3<Scalar> euler_rate_matrix_inverse(const EulerTrig<Scalar>& t) noexcept {
  const Scalar cf = t.cf, sf = t.sf, ct = t.ct, st = t.st;
  Mat3<Scalar> M;
  M << Scalar(1), Scalar(0), -st,  //
      Scalar(0), cf, sf * ct,      //
      Scalar(0), -sf, cf * ct;
  return M;
}
template <typename Scalar> Mat3<Scalar> euler_rate_matrix_inverse(Scalar phi, Scalar theta) noexcept {
  return euler_rate_matrix_inverse(EulerTrig<Scalar>::of(phi, theta));
}

}  // namespace bioquad
