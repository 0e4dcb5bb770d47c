#include "controller_step.hpp"

namespace firmware {

bioquad::StepResult control_step(FlightController& controller, const bioquad::ReferenceSample<float>& reference,
                                 const bioquad::PlantState<float>& measured, float dt_s) noexcept {
  return controller.update(reference, measured, dt_s);
}

bioquad::StepResult control_step(bioquad::Controller<float>& controller,
                                 const bioquad::ReferenceSample<float>& reference,
                                 const bioquad::PlantState<float>& measured, float dt_s) noexcept {
  return controller.update(reference, measured, dt_s);
}

}  // namespace firmware
