#pragma once
/// @file crazyflie_scenario.hpp
/// The Crazyflie 2.1 in the simulator (docs/crazyflie.md): the `crazyflie` preset (the vehicle of
/// bioquad/crazyflie.hpp at the firmware's loop rates, its motor lag and drag, bioquad's gains carried over
/// from [P]'s vehicle by one rule) and the built-in Crazyflie scenarios, [P]'s scaled to its envelope.

#include <bioquad/sim/scenario.hpp>

#include <string>
#include <string_view>
#include <vector>

namespace bioquad::sim {

/// Thrust-to-weight ratio: the four rotors at their top speed over m g.
double thrust_to_weight(const VehicleParams<double>& v) noexcept;

/// The rule that carries [P]'s scenarios to the Crazyflie (docs/crazyflie.md, "Scenarios"): lengths scale
/// by `length` ([P]'s 8 m helix radius to 1 m), accelerations by `accel`, the ratio of the two vehicles'
/// acceleration margins above hover, (T/W - 1) g; times then scale by sqrt(length / accel) and velocities
/// by length / time, so every acceleration of the reference is the same share of what the vehicle can add
/// to hover. Forces (the disturbance staircase) scale by mass times acceleration.
struct CrazyflieScaling {
  double length = 0;  ///< [m/m]
  double accel = 0;   ///< [(m/s^2)/(m/s^2)]
  double time = 0;    ///< [s/s]
  double force = 0;   ///< [N/N]
};
CrazyflieScaling crazyflie_scaling();

/// The rule that carries [P]'s gains to the Crazyflie (docs/crazyflie.md, "Gains"): every gain keeps its
/// time constants (a gain in 1/s, 1/s^2, rad/s, Hz, m, m/s is unchanged), and every gain that carries the
/// vehicle's mass or inertia in its unit (schema_tables.hpp) scales with it: a force (N, N/m, N s/m, kg) by
/// m_to / m_from, a torque (N m, N m/rad, N m s/rad, kg m^2) by I_to / I_from per axis (a scalar torque by
/// the mean of the three). A shunting filter's bounds B, D carry the unit of their filter. The same
/// closed loop, in the Crazyflie's units, as long as no limit binds. `model` becomes `to`.
ControllerParams<double> scale_gains(const ControllerParams<double>& gains, const VehicleParams<double>& from,
                                     const VehicleParams<double>& to);

/// What a file with preset = "crazyflie" does not set: default_scenario() with the Crazyflie's vehicle,
/// [P]'s gains by scale_gains(), bb-fbsmc at the firmware's stabilizer rate (1 kHz) with its position (100 Hz)
/// and attitude (500 Hz) loop rates, the motor lag and the drag of bioquad/crazyflie.hpp.
Scenario crazyflie_default_scenario(const std::string& name);

/// The built-in Crazyflie scenarios as scenario files: names, one-line descriptions and texts, in --list order.
struct CrazyflieBuiltin {
  std::string name;
  std::string description;
  std::string text;
};
const std::vector<CrazyflieBuiltin>& crazyflie_builtins();

}  // namespace bioquad::sim
