// bioquad_sim: runs a scenario of [P] Sec. 4 through the CVODE hybrid simulator, writes the trajectory CSV
// and prints the summary metrics. Usage and file formats: docs/simulator.md.
#include <bioquad/sim/csv.hpp>
#include <bioquad/sim/summary.hpp>

#include <CLI/CLI.hpp>

#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <unistd.h>

namespace {

using namespace bioquad::sim;

constexpr int exit_ok = 0, exit_usage = 2, exit_fault = 3, exit_interrupted = 130;

int usage_error(const std::string& what) {
  std::fprintf(stderr, "bioquad_sim: error: %s\n", what.c_str());
  return exit_usage;
}

/// A finite number in [lo, hi], checked on the text (CLI11's own conversion accepts nan and inf).
CLI::Validator number_in(double lo, double hi) {
  char range[64];
  std::snprintf(range, sizeof range, "[%g, %g]", lo, hi);
  const std::string description = std::string("NUMBER in ") + range;
  return CLI::Validator(
      [lo, hi, description](std::string& text) -> std::string {
        double x = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
        if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(x))
          return "'" + text + "' is not a finite number";
        if (x < lo || x > hi) return "'" + text + "' is out of range, expected " + description;
        return {};
      },
      description);
}

template <typename Names> std::string join(const Names& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

std::vector<std::string> controller_names() {
  std::vector<std::string> names;
  for (const auto& k : bioquad::controller_kinds) names.emplace_back(k.name);
  return names;
}

CLI::Validator one_of(const char* what, const std::vector<std::string>& names) {
  return CLI::Validator(
      [what, names](std::string& text) -> std::string {
        for (const auto& n : names)
          if (n == text) return {};
        return "unknown " + std::string(what) + " '" + text + "' (one of: " + join(names) + ")";
      },
      join(names));
}

struct Options {
  std::string scenario, controller = "bb-bsmc", out, summary;
  double duration_s = 0, rate_hz = 0, log_rate_hz = 0, rtol = 0, atol = 0;
  CLI::Option *duration = nullptr, *rate = nullptr, *log_rate = nullptr, *rtol_opt = nullptr, *atol_opt = nullptr;
  bool list = false, quiet = false;
};

void define(CLI::App& app, Options& o) {
  std::vector<std::string> scenarios;
  for (auto n : scenario_names()) scenarios.emplace_back(n);
  app.add_option("--scenario", o.scenario, "Built-in scenario (see --list)")->check(one_of("scenario", scenarios));
  app.add_option("--controller", o.controller, "Controller pair")
      ->check(one_of("controller", controller_names()))
      ->capture_default_str();
  app.add_option("--out", o.out, "Trajectory CSV ('-': standard output); none if omitted");
  app.add_option("--summary", o.summary, "Write the summary metrics as JSON ('-': standard output)");
  o.duration = app.add_option("--duration", o.duration_s, "Simulated time [s] (default: the scenario's)")
                   ->check(number_in(1e-6, 1e6));
  o.rate = app.add_option("--rate", o.rate_hz, "Control rate [Hz] (default: the preset's)")->check(number_in(1, 1e6));
  o.log_rate = app.add_option("--log-rate", o.log_rate_hz, "CSV row rate [Hz]; must divide --rate (default: 100)")
                   ->check(number_in(1e-3, 1e6));
  o.rtol_opt = app.add_option("--rtol", o.rtol, "CVODE relative tolerance")->check(number_in(1e-14, 0.1));
  o.atol_opt = app.add_option("--atol", o.atol, "CVODE absolute tolerance")->check(number_in(1e-16, 1));
  app.add_flag("--list", o.list, "List the scenarios and controllers, then exit");
  app.add_flag("--quiet", o.quiet, "No progress and no summary table on stderr");
  app.set_version_flag("--version", std::string("bioquad_sim ") + BIOQUAD_VERSION_STRING);
}

void print_list() {
  std::printf("scenarios:\n");
  for (auto name : scenario_names()) {
    const Scenario s = *builtin_scenario(name);
    std::printf("  %-12s %s\n", s.name.c_str(), s.description.c_str());
  }
  std::printf("controllers:\n");
  for (const auto& k : bioquad::controller_kinds) std::printf("  %s\n", k.name);
}

/// The scenario the options ask for, or the reason it cannot run.
std::optional<std::string> configure(const Options& o, Scenario& s) {
  if (o.scenario.empty()) return "--scenario is required (see --list)";
  if (!o.out.empty() && o.out == o.summary) return "--out and --summary name the same file '" + o.out + "'";
  s = *builtin_scenario(o.scenario);
  bioquad::parse_controller_kind(o.controller.c_str(), s.kind);
  if (*o.duration) s.duration_s = o.duration_s;
  if (*o.rate) s.control_rate_hz = o.rate_hz;
  if (*o.log_rate) s.log_rate_hz = o.log_rate_hz;
  if (*o.rtol_opt) s.rtol = o.rtol;
  if (*o.atol_opt) s.atol = o.atol;
  return validate(s);
}

volatile std::sig_atomic_t interrupted = 0;
extern "C" void on_interrupt(int) { interrupted = 1; }

/// Progress on stderr (a terminal only), and a clean stop on Ctrl-C.
class Progress final : public SampleObserver {
 public:
  Progress(double duration_s, bool show) : duration_s_(duration_s), show_(show) {}
  ~Progress() {
    if (printed_) std::fputs("\r\033[K", stderr);
  }
  bool on_sample(const Sample& s) override {
    if (show_ && s.k % 1024 == 0) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last_ > std::chrono::milliseconds(200)) {
        std::fprintf(stderr, "\rbioquad_sim: t = %.2f / %g s", s.t_s, duration_s_);
        last_ = now;
        printed_ = true;
      }
    }
    return interrupted == 0;
  }

 private:
  double duration_s_;
  bool show_;
  bool printed_ = false;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

/// Temporary files for the outputs that were asked for (nothing is created on error).
struct Outputs {
  std::optional<OutputFile> csv, summary;
};
std::optional<std::string> open_outputs(const Options& o, Outputs& out) {
  std::string error;
  if (!o.out.empty() && !(out.csv = OutputFile::create(o.out, error))) return error;
  if (!o.summary.empty() && !(out.summary = OutputFile::create(o.summary, error))) return error;
  return std::nullopt;
}

std::string write_error(const std::string& path, int err) {
  return "cannot write '" + path + "': " + std::strerror(err);
}

/// Ends the CSV, writes the summary and renames both into place; the first problem, or "".
std::string save(Outputs& files, std::optional<CsvWriter>& csv, const BufferedWriter* csv_out,
                 const RunSummary& summary) {
  std::string error;
  if (csv && !csv->finish(summary.result)) return write_error(files.csv->path(), csv_out->error());
  if (files.csv && !files.csv->commit(error)) return error;
  if (files.summary) {
    BufferedWriter out(files.summary->fd());
    write_summary_json(out, summary);
    if (!out.flush()) return write_error(files.summary->path(), out.error());
    if (!files.summary->commit(error)) return error;
  }
  return error;
}

int simulate(const Options& o, const Scenario& s, Outputs& files) {
  std::signal(SIGINT, on_interrupt);
  ObserverList observers;
  std::optional<BufferedWriter> csv_out;
  std::optional<CsvWriter> csv;
  if (files.csv) observers.add(csv.emplace(csv_out.emplace(files.csv->fd()), s));
  MetricsAccumulator metrics(metrics_config(s));
  observers.add(metrics);
  Progress progress(s.duration_s, !o.quiet && isatty(STDERR_FILENO));
  observers.add(progress);

  const RunResult result = Simulator(s).run(observers);
  const Metrics m = metrics.result();
  const RunSummary summary{s, result, m};
  const std::string error = save(files, csv, csv_out ? &*csv_out : nullptr, summary);
  if (!o.quiet) std::fputs(format_summary(summary).c_str(), stderr);
  if (!error.empty()) {
    std::fprintf(stderr, "bioquad_sim: error: %s\n", error.c_str());
    return exit_fault;
  }
  if (result.status == RunStatus::fault) {
    std::fprintf(stderr, "bioquad_sim: run failed %s\n", result.fault.c_str());
    return exit_fault;
  }
  return result.status == RunStatus::stopped ? exit_interrupted : exit_ok;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("bioquad_sim: the [P] quadrotor scenarios through the CVODE hybrid simulator", "bioquad_sim");
  Options o;
  define(app, o);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return usage_error(e.what());
  }
  if (o.list) {
    print_list();
    return exit_ok;
  }
  Scenario s;
  if (auto problem = configure(o, s)) return usage_error(*problem);
  Outputs files;
  if (auto problem = open_outputs(o, files)) return usage_error(*problem);
  return simulate(o, s, files);
}
