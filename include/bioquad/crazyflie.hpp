#pragma once
/// @file crazyflie.hpp
/// The Crazyflie 2.1 (Bitcraze AB) as a bioquad vehicle: each identified value once, with its source and
/// unit, and the VehicleParams, rotor lag and drag derived from them (docs/crazyflie.md).
///
/// Sources:
///  [CF]  Bitcraze, crazyflie-firmware, commit 2a18fc299d7b48cf094d26c38a79f33dec64b5d7,
///        src/platform/interface/platform_defaults_cf2.h (and the headers named below): the defaults its own
///        controllers and power distribution fly with on a Crazyflie 2.x with the 2.1+ propellers (Kconfig's default
///        platform setup, CONFIG_CRAZYFLIE_21_PLUS, with battery thrust compensation on).
///  [JF]  J. Förster, "System Identification of the Crazyflie 2.0 Nano Quadrocopter", Bachelor thesis,
///        Institute for Dynamic Systems and Control, ETH Zurich, 2015: moments of inertia (also in [CF]'s
///        controller_lee.c, which cites it) and the linear drag matrix.
///  [RS]  The Crazyflie 2 model of the RotorS simulator (F. Furrer, M. Burri, M. Achtelik and R. Siegwart,
///        "RotorS - A Modular Gazebo MAV Simulator Framework", in Robot Operating System (ROS), Studies in
///        Computational Intelligence 625, Springer, 2016), rotors_description/urdf/crazyflie2.xacro, which
///        attributes its rotor constants to [JF]: the thrust constant and the motor time constants.
///
/// The Crazyflie's motors M1..M4 sit front-right, rear-right, rear-left, front-left, M1 and M3 spinning
/// counter-clockwise seen from above; bioquad's rotors 1..4 (types.hpp) sit rear-left, rear-right,
/// front-right, front-left with 1 and 3 clockwise. The two frames are mirror images in spin: no renumbering
/// of rotors maps one onto the other, so the firmware's motor forces reach bioquad's plant as the wrench
/// they produce (docs/crazyflie.md).

#include <bioquad/aero.hpp>
#include <bioquad/vehicle.hpp>

namespace bioquad {

/// The identified values, in the units of the source (SI), each once.
struct CrazyflieFacts {
  static constexpr double mass_kg = 0.029;                 ///< [CF] CF_MASS [kg]
  static constexpr double arm_length_m = 0.046;            ///< [CF] ARM_LENGTH, centre to rotor axis [m]
  static constexpr double inertia_xx_kgm2 = 16.571710e-6;  ///< [JF] I_xx [kg m^2]
  static constexpr double inertia_yy_kgm2 = 16.655602e-6;  ///< [JF] I_yy [kg m^2]
  static constexpr double inertia_zz_kgm2 = 29.261652e-6;  ///< [JF] I_zz [kg m^2]
  static constexpr double thrust_max_N = 0.12;             ///< [CF] THRUST_MAX, per motor [N]
  /// [CF] THRUST_MIN, per motor [N]: the firmware's motor driver stops a motor commanded below it.
  static constexpr double thrust_min_N = 0.012817578393224994;
  static constexpr double thrust_to_torque_m = 0.0069928948992470565;  ///< [CF] THRUST2TORQUE [m]
  static constexpr double thrust_constant_Ns2 = 1.28192e-8;            ///< [RS] motor_constant [N s^2/rad^2]
  /// [RS] time_constant_up [s] (time_constant_down is 0.025 s: bioquad's lag is one first-order constant,
  /// docs/crazyflie.md says which one and why).
  static constexpr double motor_time_constant_s = 0.0125;
  /// [JF] the diagonal of the linear drag matrix K [kg/rad]: F_drag,B = K (sum_i w_i) v_B.
  static constexpr double drag_xy_kg_per_rad = 10.2506e-7;
  static constexpr double drag_z_kg_per_rad = 7.5530e-7;
  static constexpr double gravity_mps2 = 9.81;        ///< [CF] physicalConstants.h GRAVITY_MAGNITUDE [m/s^2]
  static constexpr double stabilizer_rate_hz = 1000;  ///< [CF] stabilizer_types.h RATE_MAIN_LOOP, the tick [Hz]
  static constexpr double attitude_rate_hz = 500;     ///< [CF] stabilizer_types.h ATTITUDE_RATE [Hz]
  static constexpr double position_rate_hz = 100;     ///< [CF] stabilizer_types.h POSITION_RATE [Hz]
};

/// The Crazyflie 2.1 as bioquad's plant, [P] Eq. (4) with the values above:
///  - the rotor arm about x_B and y_B is ARM_LENGTH / sqrt(2) (an X frame; [CF]'s power distribution uses
///    the same 0.707106781 ARM_LENGTH);
///  - b is [RS]'s thrust constant; the top rotor speed is where b w^2 = THRUST_MAX, so the rotors give the
///    firmware's thrust range, whatever b sets the speed scale to;
///  - k_tau = THRUST2TORQUE b: the yaw torque per unit thrust of [CF]'s power distribution;
///  - the rotors may stop (lowest speed 0), as the firmware's motors do below THRUST_MIN.
template <typename Scalar> VehicleParams<Scalar> crazyflie_vehicle() noexcept {
  using F = CrazyflieFacts;
  VehicleParams<Scalar> v;
  v.mass_kg = Scalar(F::mass_kg);
  v.gravity_mps2 = Scalar(F::gravity_mps2);
  v.arm_m = Scalar(F::arm_length_m * 0.70710678118654752);
  v.thrust_coeff = Scalar(F::thrust_constant_Ns2);
  v.drag_coeff = Scalar(F::thrust_to_torque_m * F::thrust_constant_Ns2);
  v.inertia_kgm2 = Vec3<Scalar>(Scalar(F::inertia_xx_kgm2), Scalar(F::inertia_yy_kgm2), Scalar(F::inertia_zz_kgm2));
  v.rotor_inertia_kgm2 = Scalar(0);  // none identified: the gyroscopic torque is left out, as in [RS]
  v.rotor_speed_min_radps = Scalar(0);
  v.rotor_speed_max_radps = Scalar(std::sqrt(F::thrust_max_N / F::thrust_constant_Ns2));
  return v;
}

/// [JF]'s linear drag as aero.hpp's rotor drag: K (sum_i w_i) at the hover rotor speed of
/// crazyflie_vehicle(), i.e. K 4 w_hover [N s/m]; aero.hpp scales it with T / m g, which [JF]'s sum of
/// rotor speeds grows as the square root of (DEVIATION C16's thrust scaling, kept for every vehicle).
template <typename Scalar> AeroParams<Scalar> crazyflie_drag() noexcept {
  using F = CrazyflieFacts;
  const double w_hover = crazyflie_vehicle<double>().hover_rotor_speed();
  AeroParams<Scalar> a;
  a.rotor_drag_xy_Nspm = Scalar(F::drag_xy_kg_per_rad * 4 * w_hover);
  a.rotor_drag_z_Nspm = Scalar(F::drag_z_kg_per_rad * 4 * w_hover);
  a.body_drag_kgpm = Scalar(0);
  return a;
}

}  // namespace bioquad
