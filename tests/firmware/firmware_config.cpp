// Firmware configuration check: this translation unit is compiled with float only, -fno-exceptions,
// -fno-rtti and EIGEN_NO_MALLOC (any Eigen heap allocation is a compile-time error), and runs a full
// cascade step of every controller pair, then the firmware preset (1 kHz) with each firmware-rate pair for
// 20 s of [P]'s helix in closed loop: it must track, and its torque must be smooth (float is admitted at
// this rate, float_torque_smooth() in presets.hpp; tests/test_float_smoothness.cpp compares with double),
// then 1 s of the state estimator on the drag model at the state the last flight ended in.
#define EIGEN_NO_MALLOC
#include <bioquad/bioquad.hpp>
#include <cstdio>

#if defined(__cpp_exceptions) || defined(__EXCEPTIONS)
#error "this translation unit must be compiled with -fno-exceptions"
#endif
#if defined(__GXX_RTTI) || defined(__cpp_rtti)
#error "this translation unit must be compiled with -fno-rtti"
#endif

int main() {
  using namespace bioquad;
  const Preset<float> preset = paper_preset<float>();
  const Helix<float> helix;
  const Reference<float>& reference = helix;  // run-time polymorphism works without RTTI or heap
  const float dt_s = 1.0f / preset.control_rate_hz;
  int failures = 0;
  for (const auto& named : controller_kinds) {
    Controller<float> controller(named.kind, preset.controller);
    PlantState<float> x;
    x.p_W = {0.0f, 0.0f, -8.0f};
    if (controller.update(reference.sample(0.0f), x, dt_s) != StepResult::ok) ++failures;
    if (!controller.output().mixer.rotor_speed_radps.allFinite()) ++failures;
  }
  const Preset<float> firmware = firmware_preset<float>();
  const float h = 1.0f / firmware.control_rate_hz;
  const RotorAllocation<float> plant_allocation = RotorAllocation<float>::make(firmware.vehicle);
  PlantState<float> last_x;
  PlantInput<float> last_u;
  for (PositionLaw position : {PositionLaw::conventional_backstepping, PositionLaw::bio_backstepping}) {
    const ControllerKind kind{position, RateLaw::bio_sliding_mode_firmware};
    if (!float_torque_smooth(kind, double(firmware.control_rate_hz))) ++failures;
    Controller<float> controller(kind, firmware.controller);
    PlantState<float> x;
    x.p_W = {0.0f, 0.0f, -8.0f};
    const int steps = 20000;
    float variation = 0.0f;
    Vec3<float> previous = Vec3<float>::Zero();
    for (int k = 0; k < steps; ++k) {
      if (controller.update(reference.sample(float(k) * h), x, h) != StepResult::ok) return 1;
      const Vec3<float>& tau = controller.output().rate.tau_B;
      if (k >= steps / 2) variation += (tau - previous).cwiseAbs().sum();  // after the 10 s transient
      previous = tau;
      PlantInput<float> u;
      u.rotor_speed_radps = controller.output().mixer.rotor_speed_radps;
      x = rk4_step(firmware.vehicle, plant_allocation, x, u, h);
      last_u = u;
    }
    last_x = x;
    const float error_m = (reference.sample(float(steps) * h).p_W - x.p_W).norm();
    const float variation_per_s = variation / (float(steps / 2) * h);
    // With the float plant cb-fbsmc's is below 1 N m/s (it prints on failure); at 10 kHz float's bb-bsmc is
    // at about 28 N m/s over the first 2 s (tests/test_float_smoothness.cpp). The bound separates the two.
    if (!(error_m < 0.05f) || !(variation_per_s < 2.0f)) {
      std::printf("%s: tracking error %g m (bound 0.05), torque variation %g N m/s (bound 2)\n", controller_name(kind),
                  double(error_m), double(variation_per_s));
      ++failures;
    }
  }
  // The estimator and the drag model in the same configuration: 1 s of IMU steps and 50 Hz position samples.
  // The state and rotor speeds are held at the end of the bb-fbsmc flight above.
  const PlantState<float> x = last_x;
  StateEstimator<float> est;
  est.reset(x);
  const AeroParams<float> aero{0.05f, 0.0f, 0.01f};
  for (int k = 0; k < 1000; ++k) {
    const PlantState<float> dx =
        derivative_in_air(firmware.vehicle, plant_allocation, aero, x, last_u, Vec3<float>(1.0f, 0.0f, 0.0f));
    const ImuSample<float> imu{x.w_B,
                               rotation_W_B(x.attitude()).transpose() * (dx.v_W + Vec3<float>(0.0f, 0.0f, 9.81f))};
    if (est.predict(imu, h) != StepResult::ok) ++failures;
    if (k % 20 == 0) {
      PositionSample<float> z;
      z.p_W = x.p_W;
      if (est.correct(z) != StepResult::ok) ++failures;
    }
  }
  if (!est.estimate().pack().allFinite()) ++failures;
  return failures == 0 && x.pack().allFinite() ? 0 : 1;
}
