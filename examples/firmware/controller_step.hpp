#pragma once
/// @file controller_step.hpp
/// The one function a flight firmware's fixed-rate loop calls. It is out of line on purpose: it is the
/// named entry point of the timing, the stack analysis (-fstack-usage / -fcallgraph-info) and the size
/// figures of docs/firmware.md.
#include <bioquad/bioquad.hpp>

namespace firmware {

/// One control step of the whole cascade (position law, angle loop, rate law, mixer) for float.
[[gnu::noinline]] bioquad::StepResult control_step(bioquad::Controller<float>& controller,
                                                   const bioquad::ReferenceSample<float>& reference,
                                                   const bioquad::PlantState<float>& measured,
                                                   float dt_s) noexcept;

}  // namespace firmware
