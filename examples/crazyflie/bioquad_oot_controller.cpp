// SPDX-License-Identifier: BSD-3-Clause
// bioquad's pair in the Crazyflie firmware's controller slot (bioquad_oot_controller.hpp).
#include "bioquad_oot_controller.hpp"

extern "C" {
#include "controller.h"
#include "stabilizer_types.h"
}

namespace bioquad_oot {
namespace {
#ifdef BIOQUAD_OOT_ANY_PAIR
Pair g_pair(bioquad::ControllerKind{bioquad::PositionLaw::BIOQUAD_OOT_POSITION, bioquad::RateLaw::BIOQUAD_OOT_RATE,
                                    bioquad::AttitudeLaw::euler_angle_loop},
            {});
#else
Pair g_pair;  // static storage: no heap
#endif
}  // namespace
constexpr Scalar rad_per_deg = Scalar(3.14159265358979323846 / 180);

void set_params(const bioquad::ControllerParams<Scalar>& params) noexcept {
  g_pair.set_params(params);
  g_pair.reset();
}
const Pair& pair() noexcept { return g_pair; }
#ifdef BIOQUAD_OOT_ANY_PAIR
void set_kind(bioquad::ControllerKind kind) noexcept {
  g_pair.set_kind(kind);
  g_pair.reset();
}
#endif
}  // namespace bioquad_oot

using bioquad_oot::rad_per_deg;
using bioquad_oot::Scalar;
using V3 = bioquad::Vec3<Scalar>;

extern "C" void controllerOutOfTreeInit(void) { bioquad_oot::g_pair.reset(); }

extern "C" bool controllerOutOfTreeTest(void) { return true; }

extern "C" void controllerOutOfTree(control_t* control, const setpoint_t* setpoint, const sensorData_t* sensors,
                                    const state_t* state, const stabilizerStep_t stabilizerStep) {
  (void)stabilizerStep;  // the pair divides its own loops (ControllerParams::loops); it runs every tick
  bioquad::ReferenceSample<Scalar> ref;
  ref.p_W = V3(Scalar(setpoint->position.x), Scalar(setpoint->position.y), Scalar(setpoint->position.z));
  ref.v_W = V3(Scalar(setpoint->velocity.x), Scalar(setpoint->velocity.y), Scalar(setpoint->velocity.z));
  ref.a_W = V3(Scalar(setpoint->acceleration.x), Scalar(setpoint->acceleration.y), Scalar(setpoint->acceleration.z));
  ref.psi = Scalar(setpoint->attitude.yaw) * rad_per_deg;
  bioquad::PlantState<Scalar> meas;
  meas.p_W = V3(Scalar(state->position.x), Scalar(state->position.y), Scalar(state->position.z));
  meas.v_W = V3(Scalar(state->velocity.x), Scalar(state->velocity.y), Scalar(state->velocity.z));
  // stabilizer_types.h: the legacy attitude in degrees, its pitch inverted
  meas.euler = V3(Scalar(state->attitude.roll) * rad_per_deg, -Scalar(state->attitude.pitch) * rad_per_deg,
                  Scalar(state->attitude.yaw) * rad_per_deg);
  meas.w_B = V3(Scalar(sensors->gyro.x) * rad_per_deg, Scalar(sensors->gyro.y) * rad_per_deg,
                Scalar(sensors->gyro.z) * rad_per_deg);
  const Scalar dt_s = Scalar(1) / Scalar(RATE_MAIN_LOOP);
  if (bioquad_oot::g_pair.update(ref, meas, dt_s) != bioquad::StepResult::ok) return;  // keep the last command
  const bioquad::Wrench<Scalar>& w = bioquad_oot::g_pair.output().command;
  control->controlMode = controlModeForceTorque;
  control->thrustSi = float(w.thrust_N);
  control->torqueX = float(w.tau_B.x());
  control->torqueY = float(w.tau_B.y());
  control->torqueZ = float(w.tau_B.z());
}
