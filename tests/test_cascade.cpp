// The cascade as a composition (docs/controllers.md): [P]'s pairs bit for bit the single-rate cascade when
// every loop runs at one rate; loops at their own rates (each an integer divisor of the fastest); every
// pair beside [P]'s tracking at firmware rates; bbi's disturbance target on [P]'s staircase.
#include <gtest/gtest.h>

#include "scalars.hpp"

#include <cstring>
#include <limits>

#include "closed_loop.hpp"

namespace {

using namespace bioquad;

template <typename Scalar> class CascadeTest : public ::testing::Test {};
using Scalars = bioquad::test::Scalars;
TYPED_TEST_SUITE(CascadeTest, Scalars);

template <typename S> bool same_bits(const Vec4<S>& a, const Vec4<S>& b) {
  return std::memcmp(a.data(), b.data(), sizeof(S) * 4) == 0;
}
template <typename S> bool same_bits(const Vec3<S>& a, const Vec3<S>& b) {
  return std::memcmp(a.data(), b.data(), sizeof(S) * 3) == 0;
}

TYPED_TEST(CascadeTest, OneRateForEveryLoopIsBitForBitTheSingleRateCascadeOfPsPairs) {
  using S = TypeParam;
  // GIVEN each of [P]'s pairs, and the single-rate cascade written out: position_step -> angle_step ->
  // rate_step -> mix, every step at dt
  const Preset<S> preset = paper_preset<S>();
  const RotorAllocation<S> mixer = RotorAllocation<S>::make(preset.controller.model);
  const Helix<S> helix;
  const S h = S(1) / preset.control_rate_hz;
  for (const auto& named : controller_kinds) {
    if (named.kind.attitude != AttitudeLaw::euler_angle_loop ||
        named.kind.position == PositionLaw::bio_backstepping_integral)
      continue;
    Controller<S> ctl(named.kind, preset.controller);  // LoopDivisors {1, 1}
    PositionState<S> ps;
    AngleState<S> as;
    RateState<S> rs;
    PlantState<S> x;
    x.p_W = {S(0), S(0), S(-8)};
    for (int k = 0; k < 3000; ++k) {
      const ReferenceSample<S> ref = helix.sample(S(k) * h);
      ASSERT_EQ(ctl.update(ref, x, h), StepResult::ok) << named.name;
      PositionOutput<S> po;
      ASSERT_EQ(position_step(named.kind.position, preset.controller.position, preset.controller.model, ps, ref, x.p_W,
                              x.v_W, h, po),
                StepResult::ok);
      const Vec3<S> w_c = angle_step(preset.controller.angle, as, po.target.euler_c, x.euler, h);
      RateOutput<S> ro;
      ASSERT_EQ(rate_step(named.kind.rate, preset.controller.rate, preset.controller.model, rs, w_c, x.w_B, h, ro),
                StepResult::ok);
      const MixerOutput<S> mo = mix(mixer, Wrench<S>{po.target.thrust_N, ro.tau_B});
      // THEN the rotor speeds, torque and rate command are the same bits at every step
      ASSERT_TRUE(same_bits(ctl.output().mixer.rotor_speed_radps, mo.rotor_speed_radps)) << named.name << " step " << k;
      ASSERT_TRUE(same_bits(ctl.output().rate.tau_B, ro.tau_B)) << named.name << " step " << k;
      ASSERT_TRUE(same_bits(ctl.output().w_c_B, w_c)) << named.name << " step " << k;
      ASSERT_TRUE(ctl.output().position_ran && ctl.output().attitude_ran);
      PlantInput<S> u;
      u.rotor_speed_radps = mo.rotor_speed_radps;
      x = rk4_step(preset.vehicle, mixer, x, u, h);
    }
  }
}

template <typename S, PositionLaw P, RateLaw R> void expect_pair_controller_matches(const char* name) {
  const Preset<S> preset = paper_preset<S>();
  const RotorAllocation<S> mixer = RotorAllocation<S>::make(preset.vehicle);
  const Helix<S> helix;
  const S h = S(1) / preset.control_rate_hz;
  FixedPair<S, P, R> fixed(preset.controller);
  Controller<S> any(kind_of<FixedPair<S, P, R>>(), preset.controller);
  PlantState<S> x;
  x.p_W = {S(0), S(0), S(-8)};
  for (int k = 0; k < 2000; ++k) {
    const ReferenceSample<S> ref = helix.sample(S(k) * h);
    ASSERT_EQ(fixed.update(ref, x, h), StepResult::ok) << name;
    ASSERT_EQ(any.update(ref, x, h), StepResult::ok) << name;
    ASSERT_TRUE(same_bits(fixed.output().mixer.rotor_speed_radps, any.output().mixer.rotor_speed_radps))
        << name << " " << k;
    ASSERT_TRUE(same_bits(fixed.output().rate.tau_B, any.output().rate.tau_B)) << name << " " << k;
    ASSERT_TRUE(same_bits(fixed.output().position.v_c_W, any.output().position.v_c_W)) << name << " " << k;
    PlantInput<S> u;
    u.rotor_speed_radps = fixed.output().mixer.rotor_speed_radps;
    x = rk4_step(preset.vehicle, mixer, x, u, h);
  }
  // a rejected input leaves both untouched, and reset() starts both from rest alike
  PlantState<S> bad = x;
  bad.w_B.x() = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(fixed.update(helix.sample(S(0)), bad, h), StepResult::invalid_input);
  EXPECT_EQ(fixed.update(helix.sample(S(0)), x, S(0)), StepResult::invalid_dt);
  fixed.reset();
  any.reset();
  ASSERT_EQ(fixed.update(helix.sample(S(0)), x, h), StepResult::ok);
  ASSERT_EQ(any.update(helix.sample(S(0)), x, h), StepResult::ok);
  EXPECT_TRUE(same_bits(fixed.output().mixer.rotor_speed_radps, any.output().mixer.rotor_speed_radps)) << name;
}

TYPED_TEST(CascadeTest, FixedPairIsBitForBitTheRunTimeControllerOfItsPair) {
  using S = TypeParam;
  // GIVEN each of [P]'s pairs as a compile-time FixedPair and as Controller<S> of the same kind
  // WHEN both fly the helix from the same states THEN their outputs are the same bits at every step
  using PL = PositionLaw;
  using RL = RateLaw;
  expect_pair_controller_matches<S, PL::conventional_backstepping, RL::sliding_mode_sign>("cb-smc");
  expect_pair_controller_matches<S, PL::conventional_backstepping, RL::sliding_mode_saturation>("cb-sat");
  expect_pair_controller_matches<S, PL::conventional_backstepping, RL::bio_sliding_mode>("cb-bsmc");
  expect_pair_controller_matches<S, PL::bio_backstepping, RL::sliding_mode_sign>("bb-smc");
  expect_pair_controller_matches<S, PL::bio_backstepping, RL::sliding_mode_saturation>("bb-sat");
  expect_pair_controller_matches<S, PL::bio_backstepping, RL::bio_sliding_mode>("bb-bsmc");
  expect_pair_controller_matches<S, PL::bio_backstepping, RL::bio_sliding_mode_firmware>("bb-fbsmc");
  // AND it holds only its pair's parameters and states
  using Fixed = FixedPair<S, PL::bio_backstepping, RL::bio_sliding_mode>;
  EXPECT_LT(sizeof(Fixed), sizeof(Controller<S>));
  EXPECT_EQ(sizeof(typename Fixed::State), sizeof(PositionState<S>) + sizeof(AngleState<S>) + sizeof(RateState<S>));
  EXPECT_TRUE((kind_of<Fixed>() == ControllerKind{PL::bio_backstepping, RL::bio_sliding_mode}));
  EXPECT_TRUE((kind_of<FixedPair<S, PL::conventional_backstepping, RL::sliding_mode_saturation>>() ==
               ControllerKind{PL::conventional_backstepping, RL::sliding_mode_saturation}));
}

// [P]'s single-rate cascade written out with each law's own checks, as the cascade of [P]'s pairs was before
// it checked every law's values together: each law on a copy of its state, all committed if every law and the
// rotor speeds are accepted.
template <typename S> struct WrittenOutCascade {
  PositionState<S> ps;
  AngleState<S> as;
  RateState<S> rs;
  CascadeOutput<S> out;
  StepResult step(ControllerKind kind, const ControllerParams<S>& prm, const RotorAllocation<S>& mixer,
                  const ReferenceSample<S>& ref, const PlantState<S>& x, S h) {
    if (!valid_dt(h)) return StepResult::invalid_dt;
    if (!all_finite(x.pack()) || !ref.finite()) return StepResult::invalid_input;
    PositionState<S> p = ps;
    AngleState<S> a = as;
    RateState<S> r = rs;
    CascadeOutput<S> o;
    StepResult res = position_step(kind.position, prm.position, prm.model, p, ref, x.p_W, x.v_W, h, o.position);
    if (res != StepResult::ok) return res;
    o.w_c_B = angle_step(prm.angle, a, o.position.target.euler_c, x.euler, h);
    res = rate_step(kind.rate, prm.rate, prm.model, r, o.w_c_B, x.w_B, h, o.rate);
    if (res != StepResult::ok) return res;
    o.command = {o.position.target.thrust_N, o.rate.tau_B};
    o.mixer = mix(mixer, o.command);
    if (!all_finite(o.mixer.rotor_speed_radps)) return StepResult::invalid_input;
    o.position_ran = o.attitude_ran = true;
    ps = p;
    as = a;
    rs = r;
    out = o;
    return StepResult::ok;
  }
};

template <typename S> bool same_output_bits(const CascadeOutput<S>& a, const CascadeOutput<S>& b) {
  const auto same = [](const auto& u, const auto& v) {
    return std::memcmp(u.data(), v.data(), sizeof(S) * u.size()) == 0;
  };
  const auto same_s = [](S u, S v) { return std::memcmp(&u, &v, sizeof(S)) == 0; };
  const PositionOutput<S>& p = a.position;
  const PositionOutput<S>& q = b.position;
  const RateOutput<S>& r = a.rate;
  const RateOutput<S>& t = b.rate;
  return same(p.e_P, q.e_P) && same(p.v_c_W, q.v_c_W) && same(p.e_V, q.e_V) && same(p.a_c_W, q.a_c_W) &&
         same(p.E_P, q.E_P) && same(p.E_V, q.E_V) && same(p.target.euler_c, q.target.euler_c) &&
         same_s(p.target.thrust_N, q.target.thrust_N) && p.target.tilt_limited == q.target.tilt_limited &&
         same(a.attitude_c_R, b.attitude_c_R) && same(a.thrust_vector_W, b.thrust_vector_W) &&
         same(a.d_hat_W, b.d_hat_W) && same(a.w_c_B, b.w_c_B) && same(r.w_c_B, t.w_c_B) && same(r.e_Omega, t.e_Omega) &&
         same(r.S, t.S) && same(r.u_q, t.u_q) && same(r.reaching_term, t.reaching_term) && same(r.E_S, t.E_S) &&
         same(r.tau_B, t.tau_B) && same_s(a.command.thrust_N, b.command.thrust_N) &&
         same(a.command.tau_B, b.command.tau_B) && same(a.mixer.rotor_speed_radps, b.mixer.rotor_speed_radps) &&
         same_s(a.mixer.achieved.thrust_N, b.mixer.achieved.thrust_N) &&
         same(a.mixer.achieved.tau_B, b.mixer.achieved.tau_B) && a.mixer.saturation.yaw == b.mixer.saturation.yaw &&
         a.mixer.saturation.thrust == b.mixer.saturation.thrust &&
         a.mixer.saturation.roll_pitch == b.mixer.saturation.roll_pitch && a.position_ran == b.position_ran &&
         a.attitude_ran == b.attitude_ran;
}

template <typename State, typename S> bool same_state_bits(const State& a, const WrittenOutCascade<S>& b) {
  const auto same = [](const auto& u, const auto& v) {
    return std::memcmp(u.data(), v.data(), sizeof(S) * u.size()) == 0;
  };
  return same(a.outer.position_filter.E, b.ps.position_filter.E) &&
         same(a.outer.velocity_filter.E, b.ps.velocity_filter.E) &&
         same(a.attitude.angle.euler_c_prev, b.as.euler_c_prev) && a.attitude.angle.primed == b.as.primed &&
         same(a.attitude.rate.e_prev, b.rs.e_prev) && same(a.attitude.rate.w_c_prev, b.rs.w_c_prev) &&
         same(a.attitude.rate.e_integral, b.rs.e_integral) &&
         same(a.attitude.rate.sliding_filter.E, b.rs.sliding_filter.E);
}

template <typename S, PositionLaw P, RateLaw R> void expect_rejections_of_the_written_out_cascade(const char* name) {
  const Preset<S> preset = paper_preset<S>();
  const RotorAllocation<S> mixer = RotorAllocation<S>::make(preset.controller.model);
  const Helix<S> helix;
  const S h = S(1) / preset.control_rate_hz;
  FixedPair<S, P, R> fixed(preset.controller);
  Controller<S> any(kind_of<FixedPair<S, P, R>>(), preset.controller);
  WrittenOutCascade<S> written;
  PlantState<S> x;
  x.p_W = {S(0), S(0), S(-8)};
  x.euler = {S(0.01), S(-0.02), S(0.03)};
  x.w_B = {S(0.1), S(-0.2), S(0.05)};
  // finite inputs whose intermediate values overflow in some law (each rejected by that law's own checks),
  // and large ones that do not; every one of them against a cascade that has run for a while
  const S top = std::numeric_limits<S>::max(), big = top / S(4);
  int rejected = 0;
  for (int k = 0; k < 60; ++k) {
    ReferenceSample<S> ref = helix.sample(S(k) * h);
    PlantState<S> m = x;
    switch (k % 15) {
      case 3:
        ref.p_W.x() = top;
        m.p_W.x() = -top;
        break;  // e_P
      case 4:
        m.v_W.y() = top;
        ref.v_W.y() = -top;
        break;  // e_V
      case 5:
        ref.a_W.z() = big;
        break;  // a_c, thrust
      case 6:
        m.euler.x() = big;
        break;  // the angle loop's rate command w_c
      case 7:
        m.euler.y() = -big;
        break;
      case 8:
        m.euler.z() = big;
        ref.psi = -big;
        break;  // yaw errors (wrapped: accepted)
      case 9:
        m.w_B.z() = big;
        break;  // the rate law's gyroscopic term
      case 10:
        m.w_B.x() = -big;
        m.w_B.y() = big;
        break;
      case 11:
        ref.psi = S(1e4);
        m.euler = {S(1), S(-1.2), S(3e3)};
        m.w_B = {S(50), S(-40), S(30)};
        break;  // accepted
      case 12:
        ref.p_W = {S(1e3), S(-1e3), S(1e3)};
        break;
      default:
        break;
    }
    const CascadeOutput<S> fixed_before = fixed.output();
    const typename FixedPair<S, P, R>::State state_before = fixed.state();
    const StepResult expected = written.step(kind_of<FixedPair<S, P, R>>(), preset.controller, mixer, ref, m, h);
    // THEN the cascade accepts and rejects the same steps as its laws do one by one
    ASSERT_EQ(fixed.update(ref, m, h), expected) << name << " step " << k;
    ASSERT_EQ(any.update(ref, m, h), expected) << name << " step " << k;
    if (expected == StepResult::ok) {
      // AND an accepted step has the same outputs and states, bit for bit
      ASSERT_TRUE(same_output_bits(fixed.output(), written.out)) << name << " step " << k;
      ASSERT_TRUE(same_output_bits(any.output(), written.out)) << name << " step " << k;
      ASSERT_TRUE(same_state_bits(fixed.state(), written)) << name << " step " << k;
    } else {
      // AND a rejected one leaves the output and the state as they were
      ++rejected;
      ASSERT_TRUE(same_output_bits(fixed.output(), fixed_before)) << name << " step " << k;
      ASSERT_TRUE(same_state_bits(fixed.state(), written)) << name << " step " << k;
      ASSERT_TRUE(same_state_bits(state_before, written)) << name << " step " << k;
    }
    if (k % 15 == 0) x.p_W.x() += S(0.01);
  }
  EXPECT_EQ(rejected, 4 * 7) << name;  // the overflowing inputs (cases 3-7, 9, 10, four rounds each)
}

TYPED_TEST(CascadeTest, PsPairsRejectExactlyTheStepsTheirLawsRejectAndTouchNothingThen) {
  using S = TypeParam;
  // GIVEN each of [P]'s pairs as FixedPair and Controller<S>, and the cascade written out with each
  // law's own checks, fed finite inputs whose intermediate values overflow (and some large ones that do not)
  using PL = PositionLaw;
  using RL = RateLaw;
  expect_rejections_of_the_written_out_cascade<S, PL::conventional_backstepping, RL::sliding_mode_sign>("cb-smc");
  expect_rejections_of_the_written_out_cascade<S, PL::conventional_backstepping, RL::sliding_mode_saturation>("cb-sat");
  expect_rejections_of_the_written_out_cascade<S, PL::conventional_backstepping, RL::bio_sliding_mode>("cb-bsmc");
  expect_rejections_of_the_written_out_cascade<S, PL::bio_backstepping, RL::sliding_mode_sign>("bb-smc");
  expect_rejections_of_the_written_out_cascade<S, PL::bio_backstepping, RL::sliding_mode_saturation>("bb-sat");
  expect_rejections_of_the_written_out_cascade<S, PL::bio_backstepping, RL::bio_sliding_mode>("bb-bsmc");
  expect_rejections_of_the_written_out_cascade<S, PL::conventional_backstepping, RL::bio_sliding_mode_firmware>(
      "cb-fbsmc");
  expect_rejections_of_the_written_out_cascade<S, PL::bio_backstepping, RL::bio_sliding_mode_firmware>("bb-fbsmc");
}

TYPED_TEST(CascadeTest, PositionAndAttitudeLoopsRunEveryNthStepWithTheirOwnPeriod) {
  using S = TypeParam;
  // GIVEN bb-fbsmc at 1 kHz with the position loop at 250 Hz (divisor 4) and the angle loop at 500 Hz (2)
  Preset<S> preset = firmware_preset<S>();
  preset.controller.loops = {4, 2};
  const S h = S(1) / preset.control_rate_hz;
  const ControllerKind kind{PositionLaw::bio_backstepping, RateLaw::bio_sliding_mode_firmware};
  Controller<S> ctl(kind, preset.controller);
  const RotorAllocation<S> plant_mixer = RotorAllocation<S>::make(preset.vehicle);
  PositionState<S> ps;  // the position law stepped alone, with the 4 h period, at the ticks it runs
  const Helix<S> helix;
  PlantState<S> x;
  x.p_W = {S(0.5), S(7.5), S(-8)};
  Vec3<S> v_c_prev = Vec3<S>::Zero(), w_c_prev = Vec3<S>::Zero();
  for (int k = 0; k < 40; ++k) {
    const ReferenceSample<S> ref = helix.sample(S(k) * h);
    ASSERT_EQ(ctl.update(ref, x, h), StepResult::ok);
    const auto& o = ctl.output();
    // THEN the position loop runs at steps 0, 4, 8, ... and the attitude loop at 0, 2, 4, ...
    EXPECT_EQ(o.position_ran, k % 4 == 0) << k;
    EXPECT_EQ(o.attitude_ran, k % 2 == 0) << k;
    if (k % 4 == 0) {
      PositionOutput<S> po;
      ASSERT_EQ(position_step(kind.position, preset.controller.position, preset.controller.model, ps, ref, x.p_W, x.v_W,
                              S(4) * h, po),
                StepResult::ok);
      EXPECT_TRUE(same_bits(o.position.v_c_W, po.v_c_W)) << k;  // stepped with its own period 4 h
    } else {
      EXPECT_TRUE(same_bits(o.position.v_c_W, v_c_prev)) << k;  // held in between
    }
    if (k % 2 != 0) {
      EXPECT_TRUE(same_bits(o.w_c_B, w_c_prev)) << k;
    }
    v_c_prev = o.position.v_c_W;
    w_c_prev = o.w_c_B;
    // the rate loop runs at every step: the torque follows the measured rate even while its command is held
    PlantInput<S> u;
    u.rotor_speed_radps = o.mixer.rotor_speed_radps;
    x = rk4_step(preset.vehicle, plant_mixer, x, u, h);
  }
  // a divisor of 0 is refused, the state left as it was
  preset.controller.loops = {0, 1};
  Controller<S> bad(kind, preset.controller);
  EXPECT_EQ(bad.update(helix.sample(S(0)), x, h), StepResult::invalid_input);
}

TEST(ControllerKinds, TheRateLawCountsOnlyOnPsAttitudePath) {
  const ControllerKind lee{PositionLaw::geometric, RateLaw::bio_sliding_mode, AttitudeLaw::geometric};
  const ControllerKind lee_other_rate{PositionLaw::geometric, RateLaw::sliding_mode_sign, AttitudeLaw::geometric};
  EXPECT_TRUE(lee == lee_other_rate);
  EXPECT_STREQ(controller_name(lee_other_rate), "lee");
  const ControllerKind bb_smc{PositionLaw::bio_backstepping, RateLaw::sliding_mode_sign};
  const ControllerKind bb_sat{PositionLaw::bio_backstepping, RateLaw::sliding_mode_saturation};
  EXPECT_FALSE(bb_smc == bb_sat);
  ControllerKind k;
  ASSERT_TRUE(parse_controller_kind("bbi-lee", k));
  EXPECT_EQ(k.position, PositionLaw::bio_backstepping_integral);
  EXPECT_EQ(k.attitude, AttitudeLaw::geometric);
}

// The pairs that fly at firmware rates, with the rate loop at 1 kHz and the position loop at 1 kHz, 250 Hz and
// 100 Hz (the attitude loop at 500 Hz in the last case): [P]'s helix from its start, 40 s.
TEST(ClosedLoop, FirmwareRatePairsTrackThePapersHelixWithThePositionLoopAt100To1000Hz) {
  const Helix<double> helix;
  PlantState<double> x0;
  x0.p_W = {0, 0, -8};
  const LoopDivisors loops[] = {{1, 1}, {4, 1}, {10, 2}};
  for (const auto& named : controller_kinds) {
    if (test::test_rate_hz(named.kind) != 1000.0) continue;
    for (const LoopDivisors& d : loops) {
      Preset<double> preset = firmware_preset<double>();
      preset.controller.loops = d;
      const auto r = test::run_closed_loop<double>(named.kind, preset, helix, x0, 40.0, 1000.0, 20.0,
                                                   [](double) { return Vec3<double>::Zero(); });
      ASSERT_TRUE(r.finite) << named.name << " position every " << d.position;
      EXPECT_LT(r.rms_error_after_m, 0.05) << named.name << " position every " << d.position;
    }
  }
}

// Issue 12 item 3 on [P]'s disturbed scenario (the staircase of docs/simulator.md), at 1 kHz: bbi's RMS error
// after 20 s within 0.05 m with every attitude law at that rate, where bb-fbsmc (no integral action) is off
// by about a metre. The literal laws at 10 kHz are measured by scripts/reproduce.sh (docs/results.md).
TEST(ClosedLoop, BioIntegralHoldsTheHelixUnderThePapersStaircase) {
  const Preset<double> preset = firmware_preset<double>();
  const Helix<double> helix;
  PlantState<double> x0;
  x0.p_W = {0, 0, -8};
  const auto staircase = [](double t) {
    const double level = t >= 80 ? 4 : t >= 60 ? 3 : t >= 40 ? 2 : t >= 20 ? 1 : 0;
    return Vec3<double>(0.2 * level, 0.2 * level, 0.15 * level);
  };
  for (const char* name : {"bbi-fbsmc", "bbi-lee", "bb-fbsmc"}) {
    ControllerKind kind;
    ASSERT_TRUE(parse_controller_kind(name, kind));
    const auto r = test::run_closed_loop<double>(kind, preset, helix, x0, 100.0, 1000.0, 20.0, staircase);
    ASSERT_TRUE(r.finite) << name;
    if (kind.position == PositionLaw::bio_backstepping_integral) {
      EXPECT_LT(r.rms_error_after_m, 0.05) << name;
    } else {
      EXPECT_GT(r.rms_error_after_m, 0.5) << name;  // the test can tell: without the integral it fails
    }
  }
}

}  // namespace
