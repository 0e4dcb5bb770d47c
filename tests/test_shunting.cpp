// [P] Eq. (8): the shunting model, its exact held-input step and its continuous derivative.
#include <gtest/gtest.h>

#include "scalars.hpp"

#include <bioquad/shunting.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <type_traits>

namespace {

using bioquad::ShuntingParams;
using bioquad::ShuntingState;
using bioquad::StepResult;
using bioquad::Vec3;

template <typename Scalar> class ShuntingTest : public ::testing::Test {
 protected:
  // Table 2's velocity filter (A = 0.25 1/s, B = -D = 1) on x, the position filter on y, sliding on z.
  ShuntingParams<Scalar> prm = ShuntingParams<Scalar>::symmetric(Vec3<Scalar>(Scalar(0.25), Scalar(0.4), Scalar(0.825)),
                                                                 Vec3<Scalar>(Scalar(1), Scalar(0.8), Scalar(1.8)));
  static Scalar tol() { return std::is_same_v<Scalar, float> ? Scalar(2e-5) : Scalar(1e-12); }
};
using Scalars = bioquad::test::Scalars;
TYPED_TEST_SUITE(ShuntingTest, Scalars);

TYPED_TEST(ShuntingTest, StepMatchesClosedFormResponse) {
  using S = TypeParam;
  // GIVEN E = 0 and a held input e WHEN stepped by t in one step THEN E(t) = E_inf (1 - exp(-(A + |e|) t)).
  const Vec3<S> e(S(0.7), S(-2.0), S(5.0));
  for (S t : {S(0.01), S(0.5), S(3.0), S(40.0)}) {
    ShuntingState<S> st;
    ASSERT_EQ(bioquad::shunting_step(this->prm, st, e, t), StepResult::ok);
    for (int i = 0; i < 3; ++i) {
      const S lambda = this->prm.A[i] + std::abs(e[i]);
      const S expected = this->prm.B[i] * e[i] / lambda * (S(1) - std::exp(-lambda * t));
      EXPECT_NEAR(st.E[i], expected, this->tol() * this->prm.B[i]) << "t=" << t << " axis " << i;
    }
  }
}

TYPED_TEST(ShuntingTest, RelaxationFactorMatchesExpm1ToRounding) {
  using S = TypeParam;
  // GIVEN x = lambda dt on both sides of each tier of the series (|x| <= 2^-10, 1/64, 1/4: elementary.hpp's
  // phi1), negative x (a negative decay) and x = 0 THEN (1 - exp(-x)) / lambda agrees with long double
  // expm1 to a few units of rounding of S, and beyond the series it is -expm1(-x) / lambda, bit for bit.
  const S eps = std::numeric_limits<S>::epsilon();
  const S dt = S(1e-3);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> log_x(-12.0, 1.0);
  auto check = [&](S x) {
    const S lambda = x / dt;
    const long double xl = x, exact = x == S(0) ? static_cast<long double>(dt) : -std::expm1(-xl) / (xl / dt);
    const S got = bioquad::relaxation_factor(x, lambda, dt);
    EXPECT_LE(std::abs(static_cast<long double>(got) - exact), 4 * eps * std::abs(exact)) << "x=" << x;
    if (std::abs(x) > S(0.25)) {
      EXPECT_EQ(got, -std::expm1(-x) / lambda) << "x=" << x;
    }
  };
  for (int k = 0; k < 2000; ++k)
    for (S sign : {S(1), S(-1)}) check(sign * S(std::pow(10.0, log_x(rng))));
  for (S x : {S(1) / S(1024), std::nextafter(S(1) / S(1024), S(1)), S(1) / S(64), std::nextafter(S(1) / S(64), S(1)),
              -S(1) / S(64), S(0.25), std::nextafter(S(0.25), S(1)), S(-0.25), S(0)})
    check(x);
}

TYPED_TEST(ShuntingTest, ManySmallStepsEqualOneLargeStep) {
  using S = TypeParam;
  // The exact step is a flow: 1000 steps of h equal one step of 1000 h for a held input.
  const Vec3<S> e(S(-0.3), S(1.5), S(0.05));
  ShuntingState<S> a, b;
  a.E = b.E = Vec3<S>(S(0.5), S(-0.2), S(1.0));
  for (int k = 0; k < 1000; ++k) ASSERT_EQ(bioquad::shunting_step(this->prm, a, e, S(1e-3)), StepResult::ok);
  ASSERT_EQ(bioquad::shunting_step(this->prm, b, e, S(1)), StepResult::ok);
  EXPECT_TRUE(a.E.isApprox(b.E, std::is_same_v<S, float> ? S(1e-4) : S(1e-10)));
}

TYPED_TEST(ShuntingTest, StaysInsideBoundsForRandomInputsAndAnyStep) {
  using S = TypeParam;
  std::mt19937 rng(20261213);
  std::uniform_real_distribution<double> mag(-6.0, 4.0);    // |e| from 1e-6 to 1e4, both signs
  std::uniform_real_distribution<double> logdt(-6.0, 3.0);  // dt from 1 us to 1000 s
  std::bernoulli_distribution neg(0.5);
  ShuntingState<S> st;
  for (int k = 0; k < 20000; ++k) {
    Vec3<S> e;
    for (int i = 0; i < 3; ++i) e[i] = S((neg(rng) ? -1 : 1) * std::pow(10.0, mag(rng)));
    const S dt = S(std::pow(10.0, logdt(rng)));
    ASSERT_EQ(bioquad::shunting_step(this->prm, st, e, dt), StepResult::ok);
    for (int i = 0; i < 3; ++i) {
      // closed interval: in float, B e / (A + |e|) rounds to B itself once |e| / A > 1e7
      ASSERT_LE(st.E[i], this->prm.B[i]);
      ASSERT_GE(st.E[i], this->prm.D[i]);
      if (std::abs(e[i]) < S(1e3)) {
        ASSERT_LT(std::abs(st.E[i]), this->prm.B[i]) << "strictly inside for moderate inputs";
      }
    }
  }
}

TYPED_TEST(ShuntingTest, StiffStepLandsOnEquilibrium) {
  using S = TypeParam;
  // dt (A + |e|) >> 1: the step returns the equilibrium B e / (A + |e|), not an overshoot.
  const Vec3<S> e(S(50), S(-80), S(1000));
  ShuntingState<S> st;
  st.E = -this->prm.B * S(0.99);
  ASSERT_EQ(bioquad::shunting_step(this->prm, st, e, S(10)), StepResult::ok);
  const Vec3<S> eq = bioquad::shunting_equilibrium(this->prm, e);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(eq[i], this->prm.B[i] * e[i] / (this->prm.A[i] + std::abs(e[i])), this->tol());
    EXPECT_NEAR(st.E[i], eq[i], this->tol() * 10);
  }
}

TYPED_TEST(ShuntingTest, EquilibriumIsAFixedPointOfTheDerivative) {
  using S = TypeParam;
  const Vec3<S> e(S(0.2), S(-3), S(0));
  const Vec3<S> eq = bioquad::shunting_equilibrium(this->prm, e);
  EXPECT_LT(bioquad::shunting_derivative(this->prm, eq, e).cwiseAbs().maxCoeff(), this->tol() * 10);
  EXPECT_EQ(eq[2], S(0)) << "zero input decays to zero";
}

TYPED_TEST(ShuntingTest, SmallSignalGainIsBOverA) {
  using S = TypeParam;
  // For |e| << A, E / e -> B / A (and the time constant is 1 / A).
  const S small = S(1e-4);
  const Vec3<S> eq = bioquad::shunting_equilibrium(this->prm, Vec3<S>::Constant(small));
  for (int i = 0; i < 3; ++i) {
    const S gain = this->prm.B[i] / this->prm.A[i];
    EXPECT_NEAR(eq[i] / small, gain, gain * S(1e-3));
  }
}

TYPED_TEST(ShuntingTest, DerivativeMatchesTheStepForSmallDt) {
  using S = TypeParam;
  // (E(h) - E) / h -> dE/dt of Eq. (8) as h -> 0, for E anywhere in the band and either input sign.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const S h = std::is_same_v<S, float> ? S(1e-3) : S(1e-7);
  for (int k = 0; k < 200; ++k) {
    ShuntingState<S> st;
    Vec3<S> e;
    for (int i = 0; i < 3; ++i) {
      st.E[i] = S(0.95 * u(rng)) * this->prm.B[i];
      e[i] = S(4 * u(rng));
    }
    const Vec3<S> d = bioquad::shunting_derivative(this->prm, st.E, e);
    const Vec3<S> E0 = st.E;
    ASSERT_EQ(bioquad::shunting_step(this->prm, st, e, h), StepResult::ok);
    const Vec3<S> fd = (st.E - E0) / h;
    for (int i = 0; i < 3; ++i) {
      const S scale = S(1) + std::abs(d[i]);
      EXPECT_NEAR(fd[i], d[i], (std::is_same_v<S, float> ? S(2e-2) : S(1e-5)) * scale);
    }
  }
}

TYPED_TEST(ShuntingTest, ForwardEulerLeavesTheBandWhereTheExactStepDoesNot) {
  using S = TypeParam;
  // GIVEN dt (A + |e|) = 3 WHEN Euler and the exact step are iterated THEN Euler leaves (D, B), exact does not.
  ShuntingParams<S> prm = ShuntingParams<S>::symmetric(Vec3<S>::Constant(S(1)), Vec3<S>::Constant(S(1)));
  const Vec3<S> e(S(2), S(-2), S(2));
  const S dt = S(1);  // (A + |e|) dt = 3 > 2: Euler is unstable
  ShuntingState<S> exact;
  Vec3<S> euler = Vec3<S>::Zero();
  bool euler_left = false;
  for (int k = 0; k < 20; ++k) {
    euler += dt * bioquad::shunting_derivative(prm, euler, e);
    euler_left = euler_left || (euler.cwiseAbs().array() > prm.B.array()).any();
    ASSERT_EQ(bioquad::shunting_step(prm, exact, e, dt), StepResult::ok);
    ASSERT_TRUE((exact.E.cwiseAbs().array() < prm.B.array()).all());
  }
  EXPECT_TRUE(euler_left);
}

TYPED_TEST(ShuntingTest, RejectsNonFiniteInputAndBadDtWithoutTouchingState) {
  using S = TypeParam;
  const S nan = std::numeric_limits<S>::quiet_NaN(), inf = std::numeric_limits<S>::infinity();
  ShuntingState<S> st;
  st.E = Vec3<S>(S(0.1), S(-0.2), S(0.3));
  const Vec3<S> before = st.E;
  EXPECT_EQ(bioquad::shunting_step(this->prm, st, Vec3<S>(nan, 0, 0), S(0.01)), StepResult::invalid_input);
  EXPECT_EQ(bioquad::shunting_step(this->prm, st, Vec3<S>(0, inf, 0), S(0.01)), StepResult::invalid_input);
  for (S dt : {S(0), S(-1), nan, inf})
    EXPECT_EQ(bioquad::shunting_step(this->prm, st, Vec3<S>::Ones(), dt), StepResult::invalid_dt);
  EXPECT_EQ(st.E, before);
}

TYPED_TEST(ShuntingTest, NegativeDecayAsPrintedGrowsWithoutInput) {
  using S = TypeParam;
  // paper-notes E1: Table 2's A = -0.4 makes E grow with e = 0 (dE/dt = |A| E); the exact step shows it.
  ShuntingParams<S> printed = ShuntingParams<S>::symmetric(Vec3<S>::Constant(S(-0.4)), Vec3<S>::Constant(S(0.8)));
  ShuntingState<S> st;
  st.E = Vec3<S>::Constant(S(0.01));
  ASSERT_EQ(bioquad::shunting_step(printed, st, Vec3<S>::Zero(), S(20)), StepResult::ok);
  EXPECT_GT(st.E[0], S(0.8)) << "leaves the band: the printed sign cannot be right";
}

}  // namespace
