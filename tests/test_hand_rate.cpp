// The angle loop and every rate law ([P] Eq. (13)-(21), with Eq. (18)'s delta bounds and Eq. (17)'s k_e
// nonzero) at a non-trivial, primed state against values computed here by hand, over float and double.
#include <gtest/gtest.h>

#include "hand_computed.hpp"
#include <bioquad/attitude_control.hpp>

namespace {

using namespace bioquad;
using namespace bioquad::hand;
TYPED_TEST_SUITE(HandComputed, Scalars);

/// Body rates of given Euler rates, summed axis by axis from Eigen's rotations: w_B = phi_dot e_x +
/// Rx(phi)^T theta_dot e_y + (Ry(theta) Rx(phi))^T psi_dot e_z (the inverse of [P] Eq. (3), another way).
template <typename Scalar> Vec3<Scalar> body_rates_of(Scalar phi, Scalar theta, const Vec3<Scalar>& euler_dot) {
  using AA = Eigen::AngleAxis<Scalar>;
  const Mat3<Scalar> Rx = AA(phi, Vec3<Scalar>::UnitX()).toRotationMatrix();
  const Mat3<Scalar> Ry = AA(theta, Vec3<Scalar>::UnitY()).toRotationMatrix();
  return euler_dot.x() * Vec3<Scalar>::UnitX() + Rx.transpose() * (euler_dot.y() * Vec3<Scalar>::UnitY()) +
         (Ry * Rx).transpose() * (euler_dot.z() * Vec3<Scalar>::UnitZ());
}

TYPED_TEST(HandComputed, AngleLoopWithFeedforwardAndWrappedYaw) {
  using S = TypeParam;
  AngleParams<S> prm;  // K_Theta = (8, 8, 4)
  AngleState<S> st;
  st.euler_c_prev = Vec3<S>(S(0.10), S(-0.05), S(-3.12));
  st.primed = true;
  const Vec3<S> euler_c(S(0.12), S(-0.02), S(3.13));  // the yaw command crossed +-pi since the last step
  const Vec3<S> euler(S(0.3), S(-0.4), S(-3.1));      // and the yaw error crosses it too
  const S h = S(0.01);
  const Vec3<S> w_c = angle_step(prm, st, euler_c, euler, h);
  const S two_pi = S(2) * pi<S>();
  const Vec3<S> e(S(0.12) - S(0.3), S(-0.02) + S(0.4), S(3.13) + S(3.1) - two_pi);
  const Vec3<S> d(S(0.02), S(0.03), S(3.13) + S(3.12) - two_pi);
  const Vec3<S> u_theta(S(8) * e[0] + d[0] / h, S(8) * e[1] + d[1] / h, S(4) * e[2] + d[2] / h);
  this->expect_near(w_c, body_rates_of(euler.x(), euler.y(), u_theta), "w_c", S(10));
  EXPECT_EQ(st.euler_c_prev, euler_c);
  // unprimed: no feedforward on the first step
  AngleState<S> fresh;
  const Vec3<S> first = angle_step(prm, fresh, euler_c, euler, h);
  this->expect_near(first, body_rates_of(euler.x(), euler.y(), Vec3<S>(S(8) * e[0], S(8) * e[1], S(4) * e[2])),
                    "first");
  EXPECT_TRUE(fresh.primed);
}

/// A rate loop at a non-trivial state: asymmetric inertia (w x I w nonzero), k_sigma != 1, delta bounds of
/// both signs, k_e != 0, a slew limit active on the z axis, and state left by an earlier step.
template <typename Scalar> struct RateCase {
  VehicleParams<Scalar> model;
  RateParams<Scalar> prm;
  RateState<Scalar> st;
  Vec3<Scalar> w_c, w;
  Scalar h = Scalar(1e-3);
  RateCase() {
    model.inertia_kgm2 = Vec3<Scalar>(Scalar(2.5e-4), Scalar(3.1e-4), Scalar(3.738e-4));
    prm.k_sigma = Vec3<Scalar>(Scalar(1.0), Scalar(0.8), Scalar(1.25));
    prm.delta_upper = Vec3<Scalar>(Scalar(3.0), Scalar(2.0), Scalar(1.0));
    prm.delta_lower = Vec3<Scalar>(Scalar(-1.0), Scalar(-4.0), Scalar(0.5));
    prm.max_command_accel_radps2 = Vec3<Scalar>(Scalar(200), Scalar(200), Scalar(50));
    prm.surface.a1 = Vec3<Scalar>(Scalar(0.1), Scalar(0.2), Scalar(0.15));
    prm.surface.a2 = Vec3<Scalar>(Scalar(0.01), Scalar(0.03), Scalar(0.02));
    prm.surface.k_e = Scalar(0.05);
    st.e_prev = Vec3<Scalar>(Scalar(0.05), Scalar(-0.02), Scalar(0.01));
    st.w_c_prev = Vec3<Scalar>(Scalar(0.4), Scalar(-0.3), Scalar(0.2));
    st.e_integral = Vec3<Scalar>(Scalar(0.02), Scalar(-0.01), Scalar(0.005));
    st.sliding_filter.E = Vec3<Scalar>(Scalar(0.1), Scalar(-0.2), Scalar(0.05));
    w_c = Vec3<Scalar>(Scalar(0.45), Scalar(-0.32), Scalar(0.9));  // z: 0.7 rad/s in 1 ms > 50 rad/s^2 * 1 ms
    w = Vec3<Scalar>(Scalar(0.3), Scalar(-0.25), Scalar(0.15));
  }
  /// Everything up to the reaching term, by hand, axis by axis.
  struct Common {
    Vec3<Scalar> w_c, e, de, dw_c, integral, u_q_literal, u_q_firmware, S_literal, S_firmware;
  };
  Common by_hand() const {
    Common c;
    const Vec3<Scalar>& I = model.inertia_kgm2;
    // slew limit: x and y pass, z moves by 50 rad/s^2 * 1 ms
    c.w_c = Vec3<Scalar>(w_c.x(), w_c.y(), st.w_c_prev.z() + Scalar(50) * h);
    c.e = c.w_c - w;
    c.de = (c.e - st.e_prev) / h;
    c.dw_c = (c.w_c - st.w_c_prev) / h;
    c.integral = st.e_integral + c.e * h;
    // -I^-1 (w x I w), component by component: (w x Iw)_x = w_y I_z w_z - w_z I_y w_y, ...
    const Vec3<Scalar> wxIw(w.y() * I.z() * w.z() - w.z() * I.y() * w.y(),
                            w.z() * I.x() * w.x() - w.x() * I.z() * w.z(),
                            w.x() * I.y() * w.y() - w.y() * I.x() * w.x());
    for (int i = 0; i < 3; ++i) {
      c.S_literal[i] = c.de[i] + prm.surface.a1[i] * c.e[i] + prm.surface.a2[i] * c.integral[i];
      c.S_firmware[i] = c.e[i] + prm.fbsmc.integral_gain[i] * c.integral[i];
    }
    for (int i = 0; i < 3; ++i) {
      // [P] Eq. (18) corrected: D = (dU + dL)/2 - (dU - dL)/2 sgn(S)
      const auto D = [&](Scalar S) {
        const Scalar sg = S > 0 ? Scalar(1) : (S < 0 ? Scalar(-1) : Scalar(0));
        return (prm.delta_upper[i] + prm.delta_lower[i]) / Scalar(2) -
               (prm.delta_upper[i] - prm.delta_lower[i]) / Scalar(2) * sg;
      };
      // [P] Eq. (17): u_q = G^-1 ((k_e de + a2 e)/a1 + dw_c + I^-1 (w x I w) - D), G = I^-1 k_sigma
      c.u_q_literal[i] = I[i] / prm.k_sigma[i] *
                         ((prm.surface.k_e * c.de[i] + prm.surface.a2[i] * c.e[i]) / prm.surface.a1[i] + c.dw_c[i] +
                          wxIw[i] / I[i] - D(c.S_literal[i]));
      c.u_q_firmware[i] =
          I[i] / prm.k_sigma[i] * (prm.fbsmc.rate_gain[i] * c.e[i] + c.dw_c[i] + wxIw[i] / I[i] - D(c.S_firmware[i]));
    }
    return c;
  }
};

template <typename Scalar>
void expect_rate_common(const RateOutput<Scalar>& o, const RateState<Scalar>& st,
                        const typename RateCase<Scalar>::Common& c, bool firmware) {
  using T = HandComputed<Scalar>;
  T::expect_near(o.w_c_B, c.w_c, "w_c");
  T::expect_near(o.e_Omega, c.e, "e_Omega");
  T::expect_near(o.S, firmware ? c.S_firmware : c.S_literal, "S", Scalar(100));
  T::expect_near(o.u_q, firmware ? c.u_q_firmware : c.u_q_literal, "u_q", Scalar(1e-3));
  T::expect_near(st.e_integral, c.integral, "int e");
  T::expect_near(st.e_prev, c.e, "e_prev");
  T::expect_near(st.w_c_prev, c.w_c, "w_c_prev");
}

TYPED_TEST(HandComputed, SignSlidingModeEq19) {
  using S = TypeParam;
  RateCase<S> rc;
  const auto c = rc.by_hand();
  // the case must exercise both branches of Eq. (18) and nonzero de, or the check proves little
  ASSERT_TRUE((c.S_literal.array() > 0).any() && (c.S_literal.array() < 0).any()) << c.S_literal.transpose();
  RateOutput<S> o;
  ASSERT_EQ(rate_step(RateLaw::sliding_mode_sign, rc.prm, rc.model, rc.st, rc.w_c, rc.w, rc.h, o), StepResult::ok);
  expect_rate_common(o, rc.st, c, false);
  for (int i = 0; i < 3; ++i) {
    const S robust = rc.prm.smc.k_s[i] * (c.S_literal[i] > 0 ? S(1) : S(-1));
    EXPECT_NEAR(o.reaching_term[i], robust, this->tol());
    EXPECT_NEAR(o.tau_B[i], rc.prm.k_sigma[i] * (c.u_q_literal[i] + robust), this->tol() * S(10)) << i;
  }
}

TYPED_TEST(HandComputed, SaturatedSlidingModeEq20InAndOutOfTheClamp) {
  using S = TypeParam;
  RateCase<S> rc;
  rc.prm.sat.k_s = Vec3<S>(S(1.25e-4), S(2e-3), S(1.869e-4));
  rc.prm.sat.bound = Vec3<S>(S(1.8), S(0.05), S(1.8));  // y: k_s |S| far above the bound, clipped
  const auto c = rc.by_hand();
  RateOutput<S> o;
  ASSERT_EQ(rate_step(RateLaw::sliding_mode_saturation, rc.prm, rc.model, rc.st, rc.w_c, rc.w, rc.h, o),
            StepResult::ok);
  expect_rate_common(o, rc.st, c, false);
  ASSERT_GT(std::abs(rc.prm.sat.k_s.y() * c.S_literal.y()), S(2) * rc.prm.sat.bound.y());
  for (int i = 0; i < 3; ++i) {
    const S lin = rc.prm.sat.k_s[i] * c.S_literal[i], B = rc.prm.sat.bound[i];
    const S robust = lin > B ? B : (lin < -B ? -B : lin);
    EXPECT_NEAR(o.reaching_term[i], robust, this->tol() * (std::abs(robust) + S(1e-3))) << i;
    EXPECT_NEAR(o.tau_B[i], rc.prm.k_sigma[i] * (c.u_q_literal[i] + robust), this->tol() * S(10)) << i;
  }
}

TYPED_TEST(HandComputed, BioSlidingModeEq21FiltersSFromItsPreviousState) {
  using S = TypeParam;
  RateCase<S> rc;
  const RateState<S> before = rc.st;
  const auto c = rc.by_hand();
  RateOutput<S> o;
  ASSERT_EQ(rate_step(RateLaw::bio_sliding_mode, rc.prm, rc.model, rc.st, rc.w_c, rc.w, rc.h, o), StepResult::ok);
  expect_rate_common(o, rc.st, c, false);
  const auto& f = rc.prm.bsmc.filter;
  for (int i = 0; i < 3; ++i) {
    const S E = shunting_by_hand(f.A[i], f.B[i], f.D[i], before.sliding_filter.E[i], c.S_literal[i], rc.h);
    EXPECT_NEAR(o.E_S[i], E, this->tol()) << i;
    EXPECT_NEAR(rc.st.sliding_filter.E[i], E, this->tol()) << i;
    EXPECT_NEAR(o.tau_B[i], rc.prm.k_sigma[i] * (c.u_q_literal[i] + E), this->tol() * S(10)) << i;
  }
}

TYPED_TEST(HandComputed, FirmwareRateBioSlidingMode) {
  using S = TypeParam;
  RateCase<S> rc;
  rc.prm.fbsmc.filter = ShuntingParams<S>{Vec3<S>(S(0.825), S(2.0), S(1.5)), Vec3<S>(S(1.8), S(1.0), S(0.6)),
                                          Vec3<S>(S(-1.8), S(-0.5), S(-0.6))};
  const RateState<S> before = rc.st;
  const auto c = rc.by_hand();
  RateOutput<S> o;
  ASSERT_EQ(rate_step(RateLaw::bio_sliding_mode_firmware, rc.prm, rc.model, rc.st, rc.w_c, rc.w, rc.h, o),
            StepResult::ok);
  expect_rate_common(o, rc.st, c, true);
  const auto& f = rc.prm.fbsmc.filter;
  for (int i = 0; i < 3; ++i) {
    const S input = rc.prm.fbsmc.surface_gain[i] * c.S_firmware[i];
    const S E = shunting_by_hand(f.A[i], f.B[i], f.D[i], before.sliding_filter.E[i], input, rc.h);
    EXPECT_NEAR(o.E_S[i], E, this->tol()) << i;
    EXPECT_NEAR(o.tau_B[i], rc.prm.k_sigma[i] * (c.u_q_firmware[i] + E), this->tol() * S(10)) << i;
  }
}

}  // namespace
