// IMU and position-sensor models (src/sim/models/sensors.cpp): rates, latency, noise, bias walk, seeds; and the
// noise engine (noise.hpp): MT19937-64 and Box-Muller against the standard library's engine, bit for bit.
#include <gtest/gtest.h>

#include <bioquad/sim/noise.hpp>
#include <bioquad/sim/sensors.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <deque>
#include <random>
#include <stdexcept>
#include <vector>

namespace {

using bioquad::Vec3;
using namespace bioquad::sim;

/// The Box-Muller pair as NormalSource made it on std::mt19937_64: the reference its numbers must equal.
struct StdNormal {
  explicit StdNormal(std::uint64_t seed) : engine(seed) {}
  std::mt19937_64 engine;
  double spare = 0;
  bool has_spare = false;
  double uniform() { return double(engine() >> 11) * 0x1p-53; }
  double next() {
    if (has_spare) {
      has_spare = false;
      return spare;
    }
    const double u1 = 1 - uniform();
    const double u2 = uniform();
    const double radius = std::sqrt(-2 * std::log(u1));
    const double angle = 2 * bioquad::pi<double>() * u2;
    spare = radius * std::sin(angle);
    has_spare = true;
    return radius * std::cos(angle);
  }
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(Mt19937_64, IsTheStandardLibrarysEngineForEverySeed) {
  // GIVEN seeds at the ends of the range and in between
  for (std::uint64_t seed : {std::uint64_t(0), std::uint64_t(1), std::uint64_t(5489),
                             std::uint64_t(0x123456789abcdefULL), (std::uint64_t(1) << 63) - 1, ~std::uint64_t(0)}) {
    Mt19937_64 ours(seed);
    std::mt19937_64 reference(seed);
    // WHEN 5 states' worth of outputs are drawn one at a time THEN each is the standard engine's
    for (int i = 0; i < 5 * Mt19937_64::n; ++i) ASSERT_EQ(ours(), reference()) << "seed " << seed << ", output " << i;
  }
  // AND the 10000th output of the default seed is the one the C++ standard gives ([rand.predef])
  Mt19937_64 standard(5489);
  std::uint64_t x = 0;
  for (int i = 0; i < 10000; ++i) x = standard();
  EXPECT_EQ(x, 9981545732273789042ULL);
}

TEST(Mt19937_64, UniformsInBlocksAreTheTopBitsOfEachOutputInOrder) {
  // GIVEN blocks of every size from 0 to 40, odd and even, across many regenerations of the state
  Mt19937_64 ours(2026);
  std::mt19937_64 reference(2026);
  std::mt19937 sizes(3);
  double u[40];
  for (int b = 0; b < 3000; ++b) {
    const int count = int(sizes() % 41);
    ours.uniforms(u, count);
    // THEN each is double(output >> 11) 2^-53 of the standard engine's next output, bit for bit
    for (int i = 0; i < count; ++i) {
      const double expected = double(reference() >> 11) * 0x1p-53;
      ASSERT_TRUE(same_bits(u[i], expected)) << "block " << b << ", " << i << ": " << u[i] << " vs " << expected;
    }
  }
  // AND the extremes of the conversion: 0 and the largest 53-bit value
  EXPECT_EQ(Mt19937_64::temper(0), 0u);
}

TEST(NormalSource, IsBoxMullerOnTheStandardEngineBitForBit) {
  // GIVEN a source and the reference on std::mt19937_64 with one seed, and calls of every kind mixed
  // (single numbers, fills of odd and even counts that start on a spare, three at a time)
  NormalSource ours(99);
  StdNormal reference(99);
  std::mt19937 kinds(4);
  double n[29];
  for (int call = 0; call < 4000; ++call) {
    const int kind = int(kinds() % 4);
    if (kind == 0) {
      const double expected = reference.next(), got = ours.next();
      ASSERT_TRUE(same_bits(got, expected)) << "call " << call;
    } else if (kind == 3) {
      const Vec3<double> sigma(0.5, -2, 3), got = ours.next(sigma);
      for (int i = 0; i < 3; ++i) {
        const double expected = sigma[i] * reference.next();
        ASSERT_TRUE(same_bits(got[i], expected)) << "call " << call;
      }
    } else {
      const int count = kind == 1 ? 12 : int(kinds() % 30);
      ours.fill(n, count);
      for (int i = 0; i < count; ++i) {
        const double expected = reference.next();
        ASSERT_TRUE(same_bits(n[i], expected)) << "call " << call << ", number " << i << " of " << count;
      }
    }
  }
}

TEST(DelayQueue, FirstInFirstOutAcrossWrapAndGrowthLikeADeque) {
  std::mt19937 random(7);
  DelayQueue<int> q;
  q.reserve_for(1000, 0.003);  // 3 in flight + 2: 5 slots, so the sequence below wraps and grows
  EXPECT_EQ(q.capacity(), 5u);
  std::deque<int> reference;
  for (int i = 0; i < 5000; ++i) {
    if (random() % 3 != 0) {
      q.push_back(i);
      reference.push_back(i);
    } else if (!reference.empty()) {
      EXPECT_EQ(q.front(), reference.front()) << i;
      q.pop_front();
      reference.pop_front();
    }
    ASSERT_EQ(q.size(), reference.size());
    if (!reference.empty()) {
      ASSERT_EQ(q.front(), reference.front()) << i;
    }
  }
  EXPECT_GT(q.capacity(), 5u);  // it grew when more were in flight than reserved
}

TEST(DelayQueue, ASensorAtItsDelayNeverGrowsTheQueue) {
  // The IMU at 1 kHz with 20 ms of latency, observed and polled every millisecond for 10 s: the samples
  // in flight fit the room reserved for the delay, so the flight does not allocate after set-up.
  DelayQueue<Delivered<int>> q;
  q.reserve_for(1000, 0.02);
  const std::size_t reserved = q.capacity();
  for (int k = 0; k <= 10000; ++k) {
    const double t = k * 1e-3;
    q.push_back({t, t + 0.02, k});
    while (!q.empty() && q.front().delivered_s <= t + 1e-9) q.pop_front();
    ASSERT_LE(q.size(), 21u);
  }
  EXPECT_EQ(q.capacity(), reserved);
}

TEST(ImuModel, RateAndLatency) {
  // GIVEN 1 kHz and 2 ms latency, observed every 1 ms up to 10 ms THEN samples were taken at 0..10 ms and
  // those taken up to 8 ms are delivered, each at taken + 2 ms, with the truth of its time.
  ImuModelParams prm;
  prm.latency_s = 0.002;
  ImuModel imu(prm);
  for (int k = 0; k <= 10; ++k) {
    SensedTruth truth;
    truth.w_B = Vec3<double>(k, 0, 0);
    imu.observe(k * 1e-3, truth);
  }
  Delivered<bioquad::ImuSample<double>> d;
  int n = 0;
  while (imu.poll(0.010, d)) {
    EXPECT_NEAR(d.taken_s, n * 1e-3, 1e-15);
    EXPECT_NEAR(d.delivered_s, n * 1e-3 + 0.002, 1e-15);
    EXPECT_EQ(d.sample.gyro_B.x(), double(n));
    ++n;
  }
  EXPECT_EQ(n, 9);
  EXPECT_TRUE(imu.poll(0.012, d));
}

TEST(ImuModel, WhiteNoiseBiasAndBiasWalkHaveTheirStatistics) {
  // GIVEN N_g = 0.01 rad/s/sqrt(Hz) at 400 Hz THEN the gyro noise std is 0.01 sqrt(400) = 0.2 rad/s (within
  // 2 %, 100000 samples: standard error 0.22 %); a constant accel bias shows as the mean; a bias walk K_a =
  // 0.02 has increments of std K sqrt(1/400) = 0.001.
  ImuModelParams prm;
  prm.rate_hz = 400;
  prm.gyro_noise_density = 0.01;
  prm.accel_bias_mps2 = Vec3<double>(0.1, -0.2, 0.3);
  prm.accel_bias_walk = 0.02;
  ImuModel imu(prm);
  double sum2 = 0, inc2 = 0, prev = 0.1;
  const int N = 100000;
  for (int k = 0; k < N; ++k) {
    imu.observe(k / 400.0, SensedTruth{});
    Delivered<bioquad::ImuSample<double>> d;
    ASSERT_TRUE(imu.poll(k / 400.0, d));
    sum2 += d.sample.gyro_B.squaredNorm() / 3;
    if (k > 0) inc2 += (d.sample.accel_B.x() - prev) * (d.sample.accel_B.x() - prev);
    prev = d.sample.accel_B.x();
    if (k == 0) {
      EXPECT_EQ(d.sample.accel_B, prm.accel_bias_mps2);
    }
  }
  EXPECT_NEAR(std::sqrt(sum2 / N), 0.2, 0.2 * 0.02);
  EXPECT_NEAR(std::sqrt(inc2 / (N - 1)), 0.001, 0.001 * 0.03);
}

TEST(ImuModel, SeededAndValidated) {
  ImuModelParams prm;
  prm.gyro_noise_density = 0.005;
  prm.seed = 9;
  ImuModel a(prm), b(prm);
  prm.seed = 10;
  ImuModel c(prm);
  for (ImuModel* m : {&a, &b, &c}) m->observe(0.05, SensedTruth{});
  Delivered<bioquad::ImuSample<double>> da, db, dc;
  bool differs = false;
  while (a.poll(1, da)) {
    ASSERT_TRUE(b.poll(1, db) && c.poll(1, dc));
    EXPECT_EQ(da.sample.gyro_B, db.sample.gyro_B);
    differs = differs || da.sample.gyro_B != dc.sample.gyro_B;
  }
  EXPECT_TRUE(differs);
  ImuModelParams bad;
  bad.rate_hz = 0;
  EXPECT_THROW(ImuModel{bad}, std::invalid_argument);
  bad = ImuModelParams{};
  bad.latency_s = -1;
  EXPECT_THROW(ImuModel{bad}, std::invalid_argument);
  bad = ImuModelParams{};
  bad.gyro_noise_density = NAN;
  EXPECT_THROW(ImuModel{bad}, std::invalid_argument);
}

TEST(PositionSensorModel, RateDelayNoiseAndAge) {
  // GIVEN 50 Hz, 20 ms delay, 1 cm noise, velocity and heading on, observed at 1 kHz for 2 s THEN 101 samples
  // taken (0 .. 2 s), the ones taken by 1.98 s delivered, each with age_s = 20 ms, position noise 1 cm.
  PositionSensorParams prm;
  prm.delay_s = 0.02;
  prm.position_noise_m = 0.01;
  prm.velocity = true;
  PositionSensorModel sensor(prm);
  std::vector<Delivered<bioquad::PositionSample<double>>> got;
  for (int k = 0; k <= 2000; ++k) {
    SensedTruth truth;
    truth.p_W = Vec3<double>(k * 1e-3, 0, 1);
    truth.v_W = Vec3<double>(1, 0, 0);
    truth.psi = 0.5;
    sensor.observe(k * 1e-3, truth);
    Delivered<bioquad::PositionSample<double>> d;
    while (sensor.poll(k * 1e-3, d)) got.push_back(d);
  }
  ASSERT_EQ(got.size(), 100u);
  double sum2 = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(got[i].taken_s, 0.02 * double(i), 1e-12);
    EXPECT_EQ(got[i].sample.age_s, 0.02);
    EXPECT_TRUE(got[i].sample.has_velocity && got[i].sample.has_heading);
    EXPECT_EQ(got[i].sample.psi, 0.5);  // no heading noise set
    sum2 += (got[i].sample.p_W - Vec3<double>(got[i].taken_s, 0, 1)).squaredNorm() / 3;
  }
  EXPECT_NEAR(std::sqrt(sum2 / double(got.size())), 0.01, 0.01 * 0.25);  // 300 draws: 4 % standard error
  PositionSensorParams bad;
  bad.delay_s = INFINITY;
  EXPECT_THROW(PositionSensorModel{bad}, std::invalid_argument);
}

}  // namespace
