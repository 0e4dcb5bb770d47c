// Consumer smoke test: compiles against an installed (or add_subdirectory'd) bioquad using only the
// exported target, and runs one step of the paper's cascade.
#include <bioquad/bioquad.hpp>

int main() {
  const auto preset = bioquad::paper_preset<float>();
  bioquad::Controller<float> controller(bioquad::ControllerKind{}, preset.controller);
  bioquad::Helix<float> helix;
  bioquad::PlantState<float> x;
  x.p_W = {0.0f, 0.0f, -8.0f};
  const bool ok = controller.update(helix.sample(0.0f), x, 1e-4f) == bioquad::StepResult::ok;
  return ok && controller.output().mixer.rotor_speed_radps.allFinite() ? 0 : 1;
}
