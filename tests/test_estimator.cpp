// estimator.hpp: Mahony et al. 2008 complementary attitude filter, the position/velocity Kalman filter with
// delayed samples (Bar-Shalom et al. 2001; Larsen et al. 1998), and the estimator in closed loop.
#include <gtest/gtest.h>

#include "scalars.hpp"

#include <bioquad/controllers.hpp>
#include <bioquad/estimator.hpp>
#include <bioquad/presets.hpp>
#include <cstdio>
#include <random>

namespace {

using bioquad::AttitudeFilterParams;
using bioquad::AttitudeFilterState;
using bioquad::ImuSample;
using bioquad::Mat3;
using bioquad::PositionSample;
using bioquad::StepResult;
using bioquad::TranslationFilterParams;
using bioquad::TranslationFilterState;
using bioquad::Vec3;

template <typename Scalar> class EstimatorTest : public ::testing::Test {
 protected:
  static Scalar tol() { return std::is_same_v<Scalar, float> ? Scalar(2e-5) : Scalar(1e-12); }
  static bioquad::Euler<Scalar> euler(const AttitudeFilterState<Scalar>& st) {
    return bioquad::euler_angles_from_rotation<Scalar>(st.q_WB.toRotationMatrix());
  }
  /// Specific force read by a resting accelerometer at attitude e: R_WB^T g e3.
  static Vec3<Scalar> resting_accel(const bioquad::Euler<Scalar>& e, Scalar g = Scalar(9.81)) {
    return bioquad::rotation_W_B(e).transpose() * Vec3<Scalar>(Scalar(0), Scalar(0), g);
  }
};
using Scalars = bioquad::test::Scalars;
TYPED_TEST_SUITE(EstimatorTest, Scalars);

TYPED_TEST(EstimatorTest, EulerFromRotationInvertsRotation) {
  using S = TypeParam;
  const bioquad::Euler<S> e{S(0.4), S(-1.1), S(2.9)};
  const bioquad::Euler<S> r = bioquad::euler_angles_from_rotation<S>(bioquad::rotation_W_B(e));
  EXPECT_NEAR(r.phi, e.phi, S(10) * this->tol());
  EXPECT_NEAR(r.theta, e.theta, S(10) * this->tol());
  EXPECT_NEAR(r.psi, e.psi, S(10) * this->tol());
}

TYPED_TEST(EstimatorTest, HandComputedSteps) {
  using S = TypeParam;
  AttitudeFilterParams<S> prm;
  prm.k_p_per_s = S(2);
  prm.k_i_per_s2 = S(0);
  AttitudeFilterState<S> st;
  ImuSample<S> imu;
  imu.accel_B = this->resting_accel({});
  // GIVEN a level estimate, level accelerometer, gyro 0.1 rad/s about x WHEN 0.01 s THEN phi = 0.001 exactly.
  imu.gyro_B = Vec3<S>(S(0.1), S(0), S(0));
  ASSERT_EQ(bioquad::attitude_filter_step(prm, st, imu, S(0.01)), StepResult::ok);
  EXPECT_NEAR(this->euler(st).phi, S(0.001), this->tol());
  // GIVEN an estimate rolled by 0.1 rad, true level, no rotation THEN w_mes_x = -sin(0.1) and
  // phi = 0.1 - k_P sin(0.1) dt = 0.1 - 2 * 0.0998334166468 * 0.01 = 0.0980033316671.
  st = AttitudeFilterState<S>{};
  st.q_WB = Eigen::Quaternion<S>(Eigen::AngleAxis<S>(S(0.1), Vec3<S>::UnitX()));
  imu.gyro_B.setZero();
  ASSERT_EQ(bioquad::attitude_filter_step(prm, st, imu, S(0.01)), StepResult::ok);
  EXPECT_NEAR(this->euler(st).phi, S(0.09800333166706344), S(10) * this->tol());
  // the bias moves against the same error: b_x = -k_I w_mes dt = 0.5 * 0.0998334 * 0.01
  prm.k_i_per_s2 = S(0.5);
  st = AttitudeFilterState<S>{};
  st.q_WB = Eigen::Quaternion<S>(Eigen::AngleAxis<S>(S(0.1), Vec3<S>::UnitX()));
  ASSERT_EQ(bioquad::attitude_filter_step(prm, st, imu, S(0.01)), StepResult::ok);
  EXPECT_NEAR(st.gyro_bias_B.x(), S(0.5 * 0.0998334166 * 0.01), this->tol());
  // heading: 0 -> 0.5 measured, gain 0.2: psi = 0.1; across the wrap: -3.1 -> 3.1: err = 6.2 - 2 pi
  prm.heading_gain = S(0.2);
  st = AttitudeFilterState<S>{};
  ASSERT_EQ(bioquad::attitude_filter_correct_heading(prm, st, S(0.5)), StepResult::ok);
  EXPECT_NEAR(this->euler(st).psi, S(0.1), this->tol());
  st.q_WB = Eigen::Quaternion<S>(Eigen::AngleAxis<S>(S(-3.1), Vec3<S>::UnitZ()));
  ASSERT_EQ(bioquad::attitude_filter_correct_heading(prm, st, S(3.1)), StepResult::ok);
  EXPECT_NEAR(this->euler(st).psi, S(-3.1 + 0.2 * (6.2 - 2 * 3.14159265358979)), S(10) * this->tol());
}

TYPED_TEST(EstimatorTest, AttitudeAndGyroBiasConverge) {
  using S = TypeParam;
  // GIVEN a vehicle resting at roll 0.3, pitch -0.2, yaw 0.7, gyro bias (0.02, -0.015, 0.01), an estimate
  // starting level at yaw 0, heading samples at 10 Hz WHEN 60 s at 200 Hz THEN attitude and bias converge.
  AttitudeFilterParams<S> prm;
  const bioquad::Euler<S> truth{S(0.3), S(-0.2), S(0.7)};
  const Vec3<S> bias(S(0.02), S(-0.015), S(0.01));
  AttitudeFilterState<S> st;
  ImuSample<S> imu{bias, this->resting_accel(truth)};
  for (int k = 0; k < 12000; ++k) {
    ASSERT_EQ(bioquad::attitude_filter_step(prm, st, imu, S(0.005)), StepResult::ok);
    if (k % 20 == 0) {
      ASSERT_EQ(bioquad::attitude_filter_correct_heading(prm, st, truth.psi), StepResult::ok);
    }
  }
  const auto e = this->euler(st);
  EXPECT_NEAR(e.phi, truth.phi, S(1e-3));
  EXPECT_NEAR(e.theta, truth.theta, S(1e-3));
  EXPECT_NEAR(e.psi, truth.psi, S(2e-3));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(st.gyro_bias_B[i], bias[i], S(2e-4)) << "axis " << i;
}

TYPED_TEST(EstimatorTest, InitFromAccelerometer) {
  using S = TypeParam;
  const bioquad::Euler<S> truth{S(-0.4), S(0.25), S(-1.0)};
  AttitudeFilterState<S> st;
  ASSERT_EQ(bioquad::attitude_filter_init(st, this->resting_accel(truth), truth.psi), StepResult::ok);
  const auto e = this->euler(st);
  EXPECT_NEAR(e.phi, truth.phi, S(10) * this->tol());
  EXPECT_NEAR(e.theta, truth.theta, S(10) * this->tol());
  EXPECT_NEAR(e.psi, truth.psi, S(10) * this->tol());
}

TYPED_TEST(EstimatorTest, BadInputLeavesStateUntouched) {
  using S = TypeParam;
  AttitudeFilterParams<S> aprm;
  AttitudeFilterState<S> a;
  a.q_WB = Eigen::Quaternion<S>(Eigen::AngleAxis<S>(S(0.2), Vec3<S>::UnitY()));
  const AttitudeFilterState<S> a0 = a;
  ImuSample<S> imu;
  imu.accel_B = this->resting_accel({});
  EXPECT_EQ(bioquad::attitude_filter_step(aprm, a, imu, S(0)), StepResult::invalid_dt);
  EXPECT_EQ(bioquad::attitude_filter_step(aprm, a, imu, S(-1)), StepResult::invalid_dt);
  imu.gyro_B.x() = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(bioquad::attitude_filter_step(aprm, a, imu, S(0.01)), StepResult::invalid_input);
  EXPECT_EQ(bioquad::attitude_filter_correct_heading(aprm, a, std::numeric_limits<S>::infinity()),
            StepResult::invalid_input);
  EXPECT_TRUE(a.q_WB.coeffs() == a0.q_WB.coeffs());
  TranslationFilterParams<S> tprm;
  TranslationFilterState<S> t;
  bioquad::translation_filter_init(tprm, t, Vec3<S>(S(1), S(2), S(3)), Vec3<S>::Zero());
  const TranslationFilterState<S> t0 = t;
  EXPECT_EQ(bioquad::translation_filter_predict(tprm, t, Mat3<S>::Identity(), imu.gyro_B, S(0.01)),
            StepResult::invalid_input);
  PositionSample<S> z;
  z.age_s = S(-0.1);
  EXPECT_EQ(bioquad::translation_filter_correct(tprm, t, z), StepResult::invalid_input);
  z.age_s = S(0);
  z.p_W.y() = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(bioquad::translation_filter_correct(tprm, t, z), StepResult::invalid_input);
  EXPECT_TRUE(t.p_W == t0.p_W && t.P == t0.P && t.t_s == t0.t_s);
}

TYPED_TEST(EstimatorTest, HandComputedKalmanStep) {
  using S = TypeParam;
  // GIVEN P0 = I, q = 0, dt = 0.1 THEN P = [[1.01, 0.1], [0.1, 1]]; a position sample z = 1 with
  // r = 0.01: S = 1.02, K = (1.01, 0.1) / 1.02, p = 0.990196..., v = 0.0980392..., P00 = 1.01 * 0.01 / 1.02.
  TranslationFilterParams<S> prm;
  prm.accel_noise_density = S(0);
  prm.position_noise_m = S(0.1);
  TranslationFilterState<S> st;
  bioquad::translation_filter_init(prm, st, Vec3<S>::Zero(), Vec3<S>::Zero());
  const Vec3<S> f_level(S(0), S(0), prm.gravity_mps2);  // resting accelerometer: a_W = 0
  ASSERT_EQ(bioquad::translation_filter_predict(prm, st, Mat3<S>::Identity(), f_level, S(0.1)), StepResult::ok);
  EXPECT_NEAR(st.P(0, 0), S(1.01), this->tol());
  EXPECT_NEAR(st.P(0, 1), S(0.1), this->tol());
  PositionSample<S> z;
  z.p_W = Vec3<S>(S(1), S(-2), S(0));
  ASSERT_EQ(bioquad::translation_filter_correct(prm, st, z), StepResult::ok);
  EXPECT_NEAR(st.p_W.x(), S(1.01 / 1.02), this->tol());
  EXPECT_NEAR(st.v_W.x(), S(0.1 / 1.02), this->tol());
  EXPECT_NEAR(st.p_W.y(), S(-2 * 1.01 / 1.02), this->tol());
  EXPECT_NEAR(st.P(0, 0), S(1.01 * 0.01 / 1.02), this->tol());
  // the accelerometer is the input: 1 m/s^2 along x_W for 0.1 s adds 0.005 m and 0.1 m/s
  const Vec3<S> p = st.p_W, v = st.v_W;
  ASSERT_EQ(
      bioquad::translation_filter_predict(prm, st, Mat3<S>::Identity(), Vec3<S>(S(1), S(0), prm.gravity_mps2), S(0.1)),
      StepResult::ok);
  EXPECT_NEAR(st.p_W.x(), p.x() + v.x() * S(0.1) + S(0.005), this->tol());
  EXPECT_NEAR(st.v_W.x(), v.x() + S(0.1), this->tol());
}

/// Constant-velocity truth, noisy accelerometer and position sensor delayed by `delay_steps`; returns the
/// RMS position error after 2 s of settling. `compensate` = false fuses each sample as if it were fresh.
template <typename S> double tracked_rms(int delay_steps, bool compensate, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  TranslationFilterParams<S> prm;
  prm.position_noise_m = S(0.01);
  prm.accel_noise_density = S(0.3);
  TranslationFilterState<S> st;
  bioquad::translation_filter_init(prm, st, Vec3<S>::Zero(), Vec3<S>::Zero());
  const double dt = 0.005, accel_sigma = 0.2 / std::sqrt(dt);  // 0.2 m/s^2/sqrt(Hz) white accel noise
  const Vec3<double> v_true(1.0, -0.5, 0.2);
  double sum = 0;
  int n_sum = 0;
  for (int k = 1; k <= 1200; ++k) {
    const Vec3<S> f(S(accel_sigma * n(rng)), S(accel_sigma * n(rng)), S(prm.gravity_mps2 + accel_sigma * n(rng)));
    EXPECT_EQ(bioquad::translation_filter_predict(prm, st, Mat3<S>::Identity(), f, S(dt)), StepResult::ok);
    if (k % 4 == 0 && k > delay_steps) {  // 50 Hz
      PositionSample<S> z;
      const double t_meas = (k - delay_steps) * dt;
      for (int i = 0; i < 3; ++i) z.p_W[i] = S(v_true[i] * t_meas + 0.01 * n(rng));
      z.age_s = compensate ? S(delay_steps * dt) : S(0);
      EXPECT_EQ(bioquad::translation_filter_correct(prm, st, z), StepResult::ok);
    }
    if (k > 400) {
      const Vec3<double> e = st.p_W.template cast<double>() - v_true * (k * dt);
      EXPECT_TRUE(std::isfinite(e.norm()));
      sum += e.squaredNorm();
      ++n_sum;
    }
  }
  return std::sqrt(sum / n_sum);
}

TYPED_TEST(EstimatorTest, BoundedErrorUnderNoiseAndDelayCompensated) {
  using S = TypeParam;
  // GIVEN 1 cm position noise and 0.2 m/s^2/sqrt(Hz) accelerometer noise THEN the RMS error stays below 1.25 cm
  // (fresh samples: 1.0-1.1 cm measured, under the raw sensor's sqrt(3) cm); a 60 ms delay, compensated,
  // below 2.5 cm (1.5-1.7 cm measured), while fusing the same delayed samples as if fresh lags by about
  // |v| * delay = 69 mm.
  for (unsigned seed : {1u, 2u, 3u}) {
    const double fresh = tracked_rms<S>(0, true, seed);
    const double compensated = tracked_rms<S>(12, true, seed);
    const double naive = tracked_rms<S>(12, false, seed);
    std::printf("seed %u: rms fresh %.4f compensated %.4f naive %.4f\n", seed, fresh, compensated, naive);
    EXPECT_LT(fresh, 0.0125) << "seed " << seed;  // the raw sensor's 3-axis RMS is sqrt(3) cm
    EXPECT_LT(compensated, 0.025) << "seed " << seed;
    EXPECT_GT(naive, 3 * compensated) << "seed " << seed;
  }
}

TYPED_TEST(EstimatorTest, ClosedLoopHoverOnTheEstimate) {
  using S = TypeParam;
  // GIVEN bb-fbsmc at 1 kHz fed by the estimator, a gyro bias and noisy IMU, a 50 Hz position sensor
  // delayed 20 ms WHEN 10 s of hover at (0, 0, 1) with the plant integrated by RK4 THEN the vehicle stays
  // within 2 cm and the gyro bias is learned.
  const bioquad::Preset<S> preset = bioquad::firmware_preset<S>();
  bioquad::ControllerKind kind;
  ASSERT_TRUE(bioquad::parse_controller_kind("bb-fbsmc", kind));
  bioquad::Controller<S> controller(kind, preset.controller);
  const bioquad::RotorAllocation<S> plant = bioquad::RotorAllocation<S>::make(preset.vehicle);
  bioquad::StateEstimator<S> est;
  bioquad::PlantState<S> x;
  x.p_W = Vec3<S>(S(0), S(0), S(1));
  est.reset(x);
  bioquad::ReferenceSample<S> ref;
  ref.p_W = x.p_W;
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const S dt = S(0.001);
  const Vec3<S> gyro_bias(S(0.01), S(-0.01), S(0.005));
  bioquad::PlantInput<S> u;
  u.rotor_speed_radps.setConstant(preset.vehicle.hover_rotor_speed());
  std::vector<Vec3<S>> past;  // true positions for the delayed sensor
  S worst = 0;
  for (int k = 0; k < 10000; ++k) {
    const auto dx = bioquad::derivative(preset.vehicle, plant, x, u);
    ImuSample<S> imu;
    const Vec3<S> a_W = dx.v_W + Vec3<S>(S(0), S(0), preset.vehicle.gravity_mps2);
    imu.accel_B = bioquad::rotation_W_B(x.attitude()).transpose() * a_W;
    imu.gyro_B = x.w_B + gyro_bias;
    for (int i = 0; i < 3; ++i) {
      imu.accel_B[i] += S(0.05 * n(rng));
      imu.gyro_B[i] += S(0.005 * n(rng));
    }
    ASSERT_EQ(est.predict(imu, dt), StepResult::ok);
    past.push_back(x.p_W);
    if (k % 20 == 0 && k >= 20) {
      PositionSample<S> z;
      z.p_W = past[past.size() - 21];
      z.age_s = S(20) * dt;
      z.psi = x.euler.z();
      z.has_heading = true;
      ASSERT_EQ(est.correct(z), StepResult::ok);
    }
    ASSERT_EQ(controller.update(ref, est.estimate(), dt), StepResult::ok);
    u.rotor_speed_radps = controller.output().mixer.rotor_speed_radps;
    x = bioquad::rk4_step(preset.vehicle, plant, x, u, dt);
    if (k > 2000) worst = std::max(worst, (x.p_W - ref.p_W).norm());
  }
  // 6 mm measured (seed 7), bias learned to 3 mrad/s; without the position-aided tilt correction (and with
  // gravity aiding alone) it oscillates out to 2 m
  EXPECT_LT(worst, S(0.02));
  EXPECT_TRUE(x.pack().allFinite());
  std::printf("worst %.4f m, bias estimate %g %g %g\n", double(worst), double(est.attitude().gyro_bias_B.x()),
              double(est.attitude().gyro_bias_B.y()), double(est.attitude().gyro_bias_B.z()));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(est.attitude().gyro_bias_B[i], gyro_bias[i], S(4e-3)) << "axis " << i;
}

}  // namespace

template struct bioquad::AttitudeFilterParams<float>;
template struct bioquad::AttitudeFilterParams<double>;
template struct bioquad::TranslationFilterState<float>;
template struct bioquad::TranslationFilterState<double>;
template class bioquad::StateEstimator<float>;
template class bioquad::StateEstimator<double>;
