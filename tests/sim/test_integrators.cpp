// The Runge-Kutta integrators (rk4, dopri5) beside CVODE: the control grid, exact breakpoints (also one
// within rounding of a sample), motor-lag states, their work counters, a stiff fault, and the error bound
// of each method's default settings against CVODE at rtol 1e-12 on a shortened disturbed flight.
#include <gtest/gtest.h>

#include <bioquad/sim/simulator.hpp>

#include <cmath>
#include <vector>

namespace {

using bioquad::PlantInput;
using bioquad::PlantState;
using bioquad::Vec3;
using bioquad::Vec4;
using namespace bioquad::sim;

struct Recorded {
  double t_s;
  PlantState<double> state;
  Vec4<double> command, rotors;
  Vec3<double> dv_W;
};

class Recorder final : public SampleObserver {
 public:
  bool on_sample(const Sample& s) override {
    samples.push_back({s.t_s, s.state, s.control.mixer.rotor_speed_radps, s.rotor_speed_radps, s.dv_W});
    return true;
  }
  std::vector<Recorded> samples;
};

Scenario disturbed(Method m, double duration_s, double rate_hz = 1000) {
  Scenario s = *builtin_scenario("disturbed");
  bioquad::parse_controller_kind("bb-fbsmc", s.kind);  // tracks from 100 Hz (the literal pairs need 10 kHz)
  s.control_rate_hz = rate_hz;
  s.duration_s = duration_s;
  s.method = m;
  return s;
}

/// The largest position deviation of scenario s from the same flight under CVODE at rtol 1e-12.
double deviation_from_reference(const Scenario& s) {
  Scenario ref = s;
  ref.method = Method::adams;
  ref.rtol = 1e-12;
  ref.atol = 1e-14;
  Recorder a, b;
  EXPECT_EQ(Simulator(ref).run(a).status, RunStatus::complete);
  const RunResult r = Simulator(s).run(b);
  EXPECT_EQ(r.status, RunStatus::complete) << r.fault;
  EXPECT_EQ(a.samples.size(), b.samples.size());
  double worst = 0;
  for (std::size_t k = 0; k < std::min(a.samples.size(), b.samples.size()); ++k)
    worst = std::max(worst, (a.samples[k].state.p_W - b.samples[k].state.p_W).norm());
  return worst;
}

class RungeKutta : public ::testing::TestWithParam<Method> {};

TEST_P(RungeKutta, SamplesLandOnTheGridAndRunsRepeat) {
  const Scenario s = disturbed(GetParam(), 0.1);
  Simulator sim(s);
  Recorder a, b;
  const RunResult r = sim.run(a);
  sim.run(b);
  ASSERT_EQ(r.status, RunStatus::complete) << r.fault;
  ASSERT_EQ(a.samples.size(), 101u);
  for (std::size_t k = 0; k < a.samples.size(); ++k) EXPECT_EQ(a.samples[k].t_s, double(k) / 1000);
  EXPECT_EQ(r.stats.segments, 100);
  EXPECT_EQ(a.samples.back().state.pack(), b.samples.back().state.pack());
}

TEST_P(RungeKutta, BreakpointsInsideAPeriodAreHonouredExactly) {
  // GIVEN a force step at t = 2.5 ms, inside period [2, 3) ms, and another 1e-17 s after the sample at 5 ms
  // (within rounding of it: merged into the sample, as for CVODE)
  Scenario s = disturbed(GetParam(), 0.01);
  s.disturbance.force_W.steps = {{2.5e-3, {1.0, -1.0, 0.5}}, {5e-3 + 1e-17, {-0.5, 0.5, 1.0}}};
  Recorder rec;
  const RunResult r = Simulator(s).run(rec);
  ASSERT_EQ(r.status, RunStatus::complete) << r.fault;
  ASSERT_GT(5e-3 + 1e-17, 5e-3);  // about 11 ulps after the sample
  EXPECT_EQ(r.stats.segments, 11);
  EXPECT_EQ(rec.samples[5].dv_W, s.disturbance.force_W.steps[1].value);  // the sample reports the merged step
  // THEN the trajectory matches CVODE at a tight tolerance (which splits there too) closely
  Scenario ref = s;
  ref.method = Method::adams;
  ref.rtol = 1e-12;
  ref.atol = 1e-14;
  Recorder exact;
  ASSERT_EQ(Simulator(ref).run(exact).status, RunStatus::complete);
  for (std::size_t k = 0; k < rec.samples.size(); ++k)
    EXPECT_LT((rec.samples[k].state.v_W - exact.samples[k].state.v_W).norm(), 1e-9) << k;
  // AND holding the pre-step force over the whole period [2, 3) ms would have missed by far more.
  PlantInput<double> u;
  u.rotor_speed_radps = rec.samples[2].command;
  const auto mixer = bioquad::RotorAllocation<double>::make(s.vehicle);
  const PlantState<double> unsplit = bioquad::rk4_step(s.vehicle, mixer, rec.samples[2].state, u, 1e-3);
  EXPECT_GT((unsplit.v_W - rec.samples[3].state.v_W).norm(), 1e-4);
}

TEST_P(RungeKutta, MotorLagStatesFollowTheExactFirstOrderResponse) {
  // GIVEN a 20 ms lag THEN over each period w(t_k+1) = c + (w(t_k) - c) exp(-dt / tau), c the held command.
  Scenario s = disturbed(GetParam(), 0.05);
  s.motor = MotorLag{0.02, Vec4<double>::Constant(s.vehicle.hover_rotor_speed())};
  Recorder rec;
  ASSERT_EQ(Simulator(s).run(rec).status, RunStatus::complete);
  const double decay = std::exp(-1.0 / s.control_rate_hz / 0.02);
  double moved = 0;
  for (std::size_t k = 0; k + 1 < rec.samples.size(); ++k) {
    const Recorded& a = rec.samples[k];
    const Vec4<double> c =
        a.command.cwiseMax(s.vehicle.rotor_speed_min_radps).cwiseMin(s.vehicle.rotor_speed_max_radps);
    const Vec4<double> expected = c + (a.rotors - c) * decay;
    // RK4 at h = dt matches exp(-h/tau) to (h/tau)^5/120 relative: 2.6e-9 of the rotors' change here.
    EXPECT_LT((rec.samples[k + 1].rotors - expected).cwiseAbs().maxCoeff(), 1e-5) << k;
    moved = std::max(moved, (a.rotors - c).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(moved, 1);  // the lag is visible
}

INSTANTIATE_TEST_SUITE_P(Methods, RungeKutta, ::testing::Values(Method::rk4, Method::dopri5),
                         [](const auto& info) { return std::string(method_name(info.param)); });

TEST(Rk4, TakesSubstepsEqualStepsPerPeriod) {
  Scenario s = disturbed(Method::rk4, 0.01);
  s.substeps = 3;
  s.disturbance.force_W.steps = {{2.5e-3, {1.0, -1.0, 0.5}}};  // splits one period into two half periods
  Recorder rec;
  const RunResult r = Simulator(s).run(rec);
  ASSERT_EQ(r.status, RunStatus::complete);
  EXPECT_EQ(r.stats.segments, 11);
  EXPECT_EQ(r.stats.steps, 9 * 3 + 2 * 2);  // a half period takes ceil(1.5) = 2 steps
  EXPECT_EQ(r.stats.rhs_evals, 4 * r.stats.steps);
}

TEST(Dopri5, AStiffLagEndsAsAnIntegratorFault) {
  // GIVEN a 1 ns motor lag THEN the explicit method cannot keep its error down with steps it may take
  Scenario s = disturbed(Method::dopri5, 0.01);
  s.motor = MotorLag{1e-9, Vec4<double>::Constant(s.vehicle.hover_rotor_speed())};
  Recorder rec;
  const RunResult r = Simulator(s).run(rec);
  EXPECT_EQ(r.status, RunStatus::fault);
  EXPECT_EQ(r.cause, Fault::integrator);
  EXPECT_NE(r.fault.find("dopri5 could not meet rtol"), std::string::npos) << r.fault;
}

// The defaults' error bounds (docs/simulator.md, "Integrators", measured on the 100 s flight; here 10 s).
// Without motor lag both measure 7.3e-10 m: the reference's own error (rk4 at 1, 2, 4 substeps and dopri5 at
// every tolerance agree to the last digit printed in docs/simulator.md).
TEST(IntegratorDefaults, Rk4WithinItsBoundOfTheReference) {
  Scenario s = disturbed(Method::rk4, 10);
  s.substeps = default_substeps;
  EXPECT_LT(deviation_from_reference(s), 5e-9);
}

TEST(IntegratorDefaults, Dopri5WithinItsBoundOfTheReference) {
  Scenario s = disturbed(Method::dopri5, 10);
  s.rtol = default_rtol;
  s.atol = default_atol;
  EXPECT_LT(deviation_from_reference(s), 5e-9);
}

TEST(IntegratorDefaults, WithAMotorLagAtTheLowestRateMeasured) {
  // The hardest case of the table: a 30 ms motor lag at 250 Hz (h / tau = 0.13).
  for (Method m : {Method::rk4, Method::dopri5}) {
    Scenario s = disturbed(m, 10, 250);
    s.log_rate_hz = 50;
    s.motor = MotorLag{0.03, Vec4<double>::Constant(s.vehicle.hover_rotor_speed())};
    // measured 1.9e-8 m (rk4) and 1.2e-10 m (dopri5); a first-order error in the lag would be ~1e-4 m
    const double bound = m == Method::rk4 ? 1e-7 : 1e-9;
    EXPECT_LT(deviation_from_reference(s), bound) << method_name(m);
  }
}

}  // namespace
