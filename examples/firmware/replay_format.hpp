#pragma once
/// @file replay_format.hpp
/// Files exchanged between the host recorder (tests/firmware_qemu/record.cpp), the firmware under QEMU
/// (examples/firmware/main.cpp) and the comparison (tests/firmware_qemu/compare.cpp). Little-endian, no
/// padding surprises: every field is 4 or 8 bytes and the header is 32 bytes.
///
///   inputs.bin        ReplayHeader, then `steps` records of kInputFields float32 (the firmware's inputs)
///   host_outputs.bin  ReplayHeader, then `pairs` x `steps` records of kOutputFields float64
///   fw_outputs.bin    ReplayHeader, then `pairs` x `steps` records of kOutputFields float32
///
/// Pairs are in the order of bioquad::controller_kinds.
#include <cstdint>

namespace bioquad_replay {

inline constexpr char kMagic[8] = {'B', 'Q', 'R', 'E', 'P', 'L', 'A', 'Y'};
inline constexpr std::uint32_t kVersion = 1;

/// One input record: the reference sample and the measured state at one control step.
enum InputField : int {
  in_ref_p = 0,        ///< P_d [m], 3
  in_ref_v = 3,        ///< dP_d [m/s], 3
  in_ref_a = 6,        ///< ddP_d [m/s^2], 3
  in_ref_psi = 9,      ///< psi_d [rad], 1
  in_meas_p = 10,      ///< p_W [m], 3
  in_meas_v = 13,      ///< v_W [m/s], 3
  in_meas_euler = 16,  ///< (phi, theta, psi) [rad], 3
  in_meas_w = 19,      ///< w_B [rad/s], 3
  kInputFields = 22,
};

/// One output record: what the cascade commands at one control step.
enum OutputField : int {
  out_rotor = 0,     ///< w_1..w_4 [rad/s], 4
  out_thrust = 4,    ///< commanded collective thrust T_K [N], 1
  out_tau = 5,       ///< commanded torque tau_B [N m], 3
  out_v_c = 8,       ///< velocity command u_p = V_d [m/s], 3
  out_euler_c = 11,  ///< angle command (phi_c, theta_c, psi_c) [rad], 3: the last signal before the rate loop
  out_status = 14,   ///< int(bioquad::StepResult), 0 = ok
  kOutputFields = 15,
};

inline constexpr const char* kOutputNames[kOutputFields] = {"w1",    "w2",    "w3",      "w4",    "thrust",
                                                            "tau_x", "tau_y", "tau_z",   "v_c_x", "v_c_y",
                                                            "v_c_z", "phi_c", "theta_c", "psi_c", "status"};

struct ReplayHeader {
  char magic[8];
  std::uint32_t version;
  std::uint32_t steps;          ///< control steps per pair
  std::uint32_t pairs;          ///< 6
  std::uint32_t input_fields;   ///< kInputFields
  std::uint32_t output_fields;  ///< kOutputFields
  float dt_s;                   ///< control period [s] (1 / paper_preset().control_rate_hz)
};
static_assert(sizeof(ReplayHeader) == 32, "ReplayHeader must have no padding");

}  // namespace bioquad_replay
