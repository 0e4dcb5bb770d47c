// The batched engine (bioquad/sim/batch.hpp): each drone's metrics against the single-drone simulator's on
// converging flights (the bound below), [P]'s pairs and bbi's, faults masked per drone, bbi's estimate
// against the force it estimates, results independent of the lane neighbours and of the threads, and what
// it refuses.
#include <gtest/gtest.h>

#include <bioquad/sim/batch.hpp>
#include <bioquad/sim/external_controller.hpp>
#include <bioquad/sim/lane_streams.hpp>
#include <bioquad/sim/summary.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <utility>

namespace {

using namespace bioquad;
using namespace bioquad::sim;

/// [P]'s undisturbed helix, bb-fbsmc at 1 kHz, rk4, 10 s: the plain campaign's flight.
Scenario plain(double seconds = 10) {
  Scenario s = *builtin_scenario("undisturbed");
  s.kind = {PositionLaw::bio_backstepping, RateLaw::bio_sliding_mode_firmware, AttitudeLaw::euler_angle_loop};
  s.control_rate_hz = 1000;
  s.method = Method::rk4;
  s.substeps = 1;
  s.duration_s = seconds;
  return s;
}

/// Flights that differ in vehicle, gains, start and constant disturbance (seeded).
std::vector<Scenario> sweep(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Scenario> flights;
  for (int i = 0; i < n; ++i) {
    Scenario s = plain();
    s.name = "flight " + std::to_string(i);
    s.vehicle.mass_kg *= 1 + 0.2 * u(rng);
    s.vehicle.inertia_kgm2 *= 1 + 0.2 * u(rng);
    s.controller.position.k_V *= 1 + 0.2 * u(rng);
    s.initial_state.p_W += Vec3<double>(u(rng), u(rng), u(rng));
    s.initial_state.euler = Vec3<double>(0.1 * u(rng), 0.1 * u(rng), 0.2 * u(rng));
    s.disturbance.force_W.constant = Vec3<double>(0.1 * u(rng), 0.1 * u(rng), 0.05 * u(rng));
    flights.push_back(s);
  }
  return flights;
}

struct Single {
  RunResult result;
  Metrics metrics;
};
Single single(const Scenario& s) {
  Simulator sim(s);
  MetricsAccumulator acc(metrics_config(s));
  Single r{sim.run(acc), {}};
  r.metrics = acc.result();
  return r;
}

double relative(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

TEST(Batch, EveryDronesMetricsAreTheSingleDroneSimulatorsOnConvergingFlights) {
  // GIVEN 7 different converging flights (two lane groups, the second one short of a drone)
  const std::vector<Scenario> flights = sweep(7, 24);
  // WHEN the batched engine flies them, and the single-drone simulator each one
  const std::vector<BatchRun> runs = run_batch(flights);
  ASSERT_EQ(runs.size(), flights.size());
  double worst = 0;
  for (std::size_t i = 0; i < flights.size(); ++i) {
    const Single want = single(flights[i]);
    const BatchRun& got = runs[i];
    // THEN the status, the samples and every summary metric agree to 1e-9 relative (the lanes round
    // differently: bioquad's own sin/cos/atan2 against the C library's, the longest phi1 series, Eigen's
    // summation order in the mixer)
    ASSERT_EQ(got.result.status, RunStatus::complete) << got.result.fault;
    ASSERT_EQ(want.result.status, RunStatus::complete);
    EXPECT_EQ(got.metrics.samples, want.metrics.samples);
    EXPECT_EQ(got.result.t_end_s, want.result.t_end_s);
    EXPECT_EQ(got.metrics.duration_s, want.metrics.duration_s);
    for (const MetricField& m : summary_metrics()) {
      const std::optional<double> a = m.of(got.metrics), b = m.of(want.metrics);
      ASSERT_EQ(a.has_value(), b.has_value()) << "flight " << i << ": " << m.key;
      if (!a) continue;
      EXPECT_LE(relative(*a, *b), 1e-9) << "flight " << i << ": " << m.key << " " << *a << " against " << *b;
      worst = std::max(worst, relative(*a, *b));
    }
  }
  std::printf("largest relative difference of a metric: %.3g\n", worst);
}

TEST(Batch, DisturbanceStepsOnTheControlGridAreTheSingleDroneSimulators) {
  // GIVEN [P]'s disturbed helix (its staircase steps every 20 s), 25 s, two vehicles
  std::vector<Scenario> flights;
  for (double mass : {0.17, 0.19}) {
    Scenario s = plain(25);
    s.disturbance = builtin_scenario("disturbed")->disturbance;
    s.vehicle.mass_kg = mass;
    flights.push_back(s);
  }
  const std::vector<BatchRun> runs = run_batch(flights);
  for (std::size_t i = 0; i < flights.size(); ++i) {
    const Single want = single(flights[i]);
    // THEN the metrics after the step at 20 s agree as well
    ASSERT_TRUE(want.metrics.rms_position_error_after_transient_m &&
                runs[i].metrics.rms_position_error_after_transient_m);
    EXPECT_LE(relative(*runs[i].metrics.rms_position_error_after_transient_m,
                       *want.metrics.rms_position_error_after_transient_m),
              1e-9);
    EXPECT_LE(relative(runs[i].metrics.rms_position_error_m, want.metrics.rms_position_error_m), 1e-9);
  }
  // and a step between two samples is refused (the engine holds inputs over whole periods)
  flights[0].disturbance.force_W.steps[0].t_s = 20.0004;
  EXPECT_TRUE(batch_unsupported(flights[0]).has_value());
}

TEST(Batch, LaneStreamsAreEachDronesMersenneTwisterBitForBit) {
  // GIVEN four seeds, one per lane (0 and 2^64 - 1 among them), and the scalar engine of each
  const std::uint64_t seeds[4] = {0, 1, 5489, ~std::uint64_t(0)};
  LaneMt19937_64<4> lanes;
  std::vector<Mt19937_64> scalar;
  for (int i = 0; i < 4; ++i) lanes.seed(i, seeds[i]), scalar.emplace_back(seeds[i]);
  // WHEN both give three regenerations' worth of uniforms
  for (int k = 0; k < 3 * Mt19937_64::n + 7; ++k) {
    const Lane<double, 4> u = lanes.uniform();
    for (int i = 0; i < 4; ++i) {
      double want;
      scalar[std::size_t(i)].uniforms(&want, 1);
      // THEN each lane's number is its own engine's, bit for bit
      ASSERT_EQ(u[i], want) << "lane " << i << ", number " << k;
    }
  }
}

/// The robustness campaign's plant (docs/campaign.md): motor lag and a 1-cos force gust, each drone with its
/// own time constant (10 to 50 ms), initial rotor speeds and gust (peak, duration, a start between two
/// samples), every third also a torque sinusoid, on sweep()'s flights with [P]'s disturbance staircase.
std::vector<Scenario> lagged(int n, std::uint64_t seed, double seconds = 6) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Scenario> flights = sweep(n, seed);
  for (int i = 0; i < n; ++i) {
    Scenario& s = flights[std::size_t(i)];
    s.duration_s = seconds;
    s.disturbance.force_W.steps = {{2.0, Vec3<double>(0.2, 0.2, 0.15)}};
    MotorLag m;
    m.time_constant_s = 0.01 * std::pow(5.0, double(i) / double(std::max(n - 1, 1)));
    m.initial_speed_radps = Vec4<double>(390.3 + 30 * u(rng), 390.3 + 30 * u(rng), 390.3, 390.3 + 30 * u(rng));
    s.motor = m;
    const double start = 1.0 + 0.6 * i + 0.00037;  // between two 1 kHz samples
    s.disturbance.force_W.gusts = {{start, 1.0 + 0.5 * u(rng), Vec3<double>(0.4 * u(rng), 0.4 * u(rng), 0.3 * u(rng))}};
    if (i % 3 == 0) s.disturbance.torque_B.sinusoids = {{Vec3<double>(2e-4, -1e-4, 5e-5), 1.7, 0.3 * i}};
  }
  return flights;
}

/// Every summary metric of got against want to `bound` relative; the largest relative difference.
double expect_metrics_near(const Metrics& got, const Metrics& want, double bound, const std::string& what) {
  double worst = 0;
  for (const MetricField& m : summary_metrics()) {
    const std::optional<double> a = m.of(got), b = m.of(want);
    EXPECT_EQ(a.has_value(), b.has_value()) << what << ": " << m.key;
    if (!a || !b) continue;
    EXPECT_LE(relative(*a, *b), bound) << what << ": " << m.key << " " << *a << " against " << *b;
    worst = std::max(worst, relative(*a, *b));
  }
  return worst;
}

TEST(Batch, MotorLagAndGustsAreTheSingleDroneSimulatorsPerDrone) {
  // GIVEN 7 converging flights with motor lag, a gust and the staircase (two lane groups), one of which
  // (flight 5) meets a strong gust that takes it past a tracking limit in the middle of the flight
  std::vector<Scenario> flights = lagged(7, 41);
  flights[5].disturbance.force_W.gusts[0].peak = Vec3<double>(3, -3, 0);
  flights[5].limits.tracking_error_max_m = 8.5;
  const std::vector<BatchRun> runs = run_batch(flights);
  double worst = 0;
  for (std::size_t i = 0; i < flights.size(); ++i) {
    const Single want = single(flights[i]);
    const BatchRun& got = runs[i];
    // THEN each drone stops where the single-drone simulator stops it, with its cause and samples
    ASSERT_EQ(got.result.status, want.result.status) << i << ": " << got.result.fault << " / " << want.result.fault;
    EXPECT_EQ(got.result.cause, want.result.cause) << i;
    EXPECT_EQ(got.result.t_end_s, want.result.t_end_s) << i;
    EXPECT_EQ(got.metrics.samples, want.metrics.samples) << i;
    // and every summary metric agrees to docs/batch.md's 1e-9 relative
    worst = std::max(worst, expect_metrics_near(got.metrics, want.metrics, 1e-9, "flight " + std::to_string(i)));
  }
  EXPECT_EQ(runs[5].result.status, RunStatus::fault);
  EXPECT_EQ(runs[5].result.cause, Fault::tracking_error);
  EXPECT_GT(runs[5].result.fault_t_s, flights[5].disturbance.force_W.gusts[0].t_s);
  for (std::size_t i : {0, 1, 2, 3, 4, 6}) EXPECT_EQ(runs[i].result.status, RunStatus::complete) << i;
  std::printf("motor lag and gusts: largest relative difference of a metric: %.3g\n", worst);
}

/// The largest relative change of a's summary metrics in b.
double largest_change(const Metrics& a, const Metrics& b) {
  double worst = 0;
  for (const MetricField& m : summary_metrics()) {
    const std::optional<double> x = m.of(a), y = m.of(b);
    if (x && y) worst = std::max(worst, relative(*y, *x));
  }
  return worst;
}

TEST(Batch, TheLiteralBsmcPairsAt5kHzWithMotorLagAndGustsAreTheSingleDroneSimulatorsWhereTheyConverge) {
  // GIVEN cb-bsmc and bb-bsmc at 5 kHz (the literal BSMC's stable rates: paper-notes C11) on [P]'s vehicle
  // and start, with motor lags of 5 to 50 ms and lagged()'s gusts, sinusoids and staircase. With a slow motor
  // these pairs ride the rotor limits at first, and a flight may then not be a converging one: the
  // single-drone simulator's own metrics move by up to 1e-2 relative when one initial rotor speed moves by
  // one ulp. That sensitivity, measured on the single-drone simulator, decides which flights the bound is for.
  int converging = 0, sensitive = 0;
  for (PositionLaw position : {PositionLaw::conventional_backstepping, PositionLaw::bio_backstepping}) {
    std::vector<Scenario> flights = lagged(4, 53, 4);
    const double time_constant_s[] = {0.005, 0.0075, 0.01, 0.05};
    for (Scenario& s : flights) {
      const Scenario base = plain(4);
      s.motor->time_constant_s = time_constant_s[&s - flights.data()];
      s.kind = {position, RateLaw::bio_sliding_mode, AttitudeLaw::euler_angle_loop};
      s.control_rate_hz = 5000;
      s.vehicle = base.vehicle;
      s.controller = base.controller;
      s.initial_state = base.initial_state;
      s.disturbance.force_W.constant.setZero();
      s.motor->initial_speed_radps.setConstant(390.3);  // gusty_helix.toml's: about hover
    }
    const std::vector<BatchRun> runs = run_batch(flights);
    for (std::size_t i = 0; i < flights.size(); ++i) {
      const Single want = single(flights[i]);
      Scenario nudged = flights[i];
      nudged.motor->initial_speed_radps[0] = std::nextafter(390.3, 400.0);
      const double own = largest_change(want.metrics, single(nudged).metrics);
      std::printf(
          "%s flight %zu: one ulp moves the single-drone simulator's metrics by %.3g, the batched "
          "engine differs by %.3g\n",
          position == PositionLaw::bio_backstepping ? "bb-bsmc" : "cb-bsmc", i, own,
          largest_change(want.metrics, runs[i].metrics));
      if (own > 1e-10) {
        ++sensitive;
        continue;
      }
      // THEN on every converging flight each metric is the single-drone simulator's to the bound
      ++converging;
      ASSERT_EQ(runs[i].result.status, want.result.status) << i;
      expect_metrics_near(runs[i].metrics, want.metrics, 1e-9, "flight " + std::to_string(i));
    }
  }
  EXPECT_GE(converging, 2);
  EXPECT_GE(sensitive, 1);  // the case the comment above describes exists
}

TEST(Batch, TheLagAndTheGustAreEachDronesOwn) {
  // GIVEN the lagged flights, flown together, each alone, and with one drone's lag or gust changed
  const std::vector<Scenario> flights = lagged(4, 43);
  const std::vector<BatchRun> together = run_batch(flights);
  // THEN a drone flies the same beside any neighbours, bit for bit
  for (std::size_t i = 0; i < flights.size(); ++i) {
    const BatchRun alone = run_batch({flights[i]})[0];
    EXPECT_EQ(alone.metrics.rms_position_error_m, together[i].metrics.rms_position_error_m) << i;
    EXPECT_EQ(alone.metrics.mean_rotor_power_W, together[i].metrics.mean_rotor_power_W) << i;
  }
  // and the lag and the gust reach its flight, and only its own: without its lag, with its gust 1 ms later,
  // or without its sinusoid, drone 0's metrics move far beyond the bound (to the single-drone simulator's,
  // to the bound, as before), the others' not at all
  for (int change = 0; change < 3; ++change) {
    std::vector<Scenario> changed = flights;
    if (change == 0) changed[0].motor.reset();
    if (change == 1) changed[0].disturbance.force_W.gusts[0].t_s += 1e-3;
    if (change == 2) changed[0].disturbance.torque_B.sinusoids.clear();
    const std::vector<BatchRun> runs = run_batch(changed);
    const Single want = single(changed[0]);
    expect_metrics_near(runs[0].metrics, want.metrics, 1e-9, "changed " + std::to_string(change));
    EXPECT_GT(relative(runs[0].metrics.rms_position_error_m, together[0].metrics.rms_position_error_m), 1e-7) << change;
    for (std::size_t i = 1; i < flights.size(); ++i)
      EXPECT_EQ(runs[i].metrics.rms_position_error_m, together[i].metrics.rms_position_error_m) << change;
  }
}

TEST(Batch, MotorLagAndGustsByDopri5AreTheAdaptiveDopri5sToItsTolerance) {
  // GIVEN lagged flights integrated by dopri5 (the batched engine at a fixed step, the single-drone
  // simulator with its error control at the default tolerances)
  std::vector<Scenario> flights = lagged(4, 47);
  for (Scenario& s : flights) {
    s.method = Method::dopri5;
    s.rtol = default_rtol;
    s.atol = default_atol;
  }
  const std::vector<BatchRun> runs = run_batch(flights);
  const std::vector<BatchRun> by_rk4 = run_batch(lagged(4, 47));
  double worst = 0;
  for (std::size_t i = 0; i < flights.size(); ++i) {
    const Single want = single(flights[i]);
    ASSERT_EQ(runs[i].result.status, RunStatus::complete);
    // THEN the metrics agree to 1e-7 relative, as without lag (the Dopri5AtAFixedStep test's bound)
    for (double Metrics::*m :
         {&Metrics::rms_position_error_m, &Metrics::torque_effort_N2m2s, &Metrics::mean_rotor_power_W}) {
      EXPECT_LE(relative(runs[i].metrics.*m, want.metrics.*m), 1e-7) << i;
      worst = std::max(worst, relative(runs[i].metrics.*m, want.metrics.*m));
    }
    EXPECT_NE(runs[i].metrics.torque_effort_N2m2s, by_rk4[i].metrics.torque_effort_N2m2s);
  }
  std::printf("dopri5 with motor lag and gusts: largest relative difference of a metric: %.3g\n", worst);
}

TEST(Batch, EachDroneHasItsOwnNoiseStreamTheSingleDroneSimulatorsOne) {
  // GIVEN flights with sensor noise, each with its own seed, and one without
  std::vector<Scenario> flights = sweep(5, 3);
  for (std::size_t i = 0; i < 4; ++i) {
    SensorNoise n;
    n.seed = 100 + i;
    n.position_m = Vec3<double>::Constant(0.01);
    n.rate_radps = Vec3<double>::Constant(0.005);
    flights[i].noise = n;
  }
  const std::vector<BatchRun> runs = run_batch(flights);
  // THEN each drone's metrics are the single-drone simulator's with the same seed (the same numbers drawn
  // in the same order), to the rounding of the lanes
  for (std::size_t i = 0; i < flights.size(); ++i) {
    const Single want = single(flights[i]);
    EXPECT_LE(relative(runs[i].metrics.rms_position_error_m, want.metrics.rms_position_error_m), 1e-9) << i;
    EXPECT_LE(relative(runs[i].metrics.torque_effort_N2m2s, want.metrics.torque_effort_N2m2s), 1e-9) << i;
  }
  // and another seed gives another flight
  flights[0].noise->seed = 999;
  EXPECT_GT(relative(run_batch({flights[0]})[0].metrics.torque_effort_N2m2s, runs[0].metrics.torque_effort_N2m2s),
            1e-6);
}

TEST(Batch, Dopri5AtAFixedStepIsTheSingleDroneSimulatorsAdaptiveDopri5ToItsTolerance) {
  // GIVEN converging flights integrated by dopri5: the batched engine at a fixed step of one control period,
  // the single-drone simulator with its error control (rtol 1e-8, atol 1e-10: the defaults)
  std::vector<Scenario> flights = sweep(4, 5);
  for (Scenario& s : flights) {
    s.method = Method::dopri5;
    s.rtol = default_rtol;
    s.atol = default_atol;
  }
  const std::vector<BatchRun> runs = run_batch(flights);
  const std::vector<BatchRun> by_rk4 = run_batch(sweep(4, 5));
  double worst = 0;
  for (std::size_t i = 0; i < flights.size(); ++i) {
    const Single want = single(flights[i]);
    ASSERT_EQ(runs[i].result.status, RunStatus::complete);
    worst = std::max({worst, relative(runs[i].metrics.rms_position_error_m, want.metrics.rms_position_error_m),
                      relative(runs[i].metrics.torque_effort_N2m2s, want.metrics.torque_effort_N2m2s)});
    // THEN the metrics agree to 1e-7 relative (both methods' errors, far below either's and rk4's difference)
    EXPECT_LE(relative(runs[i].metrics.rms_position_error_m, want.metrics.rms_position_error_m), 1e-7) << i;
    EXPECT_LE(relative(runs[i].metrics.torque_effort_N2m2s, want.metrics.torque_effort_N2m2s), 1e-7) << i;
    // and the method is really another: not rk4's numbers
    EXPECT_NE(runs[i].metrics.torque_effort_N2m2s, by_rk4[i].metrics.torque_effort_N2m2s);
  }
  std::printf("dopri5: largest relative difference of a metric: %.3g\n", worst);
}

TEST(Batch, AFaultedDroneIsStoppedAndReportedAndTheOthersFlyAsWithoutIt) {
  // GIVEN flights of which one starts with a non-finite state and one leaves a tight tracking limit
  std::vector<Scenario> flights = sweep(6, 7);
  const std::vector<BatchRun> clean = run_batch(flights);
  flights[1].initial_state.v_W.x() = std::numeric_limits<double>::quiet_NaN();
  flights[4].limits.tracking_error_max_m = 0.2;
  flights[4].initial_state.p_W.x() += 3;
  // WHEN they fly together
  const std::vector<BatchRun> runs = run_batch(flights);
  // THEN those two are faults, as the single-drone simulator reports them (cause and time)
  for (int i : {1, 4}) {
    const Single want = single(flights[std::size_t(i)]);
    ASSERT_EQ(runs[std::size_t(i)].result.status, RunStatus::fault);
    EXPECT_EQ(runs[std::size_t(i)].result.cause, want.result.cause);
    EXPECT_EQ(runs[std::size_t(i)].result.fault_t_s, want.result.fault_t_s);
    EXPECT_EQ(runs[std::size_t(i)].metrics.samples, want.metrics.samples);
  }
  EXPECT_EQ(runs[1].result.cause, Fault::controller_rejected);
  EXPECT_EQ(runs[4].result.cause, Fault::tracking_error);
  // and every other drone flies bit for bit as it did beside well-behaved neighbours
  for (int i : {0, 2, 3, 5}) {
    EXPECT_EQ(runs[std::size_t(i)].result.status, RunStatus::complete);
    EXPECT_EQ(std::memcmp(&runs[std::size_t(i)].metrics.rms_position_error_m,
                          &clean[std::size_t(i)].metrics.rms_position_error_m, sizeof(double)),
              0);
    EXPECT_EQ(runs[std::size_t(i)].metrics.torque_effort_N2m2s, clean[std::size_t(i)].metrics.torque_effort_N2m2s);
  }
}

TEST(Batch, ADronesResultDependsNeitherOnItsLaneNeighboursNorOnTheThreads) {
  // GIVEN 9 flights, flown in order on one thread, on two threads, and flight 5 alone
  const std::vector<Scenario> flights = sweep(9, 99);
  const std::vector<BatchRun> one = run_batch(flights, {1, {}});
  const std::vector<BatchRun> two = run_batch(flights, {2, {}});
  const std::vector<BatchRun> alone = run_batch({flights[5]});
  // THEN every metric is the same, bit for bit
  for (std::size_t i = 0; i < flights.size(); ++i) {
    EXPECT_EQ(one[i].metrics.rms_position_error_m, two[i].metrics.rms_position_error_m);
    EXPECT_EQ(one[i].metrics.mean_rotor_power_W, two[i].metrics.mean_rotor_power_W);
  }
  EXPECT_EQ(one[5].metrics.rms_position_error_m, alone[0].metrics.rms_position_error_m);
  EXPECT_EQ(one[5].metrics.thrust_effort_N2s, alone[0].metrics.thrust_effort_N2s);
}

/// Groups of four flights, flown by the batched engine and each by the single-drone simulator, the fourth of
/// each group faulting: the status (and a fault's cause and time), the samples and every summary metric
/// agree, to 1e-9 relative. The runs and the largest relative difference.
std::pair<std::vector<BatchRun>, double> expect_groups_fly_as_the_single_drone_simulator(
    const std::vector<Scenario>& flights) {
  std::vector<BatchRun> runs = run_batch(flights);
  double worst = 0;
  for (std::size_t i = 0; i < flights.size(); ++i) {
    const Single want = single(flights[i]);
    const BatchRun& got = runs[i];
    const std::string name = std::string(controller_name(flights[i].kind)) + " flight " + std::to_string(i);
    EXPECT_EQ(got.result.status, want.result.status) << name << ": " << got.result.fault;
    EXPECT_EQ(got.result.status, i % 4 == 3 ? RunStatus::fault : RunStatus::complete) << name;
    EXPECT_EQ(got.result.cause, want.result.cause) << name;
    EXPECT_EQ(got.result.fault_t_s, want.result.fault_t_s) << name;
    EXPECT_EQ(got.metrics.samples, want.metrics.samples) << name;
    for (const MetricField& m : summary_metrics()) {
      const std::optional<double> a = m.of(got.metrics), b = m.of(want.metrics);
      EXPECT_EQ(a.has_value(), b.has_value()) << name << ": " << m.key;
      if (!a || !b) continue;
      EXPECT_LE(relative(*a, *b), 1e-9) << name << ": " << m.key << " " << *a << " against " << *b;
      worst = std::max(worst, relative(*a, *b));
    }
  }
  return {std::move(runs), worst};
}

/// The sweep's flights flown by bbi with the rate law `rate` (at 5 kHz for bsmc, as the robustness campaign
/// flies it: [P]'s bsmc at 1 kHz chatters into the rotor limits).
std::vector<Scenario> bbi_sweep(int n, std::uint64_t seed, RateLaw rate) {
  std::vector<Scenario> flights = sweep(n, seed);
  for (Scenario& s : flights) {
    s.kind = {PositionLaw::bio_backstepping_integral, rate, AttitudeLaw::euler_angle_loop};
    if (rate == RateLaw::bio_sliding_mode) s.control_rate_hz = 5000;
  }
  return flights;
}

TEST(Batch, BbiFlightsMetricsAreTheSingleDroneSimulatorsOneFaulting) {
  // GIVEN four different flights of each bbi pair with [P]'s rate laws: in each group one drone whose
  // disturbance bound B_d is below its force (its estimate sits at the bound) and one that leaves a tight
  // tracking limit
  std::vector<Scenario> flights;
  std::uint64_t seed = 40;
  for (RateLaw rate : {RateLaw::sliding_mode_sign, RateLaw::sliding_mode_saturation, RateLaw::bio_sliding_mode,
                       RateLaw::bio_sliding_mode_firmware}) {
    std::vector<Scenario> group = bbi_sweep(4, seed++, rate);
    group[1].disturbance.force_W.constant = Vec3<double>(0.1, -0.08, 0.02);
    group[1].controller.bio_integral.disturbance_bound_mps2 = Vec3<double>::Constant(0.2);
    group[3].limits.tracking_error_max_m = 0.2;
    group[3].initial_state.p_W.x() += 3;
    flights.insert(flights.end(), group.begin(), group.end());
  }
  for (const Scenario& s : flights) ASSERT_FALSE(batch_unsupported(s).has_value()) << controller_name(s.kind);
  // WHEN the batched engine flies them, and the single-drone simulator each one
  // THEN the status (and a fault's cause and time) and every summary metric agree, to 1e-9 relative
  const auto [runs, worst] = expect_groups_fly_as_the_single_drone_simulator(flights);
  // and the drone with B_d below its force spends time with its estimate at the bound (the others too
  // little to count before their estimate settles, if at all)
  for (std::size_t i = 1; i < flights.size(); i += 4)
    EXPECT_GT(runs[i].metrics.time_at_position_integral_limit_s, 1.0) << "flight " << i;
  std::printf("bbi: largest relative difference of a metric: %.3g\n", worst);
}

TEST(Batch, TheSo3PairsFlightsAreTheSingleDroneSimulatorsOneFaulting) {
  // GIVEN four different flights of each pair on SO(3) (lee's attitude law after lee's, cb's, bb's and bbi's
  // outer laws; PX4's laws; INDI after lee's and PX4's), each drone with its own gains of those laws,
  // with sensor noise: in each group one drone that leaves a tight tracking limit
  std::vector<Scenario> flights;
  std::uint64_t seed = 60;
  for (const char* name : {"lee", "cb-lee", "bb-lee", "bbi-lee", "lee-indi", "px4", "px4-indi"}) {
    std::vector<Scenario> group = sweep(4, seed++);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    for (Scenario& s : group) {
      ASSERT_FALSE(set_controller_by_name(s, name).has_value()) << name;
      s.controller.geometric_position.k_x *= 1 + 0.2 * u(rng);
      s.controller.geometric_attitude.k_R *= 1 + 0.2 * u(rng);
      s.controller.indi.k_rate *= 1 + 0.2 * u(rng);
      s.controller.px4_position.k_v_p *= 1 + 0.2 * u(rng);
      s.controller.px4_rate.k_p *= 1 + 0.2 * u(rng);
      SensorNoise noise;
      noise.position_m = Vec3<double>::Constant(0.002);
      noise.attitude_rad = Vec3<double>::Constant(0.002);
      noise.seed = std::uint64_t(rng());
      s.noise = noise;
      s.duration_s = 8;
    }
    group[3].limits.tracking_error_max_m = 0.2;
    group[3].initial_state.p_W.x() += 3;
    flights.insert(flights.end(), group.begin(), group.end());
  }
  for (const Scenario& s : flights) ASSERT_FALSE(batch_unsupported(s).has_value()) << controller_name(s.kind);
  // WHEN the batched engine flies them, and the single-drone simulator each one
  // THEN the status (and a fault's cause and time) and every summary metric agree, to 1e-9 relative
  const auto [runs, worst] = expect_groups_fly_as_the_single_drone_simulator(flights);
  std::printf("pairs on SO(3): largest relative difference of a metric: %.3g\n", worst);
}

/// The last sample's disturbance estimate and position error of a flight.
struct LastSample final : SampleObserver {
  Vec3<double> d_hat_W = Vec3<double>::Zero(), e_W = Vec3<double>::Zero();
  bool on_sample(const Sample& s) override {
    d_hat_W = s.control.d_hat_W;
    e_W = s.reference.p_W - s.state.p_W;
    return true;
  }
};

TEST(Batch, BbisObserverEstimatesAConstantForceAndRejectsIt) {
  // GIVEN [P]'s helix for 20 s on the nominal vehicle, flown by bbi-fbsmc and by bb-fbsmc, each with and
  // without a constant force of 0.3 m/s^2 per horizontal axis, in one batch
  std::vector<Scenario> flights;
  for (PositionLaw outer : {PositionLaw::bio_backstepping_integral, PositionLaw::bio_backstepping})
    for (double force : {0.3, 0.0}) {
      Scenario s = plain(20);
      s.kind.position = outer;
      s.disturbance.force_W.constant = Vec3<double>(force, -force, 0) * s.vehicle.mass_kg;
      flights.push_back(s);
    }
  LastSample last[4];
  BatchOptions o;
  o.observers = {&last[0], &last[1], &last[2], &last[3]};
  const std::vector<BatchRun> runs = run_batch(flights, o);
  for (const BatchRun& r : runs) ASSERT_EQ(r.result.status, RunStatus::complete);
  // THEN bbi's estimate is the force per unit mass (to 1 %: the controller's model is the plant) ...
  const Vec3<double> d_W = flights[0].disturbance.force_W.constant / flights[0].vehicle.mass_kg;
  EXPECT_LT((last[0].d_hat_W - d_W).norm(), 0.01 * d_W.norm()) << last[0].d_hat_W.transpose();
  EXPECT_LT(last[1].d_hat_W.norm(), 1e-3 * d_W.norm());
  EXPECT_EQ(last[2].d_hat_W, Vec3<double>::Zero());
  // ... and the force moves bbi's position by a tenth of what it moves bb's at most (bb's shunting filter
  // on e_V leaks, A_V > 0: it holds a force with a steady error)
  const double moved_bbi = (last[0].e_W - last[1].e_W).norm(), moved_bb = (last[2].e_W - last[3].e_W).norm();
  std::printf("the force moves the position by %.3g m under bbi, %.3g m under bb\n", moved_bbi, moved_bb);
  EXPECT_LT(moved_bbi, 0.1 * moved_bb);
}

TEST(Batch, WhatItCannotFlyIsRefusedWithTheFlightAndTheReason) {
  std::vector<Scenario> flights = sweep(3, 1);
  flights[2].method = Method::adams;  // CVODE: the single-drone simulator's only
  try {
    run_batch(flights);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("flight 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rk4 or dopri5"), std::string::npos) << e.what();
  }
  // loops at their own rates (PX4's attitude P at 250 Hz, say): every loop at the control rate only
  Scenario px4 = plain();
  ASSERT_FALSE(set_controller_by_name(px4, "px4").has_value());
  EXPECT_FALSE(batch_unsupported(px4).has_value());
  px4.loop_rates.attitude_rate_hz = 250;
  const std::optional<std::string> why = batch_unsupported(px4);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("own rates"), std::string::npos) << *why;
  EXPECT_FALSE(batch_unsupported(plain()).has_value());
}

TEST(BatchEnv, StepsEveryDroneAndAutoresetsAtTheNextStep) {
  // GIVEN 6 drones hovering at full rotor command (they climb out of the altitude limit)
  Scenario s = plain(1);
  s.limits.altitude_max_m = s.initial_state.p_W.z() + 0.5;
  BatchEnv::Options o;
  o.start_spread_m = 0;
  BatchEnv env(s, 6, o);
  std::vector<float> idle(6 * 4, -1.0f);
  idle[0] = idle[1] = idle[2] = idle[3] = 1.0f;  // drone 0 climbs, the others fall
  int steps = 0;
  while (!env.terminated()[0] && steps < 2000) {
    env.step(idle.data());
    ++steps;
  }
  // THEN drone 0 terminated on its altitude limit, and at the next step it is reset (reward 0, flags clear)
  ASSERT_TRUE(env.terminated()[0]);
  EXPECT_LT(steps, 1000);
  EXPECT_FALSE(env.terminated()[1]);
  env.step(idle.data());
  EXPECT_FALSE(env.terminated()[0]);
  EXPECT_FALSE(env.truncated()[0]);
  EXPECT_EQ(env.rewards()[0], 0.0);
  EXPECT_EQ(env.times()[0], 0.0);
  // back at the start: p_W - p_d = (0, -8, 0) against the helix at t = 0
  EXPECT_NEAR(env.observations()[0], 0.0f, 1e-6f);
  EXPECT_NEAR(env.observations()[1], -8.0f, 1e-6f);
  EXPECT_NEAR(env.observations()[2], 0.0f, 1e-6f);
  EXPECT_GT(env.times()[1], 0.0);  // the others went on
}

TEST(BatchEnv, RefusesMotorLagAndTheDisturbancesSmoothTerms) {
  // GIVEN scenarios run_batch flies but the environment does not (it flies the rotor speeds it is given,
  // under constant disturbances): motor lag, a gust, a sinusoid
  std::vector<Scenario> refused = lagged(3, 1, 1);
  for (Scenario& s : refused) s.disturbance.force_W.steps.clear();
  refused[1].motor.reset();
  refused[2].motor.reset();
  refused[2].disturbance.force_W.gusts.clear();
  refused[2].disturbance.torque_B.sinusoids = {{Vec3<double>(1e-4, 0, 0), 1, 0}};
  for (const Scenario& s : refused) {
    EXPECT_FALSE(batch_unsupported(s).has_value());
    EXPECT_THROW(BatchEnv(s, 2, {}), std::invalid_argument);
  }
  // and without them it flies the same scenario
  refused[2].disturbance.torque_B.sinusoids.clear();
  EXPECT_NO_THROW(BatchEnv(refused[2], 2, {}));
}

}  // namespace
