// The simulator's fast paths against the general code they stand in for, bit for bit: the held
// disturbance's cursor (held_disturbance.hpp) against Disturbance::held_at and next_breakpoint_after, the
// smooth part's gust window (smooth_disturbance.hpp) against Disturbance::smooth_at, and the plant model's
// held-input right-hand side against the general one (plant_model.hpp).
#include <gtest/gtest.h>

#include "../../src/sim/flight/held_disturbance.hpp"
#include "../../src/sim/flight/plant_model.hpp"
#include <bioquad/sim/smooth_disturbance.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

namespace {

using bioquad::Vec3;
using bioquad::Vec4;
using namespace bioquad::sim;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_same(const Disturbance& d, HeldDisturbance& held, double t) {
  held.seek(t);
  const Vec3<double> expected = d.held_at(t), got = held.held();
  for (int i = 0; i < 3; ++i)
    EXPECT_TRUE(same_bits(expected[i], got[i]))
        << "t = " << t << ", axis " << i << ": " << expected[i] << " vs " << got[i];
  EXPECT_TRUE(same_bits(d.next_breakpoint_after(t), held.next_breakpoint()))
      << "t = " << t << ": " << d.next_breakpoint_after(t) << " vs " << held.next_breakpoint();
}

Disturbance staircase() {
  Disturbance d;
  d.constant = Vec3<double>(0.01, -0.0, 0);  // a negative zero: constant + 0 must stay as held_at forms it
  for (int i = 1; i <= 5; ++i) d.steps.push_back({0.3 * i, Vec3<double>(0.2 * i, -0.1 * i, i % 2 ? 0.0 : -0.0)});
  return d;
}

TEST(HeldDisturbance, ForwardInTimeIsHeldAtAndNextBreakpointBitForBit) {
  // GIVEN a staircase and the times a 1 kHz loop asks for, plus each step time and its neighbours
  const Disturbance d = staircase();
  HeldDisturbance held(d);
  std::vector<double> times;
  for (int k = 0; k <= 2000; ++k) times.push_back(k / 1000.0);
  for (const DisturbanceStep& s : d.steps)
    for (double t : {std::nextafter(s.t_s, 0.0), s.t_s, std::nextafter(s.t_s, 10.0)}) times.push_back(t);
  std::sort(times.begin(), times.end());
  // WHEN the cursor is moved forward through them THEN it reports what the scans report
  for (double t : times) expect_same(d, held, t);
  // AND past the last step the level stays and there is no next breakpoint
  held.seek(100);
  EXPECT_EQ(held.next_breakpoint(), std::numeric_limits<double>::infinity());
  EXPECT_EQ(held.held(), d.held_at(100));
  EXPECT_NE(held.held(), d.held_at(0));
}

TEST(HeldDisturbance, BackInTimeAndNonFiniteTimesStartOver) {
  // GIVEN random jumps forward and back, and NaN and infinite times in between
  const Disturbance d = staircase();
  HeldDisturbance held(d);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> t(-0.5, 2.5);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 500; ++i) {
    const double ti = i % 50 == 7 ? nan : i % 50 == 8 ? inf : i % 50 == 9 ? -inf : t(rng);
    // THEN every answer is the scans' answer
    expect_same(d, held, ti);
  }
}

TEST(HeldDisturbance, StepsOutOfOrderAreScannedAsHeldAtScansThem) {
  // GIVEN steps that are not increasing (a Scenario built in code, not validated): held_at stops at the
  // first step later than t
  Disturbance d;
  d.steps = {{0.5, Vec3<double>(1, 0, 0)}, {0.2, Vec3<double>(2, 0, 0)}, {0.9, Vec3<double>(3, 0, 0)}};
  HeldDisturbance held(d);
  for (int k = 0; k <= 120; ++k) expect_same(d, held, k / 100.0);
  // AND with no step at all: the constant (+ 0), never a breakpoint
  Disturbance none;
  none.constant = Vec3<double>(-0.0, 1, 0);
  HeldDisturbance held_none(none);
  for (double ti : {0.0, 1.0, 1e9}) expect_same(none, held_none, ti);
}

void expect_same_smooth(const Disturbance& d, const SmoothDisturbance& smooth, double t) {
  const Vec3<double> expected = d.smooth_at(t), got = smooth.at(t);
  for (int i = 0; i < 3; ++i)
    EXPECT_TRUE(same_bits(expected[i], got[i]))
        << "t = " << t << ", axis " << i << ": " << expected[i] << " vs " << got[i];
}

TEST(SmoothDisturbance, GustWindowIsSmoothAtBitForBit) {
  // GIVEN seeded sets of one to three gusts (peaks of either sign and negative zeros, starts and
  // durations far apart in scale) and the times around every start and end
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (int set = 0; set < 60; ++set) {
    Disturbance d;
    const int n = 1 + set % 3;
    for (int i = 0; i < n; ++i) {
      const double scale = set % 4 == 3 ? 1e6 : 10;
      d.gusts.push_back({scale * (1 + u(rng)), (set % 5 == 4 ? 1e-9 : 1) * (1.5 + u(rng)),
                         Vec3<double>(u(rng), set % 2 ? -0.0 : u(rng), 0.0)});
    }
    const SmoothDisturbance smooth(d);
    std::vector<double> times = {nan, inf, -inf, 0.0, -0.0};
    for (const DisturbanceGust& g : d.gusts)
      for (double edge : {g.t_s, g.t_s + g.duration_s, g.t_s + 2 * g.duration_s})
        for (double t = edge, k = 0; k < 4; ++k, t = std::nextafter(t, inf)) {
          times.push_back(t);
          times.push_back(std::nextafter(edge, -inf) - k * (edge - std::nextafter(edge, -inf)));
        }
    for (int k = 0; k < 200; ++k) times.push_back(25 * (1 + u(rng)));
    // WHEN the window's answer is taken at each THEN it is smooth_at's, zero or not
    for (double t : times) expect_same_smooth(d, smooth, t);
  }
  // AND inside a gust the value is not zero (the window does not just answer zero everywhere)
  Disturbance one;
  one.gusts.push_back({1.0, 2.0, Vec3<double>(1, 0, 0)});
  const SmoothDisturbance smooth_one(one);
  EXPECT_GT(smooth_one.at(2.0).x(), 0.99);
  expect_same_smooth(one, smooth_one, 2.0);
}

TEST(SmoothDisturbance, SinusoidsAndUnusualGustsAlwaysCallSmoothAt) {
  // GIVEN a sinusoid (non-zero at every t, NaN at an infinite t), a gust of zero or NaN duration, a gust
  // with an infinite peak, and no term at all
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  std::vector<Disturbance> cases(5);
  cases[0].sinusoids.push_back({Vec3<double>(1, 2, 3), 0.5, 0.1});
  cases[0].gusts.push_back({1.0, 1.0, Vec3<double>(1, 1, 1)});
  cases[1].gusts.push_back({1.0, 0.0, Vec3<double>(1, 1, 1)});
  cases[2].gusts.push_back({1.0, nan, Vec3<double>(1, 1, 1)});
  cases[3].gusts.push_back({1.0, 1.0, Vec3<double>(inf, 1, 1)});
  for (const Disturbance& d : cases) {
    const SmoothDisturbance smooth(d);
    // WHEN they are taken at ordinary and non-finite times THEN each is smooth_at's answer
    for (double t : {nan, inf, -inf, -1.0, 0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 1e9}) expect_same_smooth(d, smooth, t);
  }
}

TEST(PlantModelFastPath, HeldInputsGiveTheGeneralRightHandSideBitForBit) {
  // GIVEN the disturbed scenario (held inputs only: the fast path) and the same scenario with a smooth
  // force term of zero amplitude (the general path: input copied, smooth sum added, then the derivative)
  Scenario fast = *builtin_scenario("disturbed");
  fast.vehicle.rotor_inertia_kgm2 = 3e-5;
  Scenario general = fast;
  general.disturbance.force_W.sinusoids.push_back({Vec3<double>::Zero(), 1.0, 0.0});
  PlantModel a(fast), b(general);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 200; ++i) {
    const Vec4<double> w(300 + 300 * u(rng), 300 + 300 * u(rng), 300 + 300 * u(rng), 300 + 300 * u(rng));
    const Vec3<double> dv(0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng)), M(0.01 * u(rng), 0.01 * u(rng), 0);
    a.hold(w, dv, M);
    b.hold(w, dv, M);
    double y[12], da[12], db[12];
    for (double& v : y) v = u(rng);
    const double t = 0.001 * i;
    // WHEN both evaluate the right-hand side (with and without the finiteness test)
    ASSERT_TRUE(a.rhs<false>(t, y, da));
    b.derivative<false>(t, y, db);
    // THEN they agree to the bit
    for (int k = 0; k < 12; ++k) EXPECT_TRUE(same_bits(da[k], db[k])) << "i = " << i << ", component " << k;
  }
  // AND a derivative that is not finite is reported by rhs()
  double y[12] = {0, 0, 0, 0, 0, 0, 0, std::numeric_limits<double>::quiet_NaN(), 0, 0, 0, 0}, dy[12];
  EXPECT_FALSE(a.rhs<false>(0, y, dy));
}

}  // namespace
