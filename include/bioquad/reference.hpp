#pragma once
/// @file reference.hpp
/// Reference trajectories: position with analytic first and second derivatives, and yaw.

#include <bioquad/elementary.hpp>
#include <bioquad/types.hpp>

namespace bioquad {

/// What the position loop needs from a reference at one instant.
template <typename Scalar> struct ReferenceSample {
  Vec3<Scalar> p_W = Vec3<Scalar>::Zero();  ///< P_d [m]
  Vec3<Scalar> v_W = Vec3<Scalar>::Zero();  ///< dP_d/dt [m/s], [P] Eq. (9)
  Vec3<Scalar> a_W = Vec3<Scalar>::Zero();  ///< d^2P_d/dt^2 [m/s^2], [P] Eq. (10)-(11)
  Scalar psi = Scalar(0);                   ///< psi_d [rad]
  bool finite() const noexcept {
    return finite_residue(p_W) + finite_residue(v_W) + finite_residue(a_W) + finite_residue(psi) == Scalar(0);
  }
};

/// Interface for references chosen at run time. No virtual destructor on purpose: references are never
/// deleted through this base, and a deleting destructor would pull operator delete into firmware builds.
template <typename Scalar> class Reference {
 public:
  virtual ReferenceSample<Scalar> sample(Scalar t_s) const noexcept = 0;

 protected:
  Reference() = default;
  Reference(const Reference&) = default;
  Reference& operator=(const Reference&) = default;
  ~Reference() = default;
};

/// [P] Sec. 4.1: x = r sin(w t), y = r sin(w t + pi/2), z = z0 + c t, psi = psi_d (constant).
template <typename Scalar> class Helix final : public Reference<Scalar> {
 public:
  Scalar radius_m = Scalar(8);
  Scalar angular_rate_radps = Scalar(0.1);
  /// Altitude at t = 0 [m]. [P] Sec. 4.1 writes z_d = -8 + 0.2 t and starts the vehicle at z = -8: in
  /// this z-up world frame the helix starts 8 m below the origin and climbs (Fig. 2's "spiral ascent",
  /// docs/paper-notes.md F1); nothing here is a ground plane, so a negative z is a valid altitude.
  Scalar z0_m = Scalar(-8);
  Scalar climb_rate_mps = Scalar(0.2);
  Scalar psi_rad = Scalar(0);

  /// With bioquad's own elementary functions (elementary::use_own, paper-notes C19): sin(a + pi/2) = cos(a)
  /// and cos(a + pi/2) = -sin(a), one sincos of a for all six; otherwise the C library's of a and a + pi/2.
  ReferenceSample<Scalar> sample(Scalar t_s) const noexcept override {
    const Scalar w = angular_rate_radps, r = radius_m, a = w * t_s;
    ReferenceSample<Scalar> s;
    if constexpr (elementary::use_own<Scalar>) {
      const SinCos<Scalar> sc = elementary::sincos(a);
      s.p_W = {r * sc.sin, r * sc.cos, z0_m + climb_rate_mps * t_s};
      s.v_W = {r * w * sc.cos, -(r * w * sc.sin), climb_rate_mps};
      s.a_W = {-r * w * w * sc.sin, -r * w * w * sc.cos, Scalar(0)};
    } else {
      using std::cos;
      using std::sin;
      const Scalar half_pi = pi<Scalar>() / Scalar(2);
      s.p_W = {r * sin(a), r * sin(a + half_pi), z0_m + climb_rate_mps * t_s};
      s.v_W = {r * w * cos(a), r * w * cos(a + half_pi), climb_rate_mps};
      s.a_W = {-r * w * w * sin(a), -r * w * w * sin(a + half_pi), Scalar(0)};
    }
    s.psi = psi_rad;
    return s;
  }
};

/// Hold a point (hover) with a fixed yaw.
template <typename Scalar> class Hover final : public Reference<Scalar> {
 public:
  Vec3<Scalar> p_W = Vec3<Scalar>::Zero();
  Scalar psi_rad = Scalar(0);
  ReferenceSample<Scalar> sample(Scalar) const noexcept override {
    ReferenceSample<Scalar> s;
    s.p_W = p_W;
    s.psi = psi_rad;
    return s;
  }
};

}  // namespace bioquad
