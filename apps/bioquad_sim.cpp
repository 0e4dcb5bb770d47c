// bioquad_sim: runs a scenario of [P] Sec. 4 through the CVODE hybrid simulator, writes the trajectory CSV
// and prints the summary metrics. Usage and file formats: docs/simulator.md.
#include <bioquad/sim/campaign.hpp>
#include <bioquad/sim/csv.hpp>
#include <bioquad/sim/escape.hpp>
#include <bioquad/sim/external_controller.hpp>
#include <bioquad/sim/front_end.hpp>
#include <bioquad/sim/overrides.hpp>
#include <bioquad/sim/scenario_file.hpp>
#include <bioquad/sim/summary.hpp>
#include <bioquad/sim/text.hpp>

#include "cli_checks.hpp"

#include <CLI/CLI.hpp>

#ifdef BIOQUAD_WITH_CRAZYFLIE
#include "crazyflie_controllers.hpp"  // GPL-3.0: the Crazyflie firmware's controllers (docs/crazyflie.md)
#endif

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
using namespace bioquad::sim::cli;
using text::join;

/// docs/simulator.md, "Exit status": 3 the simulation could not go on (or an output could not be written),
/// 4 the vehicle broke a safety limit of the scenario.
constexpr int exit_ok = 0, exit_usage = 2, exit_fault = 3, exit_safety_limit = 4, exit_interrupted = 130;

const FrontEnd program("bioquad_sim");

int usage_error(const std::string& what) { return program.error(exit_usage, what); }

/// Standard output is flushed and checked before every exit that wrote to it: a failed write (a full
/// disk, a closed descriptor) is an error, not a success.
int finish_stdout(int status) { return program.finish_stdout(status, exit_fault, exit_usage); }

struct Options {
  std::string scenario, dump, controller, out, summary, seed, integrator;
  double duration_s = 0, rate_hz = 0, log_rate_hz = 0, rtol = 0, atol = 0;
  long long substeps = 0;
  CLI::Option *duration = nullptr, *rate = nullptr, *log_rate = nullptr, *rtol_opt = nullptr, *atol_opt = nullptr,
              *seed_opt = nullptr, *out_opt = nullptr, *summary_opt = nullptr, *dump_opt = nullptr, *list_opt = nullptr,
              *substeps_opt = nullptr, *set_opt = nullptr;
  std::vector<std::string> sets;  ///< --set KEY=VALUE, in order
  bool list = false, quiet = false;
};

void define(CLI::App& app, Options& o) {
  app.add_option("--scenario", o.scenario, "Built-in scenario (see --list) or a scenario file FILE.toml");
  o.dump_opt = app.add_option("--dump-scenario", o.dump, "Print a built-in scenario as a file to start from, then exit")
                   ->check(one_of("scenario", scenario_names()));
  app.add_option("--controller", o.controller,
                 "Controller pair, or a controller of the Crazyflie firmware (default: the scenario's)")
      ->check(controller_name_check());
  o.out_opt = app.add_option("--out", o.out, "Trajectory CSV ('-': standard output); none if omitted");
  o.summary_opt = app.add_option("--summary", o.summary, "Write the summary metrics as JSON ('-': standard output)");
  o.duration = app.add_option("--duration", o.duration_s, "Simulated time [s] (default: the scenario's)")
                   ->check(in_range<double>(duration_range));
  o.rate = app.add_option("--rate", o.rate_hz, "Control rate [Hz] (default: the scenario's)")
               ->check(in_range<double>(control_rate_range));
  o.log_rate =
      app.add_option("--log-rate", o.log_rate_hz, "CSV row rate [Hz]; must divide --rate (default: the scenario's)")
          ->check(in_range<double>(log_rate_range));
  app.add_option("--integrator", o.integrator, "Integrator method (default: the scenario's)")
      ->check(one_of("integrator", method_names()));
  o.rtol_opt =
      app.add_option("--rtol", o.rtol, "Relative tolerance (CVODE, dopri5)")->check(in_range<double>(rtol_range));
  o.atol_opt =
      app.add_option("--atol", o.atol, "Absolute tolerance (CVODE, dopri5)")->check(in_range<double>(atol_range));
  o.substeps_opt = app.add_option("--substeps", o.substeps, "rk4 steps per control period (default: the scenario's)")
                       ->check(in_range<long long>(substeps_range));
  o.seed_opt = app.add_option("--seed", o.seed, "Seed of the sensor noise (default: the scenario's)")
                   ->check(seed_number())
                   ->type_name("UINT");
  o.set_opt =
      app.add_option("--set", o.sets, "KEY=VALUE: set a numeric scenario key, e.g. vehicle.mass_kg=0.2 (repeatable)")
          ->take_all();
  o.list_opt = app.add_flag("--list", o.list, "List the scenarios and controllers, then exit");
  app.add_flag("--quiet", o.quiet, "No progress and no summary table on stderr");
  const std::string& linked = external_code_notice();
  app.set_version_flag("--version",
                       std::string("bioquad_sim ") + BIOQUAD_VERSION_STRING + (linked.empty() ? "" : "\n" + linked));
  if (!linked.empty()) app.footer(linked);
}

void print_list() {
  std::printf("scenarios:\n");
  for (auto name : scenario_names()) {
    const Scenario s = *builtin_scenario(name);
    std::printf("  %-12s %s\n", s.name.c_str(), s.description.c_str());
  }
  // The firmware's controllers before the pairs: scripts read the pairs as everything after "controllers:".
  if (!external_controller_names().empty()) {
    std::printf("the Crazyflie firmware's loop (GPL-3.0 code, docs/crazyflie.md):\n");
    for (std::string_view name : external_controller_names()) std::printf("  %.*s\n", int(name.size()), name.data());
  }
  std::printf("controllers:\n");
  for (const auto& k : bioquad::controller_kinds) std::printf("  %s\n", k.name);
}

/// The scenario the options ask for, or the reason it cannot run (overrides.hpp, apply_overrides).
std::optional<std::string> configure(const Options& o, Scenario& s) {
  if (o.scenario.empty()) return "--scenario is required (see --list)";
  std::string error;
  const std::optional<LoadedScenario> loaded = resolve_scenario(o.scenario, error);
  if (!loaded) return error;
  ScenarioOverrides v;
  if (!o.controller.empty()) v.controller = o.controller;  // controller_name_check() took it
  if (*o.duration) v.duration_s = o.duration_s;
  if (*o.rate) v.control_rate_hz = o.rate_hz;
  if (*o.log_rate) v.log_rate_hz = o.log_rate_hz;
  if (!o.integrator.empty()) v.method = parse_method(o.integrator);  // one_of() checked the name
  if (*o.substeps_opt) v.substeps = int(o.substeps);
  v.sets = o.sets;
  if (*o.rtol_opt) v.rtol = o.rtol;
  if (*o.atol_opt) v.atol = o.atol;
  if (*o.seed_opt) v.seed = parse_seed(o.seed);
  return apply_overrides(*loaded, v, s);
}

volatile std::sig_atomic_t interrupted = 0;
extern "C" void on_interrupt(int) { interrupted = 1; }

/// Options that only print and exit take no other option: a --out beside --dump-scenario would be ignored.
std::optional<std::string> check_exclusive(const CLI::App& app, const CLI::Option* action) {
  if (action->count() == 0) return std::nullopt;
  for (const CLI::Option* opt : app.get_options())
    if (opt != action && opt->count() > 0 && opt->get_name() != "--quiet")
      return action->get_name() + " cannot be combined with " + opt->get_name() + " (it only prints, then exits)";
  return std::nullopt;
}

/// Flies the scenario with its outputs (docs/simulator.md, "Outputs and signals"); the exit status.
int simulate(const Options& o, const Scenario& s, FlightOutputs& files) {
  catch_signal(SIGINT, on_interrupt);  // Ctrl-C stops the run cleanly (unless inherited ignored)
  ObserverList observers;
  std::optional<BufferedWriter> csv_out;
  std::optional<CsvWriter> csv;
  if (files.csv() != nullptr) observers.add(csv.emplace(csv_out.emplace(files.csv()->fd()), s));
  MetricsAccumulator metrics(metrics_config(s));
  observers.add(metrics);
  FlightProgress progress(s.duration_s, !o.quiet && isatty(STDERR_FILENO), &interrupted);
  observers.add(progress);

  const RunResult result = Simulator(s).run(observers);
  const Metrics m = metrics.result();
  const RunSummary summary{s, result, m};
  const std::string error = files.save(csv ? &*csv : nullptr, csv_out ? &*csv_out : nullptr, summary);
  if (!o.quiet) write_stderr(format_summary(summary));
  if (!error.empty()) return program.error(exit_fault, error);
  if (result.status == RunStatus::fault) {
    program.report("run failed ", result.fault);
    return is_safety_limit(result.cause) ? exit_safety_limit : exit_fault;
  }
  return result.status == RunStatus::stopped ? exit_interrupted : exit_ok;
}

int run(int argc, char** argv) {
#ifdef BIOQUAD_WITH_CRAZYFLIE
  register_crazyflie_controllers();
#endif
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
  FlightOutputs files;
  if (auto problem =
          files.open(is_scenario_file(o.scenario) ? o.scenario : "", o.out_opt->count() > 0 ? &o.out : nullptr,
                     o.summary_opt->count() > 0 ? &o.summary : nullptr))
    return usage_error(*problem);
  return simulate(o, s, files);
}

/// The program once its descriptors and signals are set up; no exception leaves it.
int guarded(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::bad_alloc&) {
    program.report("error: ", "out of memory");
  } catch (const std::exception& e) {
    program.report("error: ", std::string("internal error: ") + e.what());
  }
  return exit_fault;
}

}  // namespace

int main(int argc, char** argv) {
  guard_standard_descriptors();  // before anything opens a file: a closed stdout must not become one
  install_temp_cleanup();        // every terminating signal removes the temporaries, then ends the process
  return run_with_stack(guarded, argc, argv);
}
