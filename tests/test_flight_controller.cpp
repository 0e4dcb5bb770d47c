// The flight-controller interface (flight_controller.h): any bioquad controller behind the plain-C struct
// steps exactly as it does when called directly; bad input returns its code with the state and the output
// untouched; reset() starts again from a fresh controller. Typed over float and double.
#include <gtest/gtest.h>

#include "scalars.hpp"

#include <bioquad/flight_controller.hpp>
#include <cstring>
#include <limits>

#include "closed_loop.hpp"

// flight_controller_c.c
extern "C" bq_step_result bq_test_c_step(const bq_flight_controller_f32* fc, float dt_s, float* thrust_N);

namespace {

using namespace bioquad;

template <typename Scalar> class FlightControllerTest : public ::testing::Test {};
using Scalars = bioquad::test::Scalars;
TYPED_TEST_SUITE(FlightControllerTest, Scalars);

template <typename S> bool same_bits(const FlightOutput<S>& a, const Vec4<S>& w, const Wrench<S>& c) {
  return std::memcmp(a.rotor_speed_radps.data(), w.data(), sizeof(S) * 4) == 0 &&
         std::memcmp(&a.command.thrust_N, &c.thrust_N, sizeof(S)) == 0 &&
         std::memcmp(a.command.tau_B.data(), c.tau_B.data(), sizeof(S) * 3) == 0;
}

// A closed loop on [P]'s helix driven through the C interface against the same controller called directly.
template <typename S> void expect_same_as_direct(const char* name) {
  const Preset<S> preset = paper_preset<S>();
  ControllerKind kind;
  ASSERT_TRUE(parse_controller_kind(name, kind));
  Controller<S> direct(kind, preset.controller), behind(kind, preset.controller);
  const FlightControllerC<S> fc = flight_controller_of<S>(behind);
  const RotorAllocation<S> plant = RotorAllocation<S>::make(preset.vehicle);
  const Helix<S> helix;
  const S h = S(1) / S(1000);
  PlantState<S> x;
  x.p_W = {S(0), S(0), S(-8)};
  FlightOutput<S> out;
  for (int k = 0; k < 1500; ++k) {
    const ReferenceSample<S> ref = helix.sample(S(k) * h);
    ASSERT_EQ(direct.update(ref, x, h), StepResult::ok);
    ASSERT_EQ(step(fc, ref, x, h, out), StepResult::ok);
    // THEN the same bits as the direct call, which are the cascade's output
    ASSERT_TRUE(same_bits(out, direct.output().mixer.rotor_speed_radps, direct.output().command)) << name << " " << k;
    PlantInput<S> u;
    u.rotor_speed_radps = out.rotor_speed_radps;
    x = rk4_step(preset.vehicle, plant, x, u, h);
  }
  // and a finite, hover-like thrust: the output is the controller's, not zeros
  EXPECT_GT(out.command.thrust_N, S(0.5) * preset.vehicle.mass_kg * preset.vehicle.gravity_mps2) << name;
}

TYPED_TEST(FlightControllerTest, BehindTheCInterfaceEveryPairStepsAsWhenCalledDirectly) {
  for (const char* name : {"bb-fbsmc", "cb-fbsmc", "bbi-fbsmc", "lee", "px4", "bb-lee"})
    expect_same_as_direct<TypeParam>(name);
}

TYPED_TEST(FlightControllerTest, BadInputReturnsItsCodeAndLeavesStateAndOutputUntouched) {
  using S = TypeParam;
  const Preset<S> preset = firmware_preset<S>();
  for (const char* name : {"bb-fbsmc", "lee", "px4", "bbi-lee"}) {
    ControllerKind kind;
    ASSERT_TRUE(parse_controller_kind(name, kind));
    Controller<S> reference_run(kind, preset.controller), c(kind, preset.controller);
    const FlightControllerC<S> fc = flight_controller_of<S>(c);
    const Helix<S> helix;
    const S h = S(1e-3);
    PlantState<S> x;
    x.p_W = {S(0.1), S(-0.2), S(-7.5)};
    x.w_B = {S(0.1), S(0), S(-0.1)};
    FlightOutput<S> out;
    for (int k = 0; k < 50; ++k) {
      const ReferenceSample<S> ref = helix.sample(S(k) * h);
      // GIVEN a bad step before every good one: a NaN measurement, an Inf reference, dt of 0, -h and NaN
      PlantState<S> bad_x = x;
      bad_x.w_B.y() = std::numeric_limits<S>::quiet_NaN();
      ReferenceSample<S> bad_ref = ref;
      bad_ref.p_W.x() = std::numeric_limits<S>::infinity();
      const FlightOutput<S> before = out;
      // THEN each returns its code and leaves the output as it was
      EXPECT_EQ(step(fc, ref, bad_x, h, out), StepResult::invalid_input);
      EXPECT_EQ(step(fc, bad_ref, x, h, out), StepResult::invalid_input);
      EXPECT_EQ(step(fc, ref, x, S(0), out), StepResult::invalid_dt);
      EXPECT_EQ(step(fc, ref, x, -h, out), StepResult::invalid_dt);
      EXPECT_EQ(step(fc, ref, x, std::numeric_limits<S>::quiet_NaN(), out), StepResult::invalid_dt);
      EXPECT_TRUE(same_bits(out, before.rotor_speed_radps, before.command)) << name;
      // AND the state: the good step then gives the bits of a controller that never saw the bad ones
      ASSERT_EQ(reference_run.update(ref, x, h), StepResult::ok);
      ASSERT_EQ(step(fc, ref, x, h, out), StepResult::ok);
      ASSERT_TRUE(same_bits(out, reference_run.output().mixer.rotor_speed_radps, reference_run.output().command))
          << name << " " << k;
      x.p_W.z() += S(0.01);
    }
    // a null pointer is bad input too
    EXPECT_EQ(fc.step(fc.self, nullptr, nullptr, h, nullptr), BQ_STEP_INVALID_INPUT);
  }
}

TYPED_TEST(FlightControllerTest, ResetStartsAgainAsAFreshController) {
  using S = TypeParam;
  const Preset<S> preset = firmware_preset<S>();
  for (const auto& named : controller_kinds) {
    Controller<S> fresh(named.kind, preset.controller), used(named.kind, preset.controller);
    const FlightControllerC<S> fc = flight_controller_of<S>(used);
    const Helix<S> helix;
    const S h = S(1e-3);
    PlantState<S> x;
    x.p_W = {S(0.3), S(0), S(-7.9)};
    FlightOutput<S> out;
    // GIVEN a controller that has stepped (integrals, filters and differences are not zero)
    for (int k = 0; k < 20; ++k) ASSERT_EQ(step(fc, helix.sample(S(k) * h), x, h, out), StepResult::ok);
    // WHEN it is reset through the interface, THEN it steps as a fresh one
    reset(fc);
    for (int k = 0; k < 20; ++k) {
      x.v_W.x() = S(0.05) * S(k);
      ASSERT_EQ(fresh.update(helix.sample(S(k) * h), x, h), StepResult::ok);
      ASSERT_EQ(step(fc, helix.sample(S(k) * h), x, h, out), StepResult::ok);
      ASSERT_TRUE(same_bits(out, fresh.output().mixer.rotor_speed_radps, fresh.output().command))
          << named.name << " " << k;
    }
  }
}

TEST(FlightControllerC, ConversionsRoundTripEveryMember) {
  ReferenceSample<double> r{{1, 2, 3}, {4, 5, 6}, {7, 8, 9}, 10};
  const bq_reference_f64 rc = to_c(r);
  EXPECT_EQ(rc.p_W[2], 3.0);
  EXPECT_EQ(rc.v_W[0], 4.0);
  EXPECT_EQ(rc.a_W[1], 8.0);
  EXPECT_EQ(rc.psi, 10.0);
  const ReferenceSample<double> r2 = from_c<double>(rc);
  EXPECT_EQ(r2.p_W, r.p_W);
  EXPECT_EQ(r2.v_W, r.v_W);
  EXPECT_EQ(r2.a_W, r.a_W);
  PlantState<float> m{{1, 2, 3}, {4, 5, 6}, {7, 8, 9}, {10, 11, 12}};
  const bq_measured_state_f32 mc = to_c(m);
  EXPECT_EQ(mc.euler[0], 7.0f);
  EXPECT_EQ(mc.w_B[2], 12.0f);
  const PlantState<float> m2 = from_c<float>(mc);
  EXPECT_EQ(m2.pack(), m.pack());
  FlightOutput<float> y;
  y.rotor_speed_radps = {1, 2, 3, 4};
  y.command = {5, {6, 7, 8}};
  const bq_output_f32 yc = to_c(y);
  EXPECT_EQ(yc.rotor_speed_radps[3], 4.0f);
  EXPECT_EQ(yc.thrust_N, 5.0f);
  EXPECT_EQ(yc.tau_B[0], 6.0f);
  const FlightOutput<float> y2 = from_c<float>(yc);
  EXPECT_EQ(y2.rotor_speed_radps, y.rotor_speed_radps);
  EXPECT_EQ(y2.command.tau_B, y.command.tau_B);
}

TEST(FlightControllerC, PlainCDrivesABioquadController) {
  // GIVEN bb-fbsmc at hover behind the interface, stepped from C
  const Preset<float> preset = bioquad::firmware_preset<float>();
  ControllerKind kind;
  ASSERT_TRUE(parse_controller_kind("bb-fbsmc", kind));
  Controller<float> c(kind, preset.controller), direct(kind, preset.controller);
  const bq_flight_controller_f32 fc = flight_controller_of<float>(c);
  float thrust_N = -1.0f;
  // THEN the thrust is the controller's at that state, and dt = 0 is refused from C too
  ASSERT_EQ(bq_test_c_step(&fc, 1e-3f, &thrust_N), BQ_STEP_OK);
  ReferenceSample<float> r;
  r.p_W.z() = 1.0f;
  PlantState<float> m;
  m.p_W.z() = 1.0f;
  ASSERT_EQ(direct.update(r, m, 1e-3f), StepResult::ok);
  EXPECT_EQ(thrust_N, direct.output().command.thrust_N);
  EXPECT_NEAR(thrust_N, preset.controller.model.mass_kg * preset.controller.model.gravity_mps2, 1e-3f);
  float untouched = -1.0f;
  EXPECT_EQ(bq_test_c_step(&fc, 0.0f, &untouched), BQ_STEP_INVALID_DT);
  EXPECT_EQ(untouched, -1.0f);
}

}  // namespace
