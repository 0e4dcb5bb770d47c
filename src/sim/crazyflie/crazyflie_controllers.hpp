#pragma once
/// @file crazyflie_controllers.hpp
/// The Crazyflie firmware's controllers and bioquad's pairs in its controller slot as named controllers of
/// the simulator (docs/crazyflie.md, "In bioquad_sim, campaigns and Python"): cf-pid, cf-mellinger,
/// cf-indi, cf-brescianini, cf-lee and cf-oot-<pair> for every pair of bioquad's list, each flown through
/// CrazyflieStabilizer (the stabilizer tick at 1 kHz, the firmware's rate divisions, power distribution,
/// cap and thrust map) on the scenario's controller model of the Crazyflie.
///
/// GPL-3.0: the firmware's code; a program that calls this is a GPL-3.0 combined work, and says so
/// (external_code_notice(), shown by its --help and --version).

namespace bioquad::sim {

/// Fills the simulator's table of external controllers (external_controller.hpp); idempotent.
void register_crazyflie_controllers();

}  // namespace bioquad::sim
