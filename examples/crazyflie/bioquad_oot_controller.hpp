// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// @file bioquad_oot_controller.hpp
/// bioquad in the Crazyflie firmware's controller slot (docs/crazyflie.md): controllerOutOfTreeInit,
/// controllerOutOfTreeTest and controllerOutOfTree (the firmware's controller.h) on one bioquad pair held in
/// static storage (a Cascade of [P]'s outer loop and a rate law, each loop at its own rate), bb-fbsmc unless
/// BIOQUAD_OOT_POSITION / BIOQUAD_OOT_RATE name another. With BIOQUAD_OOT_ANY_PAIR (the host build the
/// simulator flies as cf-oot-<pair>) it holds bioquad::Controller instead, any pair of the list chosen by
/// set_kind() before flight (that pair first). It reads the firmware's state_t and sensorData_t
/// (legacy attitude in degrees with the pitch inverted, rates in deg/s), and writes control_t in
/// force-torque mode. Its scalar is BIOQUAD_OOT_SCALAR (float, the MCU's; the host
/// build may take double). This file is bioquad's; a firmware linking it is the firmware's (GPL-3.0) work.

#include <bioquad/bioquad.hpp>

#ifndef BIOQUAD_OOT_SCALAR
#define BIOQUAD_OOT_SCALAR float
#endif
#ifndef BIOQUAD_OOT_POSITION
#define BIOQUAD_OOT_POSITION bio_backstepping
#endif
#ifndef BIOQUAD_OOT_RATE
#define BIOQUAD_OOT_RATE bio_sliding_mode_firmware
#endif

namespace bioquad_oot {
using Scalar = BIOQUAD_OOT_SCALAR;
#ifdef BIOQUAD_OOT_ANY_PAIR
using Pair = bioquad::Controller<Scalar>;
/// Another pair of the list (bioquad::controller_kinds), from rest.
void set_kind(bioquad::ControllerKind kind) noexcept;
#else
using Pair = bioquad::Cascade<bioquad::Backstepping<Scalar, bioquad::PositionLaw::BIOQUAD_OOT_POSITION>,
                              bioquad::SlidingMode<Scalar, bioquad::RateLaw::BIOQUAD_OOT_RATE> >;
#endif
/// The pair's gains and its loops' divisions of the 1 kHz tick (a firmware sets them once before flight).
void set_params(const bioquad::ControllerParams<Scalar>& params) noexcept;
/// The pair, for tests.
const Pair& pair() noexcept;
}  // namespace bioquad_oot
