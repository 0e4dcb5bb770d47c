// bioquad on a Cortex-M4F: replays a closed-loop sequence recorded on the host (tests/firmware_qemu/record.cpp)
// through every controller pair in float, writes the outputs for the comparison with the host's double
// outputs, and measures the cost of one control step (SysTick under QEMU -icount: instructions, see
// systick.hpp) and the stack the step needs (stack painting). Inputs and outputs go through semihosting.
//
//   qemu-system-arm -M mps2-an386 -nographic -icount shift=0 -kernel bioquad_firmware.elf
//     -semihosting-config enable=on,target=native,arg=bioquad_firmware,arg=inputs.bin,arg=fw_outputs.bin
#include <cmath>
#include <cstdint>
#include <cstring>

#include "controller_step.hpp"
#include "replay_format.hpp"
#include "semihosting.hpp"
#include "systick.hpp"

extern "C" std::uint32_t __stack_limit;

namespace {

using namespace bioquad;
using namespace bioquad_replay;
namespace sh = semihosting;

constexpr std::uint32_t kBlockSteps = 50;  // records moved per semihosting call
constexpr std::uint32_t kStackPaint = 0xA5A5A5A5u;

float g_inputs[kBlockSteps][kInputFields];
float g_outputs[kBlockSteps][kOutputFields];
Controller<float> g_controller;

void print_line(const char* key, std::int64_t value) {
  sh::print(key);
  sh::print(value);
  sh::print("\n");
}

std::uint32_t* stack_pointer() {
  std::uint32_t* sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  return sp;
}

// Fill the unused stack below the caller's frame (minus a margin for this function) with a pattern.
[[gnu::noinline]] void paint_stack() {
  for (std::uint32_t* p = &__stack_limit; p < stack_pointer() - 16; ++p) *p = kStackPaint;
}
// Bytes of stack ever used below `top`: the lowest word that lost the pattern.
std::uint32_t stack_used_below(const std::uint32_t* top) {
  const std::uint32_t* p = &__stack_limit;
  while (p < top && *p == kStackPaint) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(top) - reinterpret_cast<std::uintptr_t>(p));
}

// Instructions per SysTick tick: a loop of exactly 1 + 2 n instructions (MOV once, then n x SUBS + BNE).
std::uint32_t calibrate_milli_instructions_per_tick() {
  constexpr std::uint32_t n = 200000;
  const std::uint32_t t0 = systick::now();
  asm volatile(
      "mov r0, %0\n"
      "1: subs r0, r0, #1\n"
      "bne 1b\n"
      :
      : "r"(n)
      : "r0", "cc");
  const std::uint32_t ticks = systick::elapsed(t0, systick::now());
  if (ticks == 0) return 0;
  return static_cast<std::uint32_t>((std::uint64_t(1 + 2 * n) * 1000u + ticks / 2) / ticks);
}

// Ticks of an empty timed window (the two SysTick reads), averaged x1000.
std::uint32_t overhead_milli_ticks() {
  std::uint64_t total = 0;
  constexpr std::uint32_t n = 1000;
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t t0 = systick::now();
    asm volatile("" ::: "memory");
    total += systick::elapsed(t0, systick::now());
  }
  return static_cast<std::uint32_t>(total * 1000u / n);
}

// Instructions per call of each libm function the cascade calls, on arguments typical of the replay
// (the per-step breakdown in docs/firmware.md multiplies these by the calls per step).
volatile float g_x = 0.05f, g_y = 9.7f, g_r;
template <typename F> void time_libm(const char* name, F f, std::uint32_t milli_ipt) {
  constexpr std::uint32_t n = 200;
  const std::uint32_t t0 = systick::now();
  for (std::uint32_t i = 0; i < n; ++i) g_r = f(g_x, g_y);
  const std::uint32_t ticks = systick::elapsed(t0, systick::now());
  // Loop overhead (two volatile loads, a store, the counter): measured with an identity "function".
  static std::uint32_t base = 0;
  const std::uint32_t milli = static_cast<std::uint32_t>(std::uint64_t(ticks) * milli_ipt / n);
  if (name == nullptr) {
    base = milli;
    return;
  }
  sh::print("libm ");
  sh::print(name);
  sh::print(" milli_instructions_per_call ");
  sh::print(std::int64_t(milli) - std::int64_t(base));
  sh::print("\n");
}

void libm_costs(std::uint32_t milli_ipt) {
  time_libm(
      nullptr, [](float x, float) { return x; }, milli_ipt);
  time_libm(
      "sinf", [](float x, float) { return std::sin(x); }, milli_ipt);
  time_libm(
      "cosf", [](float x, float) { return std::cos(x); }, milli_ipt);
  time_libm(
      "tanf", [](float x, float) { return std::tan(x * 20.94f); }, milli_ipt);
  time_libm(
      "atan2f", [](float x, float y) { return std::atan2(x, y); }, milli_ipt);
  time_libm(
      "sqrtf", [](float, float y) { return std::sqrt(y); }, milli_ipt);
  time_libm(
      "expm1f", [](float x, float) { return std::expm1(-x * 1e-3f); }, milli_ipt);
  time_libm(
      "fmodf", [](float x, float) { return std::fmod(x + 3.14159265f, 6.28318531f); }, milli_ipt);
  // bioquad's own (include/bioquad/elementary.hpp), which the cascade calls instead: sin and cos together on
  // the kernel's interval and past pi/4 (the reduction; both results used, plus one addition), atan2 at a
  // small tilt, the shunting factor's phi1
  time_libm(
      "elementary::sincos",
      [](float x, float) {
        const bioquad::SinCos<float> r = bioquad::elementary::sincos(x);
        return r.sin + r.cos;
      },
      milli_ipt);
  time_libm(
      "elementary::sincos_reduced",
      [](float x, float y) {
        const bioquad::SinCos<float> r = bioquad::elementary::sincos(x + y);
        return r.sin + r.cos;
      },
      milli_ipt);
  time_libm(
      "elementary::atan2", [](float x, float y) { return bioquad::elementary::atan2(x, y); }, milli_ipt);
  time_libm(
      "elementary::phi1", [](float x, float) { return bioquad::elementary::phi1(-x * 0.1f); }, milli_ipt);
}

bool parse_args(char* cmdline, const char*& in_path, const char*& out_path) {
  const char* args[4] = {};
  int argc = 0;
  for (char* p = cmdline; *p != '\0' && argc < 4;) {
    while (*p == ' ') *p++ = '\0';
    if (*p == '\0') break;
    args[argc++] = p;
    while (*p != '\0' && *p != ' ') ++p;
  }
  if (argc < 3) return false;
  in_path = args[1];
  out_path = args[2];
  return true;
}

struct PairCost {
  std::uint64_t ticks = 0;
  std::uint32_t min_ticks = 0xFFFFFFFFu, max_ticks = 0;
  std::uint32_t rejected = 0;
  std::uint32_t stack_bytes = 0;
  std::uint32_t mismatches = 0;  ///< steps whose outputs differ from the run-time controller's (FixedPair)
};

bool same_bits(const CascadeOutput<float>& a, const CascadeOutput<float>& b) {
  return std::memcmp(a.mixer.rotor_speed_radps.data(), b.mixer.rotor_speed_radps.data(), 4 * sizeof(float)) == 0 &&
         std::memcmp(a.command.tau_B.data(), b.command.tau_B.data(), 3 * sizeof(float)) == 0 &&
         std::memcmp(&a.command.thrust_N, &b.command.thrust_N, sizeof(float)) == 0 &&
         std::memcmp(a.position.v_c_W.data(), b.position.v_c_W.data(), 3 * sizeof(float)) == 0;
}

// Replays the inputs through `controller` at step `dt_s` (already set up and reset); writes its outputs
// unless out < 0. With a `twin` (the run-time controller of the same pair), steps it too, untimed, and
// counts the steps whose outputs differ.
template <typename Ctl>
bool replay(Ctl& controller, float dt_s, int in, int out, const ReplayHeader& header, PairCost& cost,
            Controller<float>* twin) {
  std::uint32_t* const frame = stack_pointer();
  for (std::uint32_t done = 0; done < header.steps;) {
    const std::uint32_t n = header.steps - done < kBlockSteps ? header.steps - done : kBlockSteps;
    const long want = static_cast<long>(n * sizeof(g_inputs[0]));
    if (sh::read(in, g_inputs, static_cast<std::size_t>(want)) != want) return false;
    paint_stack();
    for (std::uint32_t k = 0; k < n; ++k) {
      const float* x = g_inputs[k];
      ReferenceSample<float> ref;
      ref.p_W = {x[in_ref_p], x[in_ref_p + 1], x[in_ref_p + 2]};
      ref.v_W = {x[in_ref_v], x[in_ref_v + 1], x[in_ref_v + 2]};
      ref.a_W = {x[in_ref_a], x[in_ref_a + 1], x[in_ref_a + 2]};
      ref.psi = x[in_ref_psi];
      PlantState<float> meas;
      meas.p_W = {x[in_meas_p], x[in_meas_p + 1], x[in_meas_p + 2]};
      meas.v_W = {x[in_meas_v], x[in_meas_v + 1], x[in_meas_v + 2]};
      meas.euler = {x[in_meas_euler], x[in_meas_euler + 1], x[in_meas_euler + 2]};
      meas.w_B = {x[in_meas_w], x[in_meas_w + 1], x[in_meas_w + 2]};

      asm volatile("" ::: "memory");
      const std::uint32_t t0 = systick::now();
      const StepResult r = firmware::control_step(controller, ref, meas, dt_s);
      const std::uint32_t t1 = systick::now();
      asm volatile("" ::: "memory");

      const std::uint32_t ticks = systick::elapsed(t0, t1);
      cost.ticks += ticks;
      cost.min_ticks = ticks < cost.min_ticks ? ticks : cost.min_ticks;
      cost.max_ticks = ticks > cost.max_ticks ? ticks : cost.max_ticks;
      if (r != StepResult::ok) ++cost.rejected;
      if (twin != nullptr) {
        const StepResult r_twin = twin->update(ref, meas, dt_s);
        if (r_twin != r || !same_bits(controller.output(), twin->output())) ++cost.mismatches;
      }

      // On a rejected step the controller keeps its last output: that is what a firmware would apply.
      const CascadeOutput<float>& o = controller.output();
      float* y = g_outputs[k];
      for (int i = 0; i < 4; ++i) y[out_rotor + i] = o.mixer.rotor_speed_radps[i];
      y[out_thrust] = o.command.thrust_N;
      for (int i = 0; i < 3; ++i) y[out_tau + i] = o.command.tau_B[i];
      for (int i = 0; i < 3; ++i) y[out_v_c + i] = o.position.v_c_W[i];
      for (int i = 0; i < 3; ++i) y[out_euler_c + i] = o.position.target.euler_c[i];
      y[out_status] = static_cast<float>(static_cast<int>(r));
    }
    const std::uint32_t used = stack_used_below(frame);
    cost.stack_bytes = used > cost.stack_bytes ? used : cost.stack_bytes;
    if (out >= 0 && !sh::write(out, g_outputs, n * sizeof(g_outputs[0]))) return false;
    done += n;
  }
  return true;
}

// Replays the inputs through one pair of the run-time controller with `params` at step `dt_s`.
bool replay_pair(const NamedControllerKind& named, const ControllerParams<float>& params, float dt_s, int in, int out,
                 const ReplayHeader& header, PairCost& cost) {
  g_controller.set_kind(named.kind);
  g_controller.set_params(params);
  g_controller.reset();  // as on arming: every filter, integral and difference memory at zero
  return replay(g_controller, dt_s, in, out, header, cost, nullptr);
}

void print_cost(const char* what, const char* name, const PairCost& cost, std::uint32_t steps, std::uint32_t overhead,
                std::uint32_t milli_ipt) {
  // instructions = (ticks - overhead) * instructions per tick; printed x1000 to keep integers.
  const std::int64_t net_milli_ticks = std::int64_t(cost.ticks) * 1000 - std::int64_t(overhead) * steps;
  sh::print(what);
  sh::print(" ");
  sh::print(name);
  sh::print(" steps ");
  sh::print(std::int64_t(steps));
  sh::print(" rejected ");
  sh::print(std::int64_t(cost.rejected));
  sh::print(" milli_instructions_per_step ");
  sh::print(net_milli_ticks * milli_ipt / 1000 / steps);
  sh::print(" min_ticks ");
  sh::print(std::int64_t(cost.min_ticks));
  sh::print(" max_ticks ");
  sh::print(std::int64_t(cost.max_ticks));
  sh::print(" stack_bytes ");
  sh::print(std::int64_t(cost.stack_bytes));
}

// [P]'s pairs as FixedPair (what a firmware flies), in static storage like g_controller.
template <PositionLaw P, RateLaw R> FixedPair<float, P, R> g_pair_controller;

// One FixedPair replay, timed (its cost and stack alone), then a second replay with the run-time
// controller of the same pair stepped beside it, untimed, to compare their outputs at every step.
template <PositionLaw P, RateLaw R>
bool replay_fixed(const char* name, const char* in_path, const ControllerParams<float>& params,
                  const ReplayHeader& header, std::uint32_t overhead, std::uint32_t milli_ipt) {
  FixedPair<float, P, R>& fixed = g_pair_controller<P, R>;
  PairCost cost, compared;
  for (Controller<float>* twin : {static_cast<Controller<float>*>(nullptr), &g_controller}) {
    fixed.set_params(params);
    fixed.reset();
    g_controller.set_kind(kind_of<FixedPair<float, P, R>>());
    g_controller.set_params(params);
    g_controller.reset();
    const int in = sh::open(in_path, false);
    ReplayHeader skip;
    if (in < 0 || sh::read(in, &skip, sizeof(skip)) != long(sizeof(skip))) return false;
    const bool read = replay(fixed, header.dt_s, in, -1, header, twin == nullptr ? cost : compared, twin);
    sh::close(in);
    if (!read) return false;
  }
  cost.mismatches = compared.mismatches;
  print_cost("fixed", name, cost, header.steps, overhead, milli_ipt);
  sh::print(" mismatches ");
  sh::print(std::int64_t(cost.mismatches));
  sh::print("\n");
  return cost.rejected == 0 && cost.mismatches == 0;
}

}  // namespace

int main() {
  static char cmdline[256];
  const char* in_path = nullptr;
  const char* out_path = nullptr;
  if (!sh::command_line(cmdline, sizeof(cmdline)) || !parse_args(cmdline, in_path, out_path)) {
    sh::print("firmware: usage (semihosting args): bioquad_firmware <inputs.bin> <fw_outputs.bin>\n");
    return 1;
  }
  const int in = sh::open(in_path, false);
  if (in < 0) {
    sh::print("firmware: cannot open the inputs\n");
    return 1;
  }
  ReplayHeader header;
  if (sh::read(in, &header, sizeof(header)) != long(sizeof(header)) ||
      std::memcmp(header.magic, kMagic, sizeof(kMagic)) != 0 || header.version != kVersion ||
      header.input_fields != kInputFields || header.output_fields != kOutputFields ||
      header.pairs != sizeof(controller_kinds) / sizeof(controller_kinds[0])) {
    sh::print("firmware: the inputs are not a bioquad replay file of this version\n");
    return 1;
  }
  const long expected = long(sizeof(header)) + long(header.steps) * long(sizeof(g_inputs[0]));
  if (sh::file_length(in) != expected) {
    sh::print("firmware: the inputs file has the wrong length\n");
    return 1;
  }
  const int out = sh::open(out_path, true);
  if (out < 0 || !sh::write(out, &header, sizeof(header))) {
    sh::print("firmware: cannot write the outputs\n");
    return 1;
  }

  systick::start();
  const std::uint32_t milli_ipt = calibrate_milli_instructions_per_tick();
  const std::uint32_t overhead = overhead_milli_ticks();
  print_line("calibration_milli_instructions_per_tick ", milli_ipt);
  print_line("calibration_timer_overhead_milli_ticks ", overhead);
  print_line("sizeof_controller_bytes ", sizeof(Controller<float>));
  print_line("sizeof_cascade_state_bytes ", sizeof(Controller<float>) - sizeof(ControllerParams<float>));
  print_line("sizeof_cascade_output_bytes ", sizeof(CascadeOutput<float>));
  print_line("sizeof_controller_params_bytes ", sizeof(ControllerParams<float>));
  print_line("sizeof_allocation_bytes ", sizeof(RotorAllocation<float>));
  print_line("sizeof_flight_controller_bytes ", sizeof(firmware::FlightController));
  print_line("sizeof_pair_state_bytes ", sizeof(firmware::FlightController::State));
  print_line("sizeof_pair_params_bytes ", sizeof(firmware::FlightController::Params));
  libm_costs(milli_ipt);

  sh::close(in);

  const Preset<float> preset = paper_preset<float>();
  bool ok = true;
  for (const NamedControllerKind& named : controller_kinds) {
    // Every pair replays the same inputs from the start of the file.
    const int pair_in = sh::open(in_path, false);
    ReplayHeader skip;
    if (pair_in < 0 || sh::read(pair_in, &skip, sizeof(skip)) != long(sizeof(skip))) return 1;
    PairCost cost;
    if (!replay_pair(named, preset.controller, header.dt_s, pair_in, out, header, cost)) {
      sh::print("firmware: I/O error during the replay\n");
      return 1;
    }
    print_cost("pair", named.name, cost, header.steps, overhead, milli_ipt);
    sh::print("\n");
    ok = ok && cost.rejected == 0;
    sh::close(pair_in);
  }
  sh::close(out);

  // [P]'s pairs as compile-time FixedPairs (the firmware's type): the cost of a step, and the same
  // outputs as the run-time controller's at every step.
  using PL = PositionLaw;
  using RL = RateLaw;
  ok = replay_fixed<PL::conventional_backstepping, RL::sliding_mode_sign>("cb-smc", in_path, preset.controller, header,
                                                                          overhead, milli_ipt) &&
       ok;
  ok = replay_fixed<PL::conventional_backstepping, RL::sliding_mode_saturation>("cb-sat", in_path, preset.controller,
                                                                                header, overhead, milli_ipt) &&
       ok;
  ok = replay_fixed<PL::conventional_backstepping, RL::bio_sliding_mode>("cb-bsmc", in_path, preset.controller, header,
                                                                         overhead, milli_ipt) &&
       ok;
  ok = replay_fixed<PL::bio_backstepping, RL::sliding_mode_sign>("bb-smc", in_path, preset.controller, header, overhead,
                                                                 milli_ipt) &&
       ok;
  ok = replay_fixed<PL::bio_backstepping, RL::sliding_mode_saturation>("bb-sat", in_path, preset.controller, header,
                                                                       overhead, milli_ipt) &&
       ok;
  ok = replay_fixed<PL::bio_backstepping, RL::bio_sliding_mode>("bb-bsmc", in_path, preset.controller, header, overhead,
                                                                milli_ipt) &&
       ok;
  ok = replay_fixed<PL::conventional_backstepping, RL::bio_sliding_mode_firmware>(
           "cb-fbsmc", in_path, preset.controller, header, overhead, milli_ipt) &&
       ok;
  ok = replay_fixed<PL::bio_backstepping, RL::bio_sliding_mode_firmware>("bb-fbsmc", in_path, preset.controller, header,
                                                                         overhead, milli_ipt) &&
       ok;

  // Loops at their own rates (issue 12): the firmware preset's 1 kHz rate loop with the position loop every
  // 1, 4 and 10 steps (1 kHz, 250 Hz, 100 Hz), on the same inputs stepped at 1 ms; cost only, no outputs.
  const Preset<float> firmware = firmware_preset<float>();
  const float firmware_dt_s = 1.0f / firmware.control_rate_hz;
  for (const char* name : {"bb-fbsmc", "bbi-fbsmc", "lee", "px4", "bbi-lee"}) {
    NamedControllerKind named{name, {}};
    if (!parse_controller_kind(name, named.kind)) return 1;
    for (unsigned position : {1u, 4u, 10u}) {
      ControllerParams<float> params = firmware.controller;
      params.loops = LoopDivisors{position, 1};
      const int loop_in = sh::open(in_path, false);
      ReplayHeader skip;
      if (loop_in < 0 || sh::read(loop_in, &skip, sizeof(skip)) != long(sizeof(skip))) return 1;
      PairCost cost;
      if (!replay_pair(named, params, firmware_dt_s, loop_in, -1, header, cost)) {
        sh::print("firmware: I/O error during the replay\n");
        return 1;
      }
      const std::int64_t net_milli_ticks = std::int64_t(cost.ticks) * 1000 - std::int64_t(overhead) * header.steps;
      sh::print("loops ");
      sh::print(name);
      sh::print(" position_every ");
      sh::print(std::int64_t(position));
      sh::print(" rejected ");
      sh::print(std::int64_t(cost.rejected));
      sh::print(" milli_instructions_per_step ");
      sh::print(net_milli_ticks * milli_ipt / 1000 / header.steps);
      sh::print("\n");
      ok = ok && cost.rejected == 0;
      sh::close(loop_in);
    }
  }
  sh::print(ok ? "firmware: done\n" : "firmware: done, some steps were rejected\n");
  return ok ? 0 : 1;
}
