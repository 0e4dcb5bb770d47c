// The position laws ([P] Eq. (10)-(12)), the exact and linear tilt maps and one whole cascade step at a
// non-trivial state against values computed here by hand, over float and double. The shunting step and
// mixer are in test_hand_filters.cpp, the angle loop and rate laws in test_hand_rate.cpp.
#include <gtest/gtest.h>

#include "closed_loop.hpp"
#include "hand_computed.hpp"
#include <bioquad/presets.hpp>

namespace {

using namespace bioquad;
using namespace bioquad::hand;
TYPED_TEST_SUITE(HandComputed, Scalars);

/// A reference at psi = 0.3 and a vehicle off it in every axis and moving.
template <typename Scalar> ReferenceSample<Scalar> moving_reference() {
  ReferenceSample<Scalar> r;
  r.p_W = {Scalar(1.0), Scalar(-2.0), Scalar(3.0)};
  r.v_W = {Scalar(0.5), Scalar(0.2), Scalar(-0.1)};
  r.a_W = {Scalar(0.3), Scalar(-0.4), Scalar(0.2)};
  r.psi = Scalar(0.3);
  return r;
}

TYPED_TEST(HandComputed, ConventionalBacksteppingEq10) {
  using S = TypeParam;
  const auto preset = paper_preset<S>();
  const auto& pp = preset.controller.position;
  const auto ref = moving_reference<S>();
  const Vec3<S> p(S(0.8), S(-1.7), S(2.9)), v(S(0.1), S(0.4), S(0.3));
  PositionState<S> st;
  PositionOutput<S> o;
  ASSERT_EQ(
      position_step(PositionLaw::conventional_backstepping, pp, preset.controller.model, st, ref, p, v, S(1e-3), o),
      StepResult::ok);
  // u_p = dP_d + k_P e_P, e_V = u_p - V, a_c = ddP_d + k_V e_V with k_P = (1.48, 1.48, 1.2), k_V = (6, 6, 4.8)
  const Vec3<S> e_P(S(0.2), S(-0.3), S(0.1));
  const Vec3<S> u_p(S(0.5) + S(1.48) * S(0.2), S(0.2) - S(1.48) * S(0.3), S(-0.1) + S(1.2) * S(0.1));
  const Vec3<S> e_V = u_p - v;
  const Vec3<S> a_c(S(0.3) + S(6) * e_V[0], S(-0.4) + S(6) * e_V[1], S(0.2) + S(4.8) * e_V[2]);
  this->expect_near(o.e_P, e_P, "e_P");
  this->expect_near(o.v_c_W, u_p, "u_p");
  this->expect_near(o.e_V, e_V, "e_V");
  this->expect_near(o.a_c_W, a_c, "a_c");
  EXPECT_EQ(o.E_P, Vec3<S>::Zero());
}

TYPED_TEST(HandComputed, BioBacksteppingEq11FromPrimedFilters) {
  using S = TypeParam;
  const auto preset = paper_preset<S>();
  const auto& pp = preset.controller.position;
  const auto ref = moving_reference<S>();
  const Vec3<S> p(S(0.8), S(-1.7), S(2.9)), v(S(0.1), S(0.4), S(0.3));
  PositionState<S> st;
  st.position_filter.E = Vec3<S>(S(0.15), S(-0.05), S(0.3));
  st.velocity_filter.E = Vec3<S>(S(-0.2), S(0.1), S(0.05));
  const PositionState<S> before = st;
  const S h = S(0.01);
  PositionOutput<S> o;
  ASSERT_EQ(position_step(PositionLaw::bio_backstepping, pp, preset.controller.model, st, ref, p, v, h, o),
            StepResult::ok);
  // E_P: the filter (A_P = 0.4, B_P = 0.8) on e_P, stepped from its previous value; its new value is used
  const Vec3<S> e_P(S(0.2), S(-0.3), S(0.1));
  Vec3<S> E_P, E_V;
  for (int i = 0; i < 3; ++i)
    E_P[i] = shunting_by_hand(S(0.4), S(0.8), S(-0.8), before.position_filter.E[i], e_P[i], h);
  const Vec3<S> u_p(S(0.5) + S(1.48) * E_P[0], S(0.2) + S(1.48) * E_P[1], S(-0.1) + S(1.2) * E_P[2]);
  const Vec3<S> e_V = u_p - v;
  // E_V: the filter (A_V = 0.25, B_V = 1) on e_V
  for (int i = 0; i < 3; ++i) E_V[i] = shunting_by_hand(S(0.25), S(1), S(-1), before.velocity_filter.E[i], e_V[i], h);
  const Vec3<S> a_c(S(0.3) + S(6) * E_V[0], S(-0.4) + S(6) * E_V[1], S(0.2) + S(4.8) * E_V[2]);
  this->expect_near(o.E_P, E_P, "E_P");
  this->expect_near(o.v_c_W, u_p, "u_p");
  this->expect_near(o.e_V, e_V, "e_V");
  this->expect_near(o.E_V, E_V, "E_V");
  this->expect_near(o.a_c_W, a_c, "a_c");
  this->expect_near(st.position_filter.E, E_P, "state E_P");
  this->expect_near(st.velocity_filter.E, E_V, "state E_V");
}

TYPED_TEST(HandComputed, TiltMapsInvertTheThrustVectorAtAnyYaw) {
  using S = TypeParam;
  const auto preset = paper_preset<S>();
  auto pp = preset.controller.position;
  const auto& model = preset.controller.model;
  const S g = model.gravity_mps2, m = model.mass_kg;
  const Vec3<S> a(S(1.2), S(-0.7), S(0.4));
  const S psi = S(0.9);
  // exact: T R(phi, theta, psi) e3 = m (a + g e3), with R from Eigen's rotations (not rotation.hpp)
  const auto t = acceleration_to_attitude(pp, model, a, psi);
  using AA = Eigen::AngleAxis<S>;
  const Mat3<S> R =
      (AA(psi, Vec3<S>::UnitZ()) * AA(t.euler_c.y(), Vec3<S>::UnitY()) * AA(t.euler_c.x(), Vec3<S>::UnitX()))
          .toRotationMatrix();
  this->expect_near(t.thrust_N * R.col(2), m * (a + Vec3<S>(0, 0, g)), "thrust vector");
  EXPECT_EQ(t.euler_c.z(), psi);
  EXPECT_FALSE(t.tilt_limited);
  // linear, [P]'s G_V^-1 after the yaw rotation: theta = b_x / g, phi = -b_y / g, T = m (a_z + g)
  pp.mapping = TiltMapping::linear;
  const auto lin = acceleration_to_attitude(pp, model, a, psi);
  const S bx = std::cos(psi) * a.x() + std::sin(psi) * a.y(), by = -std::sin(psi) * a.x() + std::cos(psi) * a.y();
  EXPECT_NEAR(lin.euler_c.y(), bx / g, this->tol());
  EXPECT_NEAR(lin.euler_c.x(), -by / g, this->tol());
  EXPECT_NEAR(lin.thrust_N, m * (a.z() + g), this->tol());
}

TYPED_TEST(HandComputed, CascadeStepComposesItsLoops) {
  using S = TypeParam;
  // GIVEN a primed controller off the reference WHEN one cascade step runs THEN its outputs are the loops
  // stepped by hand in order: position law, angle loop on its angle command, rate law on its rate command,
  // mixer on (thrust, torque). [P]'s pairs (CB or BB with the Euler-angle loop) only: bbi's observer and the
  // geometric and PX4 loops have their own step tests (test_bio_integral_control, test_geometric_control,
  // test_px4_control) and fly composed in test_cascade.cpp.
  const auto preset = paper_preset<S>();
  int composed = 0;
  for (const auto& named : controller_kinds) {
    const bool papers = named.kind.attitude == AttitudeLaw::euler_angle_loop &&
                        (named.kind.position == PositionLaw::conventional_backstepping ||
                         named.kind.position == PositionLaw::bio_backstepping);
    if (!papers) continue;
    ++composed;
    Controller<S> ctl(named.kind, preset.controller);
    PlantState<S> x;
    x.p_W = {S(0.8), S(-1.7), S(2.9)};
    x.v_W = {S(0.1), S(0.4), S(0.3)};
    x.euler = {S(0.05), S(-0.08), S(0.25)};
    x.w_B = {S(0.2), S(-0.1), S(0.05)};
    const S h = S(1) / preset.control_rate_hz;
    ASSERT_EQ(ctl.update(moving_reference<S>(), x, h), StepResult::ok);
    x.w_B *= S(1.1);
    test::PaperStates<S> st = test::paper_states(ctl);
    ASSERT_EQ(ctl.update(moving_reference<S>(), x, h), StepResult::ok) << named.name;
    const auto& o = ctl.output();
    PositionOutput<S> po;
    ASSERT_EQ(position_step(named.kind.position, preset.controller.position, preset.controller.model, st.position,
                            moving_reference<S>(), x.p_W, x.v_W, h, po),
              StepResult::ok);
    const Vec3<S> w_c = angle_step(preset.controller.angle, st.angle, po.target.euler_c, x.euler, h);
    RateOutput<S> ro;
    ASSERT_EQ(rate_step(named.kind.rate, preset.controller.rate, preset.controller.model, st.rate, w_c, x.w_B, h, ro),
              StepResult::ok);
    const auto mo = mix(ctl.allocation(), Wrench<S>{po.target.thrust_N, ro.tau_B});
    EXPECT_EQ(o.position.target.euler_c, po.target.euler_c) << named.name;
    EXPECT_EQ(o.w_c_B, w_c) << named.name;
    EXPECT_EQ(o.command.thrust_N, po.target.thrust_N) << named.name;
    EXPECT_EQ(o.command.tau_B, ro.tau_B) << named.name;
    EXPECT_EQ(o.mixer.rotor_speed_radps, mo.rotor_speed_radps) << named.name;
    EXPECT_EQ(test::paper_states(ctl).rate.e_integral, st.rate.e_integral) << named.name;
  }
  EXPECT_EQ(composed, 8);  // cb and bb with smc, sat, bsmc and fbsmc
}

}  // namespace
