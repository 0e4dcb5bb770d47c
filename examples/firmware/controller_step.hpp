#pragma once
/// @file controller_step.hpp
/// The one function a flight firmware's fixed-rate loop calls. It is out of line on purpose: it is the
/// named entry point of the timing, the stack analysis (-fstack-usage / -fcallgraph-info) and the size
/// figures of docs/firmware.md.
#include <bioquad/bioquad.hpp>

namespace firmware {

/// The controller a firmware flies: [P]'s bb-bsmc, fixed at compile time (only its own laws' code,
/// parameters and states).
using FlightController =
    bioquad::FixedPair<float, bioquad::PositionLaw::bio_backstepping, bioquad::RateLaw::bio_sliding_mode>;

/// One control step of the whole cascade (position law, angle loop, rate law, mixer) for float. Flattened:
/// every library function of the step is inlined into it, so the pair's laws are compiled for their
/// constant kind (only libm stays out of line).
[[gnu::noinline, gnu::flatten]] bioquad::StepResult control_step(FlightController& controller,
                                                                 const bioquad::ReferenceSample<float>& reference,
                                                                 const bioquad::PlantState<float>& measured,
                                                                 float dt_s) noexcept;

/// The same through the run-time-selected controller of every pair (the simulator's type).
[[gnu::noinline]] bioquad::StepResult control_step(bioquad::Controller<float>& controller,
                                                   const bioquad::ReferenceSample<float>& reference,
                                                   const bioquad::PlantState<float>& measured, float dt_s) noexcept;

/// The same for any of [P]'s other pairs as a FixedPair, flattened alike (the replay measures each).
template <bioquad::PositionLaw P, bioquad::RateLaw R>
[[gnu::noinline, gnu::flatten]] bioquad::StepResult control_step(bioquad::FixedPair<float, P, R>& controller,
                                                                 const bioquad::ReferenceSample<float>& reference,
                                                                 const bioquad::PlantState<float>& measured,
                                                                 float dt_s) noexcept {
  return controller.update(reference, measured, dt_s);
}

}  // namespace firmware
