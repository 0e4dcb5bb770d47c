// Records the stabilizer inputs of a host flight for the Crazyflie replay (replay.cpp, docs/crazyflie.md, "On
// the Crazyflie's MCU"): the firmware's PID flies the built-in crazyflie_helix in bioquad's simulator through
// bioquad's driver (CrazyflieStabilizer, the same loop as every cf-* controller), and each tick's setpoint_t,
// state_t and sensorData_t, as the driver handed them to the controller, are written with the crazyflie
// preset's bb-fbsmc gains (controller_params() of that scenario: [P]'s gains by scale_gains()) for the
// out-of-tree pair. Every tick it checks that the record rebuilds the driver's three structs byte for byte
// (replay_format.hpp's unpack_inputs()). It also writes the PID's commands in that flight (outputs.bin's layout, one
// controller): the host replay must give them again bit for bit (m4f_report.py), so the file holds all the PID read.
//
//   bioquad_cf_m4f_record <ticks> <inputs.bin> <flown.bin>
// Exit status: 0 written; 1 the flight or the check failed, or the file could not be written; 2 usage.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "crazyflie_stabilizer.hpp"
#include "gains_io.hpp"
#include "replay_format.hpp"

#include <bioquad/sim/scenario_file.hpp>
#include <bioquad/sim/simulator.hpp>

int main(int argc, char** argv) {
  using namespace bioquad;
  using namespace bioquad::sim;
  using namespace cf_replay;
  if (argc != 4) {
    std::fprintf(stderr, "usage: bioquad_cf_m4f_record <ticks> <inputs.bin> <flown.bin>\n");
    return 2;
  }
  const long ticks = std::strtol(argv[1], nullptr, 10);
  if (ticks < 1 || ticks > 4000) {
    std::fprintf(stderr, "bioquad_cf_m4f_record: ticks must be in 1..4000 (the replay's buffer)\n");
    return 2;
  }
  std::string error;
  const auto text = builtin_scenario_text("crazyflie_helix");
  const auto loaded = text ? parse_scenario(*text, "crazyflie_helix", "crazyflie_helix", error) : std::nullopt;
  if (!loaded) {
    std::fprintf(stderr, "bioquad_cf_m4f_record: crazyflie_helix: %s\n", error.c_str());
    return 1;
  }
  const Scenario& s = loaded->scenario;

  std::vector<float> gains(512);
  const std::size_t n_gains = store_gains(controller_params(s), gains.data(), gains.size());
  if (n_gains == 0) {
    std::fprintf(stderr, "bioquad_cf_m4f_record: more gains than the replay holds\n");
    return 1;
  }
  gains.resize(n_gains);

  // The flight.
  std::vector<float> inputs(std::size_t(ticks) * kInputFloats);
  std::vector<control_t> flown(static_cast<std::size_t>(ticks));
  {
    Simulator sim(s);
    CrazyflieStabilizer cf(CrazyflieController::pid, s.vehicle);
    const SteppedSample* k = &sim.begin();
    CascadeOutput<double> command;
    for (long i = 0; i < ticks; ++i) {
      if (k->done || cf.update(k->reference, k->measured, 1.0 / s.control_rate_hz) != StepResult::ok) {
        std::fprintf(stderr, "bioquad_cf_m4f_record: the flight stopped at tick %ld\n", i);
        return 1;
      }
      float* x = &inputs[std::size_t(i) * kInputFloats];
      pack_inputs(cf.tick() - 1, cf.setpoint(), cf.state(), cf.sensors(), x);
      // What the replay rebuilds from the record is what the driver handed the controller, byte for byte.
      setpoint_t sp;
      state_t st;
      sensorData_t sd;
      if (unpack_inputs(x, sp, st, sd) != cf.tick() - 1 || std::memcmp(&sp, &cf.setpoint(), sizeof(sp)) != 0 ||
          std::memcmp(&st, &cf.state(), sizeof(st)) != 0 || std::memcmp(&sd, &cf.sensors(), sizeof(sd)) != 0) {
        std::fprintf(stderr, "bioquad_cf_m4f_record: the record does not rebuild the driver's structs at tick %ld\n",
                     i);
        return 1;
      }
      flown[std::size_t(i)] = cf.control();
      command.mixer = cf.output().mixer;
      k = &sim.advance(command);
    }
    std::printf("record: cf-pid flew %ld ticks of crazyflie_helix; position (%.4f, %.4f, %.4f) m\n", ticks,
                k->state.p_W.x(), k->state.p_W.y(), k->state.p_W.z());
  }

  std::printf("record: %zu gains for bb-fbsmc (the crazyflie preset's)\n", n_gains);

  InputHeader h{};
  std::memcpy(h.magic, kMagic, sizeof(kMagic));
  h.ticks = std::uint32_t(ticks);
  h.n_gains = std::uint32_t(n_gains);
  std::FILE* f = std::fopen(argv[2], "wb");
  bool ok = f != nullptr && std::fwrite(&h, sizeof(h), 1, f) == 1 &&
            std::fwrite(gains.data(), sizeof(float), gains.size(), f) == gains.size() &&
            std::fwrite(inputs.data(), sizeof(float), inputs.size(), f) == inputs.size();
  if (f != nullptr) ok = std::fclose(f) == 0 && ok;
  std::vector<float> pid(std::size_t(ticks) * kOutputFloats);
  for (long i = 0; i < ticks; ++i) pack_control(flown[std::size_t(i)], &pid[std::size_t(i) * kOutputFloats]);
  OutputHeader oh{};
  std::memcpy(oh.magic, kMagic, sizeof(kMagic));
  oh.ticks = std::uint32_t(ticks);
  oh.controllers = 1;
  std::FILE* g = ok ? std::fopen(argv[3], "wb") : nullptr;
  ok = g != nullptr && std::fwrite(&oh, sizeof(oh), 1, g) == 1 &&
       std::fwrite(pid.data(), sizeof(float), pid.size(), g) == pid.size();
  if (g != nullptr) ok = std::fclose(g) == 0 && ok;
  if (!ok) {
    std::fprintf(stderr, "bioquad_cf_m4f_record: cannot write %s and %s\n", argv[2], argv[3]);
    std::remove(argv[2]);
    std::remove(argv[3]);
    return 1;
  }
  return 0;
}
