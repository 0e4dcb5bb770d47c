#pragma once
/// @file flight.hpp
/// Inputs for the micro-benchmarks and the profile driver, recorded from a closed-loop flight, so the
/// branches (saturation, sign laws, the filters' rectifiers) take the paths they take in flight:
///   - the `paper` preset (10 kHz) for the pairs with a literal [P] rate law, the `firmware` preset (1 kHz)
///     for the others (*-fbsmc, lee, px4, *-lee; the literal rate laws are unstable at 1 kHz,
///     docs/paper-notes.md C11);
///   - the undisturbed helix of [P] Sec. 4.1 flown with bioquad::rk4_step from [P]'s start point, recorded
///     over the window_steps samples from t = window_start_s (tracking, past the initial transient).
/// Float replays use the same recorded inputs rounded to float (like the firmware replay).
#include <bioquad/bioquad.hpp>

#include <cmath>
#include <cstddef>
#include <deque>
#include <vector>

namespace bioquad_bench {
using namespace bioquad;

constexpr double window_start_s = 10.0;
constexpr std::size_t window_steps = 4096;

/// One control sample of a recorded closed-loop flight.
struct Record {
  ReferenceSample<double> ref;
  PlantState<double> state;
  CascadeOutput<double> out;  ///< what the controller answered (its command, rotor speeds, ...)
};

struct Flight {
  ControllerKind kind;
  Preset<double> preset;
  std::vector<Record> samples;
};

inline Flight fly(ControllerKind kind) {
  // [P]'s literal rate laws need 10 kHz (C11); every other pair flies at the firmware rate
  const bool firmware_rate =
      kind.attitude != AttitudeLaw::euler_angle_loop || kind.rate == RateLaw::bio_sliding_mode_firmware;
  Flight f{kind, firmware_rate ? firmware_preset<double>() : paper_preset<double>(), {}};
  const double dt = 1.0 / f.preset.control_rate_hz;
  Controller<double> ctl(kind, f.preset.controller);
  const RotorAllocation<double> plant_mixer = RotorAllocation<double>::make(f.preset.vehicle);
  const Helix<double> helix;
  PlantState<double> x;
  x.p_W = {0, 0, -8};  // [P] Sec. 4.1
  const long long first = std::llround(window_start_s * f.preset.control_rate_hz);
  f.samples.reserve(window_steps);
  for (long long k = 0; k < first + static_cast<long long>(window_steps); ++k) {
    const double t = double(k) * dt;
    const ReferenceSample<double> ref = helix.sample(t);
    if (ctl.update(ref, x, dt) != StepResult::ok) break;  // leaves a short window; the benchmark reports it
    if (k >= first) f.samples.push_back({ref, x, ctl.output()});
    PlantInput<double> u;
    u.rotor_speed_radps = ctl.output().mixer.rotor_speed_radps;
    x = rk4_step(f.preset.vehicle, plant_mixer, x, u, dt);
  }
  return f;
}

inline const Flight& flight(ControllerKind kind) {
  static std::deque<Flight> cache;  // references stay valid as it grows
  for (const Flight& f : cache)
    if (f.kind == kind) return f;
  cache.push_back(fly(kind));
  return cache.back();
}

template <typename S> ReferenceSample<S> cast(const ReferenceSample<double>& r) {
  ReferenceSample<S> o;
  o.p_W = r.p_W.cast<S>();
  o.v_W = r.v_W.cast<S>();
  o.a_W = r.a_W.cast<S>();
  o.psi = S(r.psi);
  return o;
}
template <typename S> PlantState<S> cast(const PlantState<double>& x) {
  return {x.p_W.cast<S>(), x.v_W.cast<S>(), x.euler.cast<S>(), x.w_B.cast<S>()};
}
template <typename S> VehicleParams<S> cast(const VehicleParams<double>& v) { return v.template cast<S>(); }
template <typename S> ShuntingParams<S> cast(const ShuntingParams<double>& p) {
  return {p.A.cast<S>(), p.B.cast<S>(), p.D.cast<S>()};
}

template <typename S> struct Params;
template <> struct Params<double> {
  static ControllerParams<double> controller(const Preset<double>& p) { return p.controller; }
};
template <> struct Params<float> {
  // The presets are templates: take the float instance of the same preset (the same literals, rounded).
  static ControllerParams<float> controller(const Preset<double>& p) {
    return p.control_rate_hz == firmware_preset<double>().control_rate_hz ? firmware_preset<float>().controller
                                                                          : paper_preset<float>().controller;
  }
};

}  // namespace bioquad_bench
