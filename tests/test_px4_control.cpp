// The PX4-style cascade: position/velocity PID with anti-windup, quaternion attitude P with tilt before yaw
// (Brescianini, Hehn and D'Andrea 2013), rate PID with derivative on the measurement and a frozen integrator.
// Each step against values computed by hand or by an independent formula in the test.
#include <gtest/gtest.h>

#include "scalars.hpp"

#include <bioquad/bioquad.hpp>

namespace {

using namespace bioquad;

template <typename Scalar> class Px4Test : public ::testing::Test {
 protected:
  VehicleParams<Scalar> model;
  static Scalar tol() { return std::is_same_v<Scalar, float> ? Scalar(2e-5) : Scalar(1e-12); }
};
using Scalars = bioquad::test::Scalars;
TYPED_TEST_SUITE(Px4Test, Scalars);

template <typename S> Mat3<S> rot(S angle, const NoDeduce<Vec3<S>>& axis) {
  return Eigen::AngleAxis<S>(angle, axis.normalized()).toRotationMatrix();
}

TYPED_TEST(Px4Test, TorqueScaleIsAFullDifferentialAboutHover) {
  using S = TypeParam;
  // l_b m g about x and y: rotors 1 and 4 at twice hover thrust, 2 and 3 at idle; k_tau m g / b about z
  const Vec3<S> scale = px4_torque_scale(this->model);
  const RotorAllocation<S> mixer = RotorAllocation<S>::make(this->model);
  const S hover_sq = this->model.hover_rotor_speed() * this->model.hover_rotor_speed();
  const Vec4<S> roll_sq(S(2) * hover_sq, S(0), S(0), S(2) * hover_sq),
      yaw_sq(S(2) * hover_sq, S(0), S(2) * hover_sq, S(0));
  EXPECT_NEAR(mixer.wrench(roll_sq.cwiseSqrt()).tau_B.x(), scale.x(), scale.x() * this->tol() * 10);
  EXPECT_NEAR(mixer.wrench(yaw_sq.cwiseSqrt()).tau_B.z(), scale.z(), scale.z() * this->tol() * 10);
  // the defaults are that scale for [P] Table 1
  EXPECT_LT((Px4RateParams<S>{}.torque_scale_Nm - scale).cwiseQuotient(scale).cwiseAbs().maxCoeff(), S(2e-6));
}

TYPED_TEST(Px4Test, PositionStepMatchesHandComputedPidOnTheFirstAndSecondStep) {
  using S = TypeParam;
  // GIVEN 1 m off in x, -0.5 m in z, moving, with an acceleration feed-forward
  Px4PositionParams<S> prm;
  Px4PositionState<S> st;
  const S h = S(0.01);
  const Vec3<S> p_d(S(1), S(0), S(-0.5)), v_d(S(0.1), S(0.2), S(0)), a_d(S(0.3), S(0), S(0.1)), p = Vec3<S>::Zero(),
                                                                                                v(S(0), S(0.5), S(0.2));
  Px4PositionOutput<S> o;
  ASSERT_EQ(px4_position_step(prm, this->model, st, p_d, v_d, a_d, p, v, h, o), StepResult::ok);
  // THEN v_c = v_d + k_p e_p = (0.1 + 0.95, 0.2, -0.5), e_v = (1.05, -0.3, -0.7)
  EXPECT_NEAR(o.v_c_W.x(), S(1.05), this->tol());
  EXPECT_NEAR(o.v_c_W.z(), S(-0.5), this->tol());
  // a_c = a_d + k_v_p e_v (integral 0, derivative 0 on the first step) = (0.3 + 1.89, -0.54, 0.1 - 2.8)
  EXPECT_NEAR(o.a_c_W.x(), S(0.3 + 1.8 * 1.05), this->tol() * 10);
  EXPECT_NEAR(o.a_c_W.y(), S(-1.8 * 0.3), this->tol() * 10);
  EXPECT_NEAR(o.a_c_W.z(), S(0.1 - 4.0 * 0.7), this->tol() * 10);
  EXPECT_FALSE(o.thrust.tilt_limited);
  // the integral gains k_v_i e_v h (no limit active, so the anti-windup term is 0)
  EXPECT_NEAR(st.velocity_integral.x(), S(0.4 * 1.05 * 0.01), this->tol());
  EXPECT_NEAR(st.velocity_integral.z(), S(-2.0 * 0.7 * 0.01), this->tol());
  // WHEN the velocity changes by dv over the next step THEN the derivative term is -k_v_d alpha dv / h
  const Vec3<S> dv(S(0.02), S(0), S(0));
  Px4PositionOutput<S> o2;
  ASSERT_EQ(px4_position_step(prm, this->model, st, p_d, v_d, a_d, p, Vec3<S>(v + dv), h, o2), StepResult::ok);
  const S alpha = S(1) - std::exp(-S(2) * pi<S>() * S(5) * h);
  const S expected_x = S(0.3) + S(1.8) * (S(1.05) - S(0.02)) + S(0.4 * 1.05 * 0.01) - S(0.2) * alpha * S(0.02) / h;
  EXPECT_NEAR(o2.a_c_W.x(), expected_x, this->tol() * 100);
}

TYPED_TEST(Px4Test, VelocityCommandAndIntegralRespectTheirLimits) {
  using S = TypeParam;
  Px4PositionParams<S> prm;
  Px4PositionState<S> st;
  Px4PositionOutput<S> o;
  // GIVEN 100 m off horizontally and 10 m below: v_c is capped at 12 m/s horizontally and 3 m/s up
  for (int k = 0; k < 2000; ++k)
    ASSERT_EQ(px4_position_step(prm, this->model, st, Vec3<S>(S(60), S(80), S(10)), Vec3<S>::Zero(), Vec3<S>::Zero(),
                                Vec3<S>::Zero(), Vec3<S>::Zero(), S(0.01), o),
              StepResult::ok);
  EXPECT_NEAR(o.v_c_W.template head<2>().norm(), S(12), this->tol() * 100);
  EXPECT_NEAR(o.v_c_W.z(), S(3), this->tol());
  // the thrust vector stays within 45 deg, and 20 s of saturated error leave the integral far below
  // what plain integration would give (0.4 x 12 m/s x 20 s = 96 m/s^2 horizontally)
  EXPECT_TRUE(o.thrust.tilt_limited);
  const S tilt = std::atan2(o.thrust.f_W.template head<2>().norm(), o.thrust.f_W.z());
  EXPECT_LE(tilt, S(0.78539816339744831) + this->tol() * 10);
  EXPECT_LT(st.velocity_integral.template head<2>().norm(), S(25));
  EXPECT_LE(std::abs(st.velocity_integral.z()), prm.max_vertical_integral_mps2);
}

TYPED_TEST(Px4Test, IntegralsReportTheirBoundFromTheStepTheyReachIt) {
  using S = TypeParam;
  // GIVEN a constant vertical velocity error of 0.5 m/s and no other error, h = 2^-10 s: the vertical
  // integral grows by k_v_i,z e_v h = 2 x 0.5 x 2^-10 per step, exactly in float and double, and no limit
  // of the thrust vector acts (so no anti-windup term). Its bound of 9.81 m/s^2 lies between steps 10045
  // (9.8096) and 10046 (9.8105): the flag is off before step 10046 and on from it.
  Px4PositionParams<S> prm;
  Px4PositionState<S> st;
  Px4PositionOutput<S> o;
  const S h = S(1) / S(1024);
  for (int k = 1; k <= 10100; ++k) {
    ASSERT_EQ(px4_position_step(prm, this->model, st, Vec3<S>::Zero(), Vec3<S>(S(0), S(0), S(0.5)), Vec3<S>::Zero(),
                                Vec3<S>::Zero(), Vec3<S>::Zero(), h, o),
              StepResult::ok);
    ASSERT_EQ(o.integral_limited, k >= 10046) << "step " << k;
    ASSERT_FALSE(o.thrust.tilt_limited);
  }
  // GIVEN a roll-rate error of 1 rad/s, k_i = 0.25 and h = 2^-10 s: the integral grows by 2^-12 per step and
  // passes MC_RR_INT_LIM = 0.3 between steps 1228 (0.29980) and 1229 (0.30005)
  Px4RateParams<S> rp;
  rp.k_i.x() = S(0.25);
  Px4RateState<S> rs;
  Px4RateOutput<S> ro;
  for (int k = 1; k <= 1300; ++k) {
    ASSERT_EQ(px4_rate_step(rp, rs, Vec3<S>(S(1), S(0), S(0)), Vec3<S>::Zero(), MixerSaturation{}, h, ro),
              StepResult::ok);
    ASSERT_EQ(ro.integral_limited, k >= 1229) << "step " << k;
  }
}

TYPED_TEST(Px4Test, AttitudeYawErrorIsWeightedAndTiltIsCommandedInFull) {
  using S = TypeParam;
  Px4AttitudeParams<S> prm;
  // GIVEN a pure yaw error of 0.5 rad
  auto o = px4_attitude_step(prm, rot(S(0.5), Vec3<S>::UnitZ()), Mat3<S>::Identity());
  // THEN only the share 0.4 of it is commanded: e = 2 sin(0.4 x 0.25) e3, w_c,z = (2.8 / 0.4) e_z
  EXPECT_NEAR(o.e_att.z(), S(2) * std::sin(S(0.1)), this->tol());
  EXPECT_NEAR(o.w_c_B.z(), S(7) * S(2) * std::sin(S(0.1)), this->tol() * 10);
  EXPECT_NEAR(o.w_c_B.template head<2>().norm(), S(0), this->tol());
  // GIVEN a pure tilt error of 0.2 rad about the body x axis THEN e = 2 sin(0.1) e1, w_c,x = 4 e_x
  o = px4_attitude_step(prm, rot(S(0.2), Vec3<S>::UnitX()), Mat3<S>::Identity());
  EXPECT_NEAR(o.w_c_B.x(), S(4) * S(2) * std::sin(S(0.1)), this->tol() * 10);
  EXPECT_NEAR(o.w_c_B.y(), S(0), this->tol());
  // GIVEN tilt and a large yaw error together, from a tilted attitude: the attitude actually commanded has
  // the commanded thrust axis exactly ([B]: the reduced attitude first), and the share 0.4 of the heading change
  const Mat3<S> R = rot(S(0.3), Vec3<S>(S(1), S(1), S(0)));
  const Mat3<S> R_c = rot(S(2.0), Vec3<S>::UnitZ()) * rot(S(0.25), Vec3<S>(S(0), S(1), S(0)));
  o = px4_attitude_step(prm, R_c, R);
  const Mat3<S> R_cmd = o.q_c.toRotationMatrix();
  EXPECT_LT((R_cmd.col(2) - R_c.col(2)).norm(), this->tol() * 10);
  // the remaining rotation from the commanded to the full attitude is about z_c by (1 - 0.4) of the yaw gap
  const Eigen::AngleAxis<S> rest(Mat3<S>(R_cmd.transpose() * R_c));
  EXPECT_LT(std::abs(std::abs(rest.axis().z()) - S(1)), this->tol() * 100);
  // rate command limits
  prm.k_att *= S(100);
  o = px4_attitude_step(prm, R_c, R);
  EXPECT_LE(o.w_c_B.cwiseAbs().maxCoeff(), prm.max_rate_radps.maxCoeff() + this->tol());
}

TYPED_TEST(Px4Test, RatePidMatchesHandComputedTermsAndFreezesItsIntegratorWhileSaturated) {
  using S = TypeParam;
  Px4RateParams<S> prm;
  Px4RateState<S> st;
  Px4RateOutput<S> o;
  const S h = S(1e-3);
  const Vec3<S> w_c(S(0.5), S(-0.2), S(0.1));
  // first step: no derivative history, u = k_p e
  ASSERT_EQ(px4_rate_step(prm, st, w_c, Vec3<S>::Zero(), MixerSaturation{}, h, o), StepResult::ok);
  EXPECT_NEAR(o.tau_B.x(), S(0.15 * 0.5) * prm.torque_scale_Nm.x(), this->tol());
  EXPECT_NEAR(o.tau_B.z(), S(0.2 * 0.1) * prm.torque_scale_Nm.z(), this->tol());
  EXPECT_NEAR(st.integral.x(), S(0.2 * 0.5 * 1e-3), this->tol());
  // second step, the rate rose by 0.01 rad/s: D acts on the measurement through the 20 Hz low-pass
  const Vec3<S> w(S(0.01), S(0), S(0));
  const Vec3<S> integral_before = st.integral;
  MixerSaturation sat;
  sat.roll_pitch = true;
  ASSERT_EQ(px4_rate_step(prm, st, w_c, w, sat, h, o), StepResult::ok);
  const S alpha = S(1) - std::exp(-S(2) * pi<S>() * S(20) * h);
  const S u_x = S(0.15) * S(0.49) + integral_before.x() - S(0.003) * alpha * S(0.01) / h;
  EXPECT_NEAR(o.u.x(), u_x, this->tol() * 10);
  // roll/pitch saturated: their integrals hold, yaw's still integrates
  EXPECT_EQ(st.integral.x(), integral_before.x());
  EXPECT_EQ(st.integral.y(), integral_before.y());
  EXPECT_NEAR(st.integral.z(), integral_before.z() + S(0.1 * 0.1 * 1e-3), this->tol());
  // the integral is bounded by MC_*_INT_LIM
  for (int k = 0; k < 100000; ++k)
    ASSERT_EQ(px4_rate_step(prm, st, w_c * S(100), w, MixerSaturation{}, h, o), StepResult::ok);
  EXPECT_LE(st.integral.cwiseAbs().maxCoeff(), S(0.3));
  EXPECT_NEAR(st.integral.x(), S(0.3), this->tol());
  // bad input leaves the state as it was
  const auto before = st;
  EXPECT_EQ(px4_rate_step(prm, st, Vec3<S>::Constant(std::numeric_limits<S>::quiet_NaN()), w, sat, h, o),
            StepResult::invalid_input);
  EXPECT_EQ(px4_rate_step(prm, st, w_c, w, sat, S(-1), o), StepResult::invalid_dt);
  EXPECT_EQ(st.integral, before.integral);
  EXPECT_EQ(st.dw_filtered_B, before.dw_filtered_B);
}

}  // namespace
