// Summary metrics on a synthetic trajectory whose answers are worked out by hand (docs/simulator.md,
// "Summary metrics").
#include <gtest/gtest.h>

#include <bioquad/sim/metrics.hpp>

#include <bioquad/sim/safety_limits.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace {

using bioquad::Vec3;
using namespace bioquad::sim;

constexpr double dt = 0.1;    // control period [s]
constexpr long long n = 300;  // samples k = 0 .. 300, t = 0 .. 30 s

/// The synthetic run: reference at rest at the origin, the vehicle displaced along x.
struct SyntheticRun {
  bioquad::ReferenceSample<double> ref;
  bioquad::PlantState<double> x;
  bioquad::CascadeOutput<double> u;
  Vec3<double> dv = Vec3<double>::Zero(), dtau = Vec3<double>::Zero(), wind = Vec3<double>::Zero();

  void set(long long k) {
    // |e| = 1 m until t = 10 s, then 0.05 m, except 0.2 m at t = 25 s.
    x.p_W = {k < 100 ? 1.0 : (k == 250 ? 0.2 : 0.05), 0, 0};
    // Reference velocity 1 m/s along x; the command starts at 3 m/s, then follows it.
    ref.v_W = {1, 0, 0};
    u.position.v_c_W = {k == 0 ? 3.0 : 1.0, 0, 0};
    // Roll 0.1 rad at t = 5 s, pitch 0.2 rad at t = 6 s.
    x.euler = {k == 50 ? 0.1 : 0.0, k == 60 ? 0.2 : 0.0, 0};
    // tau_x alternates +-0.01 N m for k < 10, then 0; tau_y chatters at 1e-12 N m (below the deadband).
    const double alternating = (k % 2 == 0) ? 1.0 : -1.0;
    u.command.tau_B = {k < 10 ? 0.01 * alternating : 0.0, 1e-12 * alternating, 0};
    u.command.thrust_N = 2;
    // Rotors at 400 rad/s; rotor 1 at its 700 rad/s limit for k in [200, 210) and at the last sample
    // (whose interval lies outside the run); the mixer reports saturation at k = 290.
    u.mixer.rotor_speed_radps = {(k >= 200 && k < 210) || k == n ? 700.0 : 400.0, 400, 400, 400};
    u.mixer.saturation.thrust = k == 290;
    // The tilt limit for k in [30, 45) and at the last sample (never flown); px4's vertical velocity
    // integral at its bound for k in [120, 125); bbi's estimate 9 m/s^2 on x (above 0.9 x 9.81) for k in
    // [130, 133), then 8 m/s^2 (below) until 140; px4's rate integral at its bound for k in [150, 157).
    u.position.target.tilt_limited = (k >= 30 && k < 45) || k == n;
    u.position.integral_limited = k >= 120 && k < 125;
    u.d_hat_W = {k >= 130 && k < 133 ? 9.0 : (k >= 133 && k < 140 ? 8.0 : 0.0), 0, 0};
    u.rate_integral_limited = (k >= 150 && k < 157) || k == n;
  }
};

MetricsConfig config() {
  MetricsConfig c;
  c.control_period_s = dt;
  c.rotor_speed_min_radps = 0;
  c.rotor_speed_max_radps = 700;
  c.drag_coeff = 1e-7;
  return c;
}

Metrics run_synthetic(const MetricsConfig& c = config()) {
  MetricsAccumulator acc(c);
  SyntheticRun run;
  for (long long k = 0; k <= n; ++k) {
    run.set(k);
    EXPECT_TRUE(acc.on_sample(
        {k, double(k) / 10, run.ref, run.x, run.x, run.u, run.dv, run.dtau, run.u.mixer.rotor_speed_radps, run.wind}));
  }
  return acc.result();
}

TEST(SimMetrics, PositionErrorAndSettling) {
  // GIVEN the synthetic run WHEN accumulated THEN the error statistics are the hand-computed ones.
  const Metrics m = run_synthetic();
  EXPECT_EQ(m.samples, 301);
  EXPECT_DOUBLE_EQ(m.duration_s, 30);
  // 100 samples at 1 m, one at 0.2 m, 200 at 0.05 m.
  EXPECT_NEAR(m.rms_position_error_m, std::sqrt((100 * 1.0 + 0.04 + 200 * 0.0025) / 301), 1e-14);
  EXPECT_DOUBLE_EQ(m.max_position_error_m, 1.0);
  // t >= 20 s: samples 200 .. 300, one of them at 0.2 m.
  ASSERT_TRUE(m.rms_position_error_after_transient_m && m.max_position_error_after_transient_m);
  EXPECT_NEAR(*m.rms_position_error_after_transient_m, std::sqrt((100 * 0.0025 + 0.04) / 101), 1e-14);
  EXPECT_DOUBLE_EQ(*m.max_position_error_after_transient_m, 0.2);
  // First inside 0.1 m at t = 10 s; leaves it at 25 s, inside for good from the next sample.
  ASSERT_TRUE(m.first_within_radius_s && m.settled_within_radius_s);
  EXPECT_DOUBLE_EQ(*m.first_within_radius_s, 10.0);
  EXPECT_DOUBLE_EQ(*m.settled_within_radius_s, 251.0 / 10);
}

TEST(SimMetrics, VelocityCommandAndTilt) {
  const Metrics m = run_synthetic();
  EXPECT_DOUBLE_EQ(m.peak_velocity_command_mps, 3);
  EXPECT_DOUBLE_EQ(m.peak_velocity_command_error_mps, 2);
  // The first command jumps from the initial velocity (0) to 3 m/s.
  EXPECT_DOUBLE_EQ(m.max_velocity_command_jump_mps, 3);
  // From k = 1 on: one increment of |1 - 3| = 2 m/s over the 30 s (the jump from rest is not counted).
  EXPECT_DOUBLE_EQ(m.velocity_command_total_variation_mps2, 2.0 / 30);
  EXPECT_NEAR(m.peak_tilt_rad, 0.2, 1e-12);  // acos(cos 0 cos 0.2)
}

TEST(SimMetrics, TorqueChattering) {
  const Metrics m = run_synthetic();
  // tau_x: nine increments of 0.02 with alternating signs (k = 1..9), then +0.01 at k = 10: 9 reversals.
  // tau_y: 300 increments of 2e-12, counted in the variation but below the reversal deadband.
  EXPECT_NEAR(m.torque_total_variation_Nmps, (9 * 0.02 + 0.01 + 300 * 2e-12) / 30, 1e-15);
  EXPECT_DOUBLE_EQ(m.torque_reversals_per_s, 9.0 / 30);
}

TEST(SimMetrics, EffortPowerAndRotorLimits) {
  const Metrics m = run_synthetic();
  // Integrals over the 300 intervals [t_k, t_k+1), k = 0 .. 299; the last sample's commands are not flown.
  EXPECT_NEAR(m.thrust_effort_N2s, 300 * dt * 4, 1e-9);
  EXPECT_NEAR(m.torque_effort_N2m2s, 10 * 1e-4 * dt + 300 * 1e-24 * dt, 1e-18);
  const double base_W = 1e-7 * 4 * std::pow(400.0, 3), limit_W = 1e-7 * (3 * std::pow(400.0, 3) + std::pow(700.0, 3));
  EXPECT_NEAR(m.mean_rotor_power_W, (290 * base_W + 10 * limit_W) * dt / 30, 1e-9);
  // Ten intervals with rotor 1 at its limit, one with the mixer saturated.
  EXPECT_NEAR(m.time_at_rotor_limits_s, 11 * dt, 1e-12);
}

TEST(SimMetrics, TimeAtTiltAndIntegratorLimits) {
  // GIVEN the synthetic run of a law without bbi's estimate (bound 0) THEN its d_hat never counts.
  const Metrics m = run_synthetic();
  EXPECT_NEAR(m.time_at_tilt_limit_s, 15 * dt, 1e-12);
  EXPECT_NEAR(m.time_at_position_integral_limit_s, 5 * dt, 1e-12);
  EXPECT_NEAR(m.time_at_rate_integral_limit_s, 7 * dt, 1e-12);
  // GIVEN bbi's bound of 9.81 m/s^2 on x only THEN the three samples at 9 m/s^2 count, those at 8 do not.
  MetricsConfig c = config();
  c.bio_integral_bound_mps2 = {9.81, 0, 0};
  EXPECT_NEAR(run_synthetic(c).time_at_position_integral_limit_s, (5 + 3) * dt, 1e-12);
  c.bio_integral_bound_mps2 = {10.1, 0, 0};  // 0.9 x 10.1 = 9.09 > 9: none of them
  EXPECT_NEAR(run_synthetic(c).time_at_position_integral_limit_s, 5 * dt, 1e-12);
}

TEST(SimMetrics, ShortRunHasNoAfterTransientValues) {
  // GIVEN a run that ends before the 20 s transient THEN those metrics are absent, not zero.
  MetricsAccumulator acc(config());
  SyntheticRun run;
  for (long long k = 0; k <= 50; ++k) {
    run.set(k);
    acc.on_sample(
        {k, double(k) / 10, run.ref, run.x, run.x, run.u, run.dv, run.dtau, run.u.mixer.rotor_speed_radps, run.wind});
  }
  const Metrics m = acc.result();
  EXPECT_FALSE(m.rms_position_error_after_transient_m);
  EXPECT_FALSE(m.max_position_error_after_transient_m);
  EXPECT_FALSE(m.first_within_radius_s);
  EXPECT_FALSE(m.settled_within_radius_s);
}

// The per-sample checks that skip their libm calls where a bound decides (metrics.cpp, scenario.cpp,
// safety_limits.cpp) give the answer of the direct formula, also next to the bound.

/// Roll and pitch sweeping [-1.6, 1.6] rad, with samples placed within a few rounding units of the
/// least cos-tilt so far and of the limits below.
std::vector<Vec3<double>> sweep_angles() {
  std::vector<Vec3<double>> out;
  for (int k = 0; k < 4000; ++k) {
    const double phi = 1.6 * std::sin(0.0137 * k) * std::cos(0.0021 * k), theta = 1.6 * std::sin(0.0059 * k + 1);
    out.push_back({phi, theta, 0.1 * k});
    out.push_back({std::nextafter(phi, 0.0), theta, 0});  // a hair less tilt than the sample before
  }
  return out;
}

TEST(SimMetrics, PeakTiltIsTheLeastCosTiltOfEverySample) {
  MetricsAccumulator acc(config());
  SyntheticRun run;
  double least_cos = 1;
  long long k = 0;
  for (const Vec3<double>& euler : sweep_angles()) {
    run.set(0);
    run.x.euler = euler;
    ASSERT_TRUE(acc.on_sample(
        {k, double(k) / 10, run.ref, run.x, run.x, run.u, run.dv, run.dtau, run.u.mixer.rotor_speed_radps, run.wind}));
    ++k;
    least_cos = std::min(least_cos, std::clamp(std::cos(euler.x()) * std::cos(euler.y()), -1.0, 1.0));
  }
  EXPECT_EQ(acc.result().peak_tilt_rad, std::acos(least_cos));  // bit for bit
}

TEST(SimSafety, TiltLimitDecidesAsTheTiltDoes) {
  for (const double limit : {1.5, 0.3, 1e-6, 2e-6}) {
    SafetyLimits l;
    l.tilt_max_rad = limit;
    for (int i = 0; i <= 400; ++i)
      for (int j = 0; j <= 400; ++j) {
        // angles around the circle phi^2 + theta^2 = limit^2, where the bound stops deciding
        const double r = limit * (1 + (i - 200) * 1e-5), a = 0.0157 * j;
        bioquad::PlantState<double> x;
        x.euler = {r * std::cos(a), r * std::sin(a), 0};
        ASSERT_EQ(check_state_limits(l, x).has_value(), tilt_rad(x.euler) > limit) << x.euler.transpose();
      }
  }
}

TEST(SimSafety, SingularityCheckAsTheCosineSays) {
  for (const double margin : {-1.0, 0.0, 0.1, 0.49, 0.4999999, 0.5, 1.0, 1.5}) {
    for (const bool set : {false, true}) {
      SafetyLimits l;
      if (set) l.euler_margin_rad = margin;
      const double floor = set ? std::sin(margin) : bioquad::Constants<double>::singularity_cos();
      for (int i = -20000; i <= 20000; ++i) {
        const double theta = 1.6 * i / 20000;
        ASSERT_EQ(attitude_singular(l, theta), !(std::cos(theta) > floor)) << theta << " margin " << margin;
      }
    }
  }
}

}  // namespace

namespace {

TEST(SimMetrics, NoSpuriousOverflowFarFromTheReference) {
  // GIVEN the synthetic run with its positions and velocity commands scaled by s, up to near the largest
  // double WHEN accumulated THEN every error metric is s times the unscaled one: the squares of a plain
  // norm (and the sum of squares of the RMS) overflowed to inf although no number of the flight did.
  const Metrics one = run_synthetic();
  for (const double s : {1e150, 1e200, 1e300}) {
    MetricsAccumulator acc(config());
    SyntheticRun run;
    for (long long k = 0; k <= n; ++k) {
      run.set(k);
      run.x.p_W *= s;
      run.ref.p_W = -run.x.p_W;  // the difference is 2 s e: finite, its halves' norm is used
      run.ref.v_W *= s;
      run.u.position.v_c_W *= s;
      acc.on_sample(
          {k, double(k) / 10, run.ref, run.x, run.x, run.u, run.dv, run.dtau, run.u.mixer.rotor_speed_radps, run.wind});
    }
    const Metrics m = acc.result();
    const auto near = [](double got, double want) { return std::abs(got / want - 1) < 1e-13; };
    EXPECT_TRUE(near(m.rms_position_error_m, 2 * s * one.rms_position_error_m)) << s << ": " << m.rms_position_error_m;
    EXPECT_TRUE(near(m.max_position_error_m, 2 * s * one.max_position_error_m)) << s;
    EXPECT_TRUE(near(*m.rms_position_error_after_transient_m, 2 * s * *one.rms_position_error_after_transient_m)) << s;
    EXPECT_TRUE(near(m.peak_velocity_command_mps, s * one.peak_velocity_command_mps)) << s;
    EXPECT_TRUE(near(m.peak_velocity_command_error_mps, s * one.peak_velocity_command_error_mps)) << s;
  }
}

TEST(SimMetrics, ASumOfSquaresIsThePlainSumWhereThatFits) {
  // GIVEN terms whose squares fit THEN bit for bit the plain sum (rows and results do not move);
  // GIVEN one that does not THEN the root of the sum is still exact to rounding.
  SumOfSquares a;
  double plain = 0;
  for (double x = 0.1; x < 1e150; x *= 3.7) {
    a.add(x);
    plain += x * x;
  }
  EXPECT_EQ(a.scale, 1.0);
  EXPECT_EQ(a.rms(1), std::sqrt(plain));
  SumOfSquares b;
  b.add(3e300);
  b.add(4e300);
  EXPECT_NEAR(b.rms(1) / 5e300, 1.0, 1e-15);
  b.add(std::numeric_limits<double>::infinity());
  b.add(1.0);
  EXPECT_EQ(b.rms(1), std::numeric_limits<double>::infinity());
}

}  // namespace
