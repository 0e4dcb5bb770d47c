// bioquad_batch_bench: drone-steps per second of the batched engine, for scripts/bench_batch.sh (docs/batch.md).
// The flights are bench/campaign_bench.py's plain campaign: [P]'s disturbed helix, bb-fbsmc at 1 kHz, rk4,
// the vehicle's mass varied uniformly by +-20 % (flight i's from seed i). Prints one JSON object per line.
//
//   bioquad_batch_bench [--flights N] [--duration S] [--reps R] [--threads T] [--single K] [--env N --env-steps K]
//     --single K   also times the single-drone simulator on the first K flights (one thread)
//     --env N      times BatchEnv::step for N drones (rotor-speed actions), K steps per repetition
#include <bioquad/sim/batch.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace bioquad;
using namespace bioquad::sim;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string list(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr,
               "bioquad_batch_bench: %s\nusage: bioquad_batch_bench [--flights N] [--duration S] [--reps R] "
               "[--threads T] [--single K] [--env N --env-steps K]\n",
               why);
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  long flights = 256, reps = 3, threads = 1, single = 0, env = 0, env_steps = 2000;
  double duration = 10;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) usage(("missing the value of " + a).c_str());
    char* end = nullptr;
    const char* v = argv[++i];
    const double x = std::strtod(v, &end);
    if (end == v || *end != '\0' || !(x >= 0)) usage((a + ": not a number >= 0: " + v).c_str());
    if (a == "--flights") flights = long(x);
    else if (a == "--duration") duration = x;
    else if (a == "--reps") reps = long(x);
    else if (a == "--threads") threads = long(x);
    else if (a == "--single") single = long(x);
    else if (a == "--env") env = long(x);
    else if (a == "--env-steps") env_steps = long(x);
    else usage(("unknown option " + a).c_str());
  }
  if (flights < 1 || reps < 1 || duration <= 0) usage("--flights, --reps and --duration must be positive");
  Scenario base = *builtin_scenario("disturbed");
  base.kind = {PositionLaw::bio_backstepping, RateLaw::bio_sliding_mode_firmware, AttitudeLaw::euler_angle_loop};
  base.control_rate_hz = 1000;
  base.method = Method::rk4;
  base.substeps = 1;
  base.duration_s = duration;
  std::vector<Scenario> all;
  for (long i = 0; i < flights; ++i) {
    std::mt19937_64 rng{std::uint64_t(i)};
    Scenario s = base;
    s.vehicle.mass_kg *= 1 + std::uniform_real_distribution<double>(-0.2, 0.2)(rng);
    all.push_back(s);
  }
  if (env == 0) {
    std::vector<double> rates;
    long long steps = 0;
    for (long r = 0; r < reps; ++r) {
      const Clock::time_point t0 = Clock::now();
      const std::vector<BatchRun> runs = run_batch(all, {unsigned(threads), {}});
      const double wall = seconds_since(t0);
      steps = 0;
      for (const BatchRun& b : runs) steps += b.metrics.samples;
      rates.push_back(double(steps) / wall);
    }
    std::printf(
        "{\"what\": \"batch\", \"threads\": %ld, \"flights\": %ld, \"duration_s\": %g, \"drone_steps\": %lld, "
        "\"drone_steps_per_s_median\": %.6g, \"drone_steps_per_s_all\": %s}\n",
        threads, flights, duration, steps, median(rates), list(rates).c_str());
  }
  if (single > 0) {
    std::vector<double> rates;
    long long steps = 0;
    for (long r = 0; r < reps; ++r) {
      steps = 0;
      const Clock::time_point t0 = Clock::now();
      for (long i = 0; i < std::min(single, flights); ++i) {
        Simulator sim(all[std::size_t(i)]);
        MetricsAccumulator acc(metrics_config(all[std::size_t(i)]));
        sim.run(acc);
        steps += acc.result().samples;
      }
      rates.push_back(double(steps) / seconds_since(t0));
    }
    std::printf(
        "{\"what\": \"single\", \"threads\": 1, \"flights\": %ld, \"duration_s\": %g, \"drone_steps\": %lld, "
        "\"drone_steps_per_s_median\": %.6g, \"drone_steps_per_s_all\": %s}\n",
        std::min(single, flights), duration, steps, median(rates), list(rates).c_str());
  }
  if (env > 0) {
    Scenario s = base;
    s.disturbance = {};
    BatchEnv::Options o;
    o.duration_s = 1e6;
    BatchEnv e(s, int(env), o);
    std::vector<float> actions(std::size_t(env) * 4);
    std::mt19937 rng(1);
    for (float& a : actions) a = std::uniform_real_distribution<float>(-0.1f, 0.1f)(rng);
    std::vector<double> rates;
    for (long r = 0; r < reps; ++r) {
      const Clock::time_point t0 = Clock::now();
      for (long k = 0; k < env_steps; ++k) e.step(actions.data());
      rates.push_back(double(env) * double(env_steps) / seconds_since(t0));
    }
    std::printf(
        "{\"what\": \"env_cpp\", \"drones\": %ld, \"steps\": %ld, \"env_steps_per_s_median\": %.6g, "
        "\"env_steps_per_s_all\": %s}\n",
        env, env_steps, median(rates), list(rates).c_str());
  }
  return 0;
}
