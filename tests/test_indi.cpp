// The INDI rate law (laws/indi.hpp; Smeur, Chu and de Croon 2016): one step against values computed by
// hand, the sign of its attitude error, and its defining property: a constant disturbance torque the model
// does not know is rejected without an integrator, because the measured angular acceleration carries it.
// Typed over float and double.
#include <gtest/gtest.h>

#include "scalars.hpp"

#include <bioquad/bioquad.hpp>
#include <cmath>

namespace {

using namespace bioquad;

template <typename Scalar> class IndiTest : public ::testing::Test {
 protected:
  static Scalar tol() { return std::is_same_v<Scalar, float> ? Scalar(2e-5) : Scalar(1e-12); }
};
using Scalars = bioquad::test::Scalars;
TYPED_TEST_SUITE(IndiTest, Scalars);

TYPED_TEST(IndiTest, StepMatchesHandComputedFiltersAndIncrement) {
  using S = TypeParam;
  // GIVEN a primed state with every filter away from zero, and made-up gains and inertia
  IndiParams<S> prm;
  prm.k_rate = {S(20), S(25), S(10)};
  prm.filter_cutoff_hz = S(15);
  VehicleParams<S> model;
  model.inertia_kgm2 = {S(2e-4), S(3e-4), S(5e-4)};
  IndiState<S> st;
  st.primed = true;
  st.w_prev_B = {S(0.1), S(-0.2), S(0.3)};
  st.dw_filtered_B = {S(1.5), S(-0.5), S(0.25)};
  st.tau_filtered_B = {S(1e-3), S(-2e-3), S(5e-4)};
  st.tau_applied_B = {S(2e-3), S(-1e-3), S(1e-4)};
  const Vec3<S> w_c(S(0.4), S(0.1), S(-0.2)), w(S(0.12), S(-0.21), S(0.33));
  const S dt = S(1e-3);
  IndiState<S> next;
  IndiOutput<S> out;
  const S residue = indi_rate_update(prm, model, st, next, w_c, w, dt, out);
  ASSERT_EQ(residue, S(0));
  // THEN each axis is, by hand: a = 1 - e^(-2 pi f dt); dw = (w - w_prev) / dt; the filters step by a;
  // nu = k_rate (w_c - w); tau = tau_f + I (nu - dw_f)
  const double a = 1.0 - std::exp(-2.0 * 3.14159265358979323846 * 15.0 * 1e-3);
  const double w_prev[3] = {0.1, -0.2, 0.3}, dwf[3] = {1.5, -0.5, 0.25}, tf[3] = {1e-3, -2e-3, 5e-4},
               ta[3] = {2e-3, -1e-3, 1e-4}, wc[3] = {0.4, 0.1, -0.2}, wm[3] = {0.12, -0.21, 0.33}, k[3] = {20, 25, 10},
               J[3] = {2e-4, 3e-4, 5e-4};
  for (int i = 0; i < 3; ++i) {
    const double dw = (wm[i] - w_prev[i]) / 1e-3;
    const double dw_f = dwf[i] + a * (dw - dwf[i]);
    const double tau_f = tf[i] + a * (ta[i] - tf[i]);
    const double nu = k[i] * (wc[i] - wm[i]);
    const double tau = tau_f + J[i] * (nu - dw_f);
    // float: dw = (w - w_prev) / dt amplifies the inputs' rounding by 1/dt
    const double scale = std::is_same_v<S, float> ? 2e-3 : 1e-9;
    EXPECT_NEAR(double(next.dw_filtered_B[i]), dw_f, scale * (1 + std::abs(dw_f)) * 10) << i;
    EXPECT_NEAR(double(next.tau_filtered_B[i]), tau_f, 1e-6 * std::abs(tau_f) + 1e-12) << i;
    EXPECT_NEAR(double(out.nu[i]), nu, 1e-5 * std::abs(nu)) << i;
    EXPECT_NEAR(double(out.tau_B[i]), tau, scale * std::abs(tau) + 1e-9) << i;
  }
  EXPECT_EQ(next.w_prev_B, w);
  EXPECT_TRUE(next.primed);
  // AND unprimed, the first step takes no derivative (no spike from a zero previous rate)
  IndiState<S> fresh, fresh_next;
  indi_rate_update(prm, model, fresh, fresh_next, w_c, w, dt, out);
  EXPECT_EQ(fresh_next.dw_filtered_B, Vec3<S>::Zero());
}

TYPED_TEST(IndiTest, AttitudeErrorAsksForARateTowardsTheCommand) {
  using S = TypeParam;
  // GIVEN the command rolled by +0.3 rad, pitched by -0.2 rad or yawed by +0.5 rad from level
  const Mat3<S> I3 = Mat3<S>::Identity();
  const auto about = [](S angle, int axis) {
    return Eigen::AngleAxis<S>(angle, Vec3<S>::Unit(axis)).toRotationMatrix().eval();
  };
  // THEN e_att = sin(angle) about that axis, with the angle's sign (a positive rate closes it)
  for (int axis = 0; axis < 3; ++axis) {
    for (S angle : {S(0.3), S(-0.2), S(0.5)}) {
      const Vec3<S> e = indi_attitude_error(about(angle, axis), I3);
      EXPECT_NEAR(e[axis], std::sin(angle), this->tol()) << axis;
      EXPECT_NEAR(e.norm(), std::abs(std::sin(angle)), this->tol()) << axis;
    }
  }
  // AND none at the command
  EXPECT_LT(indi_attitude_error(about(S(0.7), 1), about(S(0.7), 1)).norm(), this->tol());
}

// The body's rotation J dw/dt = tau + d about each axis, the INDI law closing the rate loop at 1 kHz with
// the applied torque fed back, against the same loop with nu inverted alone (tau = I nu, no increment).
template <typename S> Vec3<S> rate_error_after(bool incremental, const Vec3<S>& d, int steps) {
  IndiParams<S> prm;
  VehicleParams<S> model;
  IndiState<S> st;
  const Vec3<S> J = model.inertia_kgm2, w_c(S(0.5), S(-0.3), S(0.2));
  Vec3<S> w = Vec3<S>::Zero();
  const S h = S(1e-3);
  for (int k = 0; k < steps; ++k) {
    IndiState<S> next;
    IndiOutput<S> out;
    if (!(indi_rate_update(prm, model, st, next, w_c, w, h, out) == S(0))) return Vec3<S>::Constant(S(1e9));
    const Vec3<S> tau = incremental ? out.tau_B : J.cwiseProduct(out.nu).eval();
    st = next;
    st.tau_applied_B = tau;  // what Indi::commit() does with the mixer's achieved torque
    w += h * (tau + d).cwiseQuotient(J);
  }
  return w_c - w;
}

TYPED_TEST(IndiTest, RejectsAConstantDisturbanceTorqueTheModelDoesNotKnow) {
  using S = TypeParam;
  // GIVEN a constant disturbance torque of 2e-3 N m per axis (about 8 rad/s^2 of angular acceleration)
  const Vec3<S> d = Vec3<S>::Constant(S(2e-3));
  // WHEN the loop flies 3 s
  const Vec3<S> indi = rate_error_after<S>(true, d, 3000), ndi = rate_error_after<S>(false, d, 3000);
  // THEN without the increment the rate error settles at d / (I k_rate) (a P loop's offset) ...
  const IndiParams<S> prm;
  const VehicleParams<S> model;
  for (int i = 0; i < 3; ++i) {
    const S offset = d[i] / (model.inertia_kgm2[i] * prm.k_rate[i]);
    EXPECT_NEAR(-ndi[i], offset, S(0.02) * offset) << i;
    // ... and with it the disturbance is cancelled: the error is below 1 % of that offset
    EXPECT_LT(std::abs(indi[i]), S(0.01) * offset) << i;
  }
}

TYPED_TEST(IndiTest, PairsWithIndiTrackThePapersHelixAt1kHz) {
  using S = TypeParam;
  // GIVEN every pair whose attitude law is INDI, at the firmware preset's 1 kHz, on [P]'s helix
  int pairs = 0;
  for (const auto& named : controller_kinds) {
    if (named.kind.attitude != AttitudeLaw::indi) continue;
    ++pairs;
    const Preset<S> preset = firmware_preset<S>();
    Controller<S> ctl(named.kind, preset.controller);
    const RotorAllocation<S> plant = RotorAllocation<S>::make(preset.vehicle);
    const Helix<S> helix;
    PlantState<S> x;
    x.p_W = {S(0), S(0), S(-8)};
    const S h = S(1e-3);
    S worst = 0;
    for (int k = 0; k < 40000; ++k) {
      ASSERT_EQ(ctl.update(helix.sample(S(k) * h), x, h), StepResult::ok) << named.name << " " << k;
      PlantInput<S> u;
      u.rotor_speed_radps = ctl.output().mixer.rotor_speed_radps;
      x = rk4_step(preset.vehicle, plant, x, u, h);
      if (k >= 30000) worst = std::max(worst, (helix.sample(S(k + 1) * h).p_W - x.p_W).norm());
    }
    // THEN after 30 s it is on the helix within 5 cm
    EXPECT_LT(worst, S(0.05)) << named.name;
  }
  EXPECT_EQ(pairs, 2);
}

}  // namespace
