// The Crazyflie replay (docs/crazyflie.md, "On the Crazyflie's MCU"): the firmware's PID and Mellinger and
// bioquad's out-of-tree bb-fbsmc (float), each from its init, open loop on the stabilizer inputs a host flight
// recorded (record.cpp), one call per 1 kHz tick with the recorded tick; writes every call's control_t.
// Built twice from this one file: for the M4F, run under QEMU with -icount shift=0, where it also counts the
// instructions of each call (SysTick, examples/firmware/systick.hpp), and for the host, whose outputs the
// M4F's are compared with.
//
//   replay <inputs.bin> <outputs.bin>      (under QEMU: -semihosting-config ...,arg=replay,arg=<in>,arg=<out>)
// Exit status: 0 done; 1 a file could not be read or written, or the gains did not load.
#include <algorithm>
#include <cstdint>
#include <cstring>

#include "bioquad_oot_controller.hpp"
#include "gains_io.hpp"
#include "replay_format.hpp"
#include "semihosting.hpp"
#if defined(__arm__)
#include "systick.hpp"
#endif

extern "C" {
#include "controller.h"
#include "controller_mellinger.h"
#include "controller_pid.h"
}

namespace {

namespace sh = semihosting;
using namespace cf_replay;

constexpr std::uint32_t kMaxTicks = 4000;
constexpr std::uint32_t kMaxGains = 512;
constexpr std::uint32_t kBlock = 50;  // ticks moved per file call

float g_gains[kMaxGains];
float g_in[kBlock][kInputFloats];
float g_out[kBlock][kOutputFloats];
std::uint32_t g_cost[kMaxTicks];  // SysTick ticks of each call
controllerMellinger_t g_mellinger;

void report(int c, const char* key, std::int64_t value) {  // "m4f <controller> <key> <value>"
  sh::print("m4f ");
  sh::print(kControllerNames[c]);
  sh::print(" ");
  sh::print(key);
  sh::print(" ");
  sh::print(value);
  sh::print("\n");
}

#if defined(__arm__)
inline std::uint32_t clock_now() { return systick::now(); }
inline std::uint32_t clock_elapsed(std::uint32_t a, std::uint32_t b) { return systick::elapsed(a, b); }
// Instructions per SysTick tick, x1000: a loop of exactly 1 + 2 n instructions (MOV, then n x SUBS + BNE).
std::uint32_t milli_instructions_per_tick() {
  constexpr std::uint32_t n = 200000;
  const std::uint32_t t0 = systick::now();
  asm volatile("mov r0, %0\n1: subs r0, r0, #1\nbne 1b\n" : : "r"(n) : "r0", "cc");
  const std::uint32_t ticks = systick::elapsed(t0, systick::now());
  return ticks == 0 ? 0 : std::uint32_t((std::uint64_t(1 + 2 * n) * 1000u + ticks / 2) / ticks);
}
#else
inline std::uint32_t clock_now() { return 0; }
inline std::uint32_t clock_elapsed(std::uint32_t, std::uint32_t) { return 0; }
std::uint32_t milli_instructions_per_tick() { return 0; }
#endif

// Ticks of an empty timed window x1000 (the two clock reads).
std::uint32_t overhead_milli_ticks() {
  std::uint64_t total = 0;
  for (int i = 0; i < 1000; ++i) {
    const std::uint32_t t0 = clock_now();
    asm volatile("" ::: "memory");
    total += clock_elapsed(t0, clock_now());
  }
  return std::uint32_t(total);
}

bool read_header(int in, InputHeader& h) {
  return sh::read(in, &h, sizeof(h)) == long(sizeof(h)) && std::memcmp(h.magic, kMagic, sizeof(kMagic)) == 0 &&
         h.ticks >= 1 && h.ticks <= kMaxTicks && h.n_gains <= kMaxGains &&
         sh::read(in, g_gains, h.n_gains * sizeof(float)) == long(h.n_gains * sizeof(float));
}

void call(int c, control_t& control, const setpoint_t& sp, const sensorData_t& s, const state_t& st,
          std::uint32_t tick) {
  switch (c) {
    case 0:
      controllerPid(&control, &sp, &s, &st, tick);
      break;
    case 1:
      controllerMellinger(&g_mellinger, &control, &sp, &s, &st, tick);
      break;
    default:
      controllerOutOfTree(&control, &sp, &s, &st, tick);
      break;
  }
}

// One controller over the whole file: from its init, every tick, its outputs appended to `out`.
bool replay(int c, const char* in_path, int out) {
  const int in = sh::open(in_path, false);
  InputHeader h{};
  if (in < 0 || !read_header(in, h)) return false;
  switch (c) {
    case 0:
      controllerPidInit();
      break;
    case 1:
      controllerMellingerInit(&g_mellinger);
      break;
    default: {
      bioquad::ControllerParams<bioquad_oot::Scalar> p;
      if (!load_gains(g_gains, h.n_gains, p)) {
        sh::print("replay: the gains in the inputs do not match this build's schema\n");
        return false;
      }
      bioquad_oot::set_params(p);
      controllerOutOfTreeInit();
    }
  }
  control_t control{};
  setpoint_t sp;
  state_t st;
  sensorData_t s;
  for (std::uint32_t done = 0; done < h.ticks;) {
    const std::uint32_t n = std::min(h.ticks - done, kBlock);
    if (sh::read(in, g_in, n * sizeof(g_in[0])) != long(n * sizeof(g_in[0]))) return false;
    for (std::uint32_t k = 0; k < n; ++k) {
      const std::uint32_t tick = unpack_inputs(g_in[k], sp, st, s);
      asm volatile("" ::: "memory");
      const std::uint32_t t0 = clock_now();
      call(c, control, sp, s, st, tick);
      const std::uint32_t t1 = clock_now();
      asm volatile("" ::: "memory");
      g_cost[done + k] = clock_elapsed(t0, t1);
      pack_control(control, g_out[k]);
    }
    if (!sh::write(out, g_out, n * sizeof(g_out[0]))) return false;
    done += n;
  }
  sh::close(in);

  // Instructions per call: mean, median and largest over the ticks (the loops run at their own rates, so a
  // tick that runs the position loop costs more than one that does not).
  const std::uint32_t milli_ipt = milli_instructions_per_tick(), overhead = overhead_milli_ticks();
  if (milli_ipt > 0) {
    std::uint64_t sum = 0;
    for (std::uint32_t k = 0; k < h.ticks; ++k) sum += g_cost[k];
    const auto instructions = [&](std::uint64_t milli_ticks) {
      const std::int64_t net = std::int64_t(milli_ticks) - std::int64_t(overhead);
      return net * std::int64_t(milli_ipt) / 1000000;
    };
    std::sort(g_cost, g_cost + h.ticks);
    report(c, "calls", h.ticks);
    report(c, "instructions_mean", instructions(sum * 1000 / h.ticks));
    report(c, "instructions_median", instructions(std::uint64_t(g_cost[h.ticks / 2]) * 1000));
    report(c, "instructions_max", instructions(std::uint64_t(g_cost[h.ticks - 1]) * 1000));
  }
  return true;
}

int run(const char* in_path, const char* out_path) {
  const int in = sh::open(in_path, false);
  InputHeader h{};
  if (in < 0 || !read_header(in, h)) {
    sh::print("replay: cannot read the inputs (not a Crazyflie replay file?)\n");
    return 1;
  }
  sh::close(in);
  const int out = sh::open(out_path, true);
  OutputHeader oh{};
  std::memcpy(oh.magic, kMagic, sizeof(kMagic));
  oh.ticks = h.ticks;
  oh.controllers = kControllers;
  if (out < 0 || !sh::write(out, &oh, sizeof(oh))) {
    sh::print("replay: cannot write the outputs\n");
    return 1;
  }
  for (int c = 0; c < kControllers; ++c) {
    if (!replay(c, in_path, out)) {
      sh::print("replay: failed on ");
      sh::print(kControllerNames[c]);
      sh::print("\n");
      return 1;
    }
  }
  if (!sh::close(out)) return 1;
  sh::print("replay: done\n");
  return 0;
}

}  // namespace

#if defined(__arm__)
int main() {
  static char cmdline[256];
  const char* args[3] = {};
  int argc = 0;
  if (sh::command_line(cmdline, sizeof(cmdline))) {
    for (char* p = cmdline; *p != '\0' && argc < 3;) {
      while (*p == ' ') *p++ = '\0';
      if (*p == '\0') break;
      args[argc++] = p;
      while (*p != '\0' && *p != ' ') ++p;
    }
  }
  if (argc < 3) {
    sh::print("usage: replay <inputs.bin> <outputs.bin>\n");
    return 1;
  }
  systick::start();
  return run(args[1], args[2]);
}
#else
int main(int argc, char** argv) {
  if (argc != 3) {
    sh::print("usage: bioquad_cf_m4f_replay <inputs.bin> <outputs.bin>\n");
    return 2;
  }
  return run(argv[1], argv[2]);
}
#endif
