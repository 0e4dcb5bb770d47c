#pragma once
// Host side of the firmware replay: file I/O for the format of examples/firmware/replay_format.hpp, the
// cascade's outputs as one record, and the relative difference used to compare float with double.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <bioquad/bioquad.hpp>

#include "replay_format.hpp"

namespace bioquad_replay {

inline constexpr int kPairs = int(sizeof(bioquad::controller_kinds) / sizeof(bioquad::controller_kinds[0]));
inline constexpr int kCompared = kOutputFields - 1;  // every field but the status

inline ReplayHeader make_header(std::uint32_t steps, float dt_s) {
  ReplayHeader h{};
  std::memcpy(h.magic, kMagic, sizeof(kMagic));
  h.version = kVersion;
  h.steps = steps;
  h.pairs = kPairs;
  h.input_fields = kInputFields;
  h.output_fields = kOutputFields;
  h.dt_s = dt_s;
  return h;
}

template <typename T> bool write_file(const std::string& path, const ReplayHeader& h, const std::vector<T>& data) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return false;
  const bool ok =
      std::fwrite(&h, sizeof(h), 1, f) == 1 && std::fwrite(data.data(), sizeof(T), data.size(), f) == data.size();
  return std::fclose(f) == 0 && ok;
}

/// Reads a replay file with `records` x `fields` values of T after the header; empty string on success.
template <typename T>
std::string read_file(const std::string& path, ReplayHeader& h, std::vector<T>& data, bool outputs) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return "cannot open " + path;
  std::string err;
  if (std::fread(&h, sizeof(h), 1, f) != 1 || std::memcmp(h.magic, kMagic, sizeof(kMagic)) != 0 ||
      h.version != kVersion || h.input_fields != kInputFields || h.output_fields != kOutputFields ||
      h.pairs != std::uint32_t(kPairs)) {
    err = path + ": not a replay file of version " + std::to_string(kVersion);
  } else {
    const std::size_t n =
        outputs ? std::size_t(h.pairs) * h.steps * kOutputFields : std::size_t(h.steps) * kInputFields;
    data.resize(n);
    if (std::fread(data.data(), sizeof(T), n, f) != n) err = path + ": truncated";
    else if (std::fgetc(f) != EOF) err = path + ": trailing bytes";
  }
  std::fclose(f);
  return err;
}

/// The inputs of one step, as the firmware sees them (float), in any Scalar.
template <typename Scalar> struct StepInput {
  bioquad::ReferenceSample<Scalar> ref;
  bioquad::PlantState<Scalar> meas;
};

template <typename Scalar> StepInput<Scalar> unpack_input(const float* x) {
  const auto v3 = [&](int i) { return bioquad::Vec3<Scalar>(Scalar(x[i]), Scalar(x[i + 1]), Scalar(x[i + 2])); };
  StepInput<Scalar> s;
  s.ref.p_W = v3(in_ref_p);
  s.ref.v_W = v3(in_ref_v);
  s.ref.a_W = v3(in_ref_a);
  s.ref.psi = Scalar(x[in_ref_psi]);
  s.meas.p_W = v3(in_meas_p);
  s.meas.v_W = v3(in_meas_v);
  s.meas.euler = v3(in_meas_euler);
  s.meas.w_B = v3(in_meas_w);
  return s;
}

template <typename Scalar>
void pack_input(const bioquad::ReferenceSample<Scalar>& ref, const bioquad::PlantState<Scalar>& meas, float* x) {
  const auto put = [&](int i, const bioquad::Vec3<Scalar>& v) {
    for (int j = 0; j < 3; ++j) x[i + j] = float(v[j]);
  };
  put(in_ref_p, ref.p_W);
  put(in_ref_v, ref.v_W);
  put(in_ref_a, ref.a_W);
  x[in_ref_psi] = float(ref.psi);
  put(in_meas_p, meas.p_W);
  put(in_meas_v, meas.v_W);
  put(in_meas_euler, meas.euler);
  put(in_meas_w, meas.w_B);
}

/// The compared outputs of one step (the same fields the firmware writes).
template <typename Scalar, typename Out>
void pack_output(const bioquad::CascadeOutput<Scalar>& o, bioquad::StepResult r, Out* y) {
  for (int i = 0; i < 4; ++i) y[out_rotor + i] = Out(o.mixer.rotor_speed_radps[i]);
  y[out_thrust] = Out(o.command.thrust_N);
  for (int i = 0; i < 3; ++i) y[out_tau + i] = Out(o.command.tau_B[i]);
  for (int i = 0; i < 3; ++i) y[out_v_c + i] = Out(o.position.v_c_W[i]);
  for (int i = 0; i < 3; ++i) y[out_euler_c + i] = Out(o.position.target.euler_c[i]);
  y[out_status] = Out(int(r));
}

/// Which part of the cascade a compared channel comes from.
inline bool is_inner_loop(int channel) { return channel < out_v_c && channel != out_thrust; }  // rotors, torques

/// Physical full scale of each compared channel: rotor speed limit, the thrust and torques at that limit
/// (two rotors at the limit, two stopped, for a torque), 1 m/s for velocity, the 60 deg tilt limit for roll
/// and pitch, pi for yaw.
inline std::array<double, kCompared> full_scale(const bioquad::VehicleParams<double>& v) {
  const double w2 = v.rotor_speed_max_radps * v.rotor_speed_max_radps;
  const double rp = 2 * v.arm_m * v.thrust_coeff * w2, yaw = 2 * v.drag_coeff * w2;
  const double tilt = bioquad::PositionParams<double>{}.max_tilt_rad;
  const double w = v.rotor_speed_max_radps;
  return {w, w, w, w, 4 * v.thrust_coeff * w2, rp, rp, yaw, 1.0, 1.0, 1.0, tilt, tilt, bioquad::pi<double>()};
}

/// How far `test` is from `ref` on one channel over a run:
///   rel       = max_k |test_k - ref_k| / max(range, 1e-3 full scale),  range = max_k ref_k - min_k ref_k
///               (the floor keeps a channel that barely moves from dividing by almost zero)
///   rel_fs    = max_k |test_k - ref_k| / full scale  (for actuator commands: the error against the authority)
///   rel_1ms   = rel of the 10-step (1 ms) moving averages: what remains once step-to-step jitter is averaged
struct ChannelDifference {
  double max_abs = 0, range = 0, scale = 0, rel = 0, rel_fs = 0, rel_1ms = 0;
  long worst_step = -1;
};

/// `ref` and `test` hold `steps` records of kOutputFields starting at the given pointers.
template <typename A, typename B>
std::array<ChannelDifference, kCompared> compare_run(const A* ref, const B* test, long steps) {
  const auto fs = full_scale(bioquad::VehicleParams<double>{});
  constexpr long kAverage = 10;
  std::array<ChannelDifference, kCompared> d{};
  for (int c = 0; c < kCompared; ++c) {
    double lo = HUGE_VAL, hi = -HUGE_VAL, sum_ref = 0, sum_test = 0, max_avg = 0;
    for (long k = 0; k < steps; ++k) {
      const double r = double(ref[k * kOutputFields + c]), t = double(test[k * kOutputFields + c]);
      lo = std::min(lo, r);
      hi = std::max(hi, r);
      const double e = std::abs(t - r);
      if (!(e <= d[c].max_abs)) {  // also catches NaN
        d[c].max_abs = std::isnan(e) ? HUGE_VAL : e;
        d[c].worst_step = k;
      }
      sum_ref += r;
      sum_test += t;
      if (k >= kAverage) {
        sum_ref -= double(ref[(k - kAverage) * kOutputFields + c]);
        sum_test -= double(test[(k - kAverage) * kOutputFields + c]);
      }
      if (k >= kAverage - 1) {
        const double ea = std::abs(sum_test - sum_ref) / kAverage;
        max_avg = std::isnan(ea) ? HUGE_VAL : std::max(max_avg, ea);
      }
    }
    d[c].range = hi - lo;
    d[c].scale = std::max(d[c].range, 1e-3 * fs[c]);
    d[c].rel = d[c].max_abs / d[c].scale;
    d[c].rel_fs = d[c].max_abs / fs[c];
    d[c].rel_1ms = max_avg / d[c].scale;
  }
  return d;
}

}  // namespace bioquad_replay
