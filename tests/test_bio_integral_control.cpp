// Bio-inspired backstepping with bounded integral action ("bbi", paper-notes C15): the observer step against
// the closed form of [P] Eq. (8) with A = 0, the bounds that make BB worth having ([P] Eq. (12): no velocity
// command jump at t = 0, |v_c - v_ref| < k_P B_P) and the estimate's bound, for any input; convergence to
// a constant disturbance.
#include <gtest/gtest.h>

#include "scalars.hpp"

#include <random>

#include <bioquad/bioquad.hpp>

namespace {

using namespace bioquad;

template <typename Scalar> class BioIntegralTest : public ::testing::Test {
 protected:
  Preset<Scalar> preset = paper_preset<Scalar>();
  BioIntegralParams<Scalar> prm;
  static Scalar tol() { return std::is_same_v<Scalar, float> ? Scalar(2e-5) : Scalar(1e-12); }
};
using Scalars = bioquad::test::Scalars;
TYPED_TEST_SUITE(BioIntegralTest, Scalars);

TYPED_TEST(BioIntegralTest, ObserverStepMatchesTheClosedFormOfTheUndecayedShuntingNeuron) {
  using S = TypeParam;
  const auto& bb = this->preset.controller.position;
  const auto& model = this->preset.controller.model;
  BioIntegralState<S> st;
  PositionOutput<S> out;
  BioIntegralOutput<S> obs;
  ReferenceSample<S> ref;
  ref.p_W = {S(0.3), S(-0.2), S(0.1)};
  const S h = S(1e-3);
  const Vec3<S> v0(S(0.1), S(-0.2), S(0.05)), a_m(S(0.5), S(-1), S(0.2));
  // GIVEN the first step: it primes v_hat = v and leaves d_hat = 0, so a_c is BB's exactly
  ASSERT_EQ(bio_integral_position_step(bb, this->prm, model, st, ref, Vec3<S>::Zero(), v0, a_m, h, out, obs),
            StepResult::ok);
  PositionState<S> bb_state;
  PositionOutput<S> bb_out;
  ASSERT_EQ(
      position_step(PositionLaw::bio_backstepping, bb, model, bb_state, ref, Vec3<S>(Vec3<S>::Zero()), v0, h, bb_out),
      StepResult::ok);
  EXPECT_EQ(out.a_c_W, bb_out.a_c_W);
  EXPECT_EQ(out.v_c_W, bb_out.v_c_W);
  EXPECT_EQ(obs.d_hat_W, Vec3<S>::Zero());
  EXPECT_EQ(st.v_hat_W, v0);
  // WHEN the velocity then differs from the prediction v0 + h a_m by e = (0.02, -0.01, 0)
  const Vec3<S> e(S(0.02), S(-0.01), S(0));
  const Vec3<S> v1 = v0 + h * a_m + e;
  ASSERT_EQ(bio_integral_position_step(bb, this->prm, model, st, ref, Vec3<S>::Zero(), v1, a_m, h, out, obs),
            StepResult::ok);
  // THEN E_d follows [P] Eq. (8) with A = 0 and the input u = w_o^2 e / B held over h, whose exact solution
  // from 0 is E = B (1 - exp(-u h)) for u > 0 and D (1 - exp(u h)) = -B (1 - exp(u h)) for u < 0
  const S w = S(30), B = S(9.81);
  const S ux = w * w * e.x() / B, uy = w * w * e.y() / B;
  EXPECT_NEAR(obs.d_hat_W.x(), B * (S(1) - std::exp(-ux * h)), this->tol() * 10);
  EXPECT_NEAR(obs.d_hat_W.y(), -B * (S(1) - std::exp(uy * h)), this->tol() * 10);
  EXPECT_EQ(obs.d_hat_W.z(), S(0));
  const S exact_tol = std::is_same_v<S, float> ? S(1e-6) : S(1e-14);
  EXPECT_LT((obs.e_observer_W - e).norm(), exact_tol);
  // v_hat is corrected by h 2 w_o e, and a_c is BB's minus d_hat
  EXPECT_LT((st.v_hat_W - (v0 + h * a_m + h * S(2) * w * e)).norm(), this->tol());
  ASSERT_EQ(
      position_step(PositionLaw::bio_backstepping, bb, model, bb_state, ref, Vec3<S>(Vec3<S>::Zero()), v1, h, bb_out),
      StepResult::ok);
  EXPECT_LT((out.a_c_W - (bb_out.a_c_W - obs.d_hat_W)).norm(), this->tol());
}

TYPED_TEST(BioIntegralTest, KeepsTheBoundsOfEq12AndBoundsItsEstimateForWildInputs) {
  using S = TypeParam;
  const auto& bb = this->preset.controller.position;
  const auto& model = this->preset.controller.model;
  std::mt19937 rng(1212);
  std::uniform_real_distribution<double> u(-1.0, 1.0), logdt(-5.0, -1.0);
  BioIntegralState<S> st;
  for (int k = 0; k < 5000; ++k) {
    ReferenceSample<S> ref;
    Vec3<S> p, v, a;
    for (int i = 0; i < 3; ++i) {
      ref.p_W[i] = S(500 * u(rng));
      ref.v_W[i] = S(50 * u(rng));
      p[i] = S(500 * u(rng));
      v[i] = S(50 * u(rng));
      a[i] = S(100 * u(rng));
    }
    PositionOutput<S> out;
    BioIntegralOutput<S> obs;
    ASSERT_EQ(
        bio_integral_position_step(bb, this->prm, model, st, ref, p, v, a, S(std::pow(10.0, logdt(rng))), out, obs),
        StepResult::ok);
    for (int i = 0; i < 3; ++i) {
      // [P] Eq. (12), as BB
      ASSERT_LE(std::abs(out.v_c_W[i] - ref.v_W[i]), bb.k_P[i] * bb.position_filter.B[i] * (S(1) + S(1e-5)));
      ASSERT_LE(std::abs(obs.d_hat_W[i]), this->prm.disturbance_bound_mps2[i]);
      ASSERT_LE(std::abs(out.a_c_W[i] - ref.a_W[i]),
                (bb.k_V[i] * bb.velocity_filter.B[i] + this->prm.disturbance_bound_mps2[i]) * (S(1) + S(1e-5)));
    }
  }
}

TYPED_TEST(BioIntegralTest, NoVelocityCommandJumpAtTheStartOfThePapersHelix) {
  using S = TypeParam;
  // [P] Sec. 4.1: 8 m from the helix start at rest; v_c(0) = dP_d(0) + k_P E_P(h), E_P(h) of order h B_P e
  Helix<S> helix;
  BioIntegralState<S> st;
  PositionOutput<S> out;
  BioIntegralOutput<S> obs;
  const S h = S(1e-3);
  ASSERT_EQ(bio_integral_position_step(this->preset.controller.position, this->prm, this->preset.controller.model, st,
                                       helix.sample(S(0)), Vec3<S>(S(0), S(0), S(-8)), Vec3<S>::Zero(), Vec3<S>::Zero(),
                                       h, out, obs),
            StepResult::ok);
  EXPECT_LE(out.v_c_W.norm(), helix.sample(S(0)).v_W.norm() + S(0.02));
}

TYPED_TEST(BioIntegralTest, EstimateConvergesToAConstantDisturbanceWithoutError) {
  using S = TypeParam;
  // GIVEN a point mass that obeys dv/dt = a_m + d with d = (3, -2, 1) m/s^2, the observer fed its velocity
  const auto& bb = this->preset.controller.position;
  BioIntegralState<S> st;
  const Vec3<S> d(S(3), S(-2), S(1)), a_m(S(0.5), S(0), S(-0.2));
  const S h = S(1e-3);
  Vec3<S> v = Vec3<S>::Zero();
  PositionOutput<S> out;
  BioIntegralOutput<S> obs;
  ReferenceSample<S> ref;
  for (int k = 0; k < 2000; ++k) {
    ASSERT_EQ(bio_integral_position_step(bb, this->prm, this->preset.controller.model, st, ref, Vec3<S>::Zero(), v, a_m,
                                         h, out, obs),
              StepResult::ok);
    v += h * (a_m + d);
  }
  // THEN after 2 s (60 time constants of the double pole at -30 rad/s) d_hat = d: no leak (A_d = 0)
  const S conv_tol = std::is_same_v<S, float> ? S(1e-3) : S(1e-6);
  EXPECT_LT((obs.d_hat_W - d).norm(), conv_tol);
}

}  // namespace
