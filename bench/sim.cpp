// bioquad_bench_sim: Google Benchmark suite for the simulator (issue 6, docs/benchmarks.md).
//
// The 100 s `disturbed` scenario ([P] Sec. 4.2), run through the library exactly as bioquad_sim runs it
// (Simulator + MetricsAccumulator, plus a CsvWriter when there is a CSV), with the integrator defaults:
//   - at 1 kHz with bb-fbsmc, the firmware-rate pair (the literal [P] rate laws diverge at 1 kHz,
//     docs/paper-notes.md C11; bb-bsmc "completes" 1 kHz with a 15 km position error);
//   - at the paper preset's own rate, 10 kHz, with bb-bsmc (the scenario's default);
// each without CSV, with the default 100 Hz CSV, and with a full-rate CSV (a row at every control sample).
// CSVs go to a temporary file in $TMPDIR (default /tmp), removed afterwards. Each run is one iteration;
// the counters carry the CSV size and the CVODE work.
//
//   bioquad_bench_sim [google benchmark flags]   the suite
//   bioquad_bench_sim --smoke                     one 0.2 s run with a full-rate CSV (ctest)
#include <bioquad/sim/csv.hpp>
#include <bioquad/sim/metrics.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <random>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace {

using namespace bioquad::sim;

enum class Csv { none, default_rate, full_rate };

Scenario scenario(double rate_hz, const char* controller, Csv csv, double duration_s = 0) {
  Scenario s = *builtin_scenario("disturbed");
  s.control_rate_hz = rate_hz;
  bioquad::parse_controller_kind(controller, s.kind);
  if (duration_s > 0) s.duration_s = duration_s;
  if (csv == Csv::full_rate) s.log_rate_hz = rate_hz;
  return s;
}

std::string temp_path() {
  const char* dir = std::getenv("TMPDIR");
  std::string path = std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/bioquad_bench_XXXXXX.csv";
  const int fd = ::mkstemps(path.data(), 4);
  if (fd < 0) return {};
  ::close(fd);
  return path;
}

struct Outcome {
  RunResult result;
  long long csv_bytes = 0;
  bool ok = false;
};

/// One run as bioquad_sim does it: metrics always, the CSV through a 64 KiB buffer when asked for.
Outcome run(const Scenario& s, Csv csv) {
  Outcome o;
  ObserverList observers;
  MetricsAccumulator metrics(metrics_config(s));
  std::string path;
  int fd = -1;
  std::optional<BufferedWriter> out;
  std::optional<CsvWriter> writer;
  if (csv != Csv::none) {
    path = temp_path();
    fd = path.empty() ? -1 : ::open(path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (fd < 0) return o;
    observers.add(writer.emplace(out.emplace(fd), s));
  }
  observers.add(metrics);
  o.result = Simulator(s).run(observers);
  benchmark::DoNotOptimize(metrics.result());
  o.ok = o.result.status == RunStatus::complete;
  if (writer) {
    o.ok = writer->finish(o.result) && o.ok;
    struct stat st {};
    if (::fstat(fd, &st) == 0) o.csv_bytes = st.st_size;
    ::close(fd);
    ::unlink(path.c_str());
  }
  return o;
}

void BM_simulator(benchmark::State& state, double rate_hz, const char* controller, Csv csv) {
  const Scenario s = scenario(rate_hz, controller, csv);
  Outcome o;
  for (auto _ : state) o = run(s, csv);
  if (!o.ok) {
    state.SkipWithError("the run did not complete or its CSV could not be written");
    return;
  }
  const SolverStats& st = o.result.stats;
  state.counters["csv_MB"] = double(o.csv_bytes) / 1e6;
  state.counters["csv_MBps"] = benchmark::Counter(double(o.csv_bytes), benchmark::Counter::kIsRate);
  state.counters["samples"] = double(control_steps(s) + 1);
  state.counters["cvode_steps"] = double(st.steps);
  state.counters["rhs_evals"] = double(st.rhs_evals);
}

/// Number formatting alone: BufferedWriter::put(double) (std::to_chars, shortest round trip) on values
/// spread like a trajectory's, to /dev/null. Bytes per second of text produced.
void BM_format_doubles(benchmark::State& state) {
  std::mt19937_64 rng(6);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> values(4096);
  for (double& v : values) v = n(rng) * std::pow(10.0, std::floor(n(rng) * 2));
  const int fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  long long bytes = 0;
  {
    BufferedWriter out(fd);
    for (auto _ : state) {
      for (double v : values) out.put(v).put(',');
    }
    out.flush();
  }
  char buf[64];
  for (double v : values) bytes += std::to_chars(buf, buf + sizeof buf, v).ptr - buf + 1;
  ::close(fd);
  state.SetBytesProcessed(bytes * state.iterations());
  state.SetItemsProcessed(static_cast<long long>(values.size()) * state.iterations());
}

void register_all() {
  struct Case {
    const char* name;
    double rate_hz;
    const char* controller;
  };
  const Case cases[] = {{"1kHz/bb-fbsmc", 1000, "bb-fbsmc"}, {"10kHz/bb-bsmc", 10000, "bb-bsmc"}};
  const struct {
    const char* name;
    Csv csv;
  } outputs[] = {{"no_csv", Csv::none}, {"csv_100Hz", Csv::default_rate}, {"csv_full_rate", Csv::full_rate}};
  for (const Case& c : cases)
    for (const auto& o : outputs) {
      const std::string name = std::string("simulator/disturbed_100s/") + c.name + "/" + o.name;
      benchmark::RegisterBenchmark(name.c_str(), BM_simulator, c.rate_hz, c.controller, o.csv)
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1)
          ->UseRealTime()
          ->ComputeStatistics("min",
                              [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); });
    }
  benchmark::RegisterBenchmark("csv/format_doubles", BM_format_doubles);
}

int smoke() {
  const Outcome o = run(scenario(1000, "bb-fbsmc", Csv::full_rate, 0.2), Csv::full_rate);
  std::printf("bioquad_bench_sim --smoke: %s, %lld CSV bytes, %.3f s\n", o.ok ? "ok" : "FAILED", o.csv_bytes,
              o.result.wall_s);
  return o.ok && o.csv_bytes > 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "--smoke") == 0) return smoke();
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
