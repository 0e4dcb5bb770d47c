// The Crazyflie firmware's stabilizer tick in bioquad's loop (crazyflie_stabilizer.hpp). GPL-3.0: calls the
// firmware's code and uses its headers' values (cmake/crazyflie.cmake).
#include "crazyflie_stabilizer.hpp"

extern "C" {
#include "attitude_controller.h"
#include "physicalConstants.h"
#include "position_controller.h"
#include "platform_defaults.h"
}

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <vector>

// The PID's and INDI's file-scope statics: cmake/crazyflie.cmake renames their objects' .data and .bss, and
// the linker brackets each with these symbols.
extern "C" char __start_bioquad_cf_pid_indi_data[], __stop_bioquad_cf_pid_indi_data[];
extern "C" char __start_bioquad_cf_pid_indi_bss[], __stop_bioquad_cf_pid_indi_bss[];

namespace bioquad::sim {

// The firmware's values and bioquad's vehicle are written once each; they must agree.
static_assert(float(CrazyflieFacts::mass_kg) == CF_MASS && float(CrazyflieFacts::arm_length_m) == ARM_LENGTH &&
                  float(CrazyflieFacts::thrust_max_N) == THRUST_MAX &&
                  float(CrazyflieFacts::thrust_min_N) == THRUST_MIN &&
                  float(CrazyflieFacts::thrust_to_torque_m) == THRUST2TORQUE,
              "bioquad/crazyflie.hpp's CrazyflieFacts differ from the firmware's platform_defaults_cf2.h");
static_assert(CrazyflieFacts::stabilizer_rate_hz == RATE_MAIN_LOOP &&
                  CrazyflieFacts::attitude_rate_hz == ATTITUDE_RATE &&
                  CrazyflieFacts::position_rate_hz == POSITION_RATE,
              "bioquad/crazyflie.hpp's loop rates differ from the firmware's stabilizer_types.h");

namespace {
constexpr double deg_per_rad = 180.0 / 3.14159265358979323846;
constexpr double gravity_mps2 = double(GRAVITY_MAGNITUDE);  // the firmware's unit G

// Their values when the program loaded (copied during static initialisation, before any flight), put back
// before each PID or INDI flight's init: every flight starts from them, as in a fresh process, whatever
// flew before it (its caller holds the PID's and INDI's lock, crazyflie_controllers.cpp).
const std::vector<char> pid_indi_data_at_load(__start_bioquad_cf_pid_indi_data, __stop_bioquad_cf_pid_indi_data);
void restore_pid_indi_statics() noexcept {
  std::copy(pid_indi_data_at_load.begin(), pid_indi_data_at_load.end(), __start_bioquad_cf_pid_indi_data);
  std::fill(__start_bioquad_cf_pid_indi_bss, __stop_bioquad_cf_pid_indi_bss, char(0));
}
}  // namespace

std::optional<CrazyflieController> parse_crazyflie_controller(std::string_view name) noexcept {
  for (const auto& c : crazyflie_controllers)
    if (name == c.name) return c.controller;
  return std::nullopt;
}

double crazyflie_motor_thrust_N(double v) noexcept {
  return double(VMOTOR2THRUST0) + double(VMOTOR2THRUST1) * v + double(VMOTOR2THRUST2) * v * v +
         double(VMOTOR2THRUST3) * v * v * v;
}

double crazyflie_motor_voltage_V(double thrust_N) noexcept {
  // The cubic rises over the motor's range: bisection on [0, 10 V] to double precision.
  double lo = 0, hi = 10;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (crazyflie_motor_thrust_N(mid) < thrust_N ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

CrazyflieStabilizer::CrazyflieStabilizer(CrazyflieController controller, const VehicleParams<double>& plant,
                                         const CrazyflieStabilizerParams& params) noexcept
    : controller_(controller), params_(params), allocation_(RotorAllocation<double>::make(plant)) {
  reset();
}

void CrazyflieStabilizer::reset() noexcept {
  setpoint_ = {};
  sensors_ = {};
  state_ = {};
  control_ = {};
  pwm_ = {};
  out_ = {};
  tick_ = 1;  // stabilizer.c: "Initialize stabilizerStep to something else than 0"
  last_v_W_.reset();
  if (controller_ == CrazyflieController::pid || controller_ == CrazyflieController::indi) restore_pid_indi_statics();
  powerDistributionInit();
  switch (controller_) {
    case CrazyflieController::pid:
      controllerPidInit();
      break;
    case CrazyflieController::mellinger:
      controllerMellingerInit(&mellinger_);
      break;
    case CrazyflieController::indi:
      controllerINDIInit();
      break;
    case CrazyflieController::brescianini:
      controllerBrescianiniInit();
      break;
    case CrazyflieController::lee:
      controllerLeeInit(&lee_);
      break;
    case CrazyflieController::oot:
      controllerOutOfTreeInit();
      break;
  }
  prime();
}

void CrazyflieStabilizer::prime() noexcept {
  // The PID, INDI and Brescianini keep state in file-scope statics that their init leaves after a process's
  // first flight (isInit guards, the PID's attitude PIDs and last setpoint mode, the commands each holds
  // between its loops' ticks). Their own resets (the PID's, which the PID runs when the setpoint mode
  // changes), then one call on an all-zero setpoint and sensors and a level vehicle at rest at the origin,
  // at a tick where every loop runs (10: attitude and position), put every static in the same state before
  // each flight, whatever flew before it in the process (the commands it holds until its loops first run
  // are that call's). The PID's and INDI's statics are back at their load-time values by then (reset()).
  if (controller_ != CrazyflieController::pid && controller_ != CrazyflieController::indi &&
      controller_ != CrazyflieController::brescianini)
    return;
  if (controller_ != CrazyflieController::brescianini) {  // the PID's position and attitude PIDs, which INDI runs too
    attitudeControllerResetAllPID(0, 0, 0);
    positionControllerResetAllPID(0, 0, 0);
    positionControllerResetAllfilters();
  }
  const setpoint_t setpoint{};
  const sensorData_t sensors{};
  state_t state{};
  state.attitudeQuaternion.w = 1;  // level: a zero quaternion is no attitude
  control_t control{};
  constexpr stabilizerStep_t every_loop = 10;
  switch (controller_) {
    case CrazyflieController::pid:
      controllerPid(&control, &setpoint, &sensors, &state, every_loop);
      break;
    case CrazyflieController::indi:
      controllerINDI(&control, &setpoint, &sensors, &state, every_loop);
      break;
    case CrazyflieController::brescianini:
      controllerBrescianini(&control, &setpoint, &sensors, &state, every_loop);
      break;
    default:
      break;
  }
}

StepResult CrazyflieStabilizer::update(const ReferenceSample<double>& reference, const PlantState<double>& measured,
                                       double dt_s) noexcept {
  if (!std::isfinite(dt_s) || !(std::abs(dt_s * params_.tick_rate_hz - 1) <= 1e-9)) return StepResult::invalid_dt;
  if (!reference.p_W.allFinite() || !reference.v_W.allFinite() || !reference.a_W.allFinite() ||
      !std::isfinite(reference.psi) || !measured.p_W.allFinite() || !measured.v_W.allFinite() ||
      !measured.euler.allFinite() || !measured.w_B.allFinite())
    return StepResult::invalid_input;
  fill(reference, measured, dt_s);
  run_controller();
  to_rotors();
  ++tick_;
  last_v_W_ = measured.v_W;
  return StepResult::ok;
}

void CrazyflieStabilizer::fill(const ReferenceSample<double>& r, const PlantState<double>& m, double dt_s) noexcept {
  // The commander's full-state setpoint (crtp_commander_generic.c's fullState packet): position, velocity and
  // acceleration absolute in the world frame, the yaw absolute in degrees.
  setpoint_ = {};
  setpoint_.mode.x = setpoint_.mode.y = setpoint_.mode.z = modeAbs;
  setpoint_.mode.roll = setpoint_.mode.pitch = modeDisable;
  setpoint_.mode.yaw = modeAbs;
  setpoint_.mode.quat = modeDisable;
  setpoint_.velocity_body = false;
  setpoint_.position.x = float(r.p_W.x());
  setpoint_.position.y = float(r.p_W.y());
  setpoint_.position.z = float(r.p_W.z());
  setpoint_.velocity.x = float(r.v_W.x());
  setpoint_.velocity.y = float(r.v_W.y());
  setpoint_.velocity.z = float(r.v_W.z());
  setpoint_.acceleration.x = float(r.a_W.x());
  setpoint_.acceleration.y = float(r.a_W.y());
  setpoint_.acceleration.z = float(r.a_W.z());
  setpoint_.attitude.yaw = float(r.psi * deg_per_rad);

  // The estimator's state (stabilizer_types.h): legacy attitude in degrees with the pitch inverted, the
  // quaternion of R_WB = Rz(psi) Ry(theta) Rx(phi), world position and velocity, world acceleration in G
  // without gravity (estimated from the measured velocity: bioquad's state carries none).
  const double phi = m.euler.x(), theta = m.euler.y(), psi = m.euler.z();
  state_.attitude.roll = float(phi * deg_per_rad);
  state_.attitude.pitch = float(-theta * deg_per_rad);
  state_.attitude.yaw = float(psi * deg_per_rad);
  const double cr = std::cos(phi / 2), sr = std::sin(phi / 2), cp = std::cos(theta / 2), sp = std::sin(theta / 2),
               cy = std::cos(psi / 2), sy = std::sin(psi / 2);
  state_.attitudeQuaternion.w = float(cr * cp * cy + sr * sp * sy);
  state_.attitudeQuaternion.x = float(sr * cp * cy - cr * sp * sy);
  state_.attitudeQuaternion.y = float(cr * sp * cy + sr * cp * sy);
  state_.attitudeQuaternion.z = float(cr * cp * sy - sr * sp * cy);
  state_.position.x = float(m.p_W.x());
  state_.position.y = float(m.p_W.y());
  state_.position.z = float(m.p_W.z());
  state_.velocity.x = float(m.v_W.x());
  state_.velocity.y = float(m.v_W.y());
  state_.velocity.z = float(m.v_W.z());
  const Vec3<double> a_W = last_v_W_ ? Vec3<double>((m.v_W - *last_v_W_) / dt_s) : Vec3<double>::Zero();
  state_.acc.x = float(a_W.x() / gravity_mps2);
  state_.acc.y = float(a_W.y() / gravity_mps2);
  state_.acc.z = float(a_W.z() / gravity_mps2);

  // The IMU (sensors.c): body rates in deg/s, the specific force in the body frame in G.
  sensors_.gyro.x = float(m.w_B.x() * deg_per_rad);
  sensors_.gyro.y = float(m.w_B.y() * deg_per_rad);
  sensors_.gyro.z = float(m.w_B.z() * deg_per_rad);
  const Vec3<double> f_B =
      rotation_W_B(Euler<double>::from(m.euler)).transpose() * (a_W + Vec3<double>(0, 0, gravity_mps2)) / gravity_mps2;
  sensors_.acc.x = float(f_B.x());
  sensors_.acc.y = float(f_B.y());
  sensors_.acc.z = float(f_B.z());
}

void CrazyflieStabilizer::run_controller() noexcept {
  // control_ persists from tick to tick, as stabilizer.c's: the controllers update it at their own rates.
  switch (controller_) {
    case CrazyflieController::pid:
      controllerPid(&control_, &setpoint_, &sensors_, &state_, tick_);
      break;
    case CrazyflieController::mellinger:
      controllerMellinger(&mellinger_, &control_, &setpoint_, &sensors_, &state_, tick_);
      break;
    case CrazyflieController::indi:
      controllerINDI(&control_, &setpoint_, &sensors_, &state_, tick_);
      break;
    case CrazyflieController::brescianini:
      controllerBrescianini(&control_, &setpoint_, &sensors_, &state_, tick_);
      break;
    case CrazyflieController::lee:
      controllerLee(&lee_, &control_, &setpoint_, &sensors_, &state_, tick_);
      break;
    case CrazyflieController::oot:
      controllerOutOfTree(&control_, &setpoint_, &sensors_, &state_, tick_);
      break;
  }
}

void CrazyflieStabilizer::to_rotors() noexcept {
  motors_thrust_uncapped_t uncapped{};
  {
    // power_distribution_quadrotor.c's force-torque mode keeps its motor forces in a function-scope static:
    // one call at a time across the drivers of a process (a campaign's threads)
    static std::mutex power_distribution;
    const std::lock_guard<std::mutex> one_at_a_time(power_distribution);
    powerDistribution(&control_, &uncapped);
  }
  // stabilizer.c's batteryCompensation(), i.e. motors.c: the command is a thrust, (PWM / 65535) THRUST_MAX;
  // below THRUST_MIN the motor stops, else it gets the voltage of that thrust as a ratio of the battery's.
  motors_thrust_uncapped_t compensated{};
  for (int i = 0; i < STABILIZER_NR_OF_MOTORS; ++i) {
    const double thrust = double(uncapped.list[i]) / 65535.0 * double(THRUST_MAX);
    compensated.list[i] = thrust < double(THRUST_MIN)
                              ? 0
                              : std::int32_t(65535.0 * crazyflie_motor_voltage_V(thrust) / params_.battery_voltage_V);
  }
  powerDistributionCap(&compensated, &pwm_);
  // What the motors give at those PWM ratios of the battery voltage.
  Vec4<double>& f = out_.motor_thrust_N;
  for (int i = 0; i < 4; ++i)
    f[i] = pwm_.list[i] == 0
               ? 0.0
               : std::max(0.0, crazyflie_motor_thrust_N(double(pwm_.list[i]) / 65535.0 * params_.battery_voltage_V));
  // The wrench of M1..M4 (front-right, rear-right, rear-left, front-left; M1, M3 counter-clockwise) with the
  // geometry of power_distribution_quadrotor.c.
  const double a = 0.707106781 * double(ARM_LENGTH), c = double(THRUST2TORQUE);
  out_.command.thrust_N = f.sum();
  out_.command.tau_B = Vec3<double>(a * (-f[0] - f[1] + f[2] + f[3]), a * (-f[0] + f[1] + f[2] - f[3]),
                                    c * (-f[0] + f[1] - f[2] + f[3]));
  out_.mixer = mix(allocation_, out_.command);
}

}  // namespace bioquad::sim
