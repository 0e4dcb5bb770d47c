// The position laws ([P] Eq. (10)-(12)), the angle loop, the rate laws ([P] Eq. (13)-(21)) and their
// cascade: all-zero case, input rejection, the bio variants' bounds, and closed-loop convergence.
#include <gtest/gtest.h>

#include "scalars.hpp"

#include <random>

#include "closed_loop.hpp"

namespace {

using namespace bioquad;

template <typename Scalar> class ControllerTest : public ::testing::Test {
 protected:
  Preset<Scalar> preset = paper_preset<Scalar>();
  Scalar dt() const { return Scalar(1) / preset.control_rate_hz; }
  static Scalar tol() { return std::is_same_v<Scalar, float> ? Scalar(1e-4) : Scalar(1e-10); }
};
using Scalars = bioquad::test::Scalars;
TYPED_TEST_SUITE(ControllerTest, Scalars);

template <typename Scalar> ReferenceSample<Scalar> reference_at_origin() { return {}; }

TYPED_TEST(ControllerTest, AllZeroCaseHoversEveryPair) {
  using S = TypeParam;
  // GIVEN the vehicle at rest at the reference WHEN any pair steps THEN it commands hover exactly.
  const S hover = this->preset.vehicle.hover_rotor_speed();
  for (const auto& named : controller_kinds) {
    Controller<S> ctl(named.kind, this->preset.controller);
    for (int k = 0; k < 10; ++k)
      ASSERT_EQ(ctl.update(reference_at_origin<S>(), PlantState<S>{}, this->dt()), StepResult::ok);
    const auto& o = ctl.output();
    EXPECT_NEAR(o.command.thrust_N, this->preset.vehicle.mass_kg * this->preset.vehicle.gravity_mps2, this->tol())
        << named.name;
    EXPECT_LT(o.command.tau_B.cwiseAbs().maxCoeff(), this->tol()) << named.name;
    EXPECT_LT(o.position.v_c_W.cwiseAbs().maxCoeff(), this->tol()) << named.name;
    EXPECT_LT(
        o.position.E_P.cwiseAbs().maxCoeff() + o.position.E_V.cwiseAbs().maxCoeff() + o.rate.E_S.cwiseAbs().maxCoeff(),
        this->tol())
        << named.name;
    for (int i = 0; i < 4; ++i)
      EXPECT_NEAR(o.mixer.rotor_speed_radps[i], hover, hover * this->tol() * 10) << named.name;
    EXPECT_FALSE(o.mixer.saturation.any()) << named.name;
  }
}

TYPED_TEST(ControllerTest, RejectsNonFiniteInputsAndBadDtLeavingStateUnchanged) {
  using S = TypeParam;
  const S nan = std::numeric_limits<S>::quiet_NaN(), inf = std::numeric_limits<S>::infinity();
  Helix<S> helix;
  PlantState<S> x;
  x.p_W = {S(0), S(0), S(-8)};
  for (const auto& named : controller_kinds) {
    Controller<S> ctl(named.kind, this->preset.controller);
    // GIVEN a controller with non-trivial state (filters, integrals, difference memory)
    for (int k = 0; k < 50; ++k) ASSERT_EQ(ctl.update(helix.sample(S(k) * this->dt()), x, this->dt()), StepResult::ok);
    Controller<S> twin = ctl;  // the same state, to step beside it
    const auto out_before = ctl.output();
    // WHEN fed a NaN or Inf anywhere, or a bad dt
    for (int field = 0; field < 12; ++field) {
      for (S bad : {nan, inf, -inf}) {
        typename PlantState<S>::Packed p = x.pack();
        p[field] = bad;
        EXPECT_EQ(ctl.update(helix.sample(S(0)), PlantState<S>::unpack(p), this->dt()), StepResult::invalid_input);
      }
    }
    ReferenceSample<S> bad_ref = helix.sample(S(0));
    bad_ref.a_W.y() = nan;
    EXPECT_EQ(ctl.update(bad_ref, x, this->dt()), StepResult::invalid_input);
    bad_ref = helix.sample(S(0));
    bad_ref.psi = inf;
    EXPECT_EQ(ctl.update(bad_ref, x, this->dt()), StepResult::invalid_input);
    for (S dt : {S(0), S(-1e-3), nan, inf}) EXPECT_EQ(ctl.update(helix.sample(S(0)), x, dt), StepResult::invalid_dt);
    // THEN the output is bit-identical to before
    EXPECT_EQ(ctl.output().mixer.rotor_speed_radps, out_before.mixer.rotor_speed_radps) << named.name;
    EXPECT_EQ(ctl.output().rate.tau_B, out_before.rate.tau_B) << named.name;
    // AND so is the state: the next steps give the bits of the twin that never saw the bad inputs
    for (int k = 50; k < 55; ++k) {
      x.w_B = {S(0.01) * S(k - 50), S(-0.02), S(0.03)};
      ASSERT_EQ(ctl.update(helix.sample(S(k) * this->dt()), x, this->dt()), StepResult::ok);
      ASSERT_EQ(twin.update(helix.sample(S(k) * this->dt()), x, this->dt()), StepResult::ok);
      EXPECT_EQ(ctl.output().mixer.rotor_speed_radps, twin.output().mixer.rotor_speed_radps) << named.name << k;
      EXPECT_EQ(ctl.output().rate.tau_B, twin.output().rate.tau_B) << named.name << k;
      EXPECT_EQ(ctl.output().position.v_c_W, twin.output().position.v_c_W) << named.name << k;
    }
    x.w_B.setZero();
  }
}

TYPED_TEST(ControllerTest, BioLawsStayInsideTheirBoundsForWildInputs) {
  using S = TypeParam;
  // [P] Eq. (12): |k_P E_P| < k_P B_P and |k_V E_V| < k_V B_V; and |E_S| < B_S, for any errors and any dt.
  // shunting_step() clamps its result to [D, B], so a bound <= would hold whatever the filter did: the
  // bounds are checked strictly, which a clamped value (exactly B or D) fails. That shows the unclamped
  // exact step stayed inside. Only where the input is so large that B e / (A + |e|) rounds to B itself
  // (|e| / A beyond 1 / epsilon of the precision) is the closed bound the one that can hold.
  std::mt19937 rng(4242);
  std::uniform_real_distribution<double> u(-1.0, 1.0), logdt(-5.0, 0.0);
  const auto& pp = this->preset.controller.position;
  const auto& rp = this->preset.controller.rate;
  const S representable = std::is_same_v<S, float> ? S(1e5) : S(1e12);  // |e| / A below which E_inf < B in S
  PositionState<S> pst;
  RateState<S> rst;
  S reach_P = 0, reach_V = 0, reach_S = 0;  // how close to its bound each filter came
  int strict_S = 0;
  for (int k = 0; k < 5000; ++k) {
    ReferenceSample<S> ref;
    PlantState<S> x;
    for (int i = 0; i < 3; ++i) {
      ref.p_W[i] = S(500 * u(rng));
      ref.v_W[i] = S(50 * u(rng));
      x.v_W[i] = S(50 * u(rng));
      x.w_B[i] = S(100 * u(rng));
    }
    const S dt = S(std::pow(10.0, logdt(rng)));
    PositionOutput<S> po;
    ASSERT_EQ(
        position_step(PositionLaw::bio_backstepping, pp, this->preset.controller.model, pst, ref, x.p_W, x.v_W, dt, po),
        StepResult::ok);
    for (int i = 0; i < 3; ++i) {
      // |e_P| <= 866 m and |e_V| <= 200 m/s: B e / (A + |e|) < B is representable in float and double
      ASSERT_LT(std::abs(pp.k_P[i] * po.E_P[i]), pp.k_P[i] * pp.position_filter.B[i]) << "step " << k;
      ASSERT_LT(std::abs(pp.k_V[i] * po.E_V[i]), pp.k_V[i] * pp.velocity_filter.B[i]) << "step " << k;
      // hence the velocity command stays within k_P B_P of the reference velocity
      ASSERT_LE(std::abs(po.v_c_W[i] - ref.v_W[i]), pp.k_P[i] * pp.position_filter.B[i] * (S(1) + S(1e-5)));
      reach_P = std::max(reach_P, std::abs(po.E_P[i]) / pp.position_filter.B[i]);
      reach_V = std::max(reach_V, std::abs(po.E_V[i]) / pp.velocity_filter.B[i]);
    }
    ASSERT_LE(po.target.euler_c.template head<2>().cwiseAbs().maxCoeff(), pp.max_tilt_rad + S(1e-5));
    RateOutput<S> ro;
    const Vec3<S> w_c = Vec3<S>(S(100 * u(rng)), S(100 * u(rng)), S(100 * u(rng)));
    ASSERT_EQ(rate_step(RateLaw::bio_sliding_mode, rp, this->preset.controller.model, rst, w_c, x.w_B, dt, ro),
              StepResult::ok);
    for (int i = 0; i < 3; ++i) {
      const auto& f = rp.bsmc.filter;
      if (std::abs(ro.S[i]) / f.A[i] < representable) {
        ASSERT_LT(std::abs(ro.E_S[i]), f.B[i]) << "step " << k << ", S = " << ro.S[i];
        ++strict_S;
      } else {
        ASSERT_LE(std::abs(ro.E_S[i]), f.B[i]);
      }
      reach_S = std::max(reach_S, std::abs(ro.E_S[i]) / f.B[i]);
    }
  }
  // THEN the filters were driven to their bounds (the checks above were not vacuous)
  EXPECT_GT(reach_P, S(0.99));
  EXPECT_GT(reach_V, S(0.99));
  EXPECT_GT(reach_S, S(0.99));
  EXPECT_GT(strict_S, 1000);
}

TYPED_TEST(ControllerTest, EquivalentControlSubtractsTheCorrectedMomentBound) {
  using S = TypeParam;
  // [P] Eq. (18) as corrected (paper-notes E9): D_Omega = (dU + dL)/2 - ((dU - dL)/2) sgn(S), i.e. dL where
  // S > 0 and dU where S < 0. GIVEN dU = 3, dL = 1 rad/s^2 and rate errors of both signs WHEN any law steps
  // THEN u_q moves by -I D_Omega / k_sigma against the same step with dU = dL = 0 (the printed form, with
  // centre and half-width swapped, would give -1 where S > 0).
  const Vec3<S> w_c = Vec3<S>::Zero(), w_B(S(0.5), S(-0.5), S(0.2));  // e_Omega = (-, +, -), so S too
  const Vec3<S> expected_D(S(3), S(1), S(3));
  for (const RateLaw law : {RateLaw::sliding_mode_sign, RateLaw::sliding_mode_saturation, RateLaw::bio_sliding_mode,
                            RateLaw::bio_sliding_mode_firmware}) {
    RateParams<S> with = this->preset.controller.rate, without = with;
    with.k_sigma = Vec3<S>(S(1), S(2), S(0.5));
    without.k_sigma = with.k_sigma;
    with.delta_upper = Vec3<S>::Constant(S(3));
    with.delta_lower = Vec3<S>::Constant(S(1));
    RateState<S> st_with, st_without;
    RateOutput<S> o_with, o_without;
    ASSERT_EQ(rate_step(law, with, this->preset.controller.model, st_with, w_c, w_B, this->dt(), o_with),
              StepResult::ok);
    ASSERT_EQ(rate_step(law, without, this->preset.controller.model, st_without, w_c, w_B, this->dt(), o_without),
              StepResult::ok);
    ASSERT_EQ(sgn(o_with.S), Vec3<S>(S(-1), S(1), S(-1))) << int(law);
    const Vec3<S> shift =
        -this->preset.controller.model.inertia_kgm2.cwiseProduct(expected_D).cwiseQuotient(with.k_sigma);
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(o_with.u_q[i] - o_without.u_q[i], shift[i], S(1e-8)) << int(law) << " axis " << i;
  }
}

TYPED_TEST(ControllerTest, ConventionalBacksteppingJumpsAndBioBacksteppingDoesNotOverTheFirstSecond) {
  using S = TypeParam;
  // [P] Sec. 4.1 / paper-notes N5: 8 m from the helix start, CB asks ~12 m/s at once; BB's velocity command
  // moves only as fast as its shunting filter: |dE_P/dt| <= A_P B_P + 2 B_P |e_P| (Eq. (8) with |E_P| <= B_P),
  // so per step |delta (v_c - v_d)| <= k_P (A_P B_P + 2 B_P |e_P|) h. GIVEN each law flying the first second
  // of the helix in closed loop WHEN the velocity command is followed step by step THEN BB never jumps and
  // stays within k_P B_P of v_d, while CB's first step alone is a jump of k_P |e_P|.
  Helix<S> helix;
  const auto& prm = this->preset.controller.position;
  const auto allocation = RotorAllocation<S>::make(this->preset.vehicle);
  const S h = this->dt();
  for (PositionLaw law : {PositionLaw::conventional_backstepping, PositionLaw::bio_backstepping}) {
    Controller<S> ctl({law, RateLaw::bio_sliding_mode}, this->preset.controller);
    PlantState<S> x;
    x.p_W = {S(0), S(0), S(-8)};
    Vec3<S> prev = Vec3<S>::Zero();  // v_c - v_d before the start: at rest, on the reference velocity
    S largest_jump = 0, largest_offset = 0;
    const long steps = static_cast<long>(S(1) / h + S(0.5));
    for (long k = 0; k < steps; ++k) {
      const auto ref = helix.sample(S(k) * h);
      ASSERT_EQ(ctl.update(ref, x, h), StepResult::ok) << k;
      const auto& o = ctl.output();
      const Vec3<S> offset = o.position.v_c_W - ref.v_W;
      const Vec3<S> jump = (offset - prev).cwiseAbs();
      prev = offset;
      largest_jump = std::max(largest_jump, jump.maxCoeff());
      largest_offset = std::max(largest_offset, offset.cwiseAbs().maxCoeff());
      if (law == PositionLaw::bio_backstepping) {
        for (int i = 0; i < 3; ++i) {
          const S B = prm.position_filter.B[i], A = prm.position_filter.A[i];
          const S e = std::abs(o.position.e_P[i]) + S(1e-3);  // e_P moves by |v| h within the step
          ASSERT_LE(jump[i], prm.k_P[i] * (A * B + S(2) * B * e) * h * S(1.001)) << "step " << k << " axis " << i;
          ASSERT_LT(std::abs(offset[i]), prm.k_P[i] * B) << "step " << k << " axis " << i;
        }
      }
      PlantInput<S> u;
      u.rotor_speed_radps = o.mixer.rotor_speed_radps;
      x = rk4_step(this->preset.vehicle, allocation, x, u, h);
    }
    if (law == PositionLaw::conventional_backstepping) {
      EXPECT_NEAR(largest_jump, S(1.48 * 8), S(1e-3));  // step 0: e_P = (0, 8, 0) m, helix start at (0, 8, -8)
    } else {
      EXPECT_LT(largest_jump, S(3e-3));   // k_P (A B + 2 B |e|) h = 1.48 (0.32 + 12.8) 1e-4
      EXPECT_GT(largest_offset, S(0.5));  // and it did move: E_P rose towards B e / (A + e) within the second
    }
  }
}

// The closed-loop flights of every pair: one test per pair (ctest runs them side by side), named by the pair.
class EveryPair : public ::testing::TestWithParam<std::size_t> {
 protected:
  const NamedControllerKind& named() const { return controller_kinds[GetParam()]; }
};
std::string pair_test_name(const ::testing::TestParamInfo<std::size_t>& info) {
  std::string name = controller_kinds[info.param].name;
  for (char& c : name) c = c == '-' ? '_' : c;
  return name;
}
INSTANTIATE_TEST_SUITE_P(ClosedLoop, EveryPair, ::testing::Range<std::size_t>(0, std::size(controller_kinds)),
                         pair_test_name);

TEST_P(EveryPair, ConvergesToAHoverStep) {
  // GIVEN a 1 m step in each axis from rest WHEN the pair flies 20 s on the plant THEN it settles on it.
  test::for_each_scalar(test::Scalars{}, [&](auto scalar) {
    using S = decltype(scalar);
    const auto preset = paper_preset<S>();
    Hover<S> target;
    target.p_W = {S(1), S(-1), S(1)};
    const auto r =
        test::run_closed_loop<S>(named().kind, preset, target, PlantState<S>{}, S(20),
                                 S(test::test_rate_hz(named().kind)), S(15), [](S) { return Vec3<S>::Zero(); });
    ASSERT_TRUE(r.finite) << named().name;
    EXPECT_LT(r.final_error_m, S(0.05)) << named().name;
    EXPECT_LT(r.max_tilt_rad, S(0.6)) << named().name;
    EXPECT_LT(r.final_state.w_B.norm(), S(0.05)) << named().name;
  });
}

TEST_P(EveryPair, TracksThePaperHelix) {
  // [P] Sec. 4.1 at the pair's test rate (test_rate_hz): from [0, 0, -8] at rest, 60 s.
  const auto preset = paper_preset<double>();
  Helix<double> helix;
  PlantState<double> x0;
  x0.p_W = {0, 0, -8};
  const auto r = test::run_closed_loop<double>(named().kind, preset, helix, x0, 60.0, test::test_rate_hz(named().kind),
                                               30.0, [](double) { return Vec3<double>::Zero(); });
  ASSERT_TRUE(r.finite) << named().name;
  EXPECT_LT(r.rms_error_after_m, 0.02) << named().name;
  EXPECT_LT(r.final_error_m, 0.01) << named().name;
  EXPECT_LT(r.max_tilt_rad, preset.controller.position.max_tilt_rad + 0.05) << named().name;
}

TEST(ClosedLoop, SignSlidingModeChattersAndTheOthersDoNot) {
  // [P] Sec. 4.1, Fig. 6: torque total variation per second, BB position loop, 10 s of the helix.
  const auto preset = paper_preset<double>();
  Helix<double> helix;
  PlantState<double> x0;
  x0.p_W = {0, 0, -8};
  auto tv = [&](RateLaw law) {
    return test::run_closed_loop<double>({PositionLaw::bio_backstepping, law}, preset, helix, x0, 10.0,
                                         preset.control_rate_hz, 0.0, [](double) { return Vec3<double>::Zero(); })
               .torque_total_variation /
           10.0;
  };
  const double smc = tv(RateLaw::sliding_mode_sign), sat = tv(RateLaw::sliding_mode_saturation),
               bsmc = tv(RateLaw::bio_sliding_mode);
  EXPECT_GT(smc, 100.0 * sat);
  EXPECT_GT(smc, 100.0 * bsmc);
}

TEST(ControllerNames, AreStableAndRoundTrip) {
  const char* expected[] = {"cb-smc",   "cb-sat", "cb-bsmc", "bb-smc",   "bb-sat",  "bb-bsmc",  "cb-fbsmc",
                            "bb-fbsmc", "lee",    "px4",     "bbi-smc",  "bbi-sat", "bbi-bsmc", "bbi-fbsmc",
                            "bbi-lee",  "cb-lee", "bb-lee",  "lee-indi", "px4-indi"};
  ASSERT_EQ(std::size(controller_kinds), std::size(expected));
  for (const char* name : expected) {
    ControllerKind k;
    ASSERT_TRUE(parse_controller_kind(name, k)) << name;
    EXPECT_STREQ(controller_name(k), name);
  }
  ControllerKind k{PositionLaw::conventional_backstepping, RateLaw::sliding_mode_sign};
  EXPECT_FALSE(parse_controller_kind("bb-pid", k));
  EXPECT_FALSE(parse_controller_kind(nullptr, k));
  EXPECT_TRUE((k == ControllerKind{PositionLaw::conventional_backstepping, RateLaw::sliding_mode_sign}));
}

TYPED_TEST(ControllerTest, ExactTiltMappingReducesToThePapersGvInverseForSmallAngles) {
  using S = TypeParam;
  // paper-notes E7: theta_c = a_x / g and phi_c = -a_y / g for small commands at psi = 0, both maps.
  auto prm = this->preset.controller.position;
  const auto& model = this->preset.controller.model;
  const Vec3<S> a(S(0.05), S(-0.03), S(0.02));
  const auto exact = acceleration_to_attitude(prm, model, a, S(0));
  prm.mapping = TiltMapping::linear;
  const auto lin = acceleration_to_attitude(prm, model, a, S(0));
  const S g = model.gravity_mps2;
  EXPECT_NEAR(lin.euler_c.y(), a.x() / g, S(1e-6));
  EXPECT_NEAR(lin.euler_c.x(), -a.y() / g, S(1e-6));
  EXPECT_NEAR(exact.euler_c.y(), lin.euler_c.y(), S(1e-4));
  EXPECT_NEAR(exact.euler_c.x(), lin.euler_c.x(), S(1e-4));
  EXPECT_NEAR(exact.thrust_N, model.mass_kg * (a.z() + g), S(1e-3));
  // The exact map makes the thrust vector equal m (a + g e3) at any yaw.
  for (S psi : {S(0), S(0.7), S(-2.5)}) {
    const Vec3<S> big(S(3), S(-2), S(1));
    const auto t = acceleration_to_attitude(this->preset.controller.position, model, big, psi);
    const Vec3<S> f = t.thrust_N * thrust_axis_W(Euler<S>{t.euler_c.x(), t.euler_c.y(), psi});
    EXPECT_TRUE(f.isApprox(model.mass_kg * (big + Vec3<S>(0, 0, g)), S(1e-4))) << psi;
  }
}

}  // namespace

namespace {

TEST(ClosedLoop, LiteralBioSlidingModeIsStableOnlyBelowTwoInertiaOverBs) {
  // paper-notes C11: small-signal E_S(k+1) ~ E_S(k) (1 - h B_S / I), so the literal
  // loop needs h < 2 I_xx / B_S = 2.8e-4 s. GIVEN a 1 m hover step WHEN flown at 5 kHz (h = 2e-4) and at
  // 2 kHz (h = 5e-4) THEN the first settles with smooth torque and the second does not.
  using namespace bioquad;
  const auto preset = paper_preset<double>();
  const double bound_s = 2 * preset.controller.model.inertia_kgm2.x() / preset.controller.rate.bsmc.filter.B.x();
  ASSERT_GT(1.0 / 5000, bound_s * 0.5);
  ASSERT_LT(1.0 / 5000, bound_s);
  ASSERT_GT(1.0 / 2000, bound_s);
  Hover<double> target;
  target.p_W = {1, -1, 1};
  auto fly = [&](double rate_hz) {
    return test::run_closed_loop<double>({PositionLaw::bio_backstepping, RateLaw::bio_sliding_mode}, preset, target,
                                         PlantState<double>{}, 10.0, rate_hz, 5.0,
                                         [](double) { return Vec3<double>::Zero(); });
  };
  const auto stable = fly(5000), unstable = fly(2000);
  ASSERT_TRUE(stable.finite);
  EXPECT_LT(stable.final_error_m, 0.2);
  EXPECT_LT(stable.torque_total_variation / 10.0, 1.0);
  EXPECT_TRUE(!unstable.finite || unstable.final_error_m > 1.0 || unstable.torque_total_variation / 10.0 > 100.0)
      << "final error " << unstable.final_error_m << " m, torque TV " << unstable.torque_total_variation / 10.0
      << " N m/s";
}

}  // namespace

namespace {

TEST(ClosedLoop, FirmwareRateBioSlidingModeIsSmoothAt500HzAnd1kHz) {
  // paper-notes C14: the firmware-rate variant keeps [P]'s properties where the literal loop diverges.
  // GIVEN the paper helix from [0, 0, -8] WHEN flown at 500 Hz and 1 kHz THEN both fbsmc pairs track,
  // with bounded E_S and torque variation below literal BSMC's at 10 kHz.
  using namespace bioquad;
  const auto preset = paper_preset<double>();
  Helix<double> helix;
  PlantState<double> x0;
  x0.p_W = {0, 0, -8};
  const auto none = [](double) { return Vec3<double>::Zero(); };
  const double literal_tv = test::run_closed_loop<double>({PositionLaw::bio_backstepping, RateLaw::bio_sliding_mode},
                                                          preset, helix, x0, 40.0, 10000.0, 20.0, none)
                                .torque_total_variation;
  for (double rate_hz : {500.0, 1000.0}) {
    for (PositionLaw pos : {PositionLaw::conventional_backstepping, PositionLaw::bio_backstepping}) {
      const auto r = test::run_closed_loop<double>({pos, RateLaw::bio_sliding_mode_firmware}, preset, helix, x0, 40.0,
                                                   rate_hz, 20.0, none);
      ASSERT_TRUE(r.finite) << rate_hz;
      EXPECT_LT(r.rms_error_after_m, 0.05) << rate_hz;
      if (pos == PositionLaw::bio_backstepping) {
        EXPECT_LT(r.torque_total_variation, literal_tv) << rate_hz;
      }
    }
  }
}

TEST(FirmwareRateBioSlidingMode, SlidingFilterStaysBoundedForWildRateErrors) {
  // GIVEN fbsmc's own filter bound set to 0.5 N m, below BSMC's 1.8 WHEN wild rate errors drive it THEN
  // E_S stays inside fbsmc's bound (it would reach BSMC's if the law read the other law's filter).
  using namespace bioquad;
  auto preset = firmware_preset<double>();
  RateParams<double>& rate = preset.controller.rate;
  rate.fbsmc.filter = ShuntingParams<double>::symmetric(rate.fbsmc.filter.A, Vec3<double>::Constant(0.5));
  ASSERT_GT(rate.bsmc.filter.B.minCoeff(), 1.0);
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RateState<double> st;
  RateOutput<double> o;
  double peak = 0;
  for (int k = 0; k < 5000; ++k) {
    const Vec3<double> w_c(300 * u(rng), 300 * u(rng), 300 * u(rng)), w(300 * u(rng), 300 * u(rng), 300 * u(rng));
    ASSERT_EQ(rate_step(RateLaw::bio_sliding_mode_firmware, rate, preset.controller.model, st, w_c, w,
                        1.0 / preset.control_rate_hz, o),
              StepResult::ok);
    ASSERT_LE(o.E_S.cwiseAbs().maxCoeff(), 0.5);
  }
  const Vec3<double> still = Vec3<double>::Zero(), spinning = Vec3<double>::Constant(300);
  for (int k = 0; k < 2000; ++k) {  // a held error drives E_S towards its bound
    ASSERT_EQ(rate_step(RateLaw::bio_sliding_mode_firmware, rate, preset.controller.model, st, still, spinning,
                        1.0 / preset.control_rate_hz, o),
              StepResult::ok);
    ASSERT_LE(o.E_S.cwiseAbs().maxCoeff(), 0.5);
    peak = std::max(peak, o.E_S.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(peak, 0.45);  // the bound is reached, so the check above is not vacuous
}

}  // namespace
