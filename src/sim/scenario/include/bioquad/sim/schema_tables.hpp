#pragma once
// The one schema of the scenario files: one table per parameter struct, each row a key, the member it sets,
// its unit, its valid range and a one-line description (the default is the member's own initialiser, or
// the `paper` preset's). Every consumer walks these tables with a visitor: the TOML loader and its range
// messages (scenario_file.cpp, validate.cpp), the CSV metadata (csv.cpp), the numeric key paths of
// schema.hpp, --dump-scenario and the key tables of docs/scenarios.md (schema.cpp). Adding a gain to a
// library struct is one row in its table here; tests/sim/test_schema.cpp fails while a member has none.
//
// Why here and not beside the structs in include/bioquad/: the library headers are firmware code (no
// strings to carry, no allocation), and nothing on a flight controller reads scenario files; the
// simulator is the one place that needs names, units and ranges.
//
// A table is `Schema<T>::fields(v, x)` for T or const T: it calls, once per member and in file order,
//   v.number(key, double&)        v.vector(key, Vec3/Vec4&)    v.flag(key, bool&)
//   v.choice(key, Enum&, names)   v.optional_number(key, optional<double>&)   v.count(key, int&) (a whole number)
//   v.seed(key, uint64_t&)
//   v.table(key, Sub&)            (Sub has its own Schema)
// Visitors implement what they need of these (the compiler says which one is missing).

#include <bioquad/sim/scenario.hpp>

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

namespace bioquad::sim::schema {

/// The valid range of every element of a key, enforced by validate() and reported by KeyInfo.
struct Bounds {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  const char* text = nullptr;  ///< the range as the message writes it, e.g. "(0, pi/2)"; nullptr: from lo/hi
  const char* why = nullptr;   ///< appended to the message: why the range is what it is
  bool contains(double x) const noexcept {
    return std::isfinite(x) && (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
};
inline constexpr double inf = std::numeric_limits<double>::infinity();
inline constexpr Bounds finite{};
inline constexpr Bounds positive{0, inf, true, false};
inline constexpr Bounds non_negative{0, inf};
inline constexpr Bounds non_positive{-inf, 0};
inline constexpr Bounds closed(Range r) { return {r.lo, r.hi}; }
/// Every seed key: [0, max_seed] (scenario.hpp), checked as an integer by the visitors' seed().
inline constexpr Bounds seed_bounds{0, 0x1p63, false, true, seed_range_text};

/// One row of a table.
struct Key {
  const char* name;
  const char* unit;  ///< SI, "" when dimensionless
  Bounds bounds;
  const char* description;
  bool required = false;
  const char* output = nullptr;  ///< its name in the CSV metadata and the JSON summary, when not `name`
  /// For a table of [controller]: the pairs that read it (nullptr: every pair). The CSV metadata writes a
  /// table for those only, so a run's file records the gains it flew with and no others.
  bool (*read_by)(ControllerKind) noexcept = nullptr;
  const char* output_name() const noexcept { return output != nullptr ? output : name; }
  bool read_by_pair(ControllerKind kind) const noexcept { return read_by == nullptr || read_by(kind); }
};

template <typename Choice> struct Named {
  const char* name;
  Choice value;
};
inline constexpr Named<TiltMapping> tilt_mappings[] = {{"exact", TiltMapping::exact}, {"linear", TiltMapping::linear}};
inline constexpr Named<Method> methods[] = {
    {"adams", Method::adams}, {"bdf", Method::bdf}, {"rk4", Method::rk4}, {"dopri5", Method::dopri5}};

template <typename T> struct Schema;
template <typename T> using Bare = std::remove_const_t<T>;

// ---------------------------------------------------------------------------------------------------
// Library parameter structs
// ---------------------------------------------------------------------------------------------------
template <> struct Schema<VehicleParams<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.number(Key{"mass_kg", "kg", positive, "mass m, [P] Table 1"}, p.mass_kg);
    v.number(Key{"gravity_mps2", "m/s^2", non_negative, "gravity g, [P] Table 1"}, p.gravity_mps2);
    v.number(Key{"arm_m", "m", positive, "moment arm l_b about x_B and y_B, [P] Eq. (4)"}, p.arm_m);
    v.number(Key{"thrust_coeff", "N s^2/rad^2", positive, "b: rotor thrust T_i = b w_i^2, [P] Eq. (4)"},
             p.thrust_coeff);
    v.number(Key{"drag_coeff", "N m s^2/rad^2", positive, "k_tau: yaw torque per w_i^2, [P] Eq. (4)"}, p.drag_coeff);
    v.vector(Key{"inertia_kgm2", "kg m^2", positive, "diag(I), body frame, [P] Table 1 (E5)"}, p.inertia_kgm2);
    v.number(Key{"rotor_inertia_kgm2", "kg m^2", non_negative, "J_r of the gyroscopic torque G_a (C2)"},
             p.rotor_inertia_kgm2);
    v.number(Key{"rotor_speed_min_radps", "rad/s", non_negative, "lowest rotor speed (C1)"}, p.rotor_speed_min_radps);
    v.number(Key{"rotor_speed_max_radps", "rad/s", finite, "highest rotor speed, above the lowest (C1)"},
             p.rotor_speed_max_radps);
  }
};

template <> struct Schema<ShuntingParams<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"A", "1/s", positive, "passive decay rate, [P] Eq. (8) (E1)"}, p.A);
    v.vector(Key{"B", "", non_negative, "upper bound, in the unit of the filtered signal"}, p.B);
    v.vector(Key{"D", "", non_positive, "signed lower bound, below B; -B when only B is given (E2)"}, p.D);
  }
};

template <> struct Schema<PositionParams<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"k_P", "1/s", non_negative, "position gain, [P] Eq. (10)-(11), Table 2"}, p.k_P);
    v.vector(Key{"k_V", "1/s", non_negative, "velocity gain, [P] Eq. (10)-(11), Table 2"}, p.k_V);
    v.table(Key{"position_filter", "m", finite, "shunting filter on e_P (bb), [P] Eq. (11)"}, p.position_filter);
    v.table(Key{"velocity_filter", "m/s", finite, "shunting filter on e_V (bb), [P] Eq. (11)"}, p.velocity_filter);
    v.number(Key{"k_t", "", positive, "thrust gain T_K = k_t u_v3, [P] Eq. (5) (E11)"}, p.k_t);
    v.choice(Key{"mapping", "", finite, "acceleration to tilt: \"exact\" or [P]'s \"linear\" G_V^-1 (C3)"}, p.mapping,
             tilt_mappings);
    v.number(
        Key{"max_tilt_rad",
            "rad",
            {0, pi<double>() / 2, true, true, "(0, pi/2)", "the command must stay off the Euler-angle singularity"},
            "limit of the commanded tilt (C4)"},
        p.max_tilt_rad);
    v.number(Key{"min_vertical_accel_mps2", "m/s^2", positive, "least vertical specific force a_z + g (C5)"},
             p.min_vertical_accel_mps2);
  }
};

template <> struct Schema<AngleParams<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"k_Theta", "1/s", non_negative, "angle-loop gain K_Theta, not in [P] (C6)"}, p.k_Theta);
    v.flag(Key{"command_rate_feedforward", "", finite, "add the commanded angle rate dTheta_c (C6)"},
           p.command_rate_feedforward);
  }
};

template <> struct Schema<SlidingSurfaceParams<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"a1", "1/s", positive, "a_1 of S, [P] Eq. (13), Table 2 (Eq. (17) divides by it)"}, p.a1);
    v.vector(Key{"a2", "1/s^2", non_negative, "a_2 of S, [P] Eq. (13), Table 2"}, p.a2);
    v.number(Key{"k_e", "1/s", finite, "dd(e_Omega) ~ k_e d(e_Omega), [P] Sec. 3.3 (C9)"}, p.k_e);
  }
};

template <> struct Schema<SmcGains<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"k_s", "N m", non_negative, "switching gain, [P] Eq. (19) (C9)"}, p.k_s);
  }
};

template <> struct Schema<SatGains<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"k_s", "kg m^2", non_negative, "gain of clip(k_s S), [P] Eq. (20) (E10, C9)"}, p.k_s);
    v.vector(Key{"bound", "N m", non_negative, "clamp B_S of clip(k_s S, -B_S, B_S), Table 2"}, p.bound);
  }
};

template <> struct Schema<BsmcGains<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.table(Key{"filter", "N m", finite, "shunting filter on S, [P] Eq. (8), (21), Table 2"}, p.filter);
  }
};

template <> struct Schema<FbsmcGains<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"rate_gain", "1/s", non_negative, "k_w: rate feedback in the equivalent control (C14)"}, p.rate_gain);
    v.vector(Key{"integral_gain", "1/s", non_negative, "c of S_f = e_Omega + c int e_Omega (C14)"}, p.integral_gain);
    v.vector(Key{"surface_gain", "N m s/rad", non_negative, "lambda: the filter's input is lambda S_f (C14)"},
             p.surface_gain);
    v.table(Key{"filter", "N m", finite, "shunting filter on lambda S_f (C14)"}, p.filter);
  }
};

template <> struct Schema<RateParams<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"k_sigma", "", positive, "tau = k_sigma u_Omega, [P] Eq. (5), Table 2 (E11)"}, p.k_sigma);
    v.vector(Key{"delta_upper", "rad/s^2", finite, "delta_U of D_Omega, [P] Eq. (18) (E9, C9)"}, p.delta_upper);
    v.vector(Key{"delta_lower", "rad/s^2", finite, "delta_L of D_Omega, not above delta_upper (E9, C9)"},
             p.delta_lower);
    v.vector(Key{"max_command_accel_radps2", "rad/s^2", positive, "slew limit of the rate command (C8)"},
             p.max_command_accel_radps2);
    v.table(Key{"surface", "", finite, "[P] Eq. (13)'s sliding surface, for smc, sat and bsmc"}, p.surface);
    v.table(Key{"smc", "", finite, "gains of smc, [P] Eq. (19)"}, p.smc);
    v.table(Key{"sat", "", finite, "gains of sat, [P] Eq. (20)"}, p.sat);
    v.table(Key{"bsmc", "", finite, "gains of bsmc, [P] Eq. (21)"}, p.bsmc);
    v.table(Key{"fbsmc", "", finite, "gains of fbsmc, the firmware-rate variant (C14)"}, p.fbsmc);
  }
};

template <> struct Schema<BioIntegralParams<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"observer_rate_radps", "rad/s", positive, "w_o: the velocity observer's double pole (C15)"},
             p.observer_rate_radps);
    v.vector(Key{"disturbance_bound_mps2", "m/s^2", positive, "B_d = -D_d: bound of the disturbance estimate (C15)"},
             p.disturbance_bound_mps2);
  }
};

template <> struct Schema<ThrustVectorLimits<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.number(Key{"max_tilt_rad",
                 "rad",
                 {0, pi<double>() / 2, true, true, "(0, pi/2)", "the thrust vector must keep a positive vertical part"},
                 "largest angle between the specific thrust and the world z axis"},
             p.max_tilt_rad);
    v.number(Key{"min_vertical_accel_mps2", "m/s^2", positive, "least vertical specific thrust f_z (C5)"},
             p.min_vertical_accel_mps2);
  }
};

template <> struct Schema<GeometricPositionParams<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"k_x", "N/m", non_negative, "position gain k_x, [L] Eq. (15), per axis"}, p.k_x);
    v.vector(Key{"k_v", "N s/m", non_negative, "velocity gain k_v, [L] Eq. (15), per axis"}, p.k_v);
    v.table(Key{"limits", "", finite, "limits of the thrust vector (not in [L])"}, p.limits);
  }
};

template <> struct Schema<GeometricAttitudeParams<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"k_R", "N m/rad", non_negative, "attitude gain k_R, [L] Eq. (16), per axis"}, p.k_R);
    v.vector(Key{"k_Omega", "N m s/rad", non_negative, "rate gain k_Omega, [L] Eq. (16), per axis"}, p.k_Omega);
    v.flag(Key{"command_rate_feedforward", "", finite,
               "Omega_c (R_c differenced, then the command filter) in e_Omega and the moment"},
           p.command_rate_feedforward);
    v.flag(Key{"command_accel_feedforward", "", finite, "dOmega_c (the command filter's derivative) in the moment"},
           p.command_accel_feedforward);
    v.number(Key{"command_filter_radps", "rad/s", non_negative,
                 "command filter w_f of Omega_c, dOmega_c (C18); 0: raw differences"},
             p.command_filter_radps);
  }
};

template <> struct Schema<Px4PositionParams<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"k_p", "1/s", non_negative, "position P: MPC_XY_P, MPC_XY_P, MPC_Z_P"}, p.k_p);
    v.vector(
        Key{"k_v_p", "1/s", positive, "velocity P: MPC_XY_VEL_P_ACC, MPC_Z_VEL_P_ACC (the anti-windup divides by it)"},
        p.k_v_p);
    v.vector(Key{"k_v_i", "1/s^2", non_negative, "velocity I: MPC_XY_VEL_I_ACC, MPC_Z_VEL_I_ACC"}, p.k_v_i);
    v.vector(Key{"k_v_d", "", non_negative, "velocity D: MPC_XY_VEL_D_ACC, MPC_Z_VEL_D_ACC"}, p.k_v_d);
    v.number(Key{"velocity_derivative_cutoff_hz", "Hz", non_negative, "low-pass on dv/dt: MPC_VELD_LP (0: no D term)"},
             p.velocity_derivative_cutoff_hz);
    v.number(Key{"max_speed_xy_mps", "m/s", non_negative, "horizontal velocity command limit: MPC_XY_VEL_MAX"},
             p.max_speed_xy_mps);
    v.number(Key{"max_climb_mps", "m/s", non_negative, "climb command limit: MPC_Z_VEL_MAX_UP"}, p.max_climb_mps);
    v.number(Key{"max_descent_mps", "m/s", non_negative, "descent command limit: MPC_Z_VEL_MAX_DN"}, p.max_descent_mps);
    v.table(Key{"limits", "", finite, "limits of the thrust vector: MPC_TILTMAX_AIR, MPC_THR_MIN"}, p.limits);
    v.number(Key{"max_vertical_integral_mps2", "m/s^2", non_negative, "bound of the vertical velocity integral"},
             p.max_vertical_integral_mps2);
  }
};

template <> struct Schema<Px4AttitudeParams<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"k_att", "1/s", non_negative, "attitude P: MC_ROLL_P, MC_PITCH_P, MC_YAW_P"}, p.k_att);
    v.number(Key{"yaw_weight", "", {0, 1}, "MC_YAW_WEIGHT: the share of the yaw error commanded at once"},
             p.yaw_weight);
    v.vector(Key{"max_rate_radps", "rad/s", positive,
                 "rate command limits: MC_ROLLRATE_MAX, MC_PITCHRATE_MAX, MC_YAWRATE_MAX"},
             p.max_rate_radps);
  }
};

template <> struct Schema<Px4RateParams<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"k_p", "s/rad", non_negative, "rate P on the normalised torque: MC_*RATE_P"}, p.k_p);
    v.vector(Key{"k_i", "1/rad", non_negative, "rate I: MC_*RATE_I"}, p.k_i);
    v.vector(Key{"k_d", "s^2/rad", non_negative, "rate D on the measurement: MC_*RATE_D"}, p.k_d);
    v.vector(Key{"integral_limit", "", non_negative, "bound of the rate integral: MC_RR_INT_LIM, MC_PR_, MC_YR_"},
             p.integral_limit);
    v.number(Key{"derivative_cutoff_hz", "Hz", non_negative, "low-pass on dw/dt: IMU_DGYRO_CUTOFF (0: no D term)"},
             p.derivative_cutoff_hz);
    v.vector(Key{"torque_scale_Nm", "N m", positive,
                 "the torque of normalised torque 1 (px4_torque_scale() of the vehicle)"},
             p.torque_scale_Nm);
  }
};

template <> struct Schema<IndiParams<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(
        Key{"k_att", "1/s", non_negative, "attitude P: rate command per attitude error (Smeur et al. 2016 Sec. III)"},
        p.k_att);
    v.vector(Key{"k_rate", "1/s", non_negative, "rate P: angular acceleration wanted per rate error"}, p.k_rate);
    v.number(Key{"filter_cutoff_hz", "Hz", positive,
                 "low-pass on the measured angular acceleration and on the applied torque (one filter, C20)"},
             p.filter_cutoff_hz);
  }
};

// The pairs that read a table of [controller] beyond [P]'s (model, position, angle, rate), by their laws.
inline bool bbi_pairs(ControllerKind k) noexcept { return k.position == PositionLaw::bio_backstepping_integral; }
inline bool geometric_position_pairs(ControllerKind k) noexcept { return k.position == PositionLaw::geometric; }
inline bool geometric_attitude_pairs(ControllerKind k) noexcept { return k.attitude == AttitudeLaw::geometric; }
inline bool px4_position_pairs(ControllerKind k) noexcept { return k.position == PositionLaw::px4; }
inline bool px4_attitude_pairs(ControllerKind k) noexcept { return k.attitude == AttitudeLaw::px4; }
inline bool indi_pairs(ControllerKind k) noexcept { return k.attitude == AttitudeLaw::indi; }

/// [controller]'s tables (its `name` is the ControllerKind, read beside them).
template <> struct Schema<ControllerParams<double>> {
  /// Members without a key of their own: `loops`, which the run sets from LoopRates at its control rate
  /// (controller_params()), so that a new control rate keeps each loop's rate.
  static constexpr std::size_t derived_members = 1;
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.table(Key{"model", "", finite, "the controller's model of the vehicle: a copy of [vehicle] unless set"}, p.model);
    v.table(Key{"position", "", finite, "the position loop, [P] Eq. (10)-(12)"}, p.position);
    v.table(Key{"angle", "", finite, "the angle loop (C6)"}, p.angle);
    v.table(Key{"rate", "", finite, "the rate loop, [P] Eq. (13)-(21)"}, p.rate);
    v.table(Key{"bio_integral", "", finite,
                "bbi's disturbance integral (C15); its backstepping part is [controller.position]", false, nullptr,
                bbi_pairs},
            p.bio_integral);
    v.table(Key{"geometric_position", "", finite, "the position loop of lee, [L] Eq. (15)", false, nullptr,
                geometric_position_pairs},
            p.geometric_position);
    v.table(Key{"geometric_attitude", "", finite, "the attitude law of lee and *-lee, [L] Eq. (10)-(16)", false,
                nullptr, geometric_attitude_pairs},
            p.geometric_attitude);
    v.table(Key{"px4_position", "", finite, "px4's position and velocity loops", false, nullptr, px4_position_pairs},
            p.px4_position);
    v.table(Key{"px4_attitude", "", finite, "px4's attitude P, [B] Sec. 3", false, nullptr, px4_attitude_pairs},
            p.px4_attitude);
    v.table(Key{"px4_rate", "", finite, "px4's rate PID", false, nullptr, px4_attitude_pairs}, p.px4_rate);
    v.table(
        Key{"indi", "", finite, "the INDI attitude law of *-indi (Smeur et al. 2016, C20)", false, nullptr, indi_pairs},
        p.indi);
  }
};

/// The outer loops' own rates, keys of [controller] beside its tables (docs/controllers.md, "Loops at their
/// own rates"); the rate loop runs at the control rate.
template <> struct Schema<LoopRates> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.optional_number(Key{"position_rate_hz", "Hz", positive,
                          "position loop rate, a whole divisor of control_rate_hz; absent: the control rate"},
                      p.position_rate_hz);
    v.optional_number(Key{"attitude_rate_hz", "Hz", positive,
                          "attitude loop rate ([P]'s angle loop, px4's attitude P; lee's law runs at the control "
                          "rate), a whole divisor of control_rate_hz; absent: the control rate"},
                      p.attitude_rate_hz);
  }
};

// ---------------------------------------------------------------------------------------------------
// Simulator structs
// ---------------------------------------------------------------------------------------------------
template <> struct Schema<PlantState<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"p_W", "m", finite, "position; inside the [limits] altitude band"}, p.p_W);
    v.vector(Key{"v_W", "m/s", finite, "velocity, world frame"}, p.v_W);
    v.vector(
        Key{"euler", "rad", finite, "ZYX Euler angles (phi, theta, psi); off the singularity, within the tilt limit"},
        p.euler);
    v.vector(Key{"w_B", "rad/s", finite, "body rates (p, q, r)"}, p.w_B);
  }
};

template <> struct Schema<SensorNoise> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.seed(Key{"seed", "", seed_bounds, "seed of the generator (--seed overrides it)", true}, p.seed);
    v.vector(Key{"position_m", "m", non_negative, "standard deviation of p_W per axis"}, p.position_m);
    v.vector(Key{"velocity_mps", "m/s", non_negative, "of v_W"}, p.velocity_mps);
    v.vector(Key{"attitude_rad", "rad", non_negative, "of (phi, theta, psi)"}, p.attitude_rad);
    v.vector(Key{"rate_radps", "rad/s", non_negative, "of w_B"}, p.rate_radps);
  }
};

template <> struct Schema<MotorLag> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.number(Key{"time_constant_s", "s", positive, "first-order rotor time constant", true}, p.time_constant_s);
    v.vector(Key{"initial_speed_radps", "rad/s", finite,
                 "rotor speeds at t = 0 (default: the plant's hover speed), within the plant's limits"},
             p.initial_speed_radps);
  }
};

template <> struct Schema<SafetyLimits> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.optional_number(Key{"altitude_min_m", "m", finite, "z below this ends the run; below altitude_max_m"},
                      p.altitude_min_m);
    v.optional_number(Key{"altitude_max_m", "m", finite, "z above this ends the run"}, p.altitude_max_m);
    v.optional_number(Key{"tilt_max_rad",
                          "rad",
                          {0, pi<double>(), true, false, "(0, pi]", nullptr},
                          "acos(cos phi cos theta) above this ends the run"},
                      p.tilt_max_rad);
    v.optional_number(
        Key{"saturation_max_s", "s", non_negative, "the rotors at their limits for longer than this ends the run"},
        p.saturation_max_s);
    v.optional_number(Key{"euler_margin_rad",
                          "rad",
                          {0, pi<double>() / 2, false, true, "[0, pi/2)", nullptr},
                          "singular when cos(theta) <= sin(margin); absent: cos(theta) <= 1e-6"},
                      p.euler_margin_rad);
    v.optional_number(Key{"tracking_error_max_m", "m", positive,
                          "the distance |p_W - p_d| from the reference above this ends the run"},
                      p.tracking_error_max_m);
  }
};

template <> struct Schema<DisturbanceStep> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.number(Key{"t_s", "s", finite, "from t_s on (until the next step) the step term is value", true}, p.t_s);
    v.vector(Key{"value", "", finite, "the step level (N or N m)", true}, p.value);
  }
};

template <> struct Schema<DisturbanceSinusoid> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"amplitude", "", finite, "amplitude sin(2 pi f t + phase) (N or N m)", true}, p.amplitude);
    v.number(Key{"frequency_hz", "Hz", non_negative, "f", true}, p.frequency_hz);
    v.number(Key{"phase_rad", "rad", finite, "phase"}, p.phase_rad);
  }
};

template <> struct Schema<DisturbanceGust> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.number(Key{"t_s", "s", finite, "start of the 1-cos gust", true}, p.t_s);
    v.number(Key{"duration_s", "s", positive, "its length", true}, p.duration_s);
    v.vector(Key{"peak", "", finite, "peak (N or N m): peak (1 - cos(2 pi (t - t_s) / duration_s)) / 2", true}, p.peak);
  }
};

template <> struct Schema<Disturbance> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"constant", "", finite, "always on (N or N m)"}, p.constant);
    v.rows(Key{"steps", "", finite, "{ t_s, value }, t_s strictly increasing; 0 before the first"}, p.steps);
    v.rows(Key{"sinusoids", "", finite, "{ amplitude, frequency_hz, phase_rad = 0 }"}, p.sinusoids);
    v.rows(Key{"gusts", "", finite, "{ t_s, duration_s, peak }"}, p.gusts);
  }
};

template <> struct Schema<Disturbances> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.table(Key{"force_W", "N", finite, "the force dv of [P] Eq. (1), world frame"}, p.force_W);
    v.table(Key{"torque_B", "N m", finite, "the moment M_d, body frame"}, p.torque_B);
  }
};

template <> struct Schema<Waypoint> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.number(Key{"t_s", "s", finite, "when the path passes the waypoint; after the previous one's", true}, p.t_s);
    v.vector(Key{"p_W", "m", finite, "position", true}, p.p_W);
    v.vector(Key{"v_W", "m/s", finite, "velocity there"}, p.v_W);
    v.vector(Key{"a_W", "m/s^2", finite, "acceleration there"}, p.a_W);
  }
};

template <> struct Schema<Helix<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.number(Key{"radius_m", "m", finite, "r of x = r sin(w t), y = r sin(w t + pi/2), [P] Sec. 4.1"}, p.radius_m);
    v.number(Key{"angular_rate_radps", "rad/s", finite, "w"}, p.angular_rate_radps);
    v.number(Key{"z0_m", "m", finite, "z at t = 0 (world z up: -8 is 8 m below the origin, F1)"}, p.z0_m);
    v.number(Key{"climb_rate_mps", "m/s", finite, "c of z = z0 + c t"}, p.climb_rate_mps);
    v.number(Key{"psi_rad", "rad", finite, "yaw"}, p.psi_rad);
  }
};

template <> struct Schema<Hover<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"p_W", "m", finite, "the position to hold", true}, p.p_W);
    v.number(Key{"psi_rad", "rad", finite, "yaw"}, p.psi_rad);
  }
};

template <> struct Schema<Step> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"p_before_W", "m", finite, "held until t_s", true}, p.p_before_W);
    v.vector(Key{"p_after_W", "m", finite, "held from t_s on", true}, p.p_after_W);
    v.number(Key{"t_s", "s", finite, "time of the step", true}, p.t_s);
    v.number(Key{"psi_rad", "rad", finite, "yaw"}, p.psi_rad);
  }
};

/// Waypoints as a file holds them (the library class is built from this).
struct WaypointsFile {
  double psi_rad = 0;
  std::vector<Waypoint> waypoints;
};
template <> struct Schema<WaypointsFile> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.number(Key{"psi_rad", "rad", finite, "yaw"}, p.psi_rad);
    v.rows(Key{"waypoints", "", finite, "at least 2 tables { t_s, p_W, v_W = 0, a_W = 0 }", true}, p.waypoints);
  }
};

/// The kinds of [reference]: `kind = NAME` says which table the section's other keys are, each given here
/// with its defaults (the helix's are [P] Sec. 4.1's). f(name, table) once per kind, in this order.
template <typename F> void reference_kinds(F&& f) {
  f("helix", Helix<double>{});
  f("hover", Hover<double>{});
  f("step", Step{});
  f("waypoints", WaypointsFile{});
}
/// A reference built from its kind's table, and the table a reference is written as.
inline ReferenceVariant reference_of(const Helix<double>& h) { return h; }
inline ReferenceVariant reference_of(const Hover<double>& h) { return h; }
inline ReferenceVariant reference_of(const Step& s) { return s; }
inline ReferenceVariant reference_of(WaypointsFile w) { return Waypoints(std::move(w.waypoints), w.psi_rad); }
template <typename T> struct HeldAs { using type = T; };  ///< the variant's alternative of a kind's table
template <> struct HeldAs<WaypointsFile> { using type = Waypoints; };
inline const Helix<double>& table_of(const Helix<double>& h) { return h; }
inline const Hover<double>& table_of(const Hover<double>& h) { return h; }
inline const Step& table_of(const Step& s) { return s; }
inline WaypointsFile table_of(const Waypoints& w) { return {w.psi_rad(), w.waypoints()}; }
/// f(name, table) for the kind r holds.
template <typename F> void with_reference(const ReferenceVariant& r, F&& f) {
  reference_kinds([&](const char* name, const auto& proto) {
    using Held = typename HeldAs<std::decay_t<decltype(proto)>>::type;
    if (const auto* held = std::get_if<Held>(&r)) f(name, table_of(*held));
  });
}

// ---------------------------------------------------------------------------------------------------
// Wind, drag, sensors and the estimator (docs/simulator.md, "Wind, drag, sensors and the estimator")
// ---------------------------------------------------------------------------------------------------
inline constexpr Named<TurbulenceSeverity> severities[] = {{"none", TurbulenceSeverity::none},
                                                           {"light", TurbulenceSeverity::light},
                                                           {"moderate", TurbulenceSeverity::moderate},
                                                           {"severe", TurbulenceSeverity::severe}};
inline constexpr Named<EstimatorKind> estimator_kinds[] = {{"truth", EstimatorKind::truth},
                                                           {"complementary", EstimatorKind::complementary}};

template <> struct Schema<WindParams> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.vector(Key{"mean_W", "m/s", finite, "mean wind (velocity of the air), world frame"}, p.mean_W);
    v.choice(Key{"severity", "", finite,
                 "Dryden turbulence, MIL-F-8785C low altitude: \"none\", \"light\", \"moderate\", \"severe\" "
                 "(W20 = 0, 15, 30, 45 kt)"},
             p.severity, severities);
    v.number(Key{"altitude_m", "m", closed(wind_altitude_range),
                 "altitude of the Dryden scale lengths and intensities (clamped to 10..1000 ft)"},
             p.altitude_m);
    v.number(Key{"airspeed_mps", "m/s", closed(wind_airspeed_range),
                 "V of Taylor's frozen turbulence; 0: abs(mean_W); turbulence needs V > 0"},
             p.airspeed_mps);
    v.number(Key{"sample_rate_hz", "Hz", closed(wind_sample_rate_range),
                 "grid of the precomputed turbulence, interpolated linearly between points"},
             p.sample_rate_hz);
    v.seed(Key{"seed", "", seed_bounds, "seed of the turbulence"}, p.seed);
  }
};

template <> struct Schema<AeroParams<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.number(Key{"rotor_drag_xy_Nspm", "N s/m", closed(drag_coefficient_range),
                 "k_d: rotor drag in the rotor plane at hover thrust, scaled by T / m g (C16)"},
             p.rotor_drag_xy_Nspm);
    v.number(Key{"rotor_drag_z_Nspm", "N s/m", closed(drag_coefficient_range), "k_z: the same along z_B (C16)"},
             p.rotor_drag_z_Nspm);
    v.number(Key{"body_drag_kgpm", "kg/m", closed(drag_coefficient_range),
                 "c = 1/2 rho C_D A of the body drag -c abs(v_air) v_air (C16)"},
             p.body_drag_kgpm);
  }
};

template <> struct Schema<ImuModelParams> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.number(Key{"rate_hz", "Hz", closed(sensor_rate_range), "sample rate; divides control_rate_hz"}, p.rate_hz);
    v.number(Key{"latency_s", "s", closed(sensor_delay_range), "delivery delay of each sample"}, p.latency_s);
    v.number(Key{"gyro_noise_density", "rad/s/sqrt(Hz)", non_negative, "gyro white noise N_g"}, p.gyro_noise_density);
    v.number(Key{"accel_noise_density", "m/s^2/sqrt(Hz)", non_negative, "accelerometer white noise N_a"},
             p.accel_noise_density);
    v.vector(Key{"gyro_bias_radps", "rad/s", finite, "gyro bias at t = 0"}, p.gyro_bias_radps);
    v.vector(Key{"accel_bias_mps2", "m/s^2", finite, "accelerometer bias at t = 0"}, p.accel_bias_mps2);
    v.number(Key{"gyro_bias_walk", "rad/s^2/sqrt(Hz)", non_negative, "gyro bias random walk K_g"}, p.gyro_bias_walk);
    v.number(Key{"accel_bias_walk", "m/s^3/sqrt(Hz)", non_negative, "accelerometer bias random walk K_a"},
             p.accel_bias_walk);
    v.seed(Key{"seed", "", seed_bounds, "seed of the IMU's errors"}, p.seed);
  }
};

template <> struct Schema<PositionSensorParams> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.number(Key{"rate_hz", "Hz", closed(sensor_rate_range), "sample rate; divides control_rate_hz"}, p.rate_hz);
    v.number(Key{"delay_s", "s", closed(sensor_delay_range),
                 "delivery delay; plus imu.latency_s below 512 IMU periods (the estimator's history)"},
             p.delay_s);
    v.number(Key{"position_noise_m", "m", non_negative, "standard deviation of p_W per axis"}, p.position_noise_m);
    v.number(Key{"velocity_noise_mps", "m/s", non_negative, "of v_W (with velocity = true)"}, p.velocity_noise_mps);
    v.number(Key{"heading_noise_rad", "rad", non_negative, "of psi (with heading = true)"}, p.heading_noise_rad);
    v.flag(Key{"velocity", "", finite, "also measures v_W (GNSS-like)"}, p.velocity);
    v.flag(Key{"heading", "", finite, "also measures the heading psi (motion capture)"}, p.heading);
    v.seed(Key{"seed", "", seed_bounds, "seed of the position sensor's errors"}, p.seed);
  }
};

template <> struct Schema<AttitudeFilterParams<double>> {
  /// gravity_mps2: not a key; the simulator sets it to the controller model's gravity.
  static constexpr std::size_t derived_members = 1;
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.number(Key{"k_p_per_s", "1/s", non_negative, "k_P on the gravity-direction error (Mahony et al. 2008)"},
             p.k_p_per_s);
    v.number(Key{"k_i_per_s2", "1/s^2", non_negative, "k_I of the gyro-bias estimate (Mahony et al. 2008)"},
             p.k_i_per_s2);
    v.number(Key{"accel_gate", "", {0, 1}, "the accelerometer corrects only while abs(abs(f) - g) <= gate g (C17)"},
             p.accel_gate);
    v.number(Key{"heading_gain", "", {0, 1}, "fraction of the heading error removed per heading sample (C17)"},
             p.heading_gain);
    v.number(
        Key{"heading_bias_gain", "1/s", non_negative, "gyro-bias change per rad of heading error per sample (C17)"},
        p.heading_bias_gain);
    v.number(Key{"gyro_bias_limit_radps", "rad/s", non_negative, "bound of the bias estimate per axis (C17)"},
             p.gyro_bias_limit_radps);
  }
};

template <> struct Schema<TranslationFilterParams<double>> {
  /// gravity_mps2: not a key; the simulator sets it to the controller model's gravity.
  static constexpr std::size_t derived_members = 1;
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.number(Key{"accel_noise_density", "m/s^2/sqrt(Hz)", positive,
                 "sigma_a of the white-noise acceleration model (Bar-Shalom et al. 2001)"},
             p.accel_noise_density);
    v.number(Key{"position_noise_m", "m", positive, "the filter's standard deviation of one position sample"},
             p.position_noise_m);
    v.number(Key{"velocity_noise_mps", "m/s", positive, "of one velocity sample"}, p.velocity_noise_mps);
    v.number(Key{"initial_position_std_m", "m", positive, "initial standard deviation of p"}, p.initial_position_std_m);
    v.number(Key{"initial_velocity_std_mps", "m/s", positive, "initial standard deviation of v"},
             p.initial_velocity_std_mps);
  }
};

template <> struct Schema<EstimatorParams<double>> {
  template <typename V, typename P> static void fields(V& v, P& p) {
    v.table(Key{"attitude", "", finite, "the complementary attitude filter (Mahony et al. 2008, C17)"}, p.attitude);
    v.table(Key{"translation", "", finite, "the position and velocity Kalman filter (C17)"}, p.translation);
    v.number(Key{"tilt_gain_per_s", "1/s", non_negative,
                 "position-aided tilt correction: turn k e3 x dv / g per position sample (C17)"},
             p.tilt_gain_per_s);
    v.number(Key{"tilt_bias_gain_per_s", "1/s", non_negative, "gyro-bias change per rad of that turn (C17)"},
             p.tilt_bias_gain_per_s);
  }
};

inline constexpr Named<ScenarioPreset> scenario_presets[] = {{"paper", ScenarioPreset::paper},
                                                             {"crazyflie", ScenarioPreset::crazyflie}};
/// The top-level key that chooses what a file's other keys default to (read before them: scenario_file.cpp).
template <typename V, typename S> void preset_fields(V& v, S& s) {
  v.choice(Key{"preset", "", finite,
               "what every key not set defaults to: \"paper\" ([P] Table 1 and 2) or \"crazyflie\" (the "
               "Crazyflie 2.1, docs/crazyflie.md)"},
           s.preset, scenario_presets);
}

/// The top-level key that chooses what the controller runs on: a member of Scenario itself.
template <typename V, typename S> void estimator_fields(V& v, S& s) {
  v.choice(Key{"estimator", "", finite,
               "what the controller reads: \"truth\" (the state, plus [noise]) or \"complementary\" (the "
               "estimator on [imu] and [position_sensor])"},
           s.estimator, estimator_kinds);
}

/// The top-level timing keys and [integrator]: members of Scenario itself.
template <typename V, typename S> void timing_fields(V& v, S& s) {
  v.number(Key{"control_rate_hz", "Hz", closed(control_rate_range), "control rate (default: the paper preset's)"},
           s.control_rate_hz);
  v.number(Key{"log_rate_hz", "Hz", closed(log_rate_range), "CSV row rate; at most the control rate, dividing it"},
           s.log_rate_hz);
  v.number(Key{"duration_s", "s", closed(duration_range), "simulated time, a whole number of log periods", true},
           s.duration_s);
}
/// [integrator]'s keys; `substeps` only when asked for (the outputs write it for rk4 alone, the one method
/// that reads it).
template <typename V, typename S> void integrator_fields(V& v, S& s, bool with_substeps = true) {
  v.choice(Key{"method", "", finite,
               "CVODE \"adams\" (fixed-point) or \"bdf\" (Newton), or Runge-Kutta \"rk4\" or \"dopri5\"", false,
               "integrator"},
           s.method, methods);
  v.number(Key{"rtol", "", closed(rtol_range), "relative tolerance (CVODE and dopri5)"}, s.rtol);
  v.number(Key{"atol", "", closed(atol_range), "absolute tolerance (CVODE and dopri5)"}, s.atol);
  if (with_substeps)
    v.count(Key{"substeps", "", closed(substeps_range), "rk4: equal steps per control period"}, s.substeps);
}
/// The run settings at the top level of the CSV metadata and of the JSON summary, by their output names
/// (Key::output_name()): the timing keys, then the integrator's.
template <typename V, typename S> void run_settings(V& v, S& s) {
  timing_fields(v, s);
  integrator_fields(v, s, s.method == Method::rk4);
}

// ---------------------------------------------------------------------------------------------------
// The scenario's sections
// ---------------------------------------------------------------------------------------------------
/// Which runs read a section: the CSV metadata writes a section only for the runs that read it.
enum class ReadBy { every_run, estimator };  ///< estimator: only with estimator = "complementary"

/// One section of a scenario file: a [table], or keys at the file's top level (key "").
struct Section {
  const char* key;      ///< its TOML table ("" for keys at the top level), the prefix of its key paths
  const char* comment;  ///< one line: what it is (its header's comment in --dump-scenario)
  int metadata_rank;    ///< its place in the CSV metadata, which keeps its historical order; -1: not written
  ReadBy read_by = ReadBy::every_run;
  const char* absent = nullptr;  ///< for a section a scenario may lack: what a run without it does
  /// The prefix of its key paths: "vehicle." or "" at the top level.
  std::string prefix() const { return *key == '\0' ? std::string() : std::string(key) + "."; }
};

/// Keys that are members of Scenario itself, read through one of the fields functions above.
template <typename Fields, typename S> struct ScenarioKeys { S& s; };
struct PresetKeys {
  template <typename V, typename S> static void fields(V& v, S& s) { preset_fields(v, s); }
};
struct TimingKeys {
  template <typename V, typename S> static void fields(V& v, S& s) { timing_fields(v, s); }
};
struct IntegratorKeys {
  template <typename V, typename S> static void fields(V& v, S& s, bool with_substeps = true) {
    integrator_fields(v, s, with_substeps);
  }
};
struct EstimatorKeys {
  template <typename V, typename S> static void fields(V& v, S& s) { estimator_fields(v, s); }
};
template <typename Fields, typename S> ScenarioKeys<Fields, S> keys(S& s) { return {s}; }

/// [controller]: the pair's name, the loops' rates and the parameter tables (Schema<LoopRates>, then
/// Schema<ControllerParams>).
template <typename S> struct ControllerSection { S& s; };

/// A section a scenario may lack (std::optional), with what its keys default to when a file gives it.
template <typename T> struct OptionalSection {
  std::optional<T>& member;  ///< const for the writers
  T defaults;
};
template <typename T> struct OptionalSection<const T> {
  const std::optional<T>& member;
  T defaults;
};

/// [motor]'s defaults: unless given, the rotors start at the plant's hover speed (the vehicle starts trimmed).
inline MotorLag motor_defaults(const VehicleParams<double>& plant) {
  MotorLag m;
  m.initial_speed_radps = Vec4<double>::Constant(plant.hover_rotor_speed());
  return m;
}

/// Whether a section is off (the CSV metadata then writes `key=none`): only the wind and the drag can be.
inline bool section_off(const WindParams& w) { return w.severity == TurbulenceSeverity::none && w.mean_W.isZero(0); }
inline bool section_off(const AeroParams<double>& a) { return !a.enabled(); }
template <typename T> bool section_off(const T&) { return false; }

template <typename T, typename S> using Member = std::conditional_t<std::is_const_v<S>, const T, T>;

/// The file's own keys at its top level, read before its sections (the first table of docs/scenarios.md):
/// v.version(key, doc) for the schema version a loader checks first, then v.text(key, member, default_text,
/// doc) for the scenario's name and description. The loader, --dump-scenario and the docs walk this.
template <typename V, typename S> void file_keys(V& v, S& s) {
  v.version("schema_version", "the schema of this file");
  v.text("name", s.name, "the file name without `.toml`", "CSV metadata `scenario`, the summary");
  v.text("description", s.description, "\"\"", "one line, shown by `--list` for the built-ins");
}

/// Every section of a scenario file, in the order the loader reads them (its "unknown key" message lists
/// them so): v.section(Section, member) once per section, where member is a table's struct, a
/// ScenarioKeys<...>, a ControllerSection, the ReferenceVariant or an OptionalSection. The loader,
/// validate(), the numeric key paths, --dump-scenario, the CSV metadata and docs/scenarios.md walk this.
template <typename V, typename S> void scenario_sections(V& v, S& s) {
  v.section(Section{"", "the file's top level: what its keys default to", -1}, keys<PresetKeys>(s));
  v.section(Section{"", "the file's top level: the run's timing", 0}, keys<TimingKeys>(s));
  v.section(Section{"integrator", "CVODE (docs/simulator.md, \"Integrator\")", 1}, keys<IntegratorKeys>(s));
  v.section(Section{"vehicle", "the plant, [P] Table 1", 5}, s.vehicle);
  v.section(Section{"controller",
                    "the pair and its parameters; [controller.model] is the controller's model of the plant", 6},
            ControllerSection<S>{s});
  v.section(Section{"initial_state", "the plant's state at t = 0", 4}, s.initial_state);
  v.section(Section{"reference", "the reference the controller tracks (required)", 3}, s.reference);
  v.section(Section{"disturbance", "forces and moments on the plant", 2}, s.disturbance);
  v.section(Section{"noise", "seeded sensor noise", 7, ReadBy::every_run, "the controller measures the exact state"},
            OptionalSection<Member<SensorNoise, S>>{s.noise, SensorNoise{}});
  v.section(
      Section{"motor", "first-order rotor dynamics", 8, ReadBy::every_run, "the rotors follow their commands at once"},
      OptionalSection<Member<MotorLag, S>>{s.motor, motor_defaults(s.vehicle)});
  v.section(Section{"limits", "safety limits; absent: no limit", 9}, s.limits);
  v.section(Section{"", "the file's top level: what the controller reads", 12}, keys<EstimatorKeys>(s));
  v.section(Section{"wind", "mean wind and Dryden turbulence; it acts through [drag] only", 10}, s.wind);
  v.section(Section{"drag", "rotor and body drag on the air-relative velocity; 0: none", 11}, s.drag);
  v.section(Section{"imu", "the IMU (read with estimator = \"complementary\")", 13, ReadBy::estimator}, s.imu);
  v.section(Section{"position_sensor", "the position sensor (read with estimator = \"complementary\")", 14,
                    ReadBy::estimator},
            s.position_sensor);
  v.section(Section{"estimator_gains", "the estimator's gains (read with estimator = \"complementary\")", 15,
                    ReadBy::estimator},
            s.estimator_gains);
}
}  // namespace bioquad::sim::schema
