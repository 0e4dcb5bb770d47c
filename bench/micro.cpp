// bioquad_bench_micro: Google Benchmark suite for the header-only library (issue 6, docs/benchmarks.md).
//
// Every benchmark replays inputs recorded from a closed-loop flight (flight.hpp).
#include "flight.hpp"

#include <benchmark/benchmark.h>

#include <string>

namespace {

using namespace bioquad;
using namespace bioquad_bench;

// ---------------------------------------------------------------------------------------------------
// The full cascade step, each pair, float and double: position law -> angle loop -> rate law -> mixer.
// ---------------------------------------------------------------------------------------------------
template <typename S> void BM_cascade_step(benchmark::State& state, ControllerKind kind) {
  const Flight& f = flight(kind);
  if (f.samples.size() < window_steps) {
    state.SkipWithError("the recording flight failed");
    return;
  }
  const S dt = S(1.0 / f.preset.control_rate_hz);
  std::vector<ReferenceSample<S>> refs;
  std::vector<PlantState<S>> states;
  for (const Record& r : f.samples) {
    refs.push_back(cast<S>(r.ref));
    states.push_back(cast<S>(r.state));
  }
  Controller<S> ctl(kind, Params<S>::controller(f.preset));
  std::size_t i = 0;
  long long rejected = 0;
  for (auto _ : state) {
    if (ctl.update(refs[i], states[i], dt) != StepResult::ok) ++rejected;
    benchmark::DoNotOptimize(ctl.output().mixer.rotor_speed_radps.data());
    if (++i == refs.size()) {
      i = 0;
      ctl.reset();  // the replay restarts: start from rest like the recording did (once per 4096 steps)
    }
  }
  state.counters["rejected"] = double(rejected);
  state.counters["control_rate_hz"] = f.preset.control_rate_hz;
}

// ---------------------------------------------------------------------------------------------------
// The firmware-rate pairs with the position loop slower than the rate loop (LoopDivisors): the mean cost
// of a control step when the position loop runs every `position` steps (1 kHz / position).
// ---------------------------------------------------------------------------------------------------
template <typename S> void BM_cascade_step_loops(benchmark::State& state, ControllerKind kind, LoopDivisors loops) {
  const Flight& f = flight(kind);
  if (f.samples.size() < window_steps) {
    state.SkipWithError("the recording flight failed");
    return;
  }
  const S dt = S(1.0 / f.preset.control_rate_hz);
  std::vector<ReferenceSample<S>> refs;
  std::vector<PlantState<S>> states;
  for (const Record& r : f.samples) {
    refs.push_back(cast<S>(r.ref));
    states.push_back(cast<S>(r.state));
  }
  ControllerParams<S> prm = Params<S>::controller(f.preset);
  prm.loops = loops;
  Controller<S> ctl(kind, prm);
  std::size_t i = 0;
  long long rejected = 0;
  for (auto _ : state) {
    if (ctl.update(refs[i], states[i], dt) != StepResult::ok) ++rejected;
    benchmark::DoNotOptimize(ctl.output().mixer.rotor_speed_radps.data());
    if (++i == refs.size()) {
      i = 0;
      ctl.reset();
    }
  }
  state.counters["rejected"] = double(rejected);
  state.counters["position_rate_hz"] = f.preset.control_rate_hz / loops.position;
}

// ---------------------------------------------------------------------------------------------------
// The stages of bb-bsmc on their own (where a cascade step goes).
// ---------------------------------------------------------------------------------------------------
template <typename S> void BM_position_step(benchmark::State& state) {
  const ControllerKind kind{PositionLaw::bio_backstepping, RateLaw::bio_sliding_mode};
  const Flight& f = flight(kind);
  const ControllerParams<S> prm = Params<S>::controller(f.preset);
  const S dt = S(1.0 / f.preset.control_rate_hz);
  std::vector<ReferenceSample<S>> refs;
  std::vector<PlantState<S>> states;
  for (const Record& r : f.samples) {
    refs.push_back(cast<S>(r.ref));
    states.push_back(cast<S>(r.state));
  }
  PositionState<S> st;
  PositionOutput<S> out;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        position_step(kind.position, prm.position, prm.model, st, refs[i], states[i].p_W, states[i].v_W, dt, out));
    benchmark::DoNotOptimize(out.target.euler_c.data());
    if (++i == refs.size()) i = 0;
  }
}

template <typename S> void BM_angle_step(benchmark::State& state) {
  const ControllerKind kind{PositionLaw::bio_backstepping, RateLaw::bio_sliding_mode};
  const Flight& f = flight(kind);
  const ControllerParams<S> prm = Params<S>::controller(f.preset);
  const S dt = S(1.0 / f.preset.control_rate_hz);
  std::vector<Vec3<S>> commands, angles;
  for (const Record& r : f.samples) {
    commands.push_back(r.out.position.target.euler_c.cast<S>());
    angles.push_back(r.state.euler.cast<S>());
  }
  AngleState<S> st;
  std::size_t i = 0;
  for (auto _ : state) {
    Vec3<S> w_c = angle_step(prm.angle, st, commands[i], angles[i], dt);
    benchmark::DoNotOptimize(w_c.data());
    if (++i == commands.size()) i = 0;
  }
}

template <typename S> void BM_rate_step(benchmark::State& state, RateLaw law) {
  const ControllerKind kind{PositionLaw::bio_backstepping, law};
  const Flight& f = flight(kind);
  const ControllerParams<S> prm = Params<S>::controller(f.preset);
  const S dt = S(1.0 / f.preset.control_rate_hz);
  std::vector<Vec3<S>> w_c, w;
  for (const Record& r : f.samples) {
    w_c.push_back(r.out.w_c_B.cast<S>());
    w.push_back(r.state.w_B.cast<S>());
  }
  RateState<S> st;
  RateOutput<S> out;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(rate_step(law, prm.rate, prm.model, st, w_c[i], w[i], dt, out));
    benchmark::DoNotOptimize(out.tau_B.data());
    if (++i == w_c.size()) i = 0;
  }
}

// ---------------------------------------------------------------------------------------------------
// Building blocks: the shunting step ([P] Eq. (8)), the plant derivative ([P] Eq. (1)-(4)), the mixer.
// ---------------------------------------------------------------------------------------------------
template <typename S> void BM_shunting_step(benchmark::State& state) {
  const Flight& f = flight({PositionLaw::bio_backstepping, RateLaw::bio_sliding_mode});
  const ShuntingParams<S> prm = cast<S>(f.preset.controller.position.position_filter);
  const S dt = S(1.0 / f.preset.control_rate_hz);
  std::vector<Vec3<S>> inputs;
  for (const Record& r : f.samples) inputs.push_back(r.out.position.e_P.cast<S>());
  ShuntingState<S> st;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(shunting_step(prm, st, inputs[i], dt));
    benchmark::DoNotOptimize(st.E.data());
    if (++i == inputs.size()) i = 0;
  }
}

template <typename S> void BM_plant_derivative(benchmark::State& state) {
  const Flight& f = flight({PositionLaw::bio_backstepping, RateLaw::bio_sliding_mode});
  const VehicleParams<S> v = cast<S>(f.preset.vehicle);
  const RotorAllocation<S> mixer = RotorAllocation<S>::make(v);
  std::vector<PlantState<S>> states;
  std::vector<PlantInput<S>> inputs;
  for (const Record& r : f.samples) {
    states.push_back(cast<S>(r.state));
    PlantInput<S> u;
    u.rotor_speed_radps = r.out.mixer.rotor_speed_radps.cast<S>();
    u.dv_W = Vec3<S>(S(0.2), S(0.2), S(0.15));
    inputs.push_back(u);
  }
  std::size_t i = 0;
  for (auto _ : state) {
    PlantState<S> dx = derivative(v, mixer, states[i], inputs[i]);
    benchmark::DoNotOptimize(dx.w_B.data());
    if (++i == states.size()) i = 0;
  }
}

template <typename S> void BM_mixer_mix(benchmark::State& state) {
  const Flight& f = flight({PositionLaw::bio_backstepping, RateLaw::bio_sliding_mode});
  const RotorAllocation<S> mixer = RotorAllocation<S>::make(cast<S>(f.preset.controller.model));
  std::vector<Wrench<S>> commands;
  for (const Record& r : f.samples) commands.push_back({S(r.out.command.thrust_N), r.out.command.tau_B.cast<S>()});
  std::size_t i = 0;
  for (auto _ : state) {
    MixerOutput<S> out = mix(mixer, commands[i]);
    benchmark::DoNotOptimize(out.rotor_speed_radps.data());
    if (++i == commands.size()) i = 0;
  }
}

/// The mixer's commands saturate: every command is scaled past the rotor limits (the policy's slow path).
template <typename S> void BM_mixer_mix_saturated(benchmark::State& state) {
  const Flight& f = flight({PositionLaw::bio_backstepping, RateLaw::bio_sliding_mode});
  const RotorAllocation<S> mixer = RotorAllocation<S>::make(cast<S>(f.preset.controller.model));
  std::vector<Wrench<S>> commands;
  for (const Record& r : f.samples)
    commands.push_back(
        {S(3 * r.out.command.thrust_N), (r.out.command.tau_B * 50 + Vec3<double>(0.5, -0.3, 0.1)).cast<S>()});
  std::size_t i = 0;
  for (auto _ : state) {
    MixerOutput<S> out = mix(mixer, commands[i]);
    benchmark::DoNotOptimize(out.rotor_speed_radps.data());
    if (++i == commands.size()) i = 0;
  }
}

template <typename S> void BM_mixer_wrench(benchmark::State& state) {
  const Flight& f = flight({PositionLaw::bio_backstepping, RateLaw::bio_sliding_mode});
  const RotorAllocation<S> mixer = RotorAllocation<S>::make(cast<S>(f.preset.vehicle));
  std::vector<Vec4<S>> speeds;
  for (const Record& r : f.samples) speeds.push_back(r.out.mixer.rotor_speed_radps.cast<S>());
  std::size_t i = 0;
  for (auto _ : state) {
    Wrench<S> w = mixer.wrench(speeds[i]);
    benchmark::DoNotOptimize(w.tau_B.data());
    if (++i == speeds.size()) i = 0;
  }
}

void register_all() {
  for (const NamedControllerKind& k : controller_kinds) {
    benchmark::RegisterBenchmark((std::string("cascade_step/double/") + k.name).c_str(), BM_cascade_step<double>,
                                 k.kind);
    benchmark::RegisterBenchmark((std::string("cascade_step/float/") + k.name).c_str(), BM_cascade_step<float>, k.kind);
  }
  for (const char* name : {"bb-fbsmc", "bbi-fbsmc", "lee", "px4", "bbi-lee"}) {
    ControllerKind kind;
    if (!parse_controller_kind(name, kind)) continue;
    for (unsigned position : {1u, 4u, 10u}) {
      const std::string suffix = std::string(name) + "/position_every_" + std::to_string(position);
      benchmark::RegisterBenchmark(("cascade_step_loops/double/" + suffix).c_str(), BM_cascade_step_loops<double>, kind,
                                   LoopDivisors{position, 1});
      benchmark::RegisterBenchmark(("cascade_step_loops/float/" + suffix).c_str(), BM_cascade_step_loops<float>, kind,
                                   LoopDivisors{position, 1});
    }
  }
  benchmark::RegisterBenchmark("stage/position_step/double/bb", BM_position_step<double>);
  benchmark::RegisterBenchmark("stage/position_step/float/bb", BM_position_step<float>);
  benchmark::RegisterBenchmark("stage/angle_step/double", BM_angle_step<double>);
  benchmark::RegisterBenchmark("stage/angle_step/float", BM_angle_step<float>);
  benchmark::RegisterBenchmark("stage/rate_step/double/bsmc", BM_rate_step<double>, RateLaw::bio_sliding_mode);
  benchmark::RegisterBenchmark("stage/rate_step/float/bsmc", BM_rate_step<float>, RateLaw::bio_sliding_mode);
  benchmark::RegisterBenchmark("shunting_step/double", BM_shunting_step<double>);
  benchmark::RegisterBenchmark("shunting_step/float", BM_shunting_step<float>);
  benchmark::RegisterBenchmark("plant_derivative/double", BM_plant_derivative<double>);
  benchmark::RegisterBenchmark("plant_derivative/float", BM_plant_derivative<float>);
  benchmark::RegisterBenchmark("mixer_mix/double", BM_mixer_mix<double>);
  benchmark::RegisterBenchmark("mixer_mix/float", BM_mixer_mix<float>);
  benchmark::RegisterBenchmark("mixer_mix_saturated/double", BM_mixer_mix_saturated<double>);
  benchmark::RegisterBenchmark("mixer_wrench/double", BM_mixer_wrench<double>);
  benchmark::RegisterBenchmark("mixer_wrench/float", BM_mixer_wrench<float>);
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
