#pragma once
/// @file thrust_vector.hpp
/// From a commanded acceleration to a thrust vector and an attitude command on SO(3), for the laws that
/// take a rotation (geometric_control.hpp, px4_control.hpp). [P]'s own map to Euler angles is
/// acceleration_to_attitude() in position_control.hpp. Frames: see types.hpp (W z up, thrust along +z_B).

#include <bioquad/elementary.hpp>
#include <bioquad/types.hpp>

namespace bioquad {

/// Limits on the commanded specific thrust f = a_c + g e3 (the same choices as [P]'s map, paper-notes C4, C5).
template <typename Scalar> struct ThrustVectorLimits {
  /// Largest angle between f and the world z axis [rad]. DEVIATION: neither Lee et al. nor [P] limit it.
  Scalar max_tilt_rad = Scalar(1.0471975511965976);  // 60 deg, as PositionParams::max_tilt_rad
  /// Least vertical specific thrust f_z [m/s^2]: rotors cannot pull down (paper-notes C5).
  Scalar min_vertical_accel_mps2 = Scalar(0.981);
};

template <typename Scalar> struct ThrustVector {
  Vec3<Scalar> f_W = Vec3<Scalar>::Zero();  ///< specific thrust after the limits [m/s^2]
  Mask<Scalar> tilt_limited = false;
};

/// f = a_c + g e3, its z component raised to the minimum, its horizontal part shortened (direction kept) so
/// that the tilt stays within the limit: the vertical acceleration has priority, as in [P]'s exact map.
/// Branch-free (select), so it also steps lanes (lane.hpp).
template <typename Scalar>
ThrustVector<Scalar> limit_thrust_vector(const ThrustVectorLimits<Scalar>& lim, const Vec3<Scalar>& a_c_W,
                                         NoDeduce<Scalar> gravity_mps2) noexcept {
  ThrustVector<Scalar> t;
  t.f_W = a_c_W + Vec3<Scalar>(Scalar(0), Scalar(0), gravity_mps2);
  t.f_W.z() = select(t.f_W.z() < lim.min_vertical_accel_mps2, lim.min_vertical_accel_mps2, t.f_W.z());
  const Scalar horiz = elementary::sqrt(t.f_W.x() * t.f_W.x() + t.f_W.y() * t.f_W.y());
  Scalar tan_max_tilt;
  if constexpr (elementary::use_own<Scalar>) {
    const SinCos<Scalar> tilt = elementary::chosen::sincos(lim.max_tilt_rad);
    tan_max_tilt = tilt.sin / tilt.cos;
  } else {
    using std::tan;
    tan_max_tilt = tan(lim.max_tilt_rad);
  }
  const Scalar horiz_max = t.f_W.z() * tan_max_tilt;
  t.tilt_limited = horiz > horiz_max;
  t.f_W.x() = select(t.tilt_limited, t.f_W.x() * (horiz_max / horiz), t.f_W.x());
  t.f_W.y() = select(t.tilt_limited, t.f_W.y() * (horiz_max / horiz), t.f_W.y());
  return t;
}

namespace detail {
/// v / |v|: Eigen's normalized() for v != 0 (the same operations), without its branch for v = 0, which
/// does not vectorise over lanes; v must be non-zero.
template <typename Scalar> Vec3<Scalar> normalized(const Vec3<Scalar>& v) noexcept {
  return v / elementary::sqrt(v.squaredNorm());
}
}  // namespace detail

/// The attitude R_WB_c whose body z axis is `f_W` normalised and whose body x axis is the projection of
/// the heading b1d = (cos psi, sin psi, 0) on the plane normal to it: Lee, Leok and McClamroch 2010,
/// Sec. IV-A (b3c, b1c = -b3c x (b3c x b1d) / |b3c x b1d|, b2c = b3c x b1c). `f_W` must be finite and
/// non-zero and not parallel to b1d; the thrust-vector limits of the cascade keep its z component >= a
/// positive minimum, so it never is.
template <typename Scalar>
Mat3<Scalar> attitude_from_thrust_vector(const Vec3<Scalar>& f_W, NoDeduce<Scalar> psi) noexcept {
  const Vec3<Scalar> b3 = detail::normalized(f_W);
  const SinCos<Scalar> heading = elementary::chosen::sincos(psi);
  const Vec3<Scalar> b1d(heading.cos, heading.sin, Scalar(0));
  const Vec3<Scalar> b2 = detail::normalized(b3.cross(b1d));
  Mat3<Scalar> R;
  R.col(0) = b2.cross(b3);  // = -b3 x (b3 x b1d) / |b3 x b1d|
  R.col(1) = b2;
  R.col(2) = b3;
  return R;
}

}  // namespace bioquad
