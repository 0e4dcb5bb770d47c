// Records the closed-loop input sequence the firmware replays (tests/firmware_qemu, docs/firmware.md):
// the paper preset's bb-bsmc cascade flies [P]'s helix in double from its start ([0, 0, -8] at rest),
// the plant integrated with rk4_step at the control rate (10 kHz), for `steps` control steps. Per step
// it stores the reference sample and the measured state, rounded to float: the firmware's inputs.
// Then every pair replays exactly those inputs (promoted back to double) open-loop, and their double
// outputs are the reference the firmware's float outputs are compared with.
//
//   bioquad_fw_record <steps> <inputs.bin> <host_outputs.bin>
#include <cstdlib>

#include "replay_io.hpp"

int main(int argc, char** argv) {
  using namespace bioquad;
  using namespace bioquad_replay;
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s <steps> <inputs.bin> <host_outputs.bin>\n", argv[0]);
    return 2;
  }
  const long steps = std::strtol(argv[1], nullptr, 10);
  if (steps <= 0 || steps > 1000000) {
    std::fprintf(stderr, "record: steps must be in 1..1000000\n");
    return 2;
  }
  const Preset<double> preset = paper_preset<double>();
  const double dt_s = 1.0 / preset.control_rate_hz;
  const Helix<double> helix;  // [P] Sec. 4.1
  const RotorAllocation<double> plant_mixer = RotorAllocation<double>::make(preset.vehicle);

  // 1. Closed loop, bb-bsmc, double.
  std::vector<float> inputs(std::size_t(steps) * kInputFields);
  std::vector<double> closed_loop_outputs(std::size_t(steps) * kOutputFields);
  {
    Controller<double> controller(ControllerKind{PositionLaw::bio_backstepping, RateLaw::bio_sliding_mode},
                                  preset.controller);
    PlantState<double> x;
    x.p_W = {0.0, 0.0, -8.0};  // [P] Sec. 4.1: starts at rest at (0, 0, -8)
    for (long k = 0; k < steps; ++k) {
      const ReferenceSample<double> ref = helix.sample(double(k) * dt_s);
      pack_input(ref, x, &inputs[std::size_t(k) * kInputFields]);
      const StepResult r = controller.update(ref, x, dt_s);
      if (r != StepResult::ok) {
        std::fprintf(stderr, "record: the closed loop rejected step %ld\n", k);
        return 1;
      }
      pack_output(controller.output(), r, &closed_loop_outputs[std::size_t(k) * kOutputFields]);
      PlantInput<double> u;
      u.rotor_speed_radps = controller.output().mixer.rotor_speed_radps;
      x = rk4_step(preset.vehicle, plant_mixer, x, u, dt_s);
    }
    std::printf("record: %ld steps of bb-bsmc closed loop at %.0f Hz (%.3f s); final position (%.4f, %.4f, %.4f) m\n",
                steps, preset.control_rate_hz, double(steps) * dt_s, x.p_W.x(), x.p_W.y(), x.p_W.z());
  }

  // 2. Every pair, open loop, on the recorded (float) inputs, in double.
  std::vector<double> outputs(std::size_t(kPairs) * steps * kOutputFields);
  for (int p = 0; p < kPairs; ++p) {
    Controller<double> controller(controller_kinds[p].kind, preset.controller);
    long rejected = 0;
    for (long k = 0; k < steps; ++k) {
      const StepInput<double> in = unpack_input<double>(&inputs[std::size_t(k) * kInputFields]);
      const StepResult r = controller.update(in.ref, in.meas, dt_s);
      if (r != StepResult::ok) ++rejected;
      pack_output(controller.output(), r, &outputs[(std::size_t(p) * steps + k) * kOutputFields]);
    }
    std::printf("record: host replay %-8s %ld steps, %ld rejected\n", controller_kinds[p].name, steps, rejected);
  }

  // For the record: how much rounding the *inputs* to float alone changes bb-bsmc's double outputs.
  const auto q =
      compare_run(closed_loop_outputs.data(), &outputs[std::size_t(kPairs - 1) * steps * kOutputFields], steps);
  double worst = 0;
  int worst_c = 0;
  for (int c = 0; c < kCompared; ++c)
    if (q[c].rel > worst) worst = q[c].rel, worst_c = c;
  std::printf("record: bb-bsmc, inputs rounded to float, outputs in double: max relative difference %.3g (%s)\n", worst,
              kOutputNames[worst_c]);

  // For the record: the same closed loop flown by a float controller (host float, IEEE single like the
  // M4F's FPU) against the double one, 2 s of [P]'s helix per pair: does the float rounding that the rate
  // loop amplifies (docs/firmware.md, "Float against double") matter for tracking, and for the torque?
  {
    const Preset<float> preset_f = paper_preset<float>();
    const long n = long(2.0 * preset.control_rate_hz);
    for (int p = 0; p < kPairs; ++p) {
      Controller<double> cd(controller_kinds[p].kind, preset.controller);
      Controller<float> cf(controller_kinds[p].kind, preset_f.controller);
      PlantState<double> xd, xf;
      xd.p_W = xf.p_W = {0.0, 0.0, -8.0};
      double max_dp = 0, tv_d = 0, tv_f = 0;
      Vec3<double> tau_d_prev = Vec3<double>::Zero(), tau_f_prev = Vec3<double>::Zero();
      bool ok = true;
      for (long k = 0; k < n && ok; ++k) {
        const ReferenceSample<double> ref = helix.sample(double(k) * dt_s);
        float packed[kInputFields];
        pack_input(ref, xf, packed);
        const StepInput<float> in = unpack_input<float>(packed);
        ok = cd.update(ref, xd, dt_s) == StepResult::ok && cf.update(in.ref, in.meas, float(dt_s)) == StepResult::ok;
        const Vec3<double> tau_d = cd.output().command.tau_B, tau_f = cf.output().command.tau_B.cast<double>();
        if (k > 0) tv_d += (tau_d - tau_d_prev).cwiseAbs().sum(), tv_f += (tau_f - tau_f_prev).cwiseAbs().sum();
        tau_d_prev = tau_d;
        tau_f_prev = tau_f;
        PlantInput<double> ud, uf;
        ud.rotor_speed_radps = cd.output().mixer.rotor_speed_radps;
        uf.rotor_speed_radps = cf.output().mixer.rotor_speed_radps.cast<double>();
        xd = rk4_step(preset.vehicle, plant_mixer, xd, ud, dt_s);
        xf = rk4_step(preset.vehicle, plant_mixer, xf, uf, dt_s);
        max_dp = std::max(max_dp, (xd.p_W - xf.p_W).norm());
      }
      // float_torque_smooth() (presets.hpp) is the rule test_float_smoothness holds float to: a pair outside
      // it is flagged, since its float torque is not expected to be as smooth as the double one.
      const bool admitted = float_torque_smooth(controller_kinds[p].kind, preset.control_rate_hz);
      std::printf(
          "record: closed loop 2 s, float vs double controller, %-8s %s max |p_float - p_double| %.3g m, "
          "torque total variation %.3g (double) vs %.3g (float) N m%s\n",
          controller_kinds[p].name, ok ? "ok" : "REJECTED", max_dp, tv_d, tv_f,
          admitted ? "" : " [float outside float_torque_smooth() at this rate: use double or the firmware preset]");
    }
  }

  const ReplayHeader h = make_header(std::uint32_t(steps), float(dt_s));
  if (!write_file(argv[2], h, inputs) || !write_file(argv[3], h, outputs)) {
    std::fprintf(stderr, "record: cannot write the output files\n");
    return 1;
  }
  return 0;
}
