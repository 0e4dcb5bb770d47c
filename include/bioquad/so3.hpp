#pragma once
/// @file so3.hpp
/// Small SO(3) helpers shared by the rotation-based laws (geometric_control.hpp, px4_control.hpp):
/// the hat and vee maps.
/// Frames: see types.hpp (W z up, B z along the thrust).

#include <bioquad/elementary.hpp>
#include <bioquad/types.hpp>

namespace bioquad {

/// hat(a) b = a x b.
template <typename Scalar> Mat3<Scalar> hat(const Vec3<Scalar>& a) noexcept {
  Mat3<Scalar> m;
  m << Scalar(0), -a.z(), a.y(),  //
      a.z(), Scalar(0), -a.x(),   //
      -a.y(), a.x(), Scalar(0);
  return m;
}

/// vee(hat(a)) = a. Reads the skew-symmetric part only: vee(M) = vee((M - M^T) / 2).
template <typename Scalar> Vec3<Scalar> vee(const Mat3<Scalar>& m) noexcept {
  return {(m(2, 1) - m(1, 2)) / Scalar(2), (m(0, 2) - m(2, 0)) / Scalar(2), (m(1, 0) - m(0, 1)) / Scalar(2)};
}

/// ZYX Euler angles (phi, theta, psi) of R_WB = Rz(psi) Ry(theta) Rx(phi) ([P] Eq. (2), types.hpp), with
/// theta in [-pi/2, pi/2]: the inverse of rotation_W_B() away from the singularity.
template <typename Scalar> Vec3<Scalar> euler_from_rotation(const Mat3<Scalar>& R) noexcept {
  using std::asin;
  const Scalar s = select(R(2, 0) > Scalar(1), Scalar(1), select(R(2, 0) < Scalar(-1), Scalar(-1), R(2, 0)));
  return {elementary::chosen::atan2(R(2, 1), R(2, 2)), -asin(s), elementary::chosen::atan2(R(1, 0), R(0, 0))};
}

}  // namespace bioquad
