#pragma once
/// @file scenario.hpp
/// A simulation scenario: plant, controller (with its own model of the plant), initial state, reference,
/// disturbances, sensor noise, motor lag, safety limits, durations and the integrator settings, as one
/// plain struct. Scenario files (docs/scenarios.md) and the built-in scenarios, which reproduce [P]
/// Sec. 4.1 and 4.2, are read into it by scenario_file.hpp.

#include <bioquad/bioquad.hpp>
#include <bioquad/sim/references.hpp>
#include <bioquad/sim/sensors.hpp>
#include <bioquad/sim/turbulence.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace bioquad::sim {

/// From t_s on (until the next step), the step term is `value`.
struct DisturbanceStep {
  double t_s = 0;
  Vec3<double> value = Vec3<double>::Zero();
};

/// amplitude sin(2 pi frequency_hz t + phase_rad), element-wise.
struct DisturbanceSinusoid {
  Vec3<double> amplitude = Vec3<double>::Zero();
  double frequency_hz = 0;
  double phase_rad = 0;
};

/// A 1-cos gust: peak (1 - cos(2 pi (t - t_s) / duration_s)) / 2 on [t_s, t_s + duration_s], 0 outside.
/// Value and slope are continuous, so it needs no breakpoint.
struct DisturbanceGust {
  double t_s = 0;
  double duration_s = 0;
  Vec3<double> peak = Vec3<double>::Zero();
};

/// One disturbance input, a force in W [N] or a torque in B [N m]: the sum of its terms.
struct Disturbance {
  Vec3<double> constant = Vec3<double>::Zero();
  std::vector<DisturbanceStep> steps;  ///< strictly increasing t_s; zero before the first, right-continuous
  std::vector<DisturbanceSinusoid> sinusoids;
  std::vector<DisturbanceGust> gusts;

  Vec3<double> at(double t_s) const noexcept { return held_at(t_s) + smooth_at(t_s); }
  /// The constant and the step level: constant between breakpoints.
  Vec3<double> held_at(double t_s) const noexcept;
  /// The sinusoids and gusts: continuous in t, evaluated inside the integrator.
  Vec3<double> smooth_at(double t_s) const noexcept;
  /// The first step time strictly after t_s, or +infinity.
  double next_breakpoint_after(double t_s) const noexcept;
  bool none() const noexcept;
  /// One line for the CSV metadata, e.g. "none" or "steps from t [s]: 20 (0.2 0.2 0.15); 40 (...)".
  std::string describe() const;
};

struct Disturbances {
  Disturbance force_W;   ///< dv of [P] Eq. (1) [N], world frame
  Disturbance torque_B;  ///< M_d of [P] Eq. (1) [N m], body frame
};

/// The valid range of every seed: the scenario keys `noise.seed`, `wind.seed`, `imu.seed`,
/// `position_sensor.seed` and `bioquad_sim --seed`, [0, max_seed]. TOML integers are signed 64-bit, so a
/// larger seed could not be written to a scenario file (and a campaign's noise seeds are drawn in it).
inline constexpr std::uint64_t max_seed = (std::uint64_t(1) << 63) - 1;
inline constexpr const char* seed_range_text = "[0, 2^63 - 1]";

/// Gaussian noise on what the controller measures: x_measured = x + sigma n, n ~ N(0, 1) per axis, drawn
/// at every control sample from one generator seeded with `seed` (deterministic; noise.hpp).
struct SensorNoise {
  std::uint64_t seed = 0;
  Vec3<double> position_m = Vec3<double>::Zero();    ///< standard deviation of p_W per axis [m]
  Vec3<double> velocity_mps = Vec3<double>::Zero();  ///< of v_W [m/s]
  Vec3<double> attitude_rad = Vec3<double>::Zero();  ///< of (phi, theta, psi) [rad]
  Vec3<double> rate_radps = Vec3<double>::Zero();    ///< of w_B [rad/s]
};

/// First-order rotor dynamics, dw_i/dt = (w_cmd,i - w_i) / time_constant_s: the rotor speeds become
/// states of the integrator.
struct MotorLag {
  double time_constant_s = 0;
  Vec4<double> initial_speed_radps = Vec4<double>::Zero();  ///< rotor speeds at t = 0
};

/// Where a run is stopped as a fault (each optional: absent means no limit).
struct SafetyLimits {
  std::optional<double> altitude_min_m;    ///< z of p_W below this [m]
  std::optional<double> altitude_max_m;    ///< z above this [m]
  std::optional<double> tilt_max_rad;      ///< acos(cos phi cos theta) above this [rad]
  std::optional<double> saturation_max_s;  ///< the rotors at their limits for longer than this [s]
  /// The attitude counts as singular when cos(theta) <= sin(margin); absent: cos(theta) <= 1e-6
  /// (bioquad::Constants<double>::singularity_cos()).
  std::optional<double> euler_margin_rad;
  std::optional<double> tracking_error_max_m;  ///< |p_W - p_d|, the distance from the reference, above this [m]
};

/// The integrator (docs/simulator.md, "Integrators"): CVODE's linear multistep families (the reference),
/// or an explicit Runge-Kutta method stepping exactly from sample to sample.
enum class Method {
  bdf,     ///< CVODE BDF, Newton iteration with a dense Jacobian
  adams,   ///< CVODE Adams-Moulton, fixed-point iteration
  rk4,     ///< classical RK4, Scenario::substeps equal steps per control period
  dopri5,  ///< Dormand-Prince 5(4), error control with rtol/atol inside each control period
};
const char* method_name(Method m) noexcept;
/// The method of a name ("adams", "bdf", "rk4", "dopri5"), or nullopt.
std::optional<Method> parse_method(std::string_view name) noexcept;
/// Every method's name, in the order of the [integrator] table of docs/scenarios.md.
std::vector<std::string_view> method_names();
/// Adams or BDF: the methods whose work CVODE counts (SolverStats).
inline bool is_cvode(Method m) noexcept { return m == Method::bdf || m == Method::adams; }

/// How often the outer loops run [Hz] (docs/controllers.md, "Loops at their own rates"): each a whole
/// divisor of the control rate, absent for the control rate itself. A scenario keeps the rates, not the
/// divisors, so a new control rate (--rate) keeps each loop's rate; controller_params() turns them into
/// the cascade's LoopDivisors.
struct LoopRates {
  std::optional<double> position_rate_hz;
  std::optional<double> attitude_rate_hz;  ///< [P]'s angle loop, PX4's attitude P ([L]'s law runs every step)
};

/// What the controller runs on (docs/scenarios.md, "Wind, drag, sensors and the estimator").
enum class EstimatorKind {
  truth,          ///< the true state (plus [noise], if any): [P]'s full-state feedback
  complementary,  ///< bioquad::StateEstimator on the [imu] and [position_sensor] samples (estimator.hpp)
};
/// IMU samples of past estimates the simulator's estimator keeps for delayed position samples.
inline constexpr int estimator_history = 512;

using ReferenceVariant = std::variant<Helix<double>, Hover<double>, Step, Waypoints>;
const Reference<double>& as_reference(const ReferenceVariant& r) noexcept;

/// What a scenario file starts from (its top-level `preset` key): every key it does not set has that
/// preset's value.
enum class ScenarioPreset {
  paper,      ///< [P] Table 1 and 2, bb-bsmc at 10 kHz: default_scenario() (scenario_file.hpp)
  crazyflie,  ///< the Crazyflie 2.1 at its firmware's rates, gains scaled from [P]'s (crazyflie_scenario.hpp)
};

struct Scenario {
  ScenarioPreset preset = ScenarioPreset::paper;  ///< what the scenario was read over (the `preset` key)
  std::string name;
  std::string description;              ///< one line, shown by --list
  VehicleParams<double> vehicle;        ///< the simulated plant
  ControllerParams<double> controller;  ///< gains and the controller's own model of the plant; `loops`
                                        ///< is not read: controller_params() sets it from loop_rates
  LoopRates loop_rates;
  ControllerKind kind;
  /// A controller of the external table by name (external_controller.hpp, e.g. "cf-mellinger"), flown
  /// instead of the pair `kind`; empty: the pair.
  std::string external_controller;
  PlantState<double> initial_state;
  ReferenceVariant reference;
  Disturbances disturbance;
  std::optional<SensorNoise> noise;  ///< none: the controller measures the exact state
  std::optional<MotorLag> motor;     ///< none: the rotors follow their commands at once
  /// Mean wind and Dryden turbulence (turbulence.hpp); it acts on the vehicle through `drag` only.
  WindParams wind;
  AeroParams<double> drag;  ///< rotor and body drag on the air-relative velocity (aero.hpp); 0: none
  EstimatorKind estimator = EstimatorKind::truth;
  ImuModelParams imu;                       ///< used when estimator != truth
  PositionSensorParams position_sensor;     ///< used when estimator != truth
  EstimatorParams<double> estimator_gains;  ///< used when estimator != truth (gravity: the controller model's)
  SafetyLimits limits;
  double duration_s = 0;
  double control_rate_hz = 0;
  double log_rate_hz = 0;
  Method method = Method::adams;
  double rtol = 0;   ///< CVODE and dopri5
  double atol = 0;   ///< CVODE and dopri5
  int substeps = 1;  ///< rk4: steps per control period
};

/// Accepted ranges, shared by validate() and the command-line flags that override these values.
struct Range {
  double lo, hi;
  bool contains(double x) const noexcept { return x >= lo && x <= hi; }  // false for NaN
};
inline constexpr Range duration_range{1e-6, 1e6};   ///< duration_s [s]
inline constexpr Range control_rate_range{1, 1e6};  ///< control_rate_hz [Hz]
inline constexpr Range log_rate_range{1e-3, 1e6};   ///< log_rate_hz [Hz]
inline constexpr Range rtol_range{1e-14, 0.1};      ///< below 1e-14 CVODE cannot deliver in double
inline constexpr Range atol_range{1e-16, 1};
inline constexpr Range substeps_range{1, 10000};        ///< integrator.substeps (a whole number)
inline constexpr Range wind_altitude_range{0, 1e4};     ///< wind.altitude_m [m] (Dryden: clamped to 10..1000 ft)
inline constexpr Range wind_airspeed_range{0, 200};     ///< wind.airspeed_mps [m/s]
inline constexpr Range wind_sample_rate_range{1, 1e5};  ///< wind.sample_rate_hz [Hz]
inline constexpr Range drag_coefficient_range{0, 100};  ///< drag.* [N s/m] or [kg/m]
inline constexpr Range sensor_rate_range{1, 1e5};       ///< imu.rate_hz, position_sensor.rate_hz [Hz]
inline constexpr Range sensor_delay_range{0, 10};       ///< imu.latency_s, position_sensor.delay_s [s]

/// Default CSV rate [Hz]; a 100 s run writes 10,001 rows.
inline constexpr double default_log_rate_hz = 100;
/// Integrator defaults, chosen by measurement (docs/simulator.md, "Integrator").
inline constexpr Method default_method = Method::adams;
inline constexpr double default_rtol = 1e-8;
inline constexpr double default_atol = 1e-10;
inline constexpr int default_substeps = 1;

/// A value a scenario cannot run with: its key in the file schema (docs/scenarios.md), e.g.
/// "vehicle.mass_kg" or "reference.waypoints[2].t_s", and why.
struct ScenarioError {
  std::string key;
  std::string message;
  std::string what() const { return key + ": " + message; }
};

/// The names of the built-in scenarios, in --list order.
std::vector<std::string_view> scenario_names();
/// The names of the controller pairs (bioquad::controller_kinds), in order: what `[controller] name`,
/// --controller and the Python package accept.
std::vector<std::string_view> controller_names();
/// A built-in scenario by name (read from its embedded file by the loader of scenario_file.hpp), or nullopt.
std::optional<Scenario> builtin_scenario(std::string_view name);

/// Why a scenario cannot run (the first problem found), or nullopt when it can.
std::optional<ScenarioError> validate(const Scenario& s);

/// The tilt, acos(cos phi cos theta): the angle between the body and the world z axes [rad].
double tilt_rad(const Vec3<double>& euler) noexcept;
/// True at or past the Euler-angle singularity by the limits' margin: cos(theta) <= sin(margin), or
/// <= 1e-6 without one. Unlike bioquad::euler_singular (|cos theta| small) it also catches a pitch that
/// stepped over pi/2 between two checks.
bool attitude_singular(const SafetyLimits& limits, double theta) noexcept;

/// Number of control periods: duration_s * control_rate_hz, rounded (validate() ensures it is whole).
long long control_steps(const Scenario& s) noexcept;
/// The controller's parameters as a run uses them: `controller` with `loops` from `loop_rates` at
/// control_rate_hz (validate() ensures the divisions are whole).
ControllerParams<double> controller_params(const Scenario& s) noexcept;
/// Control periods per log row: control_rate_hz / log_rate_hz, rounded (validate() ensures it is whole).
long long log_decimation(const Scenario& s) noexcept;

}  // namespace bioquad::sim
