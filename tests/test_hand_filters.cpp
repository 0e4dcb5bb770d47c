// [P] Eq. (8) (the shunting step, its derivative and equilibrium) and Eq. (4) (the mixer) at a non-trivial
// state against values computed here by hand, over float and double. The smallest of the hand-computed
// tests: scripts/mutate.py's quick subset builds it.
#include <gtest/gtest.h>

#include "hand_computed.hpp"
#include <bioquad/mixer.hpp>

namespace {

using namespace bioquad;
using namespace bioquad::hand;
TYPED_TEST_SUITE(HandComputed, Scalars);

TYPED_TEST(HandComputed, ShuntingStepWithAsymmetricBoundsFromAPrimedState) {
  using S = TypeParam;
  ShuntingParams<S> prm{Vec3<S>(S(0.4), S(2.0), S(0.825)), Vec3<S>(S(1.2), S(0.8), S(1.8)),
                        Vec3<S>(S(-0.5), S(-2.0), S(-1.0))};
  ShuntingState<S> st;
  st.E = Vec3<S>(S(0.3), S(-1.1), S(0.9));
  const Vec3<S> e(S(1.7), S(-0.6), S(-3.0));
  const S h = S(0.05);
  const ShuntingState<S> before = st;
  ASSERT_EQ(shunting_step(prm, st, e, h), StepResult::ok);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(st.E[i], shunting_by_hand(prm.A[i], prm.B[i], prm.D[i], before.E[i], e[i], h), this->tol()) << i;
  // [P] Eq. (8)'s right-hand side by hand: -A E + (B - E) f - (E - D) g
  const Vec3<S> d = shunting_derivative(prm, before.E, e);
  EXPECT_NEAR(d[0], -S(0.4) * S(0.3) + (S(1.2) - S(0.3)) * S(1.7), this->tol());
  EXPECT_NEAR(d[1], -S(2.0) * S(-1.1) - (S(-1.1) + S(2.0)) * S(0.6), this->tol());
  EXPECT_NEAR(d[2], -S(0.825) * S(0.9) - (S(0.9) + S(1.0)) * S(3.0), this->tol() * S(10));
  const Vec3<S> eq = shunting_equilibrium(prm, e);
  EXPECT_NEAR(eq[0], S(1.2) * S(1.7) / (S(0.4) + S(1.7)), this->tol());
  EXPECT_NEAR(eq[1], S(-2.0) * S(0.6) / (S(2.0) + S(0.6)), this->tol());
  EXPECT_NEAR(eq[2], S(-1.0) * S(3.0) / (S(0.825) + S(3.0)), this->tol());
}

TYPED_TEST(HandComputed, MixerSolvesEq4RotorByRotor) {
  using S = TypeParam;
  const VehicleParams<S> v;
  const auto alloc = RotorAllocation<S>::make(v);
  Wrench<S> cmd;
  cmd.thrust_N = S(2.1);
  cmd.tau_B = Vec3<S>(S(0.012), S(-0.008), S(0.0015));
  const auto out = mix(alloc, cmd);
  ASSERT_FALSE(out.saturation.any());
  // w_i^2 = T/(4b) + s_x tau_x/(4 l b) + s_y tau_y/(4 l b) + s_z tau_z/(4 k), signs from the rotor positions
  // (1 rear-left, 2 rear-right, 3 front-right, 4 front-left) and spin (1, 3 clockwise: +z reaction)
  const S b = v.thrust_coeff, lb = v.arm_m * v.thrust_coeff, k = v.drag_coeff;
  const S sx[4] = {1, -1, -1, 1}, sy[4] = {1, 1, -1, -1}, sz[4] = {1, -1, 1, -1};
  for (int i = 0; i < 4; ++i) {
    const S w2 = cmd.thrust_N / (4 * b) + sx[i] * cmd.tau_B.x() / (4 * lb) + sy[i] * cmd.tau_B.y() / (4 * lb) +
                 sz[i] * cmd.tau_B.z() / (4 * k);
    EXPECT_NEAR(out.rotor_speed_radps[i] * out.rotor_speed_radps[i], w2, this->tol() * w2 * S(10)) << "rotor " << i + 1;
  }
  EXPECT_NEAR(out.achieved.thrust_N, cmd.thrust_N, this->tol() * S(10));
  this->expect_near(out.achieved.tau_B, cmd.tau_B, "achieved torque", S(1e-2));
}

}  // namespace
