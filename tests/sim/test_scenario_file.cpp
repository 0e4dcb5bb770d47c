// Scenario files and what they add to the simulator: the built-ins read from their embedded files are
// [P]'s preset exactly; error locations; the waypoint and step references; disturbance shapes; the noise
// generator and the noisy measurement; motor lag as integrator states.
#include <gtest/gtest.h>

#include <bioquad/sim/csv.hpp>
#include <bioquad/sim/noise.hpp>
#include <bioquad/sim/scenario_file.hpp>
#include <bioquad/sim/simulator.hpp>

#include <cmath>
#include <unistd.h>

namespace {

using bioquad::Vec3;
using bioquad::Vec4;
using namespace bioquad::sim;

/// Every parameter of a scenario as its CSV metadata text (write_metadata covers every field).
std::string metadata(const Scenario& s) {
  char path[] = "/tmp/bioquad_metadata_XXXXXX";
  const int fd = ::mkstemp(path);
  EXPECT_GE(fd, 0);
  BufferedWriter out(fd);
  write_metadata(out, s);
  EXPECT_TRUE(out.flush());
  std::string text(std::size_t(::lseek(fd, 0, SEEK_END)), '\0');
  EXPECT_EQ(::pread(fd, text.data(), text.size(), 0), ssize_t(text.size()));
  ::close(fd);
  ::unlink(path);
  return text;
}

LoadedScenario parse(const std::string& text) {
  std::string error;
  std::optional<LoadedScenario> s = parse_scenario(text, "test.toml", "test", error);
  EXPECT_TRUE(s) << error;
  return s ? *s : LoadedScenario{};
}

std::string parse_error(const std::string& text) {
  std::string error;
  EXPECT_FALSE(parse_scenario(text, "test.toml", "test", error));
  return error;
}

const std::string hover_file =
    "schema_version = 2\nduration_s = 0.01\n[reference]\nkind = \"hover\"\np_W = [0, 0, 0]\n";

TEST(ScenarioFile, BuiltinsAreThePaperPresetOnThePaperHelix) {
  // GIVEN the scenarios as the simulator defined them in code before they became files
  const bioquad::Preset<double> preset = bioquad::paper_preset<double>();
  Scenario expected;
  expected.name = "disturbed";
  expected.vehicle = preset.vehicle;
  expected.controller = preset.controller;
  expected.initial_state.p_W = {0, 0, -8};
  expected.reference = bioquad::Helix<double>{};
  expected.disturbance.force_W.steps = {
      {20, {0.2, 0.2, 0.15}}, {40, {0.4, 0.4, 0.3}}, {60, {0.6, 0.6, 0.45}}, {80, {0.8, 0.8, 0.6}}};
  expected.duration_s = 100;
  expected.control_rate_hz = preset.control_rate_hz;
  expected.log_rate_hz = default_log_rate_hz;
  expected.rtol = default_rtol;
  expected.atol = default_atol;
  // and the default safety limits the built-ins add (docs/scenarios.md)
  expected.limits.altitude_min_m = -40;
  expected.limits.altitude_max_m = 40;
  expected.limits.tracking_error_max_m = 20;
  expected.limits.tilt_max_rad = 1.5;
  // THEN the embedded file gives every parameter identically, and `undisturbed` differs only by its steps.
  const Scenario disturbed = *builtin_scenario("disturbed");
  EXPECT_EQ(metadata(disturbed), metadata(expected));
  Scenario undisturbed = *builtin_scenario("undisturbed");
  EXPECT_TRUE(undisturbed.disturbance.force_W.none());
  undisturbed.name = disturbed.name;
  undisturbed.disturbance = disturbed.disturbance;
  EXPECT_EQ(metadata(undisturbed), metadata(disturbed));
  EXPECT_FALSE(builtin_scenario("windy"));
}

TEST(ScenarioFile, OmittedKeysTakeTheDefaultsAndTheModelFollowsThePlant) {
  const Scenario s = parse(hover_file + "[vehicle]\nmass_kg = 0.2\n[controller.model]\narm_m = 0.3\n").scenario;
  EXPECT_EQ(s.name, "test");
  EXPECT_EQ(s.vehicle.mass_kg, 0.2);
  EXPECT_EQ(s.controller.model.mass_kg, 0.2);  // copied from the plant
  EXPECT_EQ(s.controller.model.arm_m, 0.3);    // the mismatch asked for
  EXPECT_EQ(s.vehicle.arm_m, 0.225);
  EXPECT_EQ(s.control_rate_hz, 10000);
  EXPECT_EQ(bioquad::controller_name(s.kind), std::string("bb-bsmc"));
  EXPECT_FALSE(s.noise);
  EXPECT_FALSE(s.motor);
}

TEST(ScenarioFile, AFilterGivenOnlyBIsSymmetric) {
  const Scenario s = parse(hover_file + "[controller.rate.bsmc.filter]\nB = [2, 2, 1]\n").scenario;
  EXPECT_EQ(s.controller.rate.bsmc.filter.D, Vec3<double>(-2, -2, -1));
}

TEST(ScenarioFile, ErrorsNameTheLineOfTheKeyOrOfItsTable) {
  // A value the loader rejects, at its own position
  EXPECT_EQ(parse_error(hover_file + "[vehicle]\nmass_kg = -1\n"),
            "test.toml:7:11: vehicle.mass_kg: must be a finite number > 0 (got -1)");
  // A key the file does not set is located at the nearest table it does set
  LoadedScenario s = parse(hover_file + "[controller]\nname = \"cb-smc\"\n");
  EXPECT_EQ(s.locate({"controller.model.mass_kg", "why"}), "test.toml:6:1: controller.model.mass_kg: why");
  EXPECT_EQ(s.locate({"limits.tilt_max_rad", "why"}), "test.toml: limits.tilt_max_rad: why");
}

TEST(ScenarioFile, TheLastWaypointMayMoveIfTheRunEndsThere) {
  const std::string waypoints =
      "schema_version = 2\nduration_s = 2\n[reference]\nkind = \"waypoints\"\n"
      "waypoints = [{ t_s = 0, p_W = [0, 0, 0] }, { t_s = 2, p_W = [1, 0, 0], v_W = [1, 0, 0] }]\n";
  EXPECT_TRUE(parse(waypoints).scenario.duration_s == 2);
}

Waypoints square() {
  return Waypoints({{0, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}},
                    {2, {1, 0, 1}, {0.5, 0.2, 0}, {0.1, 0, -0.2}},
                    {5, {1, 2, 1}, {-0.3, 0, 0.1}, {0, 0, 0}},
                    {7, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}}},
                   0.3);
}

TEST(Waypoints, PassEveryWaypointWithItsVelocityAndAcceleration) {
  const Waypoints ref = square();
  for (const Waypoint& w : ref.waypoints()) {
    const auto s = ref.sample(w.t_s);
    EXPECT_LT((s.p_W - w.p_W).norm(), 1e-12) << w.t_s;
    EXPECT_LT((s.v_W - w.v_W).norm(), 1e-12) << w.t_s;
    EXPECT_LT((s.a_W - w.a_W).norm(), 1e-12) << w.t_s;
    EXPECT_EQ(s.psi, 0.3);
  }
  // Held (at rest) before the first and after the last
  EXPECT_EQ(ref.sample(-1).p_W, Vec3<double>::Zero());
  EXPECT_EQ(ref.sample(9).v_W, Vec3<double>::Zero());
}

TEST(Waypoints, DerivativesAreThoseOfThePositionEverywhere) {
  // Central differences of p and v agree with v and a, inside segments and across the joins.
  const Waypoints ref = square();
  const double h = 1e-5;
  for (double t = 0.013; t < 7; t += 0.25) {
    const auto s = ref.sample(t), before = ref.sample(t - h), after = ref.sample(t + h);
    EXPECT_LT(((after.p_W - before.p_W) / (2 * h) - s.v_W).norm(), 1e-7) << t;
    EXPECT_LT(((after.v_W - before.v_W) / (2 * h) - s.a_W).norm(), 1e-7) << t;
  }
}

TEST(Waypoints, RestToRestSegmentIsTheMinimumJerkProfile) {
  // From rest to rest the quintic is p0 + dp (10 s^3 - 15 s^4 + 6 s^5), s = t / T (Flash and Hogan).
  const Vec3<double> rest = Vec3<double>::Zero();
  const Waypoints ref({{0, rest, rest, rest}, {4, {2, -1, 3}, rest, rest}}, 0);
  for (double t = 0; t <= 4; t += 0.5) {
    const double s = t / 4, shape = 10 * std::pow(s, 3) - 15 * std::pow(s, 4) + 6 * std::pow(s, 5);
    EXPECT_LT((ref.sample(t).p_W - shape * Vec3<double>(2, -1, 3)).norm(), 1e-12) << t;
  }
}

TEST(Step, JumpsAtItsTime) {
  Step step;
  step.p_before_W = {1, 2, 3};
  step.p_after_W = {4, 5, 6};
  step.t_s = 2;
  EXPECT_EQ(step.sample(1.999).p_W, step.p_before_W);
  EXPECT_EQ(step.sample(2).p_W, step.p_after_W);
  EXPECT_EQ(step.sample(2).v_W, Vec3<double>::Zero());
}

TEST(Disturbance, TermsAddUpAndOnlyStepsAreBreakpoints) {
  Disturbance d;
  d.constant = {1, 0, 0};
  d.steps = {{2, {0, 1, 0}}, {4, {0, 0, 0}}};
  d.sinusoids = {{{0, 0, 0.5}, 0.25, 0}};
  d.gusts = {{1, 2, {0, 0, 4}}};
  EXPECT_EQ(d.at(0), Vec3<double>(1, 0, 0));
  EXPECT_EQ(d.held_at(2), Vec3<double>(1, 1, 0));  // right-continuous
  EXPECT_EQ(d.held_at(4), Vec3<double>(1, 0, 0));
  // The 1-cos gust: 0 at both ends, its peak halfway; the sinusoid 0.5 sin(pi t / 2) adds to it
  EXPECT_NEAR(d.smooth_at(1).z(), 0.5, 1e-15);
  EXPECT_NEAR(d.smooth_at(2).z(), 4 + 0.5 * std::sin(bioquad::pi<double>()), 1e-12);
  EXPECT_NEAR(d.smooth_at(3).z(), 0.5 * std::sin(1.5 * bioquad::pi<double>()), 1e-12);
  EXPECT_EQ(d.next_breakpoint_after(0), 2);
  EXPECT_EQ(d.next_breakpoint_after(2), 4);
  EXPECT_TRUE(std::isinf(d.next_breakpoint_after(4)));
}

TEST(NormalSource, IsSeededAndStandardNormal) {
  NormalSource a(42), b(42), c(43);
  double sum = 0, sum_sq = 0, differ = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = a.next();
    EXPECT_EQ(x, b.next());
    differ += x != c.next();
    sum += x;
    sum_sq += x * x;
  }
  EXPECT_EQ(differ, n);
  EXPECT_NEAR(sum / n, 0, 5 / std::sqrt(double(n)));  // 5 standard errors
  EXPECT_NEAR(sum_sq / n, 1, 5 * std::sqrt(2.0 / n));
}

/// Records the measured and the true state, and the rotor speeds.
struct Trace final : SampleObserver {
  std::vector<bioquad::PlantState<double>> state, measured;
  std::vector<Vec4<double>> rotors, commands;
  bool on_sample(const Sample& s) override {
    state.push_back(s.state);
    measured.push_back(s.measured);
    rotors.push_back(s.rotor_speed_radps);
    commands.push_back(s.control.mixer.rotor_speed_radps);
    return true;
  }
};

TEST(SimNoise, TheControllerSeesTheStatePlusNoiseOfTheGivenSigma) {
  Scenario s = *builtin_scenario("undisturbed");
  s.duration_s = 0.5;
  SensorNoise noise;
  noise.seed = 7;
  noise.position_m = {0.01, 0.02, 0.03};
  noise.rate_radps = {0.001, 0.001, 0.001};
  s.noise = noise;
  Trace a, b;
  ASSERT_EQ(Simulator(s).run(a).status, RunStatus::complete);
  ASSERT_EQ(Simulator(s).run(b).status, RunStatus::complete);
  Vec3<double> sum_sq = Vec3<double>::Zero();
  for (std::size_t k = 0; k < a.state.size(); ++k) {
    const Vec3<double> e = a.measured[k].p_W - a.state[k].p_W;
    sum_sq += e.cwiseAbs2();
    EXPECT_EQ(a.measured[k].v_W, a.state[k].v_W);           // no noise asked on velocity
    EXPECT_EQ(a.measured[k].pack(), b.measured[k].pack());  // the same seed, the same run
  }
  const Vec3<double> sigma = (sum_sq / double(a.state.size())).cwiseSqrt();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(sigma[i], noise.position_m[i], 0.05 * noise.position_m[i]);
}

TEST(SimMotorLag, RotorSpeedsFollowTheirCommandsAsFirstOrderStates) {
  // GIVEN a 20 ms lag THEN over each period w(t_k+1) = c + (w(t_k) - c) exp(-dt / tau), c the held command.
  Scenario s = *builtin_scenario("undisturbed");
  s.duration_s = 0.05;
  s.motor = MotorLag{0.02, Vec4<double>::Constant(s.vehicle.hover_rotor_speed())};
  Trace t;
  ASSERT_EQ(Simulator(s).run(t).status, RunStatus::complete);
  EXPECT_EQ(t.rotors.front(), s.motor->initial_speed_radps);
  const double decay = std::exp(-1.0 / s.control_rate_hz / 0.02);
  double moved = 0;
  for (std::size_t k = 0; k + 1 < t.rotors.size(); ++k) {
    const Vec4<double> expected = t.commands[k] + (t.rotors[k] - t.commands[k]) * decay;
    EXPECT_LT((t.rotors[k + 1] - expected).cwiseAbs().maxCoeff(), 1e-5) << k;
    moved = std::max(moved, (t.rotors[k] - t.commands[k]).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(moved, 1);  // the lag is visible: the rotors trail their commands by more than 1 rad/s
}

}  // namespace
