#pragma once
/// @file vehicle.hpp
/// Vehicle parameters, [P] Table 1 (with docs/paper-notes.md E5, E6, C1, C2), and derived quantities computed once.

#include <bioquad/types.hpp>

namespace bioquad {

template <typename Scalar> struct VehicleParams {
  Scalar mass_kg = Scalar(0.18);         ///< m [kg], [P] Table 1
  Scalar gravity_mps2 = Scalar(9.81);    ///< g [m/s^2], [P] Table 1
  Scalar arm_m = Scalar(0.225);          ///< l_b [m], moment arm about x_B and y_B, [P] Eq. (4)
  Scalar thrust_coeff = Scalar(2.9e-6);  ///< b = k_omega [N s^2/rad^2]: T_i = b w_i^2, [P] Eq. (4)
  Scalar drag_coeff = Scalar(1.779e-7);  ///< k_tau [N m s^2/rad^2]: yaw torque per w_i^2, [P] Eq. (4)
  Vec3<Scalar> inertia_kgm2 = Vec3<Scalar>(Scalar(2.5e-4), Scalar(2.5e-4), Scalar(3.738e-4));  ///< diag(I) [kg m^2]
  Scalar rotor_inertia_kgm2 = Scalar(0);  ///< J_r for the gyroscopic torque G_a; [P] gives none: 0
  /// Rotor speed limits [rad/s]. DEVIATION: not in [P]. Hover is 390 rad/s; 700 rad/s gives a
  /// thrust-to-weight ratio of 3.2, typical of small agile quadrotors; idle 0 (rotors may stop).
  Scalar rotor_speed_min_radps = Scalar(0);
  Scalar rotor_speed_max_radps = Scalar(700);

  /// Rotor speed at which the four rotors hold the vehicle in hover [rad/s].
  Scalar hover_rotor_speed() const noexcept { return std::sqrt(mass_kg * gravity_mps2 / (Scalar(4) * thrust_coeff)); }
  template <typename Other> VehicleParams<Other> cast() const noexcept {
    return {Other(mass_kg),
            Other(gravity_mps2),
            Other(arm_m),
            Other(thrust_coeff),
            Other(drag_coeff),
            inertia_kgm2.template cast<Other>(),
            Other(rotor_inertia_kgm2),
            Other(rotor_speed_min_radps),
            Other(rotor_speed_max_radps)};
  }
};

}  // namespace bioquad
