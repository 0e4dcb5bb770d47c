#pragma once
/// @file crazyflie_stabilizer.hpp
/// The Crazyflie firmware's own controllers in bioquad's loop (docs/crazyflie.md): one stabilizer tick of
/// the firmware (src/modules/src/stabilizer.c) per control step, on bioquad's reference and measured state.
///
/// GPL-3.0: this driver calls the firmware's code (bioquad_cf_firmware) and includes its headers; every
/// target linking it is a GPL-3.0 combined work (cmake/crazyflie.cmake). It needs the firmware's sources.
///
/// At each step (tick k = 1, 2, ..., the firmware's stabilizerStep, which starts at 1):
///  1. fills setpoint_t, sensorData_t and state_t as the firmware's commander, sensors and estimator do
///     (units and signs of stabilizer_types.h: attitude in degrees with the legacy pitch inverted, the
///     quaternion, position and velocity in the world frame z up, rates in deg/s, accelerations in G);
///  2. calls the controller with the tick (its RATE_DO_EXECUTE divisions: attitude at 500 Hz, position at
///     100 Hz), then powerDistribution(), the battery compensation of the firmware's motor driver
///     (motors.c: a motor commanded below THRUST_MIN stops; otherwise the voltage whose VMOTOR2THRUST
///     thrust is the command, as a ratio of the battery voltage) and powerDistributionCap();
///  3. turns the capped PWM into each motor's thrust, VMOTOR2THRUST(PWM / 65535 x battery voltage), into
///     the wrench those forces produce at the motors' places (power_distribution_quadrotor.c's geometry),
///     and into bioquad's rotor speeds for that wrench (mixer.hpp; the two frames are mirror images in
///     spin, bioquad/crazyflie.hpp).
///
/// Its reset()/update()/output() fit bioquad's flight-controller interface (flight_controller.hpp,
/// flight_controller_of()). The firmware's PID, INDI and Brescianini controllers keep their state in
/// file-scope statics: one driver of each of those at a time (PID and INDI share the PID's). reset() puts
/// those statics in the same state before every flight (the PID's and INDI's back at their load-time values).

#include <bioquad/crazyflie.hpp>
#include <bioquad/mixer.hpp>
#include <bioquad/reference.hpp>
#include <bioquad/rotation.hpp>
#include <bioquad/types.hpp>

extern "C" {
#include "controller.h"
#include "controller_brescianini.h"
#include "controller_indi.h"
#include "controller_lee.h"
#include "controller_mellinger.h"
#include "controller_pid.h"
#include "power_distribution.h"
#include "stabilizer_types.h"
}

#include <optional>
#include <string_view>

namespace bioquad::sim {

/// The firmware's five controllers, and its out-of-tree slot holding a bioquad pair
/// (examples/crazyflie/bioquad_oot_controller.hpp; its pair and gains: bioquad_oot::set_kind(), set_params();
/// bb-fbsmc until set).
enum class CrazyflieController { pid, mellinger, indi, brescianini, lee, oot };

/// "cf-pid", "cf-mellinger", "cf-indi", "cf-brescianini", "cf-lee", "cf-oot-bb-fbsmc".
inline constexpr struct {
  const char* name;
  CrazyflieController controller;
} crazyflie_controllers[] = {
    {"cf-pid", CrazyflieController::pid},   {"cf-mellinger", CrazyflieController::mellinger},
    {"cf-indi", CrazyflieController::indi}, {"cf-brescianini", CrazyflieController::brescianini},
    {"cf-lee", CrazyflieController::lee},   {"cf-oot-bb-fbsmc", CrazyflieController::oot}};
std::optional<CrazyflieController> parse_crazyflie_controller(std::string_view name) noexcept;

struct CrazyflieStabilizerParams {
  double battery_voltage_V = 3.7;  ///< supply of the motor driver's compensation (a LiPo mid-charge, motors.c)
  double tick_rate_hz = 1000;      ///< the stabilizer's RATE_MAIN_LOOP; dt_s must be its period
};

/// What one step gives: the rotor speeds for bioquad's plant, with the wrench the firmware commanded.
struct CrazyflieStabilizerOutput {
  MixerOutput<double> mixer;  ///< rotor speeds for the plant, and the wrench they achieve
  Wrench<double> command;     ///< the wrench of the motors' forces after the firmware's cap [N, N m]
  Vec4<double> motor_thrust_N = Vec4<double>::Zero();  ///< M1..M4 after the cap [N]
};

class CrazyflieStabilizer {
 public:
  /// `plant` is the vehicle the rotor speeds are for (its allocation maps the firmware's wrench to them).
  CrazyflieStabilizer(CrazyflieController controller, const VehicleParams<double>& plant,
                      const CrazyflieStabilizerParams& params = {}) noexcept;

  void reset() noexcept;
  /// One stabilizer tick. dt_s must be the tick period (1 / tick_rate_hz, to 1e-9 relative): else
  /// invalid_dt. A non-finite input: invalid_input. Either way nothing changes.
  StepResult update(const ReferenceSample<double>& reference, const PlantState<double>& measured, double dt_s) noexcept;
  const CrazyflieStabilizerOutput& output() const noexcept { return out_; }

  /// What the last update() handed the firmware and got back, for tests.
  const setpoint_t& setpoint() const noexcept { return setpoint_; }
  const sensorData_t& sensors() const noexcept { return sensors_; }
  const state_t& state() const noexcept { return state_; }
  const control_t& control() const noexcept { return control_; }
  const motors_thrust_pwm_t& pwm() const noexcept { return pwm_; }
  std::uint32_t tick() const noexcept { return tick_; }

 private:
  void prime() noexcept;
  void fill(const ReferenceSample<double>& reference, const PlantState<double>& measured, double dt_s) noexcept;
  void run_controller() noexcept;
  void to_rotors() noexcept;

  CrazyflieController controller_;
  CrazyflieStabilizerParams params_;
  RotorAllocation<double> allocation_;
  controllerMellinger_t mellinger_{};
  controllerLee_t lee_{};
  setpoint_t setpoint_{};
  sensorData_t sensors_{};
  state_t state_{};
  control_t control_{};
  motors_thrust_pwm_t pwm_{};
  CrazyflieStabilizerOutput out_;
  std::uint32_t tick_ = 1;
  std::optional<Vec3<double>> last_v_W_;
};

/// The firmware's thrust of one motor at motor voltage v [V] (platform_defaults_cf2.h, VMOTOR2THRUST0..3) [N].
double crazyflie_motor_thrust_N(double v_motor_V) noexcept;
/// The motor voltage whose thrust is f [N] (the inverse of the cubic; motors.c inverts it the same way).
double crazyflie_motor_voltage_V(double thrust_N) noexcept;

}  // namespace bioquad::sim
