#pragma once
/// @file types.hpp
/// Fixed-size Eigen aliases, precision-dependent constants and the result code of every step function.
///
/// Conventions, stated once for the whole library (see docs/paper-notes.md, "Frames"):
///  - World frame W: inertial, z **up** ([P] Eq. (1), docs/paper-notes.md F1), gravity is -g e3.
///  - Body frame B: x forward, y left, z up (thrust along +z_B), origin at the centre of mass.
///  - Attitude: ZYX Euler angles (phi roll, theta pitch, psi yaw), R_WB = Rz(psi) Ry(theta) Rx(phi), [P] Eq. (2).
///  - Angular velocity w_B = [p q r] is expressed in B; Euler rates = R_Theta(phi, theta) w_B, [P] Eq. (3).
///  - Rotors ([P] Eq. (4)): 1 rear-left (-x,+y), 2 rear-right (-x,-y), 3 front-right (+x,-y),
///    4 front-left (+x,+y); rotors 1 and 3 spin clockwise seen from above (their drag gives +z_B torque),
///    2 and 4 counter-clockwise.
///  - Units: SI and radians everywhere; time steps are `dt_s`.
///  - Names carry the frame: p_W, v_W, w_B, tau_B, R_WB.

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross()
#include <cmath>
#include <limits>
#include <type_traits>

namespace bioquad {

template <typename Scalar> using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
template <typename Scalar> using Vec4 = Eigen::Matrix<Scalar, 4, 1>;
template <typename Scalar> using Mat3 = Eigen::Matrix<Scalar, 3, 3>;
template <typename Scalar> using Mat4 = Eigen::Matrix<Scalar, 4, 4>;

/// Blocks template deduction on an argument, so Eigen expressions (e.g. Vec3::Zero()) can be passed where
/// the Scalar is already fixed by another argument.
template <typename T> struct Identity { using type = T; };
template <typename T> using NoDeduce = typename Identity<T>::type;

/// Precision-dependent tolerances (Sophus-style specialisation).
template <typename Scalar> struct Constants;
template <> struct Constants<double> {
  static constexpr double epsilon() noexcept { return 1e-12; }
  /// |cos(theta)| below this is treated as the Euler-angle singularity.
  static constexpr double singularity_cos() noexcept { return 1e-6; }
};
template <> struct Constants<float> {
  static constexpr float epsilon() noexcept { return 1e-6f; }
  static constexpr float singularity_cos() noexcept { return 1e-3f; }
};

/// The type of a comparison of two Scalars: bool for float and double; a mask of lanes for lane.hpp's
/// Lane (one boolean per drone). A law keeps a per-drone flag as Mask<Scalar>.
template <typename Scalar> struct MaskOf { using type = bool; };
template <typename Scalar> using Mask = typename MaskOf<Scalar>::type;

/// c ? a : b. For float and double exactly the ternary; lane.hpp's overload selects lane by lane. The laws
/// use it where a value depends on a comparison, so that they compile for lanes.
template <typename Scalar, std::enable_if_t<std::is_arithmetic_v<Scalar>, int> = 0>
constexpr Scalar select(bool c, Scalar a, NoDeduce<Scalar> b) noexcept {
  return c ? a : b;
}
/// Whether c holds (for a mask of lanes: in any lane; in every lane).
constexpr bool any(bool c) noexcept { return c; }
constexpr bool all(bool c) noexcept { return c; }
/// if (c) dst = value. lane.hpp's overload assigns in the lanes where c holds. (The laws keep their plain
/// branches for float and double, the firmware's code, and use this on lanes.)
template <typename Dst, typename Src> void assign_if(bool c, Dst& dst, const Src& value) noexcept {
  if (c) dst = value;
}

template <typename Scalar> constexpr Scalar pi() noexcept { return Scalar(3.14159265358979323846); }

/// Outcome of every step function. Anything but `ok` leaves the caller's state exactly as it was.
enum class StepResult {
  ok,
  invalid_dt,     ///< dt_s is zero, negative or non-finite
  invalid_input,  ///< a measurement, reference or input is NaN or Inf
};

/// The sum of x - x over the coefficients: 0 when every coefficient is finite, NaN otherwise (x - x is 0 for
/// a finite x and NaN for NaN and Inf, and NaN propagates through +). Residues of several values add up to
/// one residue, so one comparison tests them all: the step functions check every value they check with a
/// single branch this way.
template <typename Derived> typename Derived::Scalar finite_residue(const Eigen::MatrixBase<Derived>& m) noexcept {
  using Scalar = typename Derived::Scalar;
  const typename Eigen::internal::nested_eval<Derived, 1>::type v(m.derived());
  Scalar nan_if_not_finite = Scalar(0);
  for (Eigen::Index j = 0; j < v.cols(); ++j)
    for (Eigen::Index i = 0; i < v.rows(); ++i) {
      const Scalar x = v.coeff(i, j);
      nan_if_not_finite += x - x;
    }
  return nan_if_not_finite;
}
/// The same for one scalar: 0 when x is finite, NaN otherwise.
template <typename Scalar, std::enable_if_t<std::is_floating_point_v<Scalar>, int> = 0>
Scalar finite_residue(Scalar x) noexcept {
  return x - x;
}

/// Every coefficient finite (no NaN, no Inf): finite_residue() is 0. The same answer as Eigen's allFinite(),
/// as one branch-free pass the compiler inlines (allFinite's comparison unroller was an out-of-line call on
/// every check, 13 % of a cascade step on the host).
template <typename Derived> bool all_finite(const Eigen::MatrixBase<Derived>& m) noexcept {
  return finite_residue(m) == typename Derived::Scalar(0);
}
template <typename Scalar> bool valid_dt(Scalar dt_s) noexcept { return std::isfinite(dt_s) && dt_s > Scalar(0); }

/// Sign with sgn(0) = 0, element-wise; [P] Eq. (18)-(19).
template <typename Scalar> Vec3<Scalar> sgn(const Vec3<Scalar>& v) noexcept {
  return v.unaryExpr([](Scalar x) { return Scalar((Scalar(0) < x) - (x < Scalar(0))); });
}

/// Wrap an angle to (-pi, pi].
template <typename Scalar> Scalar wrap_pi(Scalar a) noexcept {
  const Scalar two_pi = Scalar(2) * pi<Scalar>();
  const Scalar shifted = a + pi<Scalar>();
  // fmod(s, 2 pi) is s itself for s in (0, 2 pi): the common case skips the call (35 instructions of fmodf
  // on a Cortex-M4, docs/firmware.md) with the same result, bit for bit.
  a = shifted > Scalar(0) && shifted < two_pi ? shifted : std::fmod(shifted, two_pi);
  if (a <= Scalar(0)) a += two_pi;
  return a - pi<Scalar>();
}

}  // namespace bioquad
