// libFuzzer target for the scenario loader: any bytes, as a scenario file, must give a scenario that
// validates or one line saying why; never a crash, a hang, undefined behaviour or a leak. A scenario that
// loads is exercised further: its reference and disturbances sampled over the run, its errors located.
#include <bioquad/sim/scenario_file.hpp>

#include <cstdint>
#include <cstdlib>
#include <string>

namespace {

using namespace bioquad::sim;

void exercise(const LoadedScenario& loaded) {
  const Scenario& s = loaded.scenario;
  const bioquad::Reference<double>& reference = as_reference(s.reference);
  for (int i = 0; i <= 16; ++i) {
    const double t = s.duration_s * i / 16;
    (void)reference.sample(t);
    (void)s.disturbance.force_W.at(t);
    (void)s.disturbance.torque_B.at(t);
    (void)s.disturbance.force_W.next_breakpoint_after(t);
  }
  (void)s.disturbance.force_W.describe();
  (void)loaded.locate({"controller.model.mass_kg", "located"});
  if (control_steps(s) < 1 || log_decimation(s) < 1) std::abort();  // validate() guarantees both
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string error;
  if (const auto loaded = parse_scenario(text, "fuzz.toml", "fuzz", error)) {
    exercise(*loaded);
  } else if (error.empty() || error.find('\n') != std::string::npos) {
    std::abort();  // every refusal is exactly one non-empty line
  }
  return 0;
}
