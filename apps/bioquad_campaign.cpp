// bioquad_campaign: flies a campaign of randomized flights per controller (docs/campaign.md) over the
// campaign library (bioquad/sim/campaign.hpp, rows_file.hpp), and merges shard files.
//   bioquad_campaign FILE.toml --out runs.csv [--threads N] [--shard K/M] [--resume] [--trajectories ...]
//   bioquad_campaign FILE.toml --rerun FLIGHT --controller NAME      (prints the bioquad_sim command)
//   bioquad_campaign merge --out all.csv SHARD.csv...
#include <bioquad/sim/batch.hpp>
#include <bioquad/sim/campaign.hpp>
#include <bioquad/sim/escape.hpp>
#include <bioquad/sim/external_controller.hpp>
#include <bioquad/sim/front_end.hpp>
#include <bioquad/sim/output.hpp>
#include <bioquad/sim/rows_file.hpp>
#include <bioquad/sim/schema.hpp>

#include <CLI/CLI.hpp>

#ifdef BIOQUAD_WITH_CRAZYFLIE
#include "crazyflie_controllers.hpp"  // GPL-3.0: the Crazyflie firmware's controllers (docs/crazyflie.md)
#endif

#include <algorithm>
#include <atomic>
#include <charconv>
#include <csignal>
#include <cstring>
#include <new>
#include <sys/stat.h>
#include <thread>

namespace {

using namespace bioquad::sim;

/// docs/campaign.md, "Exit status": 2 bad input (nothing written), 3 an output could not be written,
/// 130 interrupted by SIGINT or SIGTERM (--resume finishes it).
constexpr int exit_ok = 0, exit_usage = 2, exit_io = 3, exit_interrupted = 130;
const FrontEnd program("bioquad_campaign");
int usage_error(const std::string& what) { return program.error(exit_usage, what); }
int io_error(const std::string& what) { return program.error(exit_io, what); }
int finish_stdout(int status) { return program.finish_stdout(status, exit_io, exit_usage); }

std::atomic<bool> stop_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");
extern "C" void on_signal(int) { stop_requested.store(true); }

/// "K/M" with 1 <= K <= M, whole numbers, nothing else.
bool parse_shard(const std::string& text, long long& k, long long& m) {
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) return false;
  const char* b = text.data();
  const auto [e1, c1] = std::from_chars(b, b + slash, k);
  const auto [e2, c2] = std::from_chars(b + slash + 1, b + text.size(), m);
  return c1 == std::errc() && c2 == std::errc() && e1 == b + slash && e2 == b + text.size() && slash > 0 && m >= 1 &&
         k >= 1 && k <= m;
}

/// The exit codes of a CLI11 parse: help and version print and exit 0, anything else is bad input.
std::optional<int> parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return finish_stdout(app.exit(e));
  } catch (const CLI::CallForVersion& e) {
    return finish_stdout(app.exit(e));
  } catch (const CLI::ParseError& e) {
    return usage_error(e.what());
  }
  return std::nullopt;
}

const char* const exit_status_help =
    "Exit status: 0 done (flights that fail their criteria are results, not errors); 2 bad input, nothing "
    "written; 3 an output could not be written; 130 interrupted by SIGINT or SIGTERM (a campaign run: --resume "
    "finishes it; merge and --rerun end with the signal's status). "
    "docs/campaign.md";

/// Writes `text` to the output `path` of `files`, committed alone (merge, --scenario-out).
int write_output(OutputSet& files, const std::string& label, const std::string& path, const std::string& text) {
  return program.write_output(files, label, path, text, exit_usage, exit_io);
}

int merge_main(int argc, char** argv) {
  CLI::App app(
      "bioquad_campaign merge: joins the rows files of a campaign's shards into one, sorted by flight "
      "and controller; refuses a set with a missing or a duplicated flight, or files of different "
      "campaigns",
      "bioquad_campaign merge");
  app.footer(exit_status_help);
  std::string out;
  std::vector<std::string> inputs;
  app.add_option("--out", out, "Merged rows file ('-': standard output); must not exist")->required();
  app.add_option("files", inputs, "Rows files of the shards (any order)")->required();
  if (auto status = parse(app, argc, argv)) return *status;
  if (out.empty()) return usage_error("--out: an empty file name");
  OutputSet files;
  std::string error;
  const std::optional<std::string> merged = merge_rows_files(files, inputs, error);
  if (!merged) return usage_error(error);
  struct stat st {};
  if (out != "-" && ::lstat(out.c_str(), &st) == 0) return usage_error("--out: '" + out + "' exists: remove it first");
  const int status = write_output(files, "--out", out, *merged);
  return status == exit_ok ? finish_stdout(exit_ok) : status;
}

struct Options {
  std::string file, out, shard = "1/1", trajectories, trajectory_dir, controller, scenario_out, engine = "scalar";
  int threads = 0;
  long long rerun = -1;
  bool resume = false, quiet = false;
  CLI::Option *out_opt = nullptr, *rerun_opt = nullptr, *scenario_out_opt = nullptr;
};

void define(CLI::App& app, Options& o) {
  const std::string& linked = external_code_notice();
  app.footer(std::string(exit_status_help) + (linked.empty() ? "" : "\n" + linked));
  app.add_option("file", o.file, "Campaign file FILE.toml")->required();
  o.out_opt = app.add_option("--out", o.out,
                             "Rows file (CSV, one row per flight and controller); must not exist unless --resume");
  app.add_option("--threads", o.threads, "Worker threads (default: the machine's cores)")->check(CLI::Range(1, 1024));
  app.add_option("--shard", o.shard, "Fly shard K of M (1-based), e.g. --shard 3/8")->capture_default_str();
  app.add_option("--engine", o.engine,
                 "scalar: every flight on the single-drone simulator; batch: the flights the batched engine "
                 "accepts in lane groups, the others on the simulator (docs/campaign.md, Engines)")
      ->capture_default_str();
  app.add_flag("--resume", o.resume, "Finish an interrupted --out file: keep its rows, fly the missing ones");
  app.add_option("--trajectories", o.trajectories, "Trajectory CSVs: none, failed or all (default: the file's)")
      ->check(CLI::IsMember({"none", "failed", "all"}));
  app.add_option("--trajectory-dir", o.trajectory_dir, "Where trajectories go (default: OUT.trajectories)");
  o.rerun_opt = app.add_option("--rerun", o.rerun, "Print the bioquad_sim command that flies flight I alone, then exit")
                    ->check(CLI::NonNegativeNumber);
  app.add_option("--controller", o.controller, "With --rerun: the controller");
  o.scenario_out_opt = app.add_option("--scenario-out", o.scenario_out,
                                      "With --rerun: also write the flight's complete scenario file there ('-': "
                                      "standard output); bioquad_sim --scenario FILE flies it");
  app.add_flag("--quiet", o.quiet, "No progress on stderr");
  app.set_version_flag(
      "--version", std::string("bioquad_campaign ") + BIOQUAD_VERSION_STRING + (linked.empty() ? "" : "\n" + linked));
}

int rerun_main(const Options& o, const Campaign& c) {
  if (o.rerun >= c.flights)
    return usage_error("--rerun: flight " + std::to_string(o.rerun) + " is not in [0, " + std::to_string(c.flights) +
                       ")");
  const std::optional<std::size_t> ci = campaign_controller(c, o.controller);
  if (!ci) return usage_error("--controller: '" + o.controller + "' is not a controller of the campaign");
  const FlightSample f = sample_flight(c, o.rerun);
  if (o.scenario_out_opt->count() > 0) {
    install_temp_cleanup();  // SIGINT and SIGTERM too: nothing here to finish, only a temporary to remove
    std::string why, error;
    const std::optional<std::string> text = flight_scenario_file(c, f, *ci, why);
    if (!text) return usage_error("--rerun: flight " + std::to_string(o.rerun) + " is invalid: " + why);
    OutputSet files;
    if (!add_campaign_inputs(files, o.file, c, error)) return usage_error(error);
    if (const int status = write_output(files, "--scenario-out", o.scenario_out, *text); status != exit_ok)
      return status;
    if (o.scenario_out == "-") return finish_stdout(exit_ok);
  }
  std::printf("%s\n", rerun_command(c, f, *ci).c_str());
  return finish_stdout(exit_ok);
}

int run_main(const Options& o, const Campaign& c, long long k, long long m) {
  if (o.out.empty()) return usage_error(o.out_opt->count() > 0 ? "--out: an empty file name" : "--out is required");
  const std::string shard_text = std::to_string(k) + "/" + std::to_string(m);
  CampaignRun run;
  shard_range(c.flights, k, m, run.first, run.last);
  run.engine = *engine_by_name(o.engine);  // checked by campaign_main()
  if (run.engine == Engine::batch) {
    if (const std::optional<std::string> why = batch_campaign_unsupported(c))
      return usage_error("--engine batch: the batched engine flies no flight of this campaign (" + *why + ")");
    run.group = fly_campaign_group;
  }
  run.trajectories = c.trajectories;
  for (Trajectories t : {Trajectories::none, Trajectories::failed, Trajectories::all})
    if (o.trajectories == trajectories_name(t)) run.trajectories = t;
  run.trajectory_dir = o.trajectory_dir.empty() ? o.out + ".trajectories" : o.trajectory_dir;
  std::string error;
  bool io = false;
  std::set<RowKey> done;
  std::optional<RowsWriter> rows = open_campaign_rows(o.file, c, run, o.out, shard_text, o.resume, done, error, io);
  if (!rows) return program.error(io ? exit_io : exit_usage, error);
  run.threads = o.threads > 0 ? o.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  run.stop = &stop_requested;
  run.done = [&done](long long flight, std::size_t ci) { return done.count({flight, ci}) > 0; };
  const long long total = (run.last - run.first) * (long long)c.controllers.size() - (long long)done.size();
  CampaignTally tally(program, *rows, total, o.quiet, stop_requested);
  run.on_row = [&tally](const FlightRow& r) { tally.row(r); };
  // A trajectory that cannot be written does not stop the flights (their rows are the results), but the
  // run ends with exit 3; one line for the first, a count at the end (not one line per flight).
  run.on_trajectory_error = [&tally](const std::string& e) { tally.trajectory_error(e); };
  run.on_warning = [](const std::string& w) { program.report("warning: ", w); };
  catch_signal(SIGINT, on_signal);  // unless inherited ignored (nohup, a background job)
  catch_signal(SIGTERM, on_signal);
  const long long written = run_campaign(c, run);
  if (!tally.finish(written, o.out, error)) return io_error(error);
  if (tally.interrupted(written)) return exit_interrupted;
  return tally.trajectory_errors() > 0 ? exit_io : exit_ok;
}

int campaign_main(int argc, char** argv) {
  CLI::App app(
      "bioquad_campaign: randomized flights of a scenario per controller, sharded (docs/campaign.md)\n"
      "  bioquad_campaign FILE.toml --out ROWS.csv [--threads N] [--shard K/M] [--resume]\n"
      "  bioquad_campaign FILE.toml --rerun I --controller NAME\n"
      "  bioquad_campaign merge --out ALL.csv SHARD.csv...",
      "bioquad_campaign");
  Options o;
  define(app, o);
  if (auto status = parse(app, argc, argv)) return *status;
  long long k = 1, m = 1;
  if (!engine_by_name(o.engine)) return usage_error("--engine: '" + o.engine + "' is not an engine (scalar or batch)");
  if (!parse_shard(o.shard, k, m))
    return usage_error("--shard: '" + o.shard + "' is not K/M with whole numbers 1 <= K <= M");
  if (o.rerun_opt->count() > 0 && o.out_opt->count() > 0)
    return usage_error("--rerun cannot be combined with --out (it only prints, then exits)");
  if (o.scenario_out_opt->count() > 0 && o.rerun_opt->count() == 0)
    return usage_error("--scenario-out needs --rerun I --controller NAME");
  std::string error;
  const std::optional<Campaign> c = load_campaign_file(o.file, error);
  if (!c) return usage_error(error);
  return o.rerun_opt->count() > 0 ? rerun_main(o, *c) : run_main(o, *c, k, m);
}

/// The program once its descriptors and signals are set up; no exception leaves it.
int guarded(int argc, char** argv) {
#ifdef BIOQUAD_WITH_CRAZYFLIE
  register_crazyflie_controllers();
#endif
  try {
    if (argc > 1 && std::strcmp(argv[1], "merge") == 0) {
      install_temp_cleanup();  // SIGINT and SIGTERM too: a merge has no flights to finish, only its temporary
      return merge_main(argc - 1, argv + 1);
    }
    return campaign_main(argc, argv);
  } catch (const std::bad_alloc&) {
    program.report("error: ", "out of memory");
  } catch (const std::exception& e) {
    program.report("error: ", std::string("internal error: ") + e.what());
  }
  return exit_io;
}

}  // namespace

int main(int argc, char** argv) {
  guard_standard_descriptors();  // before anything opens a file: a closed stdout must not become one
  // Every terminating signal removes the temporary files (trajectories, merge output) and ends the process;
  // SIGINT and SIGTERM instead stop the campaign cleanly (flights in progress finish, exit 130).
  install_temp_cleanup({SIGINT, SIGTERM});
  return run_with_stack(guarded, argc, argv);
}
