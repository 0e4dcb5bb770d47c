// The Crazyflie 2.1 vehicle, the `crazyflie` preset, its gain and scenario scaling rules, and the built-in
// Crazyflie scenarios (bioquad/crazyflie.hpp, crazyflie_scenario.hpp, docs/crazyflie.md). The expected
// values are computed here from the sources' numbers, not read back from the code under test.
#include <bioquad/crazyflie.hpp>
#include <bioquad/sim/crazyflie_scenario.hpp>
#include <bioquad/sim/external_controller.hpp>
#include <bioquad/sim/overrides.hpp>
#include <bioquad/sim/scenario_file.hpp>
#include <bioquad/sim/simulator.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace bioquad::sim {
namespace {

// platform_defaults_cf2.h of the pinned firmware (2.1+ propellers), typed here from the header.
constexpr double fw_mass_kg = 0.029, fw_arm_length_m = 0.046, fw_thrust_max_N = 0.12,
                 fw_thrust2torque_m = 0.0069928948992470565;

template <typename Scalar> class CrazyflieVehicle : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(CrazyflieVehicle, Scalars);

TYPED_TEST(CrazyflieVehicle, HoversOnAQuarterOfItsWeightPerRotorAndTopsOutAtTheFirmwaresThrustMax) {
  using S = TypeParam;
  const VehicleParams<S> v = crazyflie_vehicle<S>();
  const double tol = std::is_same_v<S, float> ? 1e-6 : 1e-12;
  EXPECT_NEAR(double(v.mass_kg), fw_mass_kg, tol);
  const double w_h = double(v.hover_rotor_speed()), b = double(v.thrust_coeff);
  EXPECT_NEAR(4 * b * w_h * w_h / (fw_mass_kg * 9.81), 1.0, 1e-5);
  const double w_max = double(v.rotor_speed_max_radps);
  EXPECT_NEAR(b * w_max * w_max / fw_thrust_max_N, 1.0, 1e-5);
  EXPECT_NEAR(double(v.arm_m), fw_arm_length_m / std::sqrt(2.0), 1e-7);
  EXPECT_NEAR(double(v.drag_coeff) / b, fw_thrust2torque_m, 1e-7);
  EXPECT_EQ(double(v.rotor_speed_min_radps), 0.0);
}

// GIVEN a torque the firmware's power distribution turns into motor forces (force-torque mode, its formula:
// f_i = T/4 -+ tau_x / (4 a) -+ tau_y / (4 a) -+ tau_z / (4 c), a = 0.707106781 ARM_LENGTH, c = THRUST2TORQUE)
// WHEN bioquad's rotors at the same places give the same forces
// THEN roll, pitch and thrust agree and yaw is reversed: the two frames are mirror images in spin.
TEST(CrazyflieVehicle, FirmwareMotorsAtBioquadsRotorPlacesGiveItsRollAndPitchAndTheOppositeYaw) {
  const VehicleParams<double> v = crazyflie_vehicle<double>();
  const RotorAllocation<double> alloc = RotorAllocation<double>::make(v);
  const double a = 0.707106781 * fw_arm_length_m, c = fw_thrust2torque_m;
  const double T = 0.3, tx = 1.1e-3, ty = -0.7e-3, tz = 0.4e-4;
  // M1 front-right, M2 rear-right, M3 rear-left, M4 front-left (power_distribution_quadrotor.c)
  const double r = tx / (4 * a), p = ty / (4 * a), y = tz / (4 * c);
  const double m1 = T / 4 - r - p - y, m2 = T / 4 - r + p + y, m3 = T / 4 + r + p - y, m4 = T / 4 + r - p + y;
  // bioquad's rotors 1..4: rear-left (M3), rear-right (M2), front-right (M1), front-left (M4)
  const Vec4<double> forces(m3, m2, m1, m4);
  const Vec4<double> speeds = (forces / v.thrust_coeff).cwiseSqrt();
  const Wrench<double> w = alloc.wrench(speeds);
  EXPECT_NEAR(w.thrust_N, T, 1e-12);
  EXPECT_NEAR(w.tau_B.x(), tx, 1e-9);
  EXPECT_NEAR(w.tau_B.y(), ty, 1e-9);
  EXPECT_NEAR(w.tau_B.z(), -tz, 1e-9);
}

TEST(CrazyflieScaling, AccelerationsKeepTheirShareOfEachVehiclesMarginAboveHover) {
  // [P]'s vehicle: b = 2.9e-6, 700 rad/s, 0.18 kg; the Crazyflie: 4 x 0.12 N on 0.029 kg.
  const double tw_paper = 4 * 2.9e-6 * 700 * 700 / (0.18 * 9.81), tw_cf = 4 * fw_thrust_max_N / (fw_mass_kg * 9.81);
  EXPECT_NEAR(thrust_to_weight(crazyflie_vehicle<double>()), tw_cf, 1e-9);
  const CrazyflieScaling k = crazyflie_scaling();
  EXPECT_NEAR(k.length, 1.0 / 8, 1e-15);
  EXPECT_NEAR(k.accel, (tw_cf - 1) / (tw_paper - 1), 1e-9);
  EXPECT_NEAR(k.time, std::sqrt(k.length / k.accel), 1e-12);
  EXPECT_NEAR(k.force, fw_mass_kg / 0.18 * k.accel, 1e-12);

  const Scenario helix = *builtin_scenario("crazyflie_helix");
  const Helix<double>& h = std::get<Helix<double>>(helix.reference);
  EXPECT_NEAR(h.radius_m, 1.0, 1e-15);
  // [P] Sec. 4.1: r w^2 = 8 x 0.1^2; the climb 0.2 m/s; 100 s from [0 0 -8]
  EXPECT_NEAR(h.radius_m * h.angular_rate_radps * h.angular_rate_radps / (8 * 0.01), k.accel, 1e-12);
  EXPECT_NEAR(h.climb_rate_mps, 0.2 * k.length / k.time, 1e-12);
  EXPECT_NEAR(helix.duration_s, 100 * k.time, 0.005);
  EXPECT_NEAR(helix.initial_state.p_W.z(), -1.0, 1e-15);
  EXPECT_EQ(helix.preset, ScenarioPreset::crazyflie);

  const Scenario disturbed = *builtin_scenario("crazyflie_disturbed");
  const auto& steps = disturbed.disturbance.force_W.steps;
  ASSERT_EQ(steps.size(), 4u);
  EXPECT_NEAR(steps[0].t_s, 20 * k.time, 1e-12);
  EXPECT_NEAR(steps[3].value.z(), 0.6 * k.force, 1e-15);
  EXPECT_NEAR(steps[1].value.x(), 0.4 * k.force, 1e-15);
}

TEST(CrazyflieGains, WhatCarriesMassOrInertiaScalesWithItAndTimeConstantsStay) {
  const Scenario paper = default_scenario("p");
  const VehicleParams<double> cf = crazyflie_vehicle<double>();
  const ControllerParams<double> g = scale_gains(paper.controller, paper.vehicle, cf);
  const ControllerParams<double>& p = paper.controller;
  const double m = fw_mass_kg / 0.18;
  const Vec3<double> i(16.571710e-6 / 2.5e-4, 16.655602e-6 / 2.5e-4, 29.261652e-6 / 3.738e-4);
  // forces: N/m, N s/m
  EXPECT_DOUBLE_EQ(g.geometric_position.k_x.x(), p.geometric_position.k_x.x() * m);
  EXPECT_DOUBLE_EQ(g.geometric_position.k_v.z(), p.geometric_position.k_v.z() * m);
  // torques, per axis: N m/rad, N m s/rad, N m, kg m^2, and a filter in N m (its B and D, not its A)
  for (int a = 0; a < 3; ++a) {
    EXPECT_DOUBLE_EQ(g.geometric_attitude.k_R[a], p.geometric_attitude.k_R[a] * i[a]);
    EXPECT_DOUBLE_EQ(g.geometric_attitude.k_Omega[a], p.geometric_attitude.k_Omega[a] * i[a]);
    EXPECT_DOUBLE_EQ(g.rate.smc.k_s[a], p.rate.smc.k_s[a] * i[a]);
    EXPECT_DOUBLE_EQ(g.rate.sat.k_s[a], p.rate.sat.k_s[a] * i[a]);
    EXPECT_DOUBLE_EQ(g.rate.bsmc.filter.B[a], p.rate.bsmc.filter.B[a] * i[a]);
    EXPECT_DOUBLE_EQ(g.rate.bsmc.filter.D[a], p.rate.bsmc.filter.D[a] * i[a]);
    EXPECT_DOUBLE_EQ(g.rate.bsmc.filter.A[a], p.rate.bsmc.filter.A[a]);
    EXPECT_DOUBLE_EQ(g.rate.fbsmc.surface_gain[a], p.rate.fbsmc.surface_gain[a] * i[a]);
    // 1/s, 1/s^2 and m-valued filters stay
    EXPECT_DOUBLE_EQ(g.position.k_P[a], p.position.k_P[a]);
    EXPECT_DOUBLE_EQ(g.position.k_V[a], p.position.k_V[a]);
    EXPECT_DOUBLE_EQ(g.position.position_filter.B[a], p.position.position_filter.B[a]);
    EXPECT_DOUBLE_EQ(g.rate.surface.a2[a], p.rate.surface.a2[a]);
    EXPECT_DOUBLE_EQ(g.rate.fbsmc.rate_gain[a], p.rate.fbsmc.rate_gain[a]);
  }
  EXPECT_EQ(g.model.mass_kg, cf.mass_kg);
  EXPECT_EQ(g.model.inertia_kgm2, cf.inertia_kgm2);
}

std::optional<LoadedScenario> parse(const std::string& text, std::string& error) {
  return parse_scenario(text, "test", "t", error);
}

TEST(CrazyflieScenario, ThePresetKeySetsWhatTheFileDoesNotAndTheFileOverridesIt) {
  const std::string body = "duration_s = 1\n[reference]\nkind = \"hover\"\np_W = [0, 0, 0]\n";
  std::string error;
  const auto cf = parse("schema_version = 2\npreset = \"crazyflie\"\n" + body, error);
  ASSERT_TRUE(cf) << error;
  EXPECT_EQ(cf->scenario.vehicle.mass_kg, fw_mass_kg);
  EXPECT_EQ(cf->scenario.controller.model.mass_kg, fw_mass_kg);
  EXPECT_EQ(cf->scenario.control_rate_hz, 1000);
  EXPECT_EQ(cf->scenario.loop_rates.position_rate_hz, std::optional<double>(100));
  EXPECT_EQ(cf->scenario.loop_rates.attitude_rate_hz, std::optional<double>(500));
  ASSERT_TRUE(cf->scenario.motor);
  EXPECT_EQ(cf->scenario.motor->time_constant_s, 0.0125);
  EXPECT_EQ(std::string(controller_name(cf->scenario.kind)), "bb-fbsmc");
  EXPECT_GT(cf->scenario.drag.rotor_drag_xy_Nspm, 0);

  const auto paper = parse("schema_version = 2\n" + body, error);
  ASSERT_TRUE(paper) << error;
  EXPECT_EQ(paper->scenario.vehicle.mass_kg, 0.18);
  EXPECT_EQ(paper->scenario.preset, ScenarioPreset::paper);

  const auto heavier =
      parse("schema_version = 2\npreset = \"crazyflie\"\n" + body + "[vehicle]\nmass_kg = 0.0325\n", error);
  ASSERT_TRUE(heavier) << error;
  EXPECT_EQ(heavier->scenario.vehicle.mass_kg, 0.0325);
  EXPECT_EQ(heavier->scenario.vehicle.arm_m, cf->scenario.vehicle.arm_m);

  EXPECT_FALSE(parse("schema_version = 2\npreset = \"bebop\"\n" + body, error));
  EXPECT_NE(error.find("preset"), std::string::npos) << error;
  EXPECT_NE(error.find("crazyflie"), std::string::npos) << error;
}

TEST(CrazyflieScenario, EveryBuiltInDumpsToAFileThatReadsBackTheSame) {
  for (const CrazyflieBuiltin& b : crazyflie_builtins()) {
    SCOPED_TRACE(b.name);
    const Scenario s = *builtin_scenario(b.name);
    std::string error;
    const auto again = parse(*builtin_scenario_text(b.name), error);
    ASSERT_TRUE(again) << error;
    const Scenario& r = again->scenario;
    EXPECT_EQ(r.preset, ScenarioPreset::crazyflie);
    EXPECT_EQ(r.vehicle.mass_kg, s.vehicle.mass_kg);
    EXPECT_EQ(r.vehicle.rotor_speed_max_radps, s.vehicle.rotor_speed_max_radps);
    EXPECT_EQ(r.controller.rate.fbsmc.filter.B, s.controller.rate.fbsmc.filter.B);
    EXPECT_EQ(r.duration_s, s.duration_s);
    EXPECT_EQ(r.motor.has_value(), s.motor.has_value());
    EXPECT_EQ(r.drag.rotor_drag_xy_Nspm, s.drag.rotor_drag_xy_Nspm);
    EXPECT_EQ(r.reference.index(), s.reference.index());
    EXPECT_FALSE(validate(s)) << validate(s)->what();
  }
}

// The figure-eight's waypoints lie on x = R sin(w t'), y = R/2 sin(2 w t') (R = 1 m), and its peak acceleration is a
// quarter of the margin (T/W - 1) g.
TEST(CrazyflieScenario, TheFigureEightIsALissajousCurveAtAQuarterOfTheMargin) {
  const Scenario s = *builtin_scenario("crazyflie_figure_eight");
  const auto& w = std::get<Waypoints>(s.reference).waypoints();
  ASSERT_GT(w.size(), 30u);
  double peak = 0;
  for (std::size_t n = 1; n + 1 < w.size(); ++n) {
    const double x = w[n].p_W.x(), y = w[n].p_W.y();  // R = 1: y = x cos(w t'), so y^2 = x^2 (1 - x^2)
    EXPECT_NEAR(y * y, x * x * (1 - x * x), 1e-12);
    peak = std::max(peak, w[n].a_W.norm());
  }
  const double margin = (4 * fw_thrust_max_N / (fw_mass_kg * 9.81) - 1) * 9.81;
  EXPECT_LE(peak, 0.25 * margin * (1 + 1e-9));
  EXPECT_GT(peak, 0.25 * margin * 0.97);  // sampled every 1/16 period
}

/// The largest position error at or after t0.
class ErrorAfter final : public SampleObserver {
 public:
  explicit ErrorAfter(double t0) : t0_(t0) {}
  bool on_sample(const Sample& s) override {
    if (s.t_s >= t0_) max_m = std::max(max_m, (s.state.p_W - s.reference.p_W).norm());
    return true;
  }
  double max_m = 0;

 private:
  double t0_;
};

// bioquad's firmware-rate pair, with [P]'s gains carried over by the rule, flies the scaled helix on the
// Crazyflie's loop rates, motor lag and drag: within 2 cm from 20 s on, once the start's 1 m offset is
// flown off.
TEST(CrazyflieScenario, BbFbsmcFliesTheScaledHelix) {
  Scenario s = *builtin_scenario("crazyflie_helix");
  s.duration_s = 30;
  ErrorAfter error(20);
  Simulator sim(s);
  const RunResult r = sim.run(error);
  EXPECT_EQ(r.status, RunStatus::complete) << r.fault;
  EXPECT_LT(error.max_m, 0.02);
}

/// The position error at every 10th sample.
class ErrorTrace final : public SampleObserver {
 public:
  bool on_sample(const Sample& s) override {
    if (s.k % 10 == 0) e.push_back(s.state.p_W - s.reference.p_W);
    return true;
  }
  std::vector<Vec3<double>> e;
};

// GIVEN every pair of the list (bioquad's laws and the baselines lee, px4, indi) with [P]'s gains on [P]'s
// vehicle, and the same pair with scale_gains()'s gains on that vehicle given the Crazyflie's mass and
// inertia (its rotors' thrust and torque coefficients scaled with the mass, so the hover rotor speed and
// thrust-to-weight stay [P]'s)
// WHEN both fly off the same small offset (2 cm, 0.02 rad: no limit binds)
// THEN the errors follow the same trajectory in time: the rule keeps every closed-loop pole. The expected
// trajectory is [P]'s own flight, not the rule's arithmetic. What remains is the gyroscopic coupling
// (I_y - I_z) / I_x, which the Crazyflie's inertia ratios change, second order in the small rates.
TEST(CrazyflieGains, TheRuleKeepsEveryPairsClosedLoop) {
  Scenario paper = default_scenario("p");
  paper.duration_s = 2;
  paper.initial_state.p_W = {0.02, -0.015, 0.01};
  paper.initial_state.euler = {0.02, -0.01, 0.015};
  paper.reference = Hover<double>{};
  const VehicleParams<double> cf = crazyflie_vehicle<double>();
  Scenario scaled = paper;
  const double m = cf.mass_kg / paper.vehicle.mass_kg;
  scaled.vehicle.mass_kg = cf.mass_kg;
  scaled.vehicle.inertia_kgm2 = cf.inertia_kgm2;
  scaled.vehicle.thrust_coeff *= m;
  scaled.vehicle.drag_coeff *= m;
  scaled.controller = scale_gains(paper.controller, paper.controller.model, scaled.vehicle);
  for (const auto& k : controller_kinds) {
    SCOPED_TRACE(k.name);
    paper.kind = scaled.kind = k.kind;
    // [P]'s literal BSMC needs its 10 kHz; the others fly at the firmware's 1 kHz (paper-notes C11)
    const bool literal = k.kind.attitude == AttitudeLaw::euler_angle_loop && k.kind.rate == RateLaw::bio_sliding_mode;
    paper.control_rate_hz = scaled.control_rate_hz = literal ? 10000 : 1000;
    ASSERT_FALSE(validate(scaled)) << validate(scaled)->what();
    ErrorTrace a, b;
    const RunResult ra = Simulator(paper).run(a), rb = Simulator(scaled).run(b);
    ASSERT_EQ(ra.status, RunStatus::complete) << ra.fault;
    ASSERT_EQ(rb.status, RunStatus::complete) << rb.fault;
    ASSERT_EQ(a.e.size(), b.e.size());
    double worst = 0, moved = 0;
    for (std::size_t i = 0; i < a.e.size(); ++i) {
      worst = std::max(worst, (a.e[i] - b.e[i]).norm());
      moved = std::max(moved, (a.e[i] - a.e.front()).norm());
    }
    EXPECT_LT(worst, 0.01 * paper.initial_state.p_W.norm());
    EXPECT_GT(moved, 0.5 * paper.initial_state.p_W.norm());  // the loop acted: not two vehicles at rest
    std::printf("%-10s |e_P - e_cf| max %.3g of the offset\n", k.name, worst / paper.initial_state.p_W.norm());
  }
}

// This program links no Crazyflie driver (as bioquad_sim without the firmware): a cf-* name, from a file, a flag
// or a campaign's list, gets one line saying how to build the firmware in; any other unknown name the list.
TEST(CrazyflieNames, WithoutTheFirmwareACrazyflieNameSaysHowToBuildItIn) {
  ASSERT_TRUE(external_controller_names().empty());
  ASSERT_TRUE(external_code_notice().empty());
  Scenario s = *builtin_scenario("crazyflie_helix");
  const std::optional<std::string> why = set_controller_by_name(s, "cf-mellinger", '\'');
  ASSERT_TRUE(why);
  EXPECT_EQ(why->find('\n'), std::string::npos);
  EXPECT_EQ(why->rfind("controller 'cf-mellinger': the Crazyflie firmware's controllers are not in this build", 0), 0u)
      << *why;
  EXPECT_NE(why->find("-DFETCHCONTENT_SOURCE_DIR_CRAZYFLIE_FIRMWARE="), std::string::npos) << *why;
  EXPECT_NE(why->find("-DBIOQUAD_CRAZYFLIE=ON"), std::string::npos) << *why;
  EXPECT_TRUE(s.external_controller.empty());  // nothing changed
  EXPECT_EQ(std::string(controller_name(s.kind)), "bb-fbsmc");

  const std::optional<std::string> other = set_controller_by_name(s, "pid", '\'');
  ASSERT_TRUE(other);
  EXPECT_EQ(other->rfind("unknown controller 'pid' (one of: cb-smc", 0), 0u) << *other;

  std::string error;
  const std::string file =
      "schema_version = 2\npreset = \"crazyflie\"\nduration_s = 1\n[reference]\nkind = \"hover\"\n"
      "p_W = [0, 0, 0]\n[controller]\nname = \"cf-pid\"\n";
  EXPECT_FALSE(parse(file, error));
  EXPECT_NE(error.find("controller.name: controller \"cf-pid\": the Crazyflie firmware's"), std::string::npos) << error;

  const std::optional<LoadedScenario> loaded = parse(file.substr(0, file.find("[controller]")), error);
  ASSERT_TRUE(loaded) << error;
  ScenarioOverrides o;
  o.controller = "cf-lee";
  Scenario out;
  const std::optional<std::string> flag = apply_overrides(*loaded, o, out);
  ASSERT_TRUE(flag);
  EXPECT_EQ(flag->rfind("--controller: controller 'cf-lee': the Crazyflie firmware's", 0), 0u) << *flag;

  // a pair's name sets the pair and clears an external controller
  s.external_controller = "cf-lee";
  EXPECT_FALSE(set_controller_by_name(s, "bbi-lee"));
  EXPECT_TRUE(s.external_controller.empty());
  EXPECT_EQ(std::string(controller_name(s.kind)), "bbi-lee");
  EXPECT_EQ(scenario_controller_name(s), "bbi-lee");
}

}  // namespace
}  // namespace bioquad::sim
