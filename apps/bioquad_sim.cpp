// bioquad_sim: runs a scenario of [P] Sec. 4 through the CVODE hybrid simulator, writes the trajectory CSV
// and prints the summary metrics. Usage and file formats: docs/simulator.md.
#include <bioquad/sim/campaign.hpp>
#include <bioquad/sim/csv.hpp>
#include <bioquad/sim/escape.hpp>
#include <bioquad/sim/scenario_file.hpp>
#include <bioquad/sim/summary.hpp>
#include <bioquad/sim/text.hpp>

#include <CLI/CLI.hpp>

#include <charconv>
#include <cstdint>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <new>
#include <string>
#include <unistd.h>

namespace {

using namespace bioquad::sim;
using text::join;

/// docs/simulator.md, "Exit status": 3 the simulation could not go on (or an output could not be written),
/// 4 the vehicle broke a safety limit of the scenario.
constexpr int exit_ok = 0, exit_usage = 2, exit_fault = 3, exit_safety_limit = 4, exit_interrupted = 130;

/// Every message of the program goes through here: one line, whatever text from the input it holds.
void report(const char* kind, const std::string& what) {
  std::fprintf(stderr, "bioquad_sim: %s%s\n", kind, one_line(what).c_str());
}

int usage_error(const std::string& what) {
  report("error: ", what);
  return exit_usage;
}

/// Standard output is flushed and checked before every exit that wrote to it: a failed write (a full
/// disk, a closed descriptor) is an error, not a success.
int finish_stdout(int status) {
  const int err = flush_standard_output();
  if (err == 0) return status;
  report("error: ", std::string("cannot write standard output: ") + std::strerror(err));
  return status == exit_ok || status == exit_usage ? exit_fault : status;
}

/// A value in the range, checked on the text (CLI11's own conversion accepts nan and inf): a finite number
/// for T = double, a decimal whole number for an integer T.
template <typename T> CLI::Validator in_range(Range r) {
  constexpr bool whole = std::is_integral_v<T>;
  const std::string range = text::format("[%g, %g]", r.lo, r.hi);
  const std::string description = std::string(whole ? "INTEGER" : "NUMBER") + " in " + range;
  return CLI::Validator(
      [r, range, description](std::string& input) -> std::string {
        T x{};
        const auto [end, ec] = std::from_chars(input.data(), input.data() + input.size(), x);
        const bool read = ec == std::errc() && end == input.data() + input.size() && std::isfinite(double(x));
        if (whole) return read && r.contains(double(x)) ? "" : "'" + input + "' is not a whole number in " + range;
        if (!read) return "'" + input + "' is not a finite number";
        if (!r.contains(double(x))) return "'" + input + "' is out of range, expected " + description;
        return {};
      },
      description);
}

/// A decimal whole number in [0, 2^64 - 1]; nullopt for anything else ("-1", "1e3", "0x10"). Leading
/// zeros are decimal: "010" is 10 (the option is kept as text so CLI11 never reads it as octal).
/// A seed: a decimal whole number in [0, max_seed], the range of the scenario's seed keys (scenario.hpp).
std::optional<std::uint64_t> parse_seed(const std::string& text) {
  std::uint64_t n = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n, 10);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || n > max_seed) return std::nullopt;
  return n;
}

CLI::Validator seed_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (!parse_seed(text)) return "'" + text + "' is not a whole number in " + seed_range_text;
        return {};
      },
      std::string("INTEGER in ") + seed_range_text);
}

/// One of `names` (static strings: the tables of the library and the schema).
CLI::Validator one_of(const char* what, const std::vector<std::string_view>& names) {
  return CLI::Validator(
      [what, names](std::string& text) -> std::string {
        for (const auto& n : names)
          if (n == text) return {};
        return "unknown " + std::string(what) + " '" + text + "' (one of: " + join(names) + ")";
      },
      join(names));
}

struct Options {
  std::string scenario, dump, controller, out, summary, seed, integrator;
  double duration_s = 0, rate_hz = 0, log_rate_hz = 0, rtol = 0, atol = 0;
  long long substeps = 0;
  CLI::Option *duration = nullptr, *rate = nullptr, *log_rate = nullptr, *rtol_opt = nullptr, *atol_opt = nullptr,
              *seed_opt = nullptr, *out_opt = nullptr, *summary_opt = nullptr, *dump_opt = nullptr,
              *list_opt = nullptr, *substeps_opt = nullptr, *set_opt = nullptr;
  std::vector<std::string> sets;  ///< --set KEY=VALUE, in order
  bool list = false, quiet = false;
};

void define(CLI::App& app, Options& o) {
  app.add_option("--scenario", o.scenario, "Built-in scenario (see --list) or a scenario file FILE.toml");
  o.dump_opt = app.add_option("--dump-scenario", o.dump, "Print a built-in scenario as a file to start from, then exit")
      ->check(one_of("scenario", scenario_names()));
  app.add_option("--controller", o.controller, "Controller pair (default: the scenario's)")
      ->check(one_of("controller", controller_names()));
  o.out_opt = app.add_option("--out", o.out, "Trajectory CSV ('-': standard output); none if omitted");
  o.summary_opt = app.add_option("--summary", o.summary, "Write the summary metrics as JSON ('-': standard output)");
  o.duration = app.add_option("--duration", o.duration_s, "Simulated time [s] (default: the scenario's)")
                   ->check(in_range<double>(duration_range));
  o.rate = app.add_option("--rate", o.rate_hz, "Control rate [Hz] (default: the scenario's)")
               ->check(in_range<double>(control_rate_range));
  o.log_rate = app.add_option("--log-rate", o.log_rate_hz, "CSV row rate [Hz]; must divide --rate (default: the scenario's)")
                   ->check(in_range<double>(log_rate_range));
  app.add_option("--integrator", o.integrator, "Integrator method (default: the scenario's)")
      ->check(one_of("integrator", method_names()));
  o.rtol_opt = app.add_option("--rtol", o.rtol, "Relative tolerance (CVODE, dopri5)")->check(in_range<double>(rtol_range));
  o.atol_opt = app.add_option("--atol", o.atol, "Absolute tolerance (CVODE, dopri5)")->check(in_range<double>(atol_range));
  o.substeps_opt = app.add_option("--substeps", o.substeps, "rk4 steps per control period (default: the scenario's)")
                       ->check(in_range<long long>(substeps_range));
  o.seed_opt = app.add_option("--seed", o.seed, "Seed of the sensor noise (default: the scenario's)")->check(seed_number())->type_name("UINT");
  o.set_opt = app.add_option("--set", o.sets, "KEY=VALUE: set a numeric scenario key, e.g. vehicle.mass_kg=0.2 (repeatable)")
      ->take_all();
  o.list_opt = app.add_flag("--list", o.list, "List the scenarios and controllers, then exit");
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

bool is_scenario_file(const std::string& name) {
  return name.size() > 5 && name.compare(name.size() - 5, 5, ".toml") == 0;
}

/// The scenario --scenario names: a file if the name ends in ".toml", else a built-in.
std::optional<LoadedScenario> load(const std::string& name, std::string& error) {
  if (is_scenario_file(name)) return load_scenario_file(name, error);
  if (auto text = builtin_scenario_text(name)) return parse_scenario(*text, "builtin:" + name, name, error);
  error = "unknown scenario '" + name + "' (one of: " + join(scenario_names()) + ", or a FILE.toml)";
  return std::nullopt;
}

/// The scenario the options ask for, or the reason it cannot run: "origin:line:column: key: why" for a
/// value of the file, "--flag: why" for a value a flag overrides.
std::optional<std::string> configure(const Options& o, Scenario& s) {
  if (o.scenario.empty()) return "--scenario is required (see --list)";
  std::string error;
  std::optional<LoadedScenario> loaded = load(o.scenario, error);
  if (!loaded) return error;
  s = std::move(loaded->scenario);
  if (!o.controller.empty()) bioquad::parse_controller_kind(o.controller.c_str(), s.kind);
  if (*o.duration) s.duration_s = o.duration_s;
  if (*o.rate) s.control_rate_hz = o.rate_hz;
  if (*o.log_rate) s.log_rate_hz = o.log_rate_hz;
  if (!o.integrator.empty()) s.method = *parse_method(o.integrator);  // one_of() checked the name
  if (*o.substeps_opt) s.substeps = int(o.substeps);
  for (const std::string& a : o.sets) {
    const std::size_t eq = a.find('=');
    double x = 0;
    const char* b = a.data() + (eq == std::string::npos ? a.size() : eq + 1);
    const auto [end, ec] = std::from_chars(b, a.data() + a.size(), x);
    if (eq == std::string::npos || eq == 0 || ec != std::errc() || end != a.data() + a.size() || b == end ||
        !std::isfinite(x))
      return "--set: '" + a + "' is not KEY=NUMBER (a finite number)";
    std::string why;
    if (!set_scenario_value(s, a.substr(0, eq), x, why)) return "--set: " + why;
  }
  if (*o.rtol_opt) s.rtol = o.rtol;
  if (*o.atol_opt) s.atol = o.atol;
  if (*o.seed_opt) {
    if (!s.noise) return "--seed: scenario '" + s.name + "' has no sensor noise to seed (no [noise] table)";
    s.noise->seed = *parse_seed(o.seed);
  }
  const std::optional<ScenarioError> problem = validate(s);
  if (!problem) return std::nullopt;
  const std::pair<const CLI::Option*, const char*> overrides[] = {{o.duration, "duration_s"},
                                                                  {o.rate, "control_rate_hz"},
                                                                  {o.log_rate, "log_rate_hz"},
                                                                  {o.rtol_opt, "integrator.rtol"},
                                                                  {o.atol_opt, "integrator.atol"},
                                                                  {o.substeps_opt, "integrator.substeps"}};
  for (const auto& [flag, key] : overrides)
    if (*flag && problem->key == key) return flag->get_name() + ": " + problem->message;
  for (const std::string& a : o.sets)
    if (a.substr(0, a.find('=')) == problem->key) return "--set " + problem->what();
  return loaded->locate(*problem);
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

/// Options that only print and exit take no other option: a --out beside --dump-scenario would be ignored.
std::optional<std::string> check_exclusive(const CLI::App& app, const CLI::Option* action) {
  if (action->count() == 0) return std::nullopt;
  for (const CLI::Option* opt : app.get_options())
    if (opt != action && opt->count() > 0 && opt->get_name() != "--quiet")
      return action->get_name() + " cannot be combined with " + opt->get_name() + " (it only prints, then exits)";
  return std::nullopt;
}

/// The files of the run (docs/simulator.md, "Outputs and signals"): the scenario file is an input no
/// output may name; the outputs are created now (nothing is created on error) and committed together.
struct Outputs {
  OutputSet set;
  OutputFile *csv = nullptr, *summary = nullptr;
};
std::optional<std::string> open_outputs(const Options& o, Outputs& out) {
  std::string error;
  for (const auto& [opt, path] : {std::pair{o.out_opt, &o.out}, std::pair{o.summary_opt, &o.summary}})
    if (opt->count() > 0 && path->empty()) return opt->get_name() + ": an empty file name";
  if (is_scenario_file(o.scenario) && !out.set.add_input("the scenario file", o.scenario, error)) return error;
  if (o.out_opt->count() > 0 && !(out.csv = out.set.add_output("--out", o.out, error))) return error;
  if (o.summary_opt->count() > 0 && !(out.summary = out.set.add_output("--summary", o.summary, error))) return error;
  return std::nullopt;
}

std::string write_error(const std::string& path, int err) {
  return "cannot write '" + path + "': " + std::strerror(err);
}

/// Ends the CSV, writes the summary, and only when both were written renames them into place; the first
/// problem, or "" (then every output is new; otherwise every file output keeps its earlier content).
std::string save(Outputs& files, std::optional<CsvWriter>& csv, const BufferedWriter* csv_out,
                 const RunSummary& summary) {
  std::string error;
  if (csv && !csv->finish(summary.result)) error = write_error(files.csv->path(), csv_out->error());
  if (error.empty() && files.summary) {
    BufferedWriter out(files.summary->fd());
    write_summary_json(out, summary);
    if (!out.flush()) error = write_error(files.summary->path(), out.error());
  }
  if (error.empty() && files.set.commit_all(error)) return "";
  files.set.abandon();
  return error;
}

int simulate(const Options& o, const Scenario& s, Outputs& files) {
  std::signal(SIGINT, on_interrupt);  // Ctrl-C stops the run cleanly; the other signals remove temporaries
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
    report("error: ", error);
    return exit_fault;
  }
  if (result.status == RunStatus::fault) {
    report("run failed ", result.fault);
    return is_safety_limit(result.cause) ? exit_safety_limit : exit_fault;
  }
  return result.status == RunStatus::stopped ? exit_interrupted : exit_ok;
}

int run(int argc, char** argv) {
  CLI::App app("bioquad_sim: the [P] quadrotor scenarios through the CVODE hybrid simulator", "bioquad_sim");
  Options o;
  define(app, o);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return finish_stdout(app.exit(e));
  } catch (const CLI::CallForVersion& e) {
    return finish_stdout(app.exit(e));
  } catch (const CLI::ParseError& e) {
    return usage_error(e.what());
  }
  for (const CLI::Option* action : {o.list_opt, o.dump_opt})
    if (auto problem = check_exclusive(app, action)) return usage_error(*problem);
  if (o.list) {
    print_list();
    return finish_stdout(exit_ok);
  }
  if (!o.dump.empty()) {
    std::fputs(builtin_scenario_text(o.dump)->c_str(), stdout);
    return finish_stdout(exit_ok);
  }
  Scenario s;
  if (auto problem = configure(o, s)) return usage_error(*problem);
  Outputs files;
  if (auto problem = open_outputs(o, files)) return usage_error(*problem);
  return simulate(o, s, files);
}

}  // namespace

int main(int argc, char** argv) {
  guard_standard_descriptors();  // before anything opens a file: a closed stdout must not become one
  install_temp_cleanup();        // every terminating signal removes the temporaries, then ends the process
  try {
    return run(argc, argv);
  } catch (const std::bad_alloc&) {
    report("error: ", "out of memory");
  } catch (const std::exception& e) {
    report("error: ", std::string("internal error: ") + e.what());
  }
  return exit_fault;
}
