// Float against double: the torque a float build commands must be as smooth as the double build's, for
// every pair at the rates float_torque_smooth() admits (presets.hpp); where it does not admit a pair the
// test shows why (the ratio it measures there). Both builds get the same measurements, rounded to float as
// a float firmware's estimator gives them, and fly [P]'s helix on a double plant for 2 s.
#include <gtest/gtest.h>

#include <bioquad/presets.hpp>
#include <cstdio>

namespace {

using namespace bioquad;

/// Torque total variation per second [N m/s] from `from_s` to `duration` of a controller in Scalar, plant in double.
/// A command_filter_radps >= 0 replaces the geometric attitude law's default (paper-notes C18).
template <typename Scalar>
double torque_variation(ControllerKind kind, const Preset<double>& preset, double rate_hz, double duration = 2.0,
                        double from_s = 0.0, double command_filter_radps = -1.0) {
  ControllerParams<Scalar> params = paper_preset<Scalar>().controller;  // every preset has the paper's gains
  if (command_filter_radps >= 0) params.geometric_attitude.command_filter_radps = Scalar(command_filter_radps);
  Controller<Scalar> ctl(kind, params);
  const auto allocation = RotorAllocation<double>::make(preset.vehicle);
  const Helix<double> helix;
  PlantState<double> x;
  x.p_W = {0, 0, -8};
  const double h = 1.0 / rate_hz;
  const long steps = static_cast<long>(duration * rate_hz + 0.5);
  const auto to_float = [](const Vec3<double>& v) -> Vec3<Scalar> { return v.cast<float>().template cast<Scalar>(); };
  double tv = 0;
  Vec3<double> prev = Vec3<double>::Zero();
  for (long k = 0; k < steps; ++k) {
    const ReferenceSample<double> r = helix.sample(double(k) * h);
    ReferenceSample<Scalar> ref;
    ref.p_W = to_float(r.p_W);
    ref.v_W = to_float(r.v_W);
    ref.a_W = to_float(r.a_W);
    ref.psi = Scalar(float(r.psi));
    PlantState<Scalar> meas;
    meas.p_W = to_float(x.p_W);
    meas.v_W = to_float(x.v_W);
    meas.euler = to_float(x.euler);
    meas.w_B = to_float(x.w_B);
    if (ctl.update(ref, meas, Scalar(h)) != StepResult::ok) return -1;
    const Vec3<double> tau = ctl.output().rate.tau_B.template cast<double>();
    if (k > 0 && double(k) * h > from_s) tv += (tau - prev).cwiseAbs().sum();
    prev = tau;
    PlantInput<double> u;
    u.rotor_speed_radps = ctl.output().mixer.rotor_speed_radps.template cast<double>();
    for (int i = 0; i < 2; ++i) x = rk4_step(preset.vehicle, allocation, x, u, h / 2);
    if (!x.pack().allFinite()) return -1;
  }
  return tv / (duration - from_s);
}

TEST(FloatSmoothness, EveryPairIsAsSmoothInFloatWhereFloatIsAdmitted) {
  // GIVEN the firmware preset's rate (1 kHz) and half of it WHEN every pair float_torque_smooth() admits at
  // that rate flies in float and in double THEN the float torque varies at most 1.5 times as much (measured:
  // 1.0 to 1.23).
  const auto preset = firmware_preset<double>();
  int admitted = 0;
  for (double rate_hz : {500.0, double(preset.control_rate_hz)}) {
    ASSERT_TRUE(float_torque_smooth(ControllerKind{}, rate_hz));
    for (const auto& named : controller_kinds) {
      if (!float_torque_smooth(named.kind, rate_hz)) continue;
      ++admitted;
      const double f = torque_variation<float>(named.kind, preset, rate_hz);
      const double d = torque_variation<double>(named.kind, preset, rate_hz);
      std::printf("%-9s %6.0f Hz: torque variation float %9.4f N m/s, double %9.4f N m/s, ratio %.3f\n", named.name,
                  rate_hz, f, d, f / d);
      ASSERT_GT(f, 0) << named.name << " float run failed";
      ASSERT_GT(d, 0) << named.name << " double run failed";
      EXPECT_LE(f / d, 1.5) << named.name << " at " << rate_hz << " Hz";
    }
  }
  // every pair at 500 Hz and at 1 kHz (the geometric attitude law's four with its command filter, C18)
  const int pairs = int(sizeof(controller_kinds) / sizeof(controller_kinds[0]));
  EXPECT_EQ(admitted, 2 * pairs);
}

TEST(FloatSmoothness, GeometricAttitudeWithRawDifferencesIsNotSmoothAtTheFirmwareRate) {
  // GIVEN the firmware preset's 1 kHz WHEN BB and BBI fly with the geometric attitude law without its
  // command filter (command_filter_radps = 0: raw differences of R_c, paper-notes C18) in float and in
  // double THEN float's torque varies more than 1.5 times as much (measured 2.4-2.9): the filter is what
  // float_torque_smooth() admits this law at 1 kHz for.
  const auto preset = firmware_preset<double>();
  for (PositionLaw position : {PositionLaw::bio_backstepping, PositionLaw::bio_backstepping_integral}) {
    const ControllerKind kind{position, RateLaw::bio_sliding_mode, AttitudeLaw::geometric};
    const double f = torque_variation<float>(kind, preset, preset.control_rate_hz, 2.0, 0.0, 0.0);
    const double d = torque_variation<double>(kind, preset, preset.control_rate_hz, 2.0, 0.0, 0.0);
    std::printf("%-9s %6.0f Hz, raw differences: torque variation float %9.4f N m/s, double %9.4f N m/s, ratio %.3f\n",
                controller_name(kind), double(preset.control_rate_hz), f, d, f / d);
    ASSERT_GT(d, 0);
    EXPECT_GT(f / d, 1.5) << controller_name(kind);
  }
}

TEST(FloatSmoothness, SteadyStateNoiseFloorAtTheFirmwareRate) {
  // GIVEN the firmware preset WHEN the firmware-rate pairs fly 20 s THEN over the second 10 s (transient
  // over) float's torque variation stays below 2 N m/s, and the test prints both precisions' floors
  // (docs/firmware.md quotes them).
  const auto preset = firmware_preset<double>();
  for (PositionLaw position : {PositionLaw::conventional_backstepping, PositionLaw::bio_backstepping}) {
    const ControllerKind kind{position, RateLaw::bio_sliding_mode_firmware};
    const double f = torque_variation<float>(kind, preset, preset.control_rate_hz, 20.0, 10.0);
    const double d = torque_variation<double>(kind, preset, preset.control_rate_hz, 20.0, 10.0);
    std::printf("%-9s %6.0f Hz, 10-20 s: torque variation float %9.5f N m/s, double %9.5f N m/s, ratio %.3f\n",
                controller_name(kind), double(preset.control_rate_hz), f, d, f / d);
    ASSERT_GT(d, 0);
    EXPECT_LT(f, 2.0) << controller_name(kind);
  }
}

TEST(FloatSmoothness, FloatIsRefusedAtTenKilohertzBecauseTheBioPairsChatter) {
  // GIVEN the paper preset's 10 kHz WHEN the bb pairs with a smooth rate law fly in float and in double
  // THEN float's torque varies more than 10 times as much: float_torque_smooth() refuses this rate.
  const auto preset = paper_preset<double>();
  EXPECT_FALSE(float_torque_smooth(ControllerKind{}, preset.control_rate_hz));
  for (RateLaw law :
       {RateLaw::sliding_mode_saturation, RateLaw::bio_sliding_mode, RateLaw::bio_sliding_mode_firmware}) {
    const ControllerKind kind{PositionLaw::bio_backstepping, law};
    const double f = torque_variation<float>(kind, preset, preset.control_rate_hz);
    const double d = torque_variation<double>(kind, preset, preset.control_rate_hz);
    std::printf("%-9s %6.0f Hz: torque variation float %9.4f N m/s, double %9.4f N m/s, ratio %.3f\n",
                controller_name(kind), double(preset.control_rate_hz), f, d, f / d);
    ASSERT_GT(d, 0);
    EXPECT_GT(f / d, 10.0) << controller_name(kind)
                           << ": float became smooth at 10 kHz; admit it in float_torque_smooth()";
  }
}

}  // namespace
