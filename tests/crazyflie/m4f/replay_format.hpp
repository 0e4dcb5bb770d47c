#pragma once
// The Crazyflie M4F replay (docs/crazyflie.md, "On the Crazyflie's MCU"): the files that carry a host flight's
// stabilizer inputs to the firmware's PID and Mellinger and to bioquad's out-of-tree pair, on the host and
// under QEMU, and what they give back. Shared by the host recorder, the host replay and the M4F replay.
//
// inputs.bin:  InputHeader, gains (n_gains floats, in the order of the schema's [controller] tables, then the
//              two loop divisors), then per tick kInputFloats floats (pack_inputs()).
// outputs.bin: OutputHeader, then per controller (kControllers, in kControllerNames' order) and per tick
//              kOutputFloats floats (pack_control()).
// Every value is a little-endian IEEE float (the host's and the M4F's): no struct is written raw, since the
// firmware's enums are one byte on the M4F and four on the host.
#include <cstdint>
#include <cstring>

extern "C" {
#include "stabilizer_types.h"
}

namespace cf_replay {

inline constexpr char kMagic[8] = {'b', 'q', 'c', 'f', 'm', '4', 'f', '1'};
inline constexpr int kControllers = 3;
inline constexpr const char* kControllerNames[kControllers] = {"cf-pid", "cf-mellinger", "cf-oot-bb-fbsmc"};
inline constexpr int kInputFloats = 33;
inline constexpr int kOutputFloats = 5;
inline constexpr const char* kOutputNames[kOutputFloats] = {"mode", "thrust", "roll_or_tau_x", "pitch_or_tau_y",
                                                            "yaw_or_tau_z"};

struct InputHeader {
  char magic[8];
  std::uint32_t ticks;
  std::uint32_t n_gains;
};
struct OutputHeader {
  char magic[8];
  std::uint32_t ticks;
  std::uint32_t controllers;
};

/// What the driver (src/sim/crazyflie/crazyflie_stabilizer.cpp) hands a controller at one tick: the tick, the
/// full-state setpoint's position, velocity, acceleration and yaw, the state's attitude, quaternion, position,
/// velocity and acceleration, the IMU's rates and specific force.
inline void pack_inputs(std::uint32_t tick, const setpoint_t& sp, const state_t& st, const sensorData_t& s, float* x) {
  const float v[kInputFloats] = {float(tick),
                                 sp.position.x,
                                 sp.position.y,
                                 sp.position.z,
                                 sp.velocity.x,
                                 sp.velocity.y,
                                 sp.velocity.z,
                                 sp.acceleration.x,
                                 sp.acceleration.y,
                                 sp.acceleration.z,
                                 sp.attitude.yaw,
                                 st.attitude.roll,
                                 st.attitude.pitch,
                                 st.attitude.yaw,
                                 st.attitudeQuaternion.w,
                                 st.attitudeQuaternion.x,
                                 st.attitudeQuaternion.y,
                                 st.attitudeQuaternion.z,
                                 st.position.x,
                                 st.position.y,
                                 st.position.z,
                                 st.velocity.x,
                                 st.velocity.y,
                                 st.velocity.z,
                                 st.acc.x,
                                 st.acc.y,
                                 st.acc.z,
                                 s.gyro.x,
                                 s.gyro.y,
                                 s.gyro.z,
                                 s.acc.x,
                                 s.acc.y,
                                 s.acc.z};
  std::memcpy(x, v, sizeof(v));
}

/// The inverse of pack_inputs(), with the setpoint's modes the driver sets (a full-state setpoint).
inline std::uint32_t unpack_inputs(const float* x, setpoint_t& sp, state_t& st, sensorData_t& s) {
  sp = setpoint_t{};
  st = state_t{};
  s = sensorData_t{};
  sp.mode.x = sp.mode.y = sp.mode.z = modeAbs;
  sp.mode.roll = sp.mode.pitch = modeDisable;
  sp.mode.yaw = modeAbs;
  sp.mode.quat = modeDisable;
  sp.velocity_body = false;
  int i = 1;
  const auto put = [&](float& f) { f = x[i++]; };
  put(sp.position.x), put(sp.position.y), put(sp.position.z);
  put(sp.velocity.x), put(sp.velocity.y), put(sp.velocity.z);
  put(sp.acceleration.x), put(sp.acceleration.y), put(sp.acceleration.z);
  put(sp.attitude.yaw);
  put(st.attitude.roll), put(st.attitude.pitch), put(st.attitude.yaw);
  put(st.attitudeQuaternion.w), put(st.attitudeQuaternion.x), put(st.attitudeQuaternion.y),
      put(st.attitudeQuaternion.z);
  put(st.position.x), put(st.position.y), put(st.position.z);
  put(st.velocity.x), put(st.velocity.y), put(st.velocity.z);
  put(st.acc.x), put(st.acc.y), put(st.acc.z);
  put(s.gyro.x), put(s.gyro.y), put(s.gyro.z);
  put(s.acc.x), put(s.acc.y), put(s.acc.z);
  return std::uint32_t(x[0]);
}

/// A control_t as five floats: its mode, then the legacy thrust and the int16 roll, pitch, yaw commands, or in
/// force-torque mode thrustSi [N] and torqueX..Z [N m].
inline void pack_control(const control_t& c, float* y) {
  y[0] = float(int(c.controlMode));
  if (c.controlMode == controlModeForceTorque) {
    y[1] = c.thrustSi, y[2] = c.torqueX, y[3] = c.torqueY, y[4] = c.torqueZ;
  } else {
    y[1] = c.thrust, y[2] = float(c.roll), y[3] = float(c.pitch), y[4] = float(c.yaw);
  }
}

}  // namespace cf_replay
