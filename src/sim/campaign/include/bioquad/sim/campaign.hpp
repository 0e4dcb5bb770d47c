#pragma once
/// @file campaign.hpp
/// Campaigns: thousands of randomized flights of one base scenario per controller (docs/campaign.md).
/// A campaign file (TOML, schema-versioned) names a base scenario, the controllers, the number of flights,
/// a master seed, distributions over numeric scenario keys and pass criteria. Flight i's sampled values and
/// seeds (sensor noise, turbulence, IMU, position sensor) depend only on (master seed, i) through a
/// counter-based generator (SplitMix64), so any flight can be re-run alone and any split of the flights
/// over threads, shards or machines gives the same rows.
///
/// The library API is what `bioquad_campaign` (apps/) and the Python bindings call:
///   std::string error;
///   auto c = bioquad::sim::load_campaign_file("robustness.toml", error);   // or parse_campaign(text, ...)
///   bioquad::sim::CampaignRun run;
///   run.first = 0; run.last = c->flights; run.threads = 2;
///   run.on_row = [](const bioquad::sim::FlightRow& r) { ... r.csv ... };  // called under a lock
///   bioquad::sim::run_campaign(*c, run);
/// Rows are formatted by format_row(); the header by row_header().

#include <bioquad/sim/metrics.hpp>
#include <bioquad/sim/simulator.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace bioquad::sim {

inline constexpr long long campaign_schema_version = 1;

enum class DistributionKind { fixed, uniform, normal, truncated_normal, log_uniform, choice };
const char* distribution_name(DistributionKind k) noexcept;

/// How a sampled number x becomes the key's value v, given the base scenario's value b.
enum class Apply {
  absolute,  ///< v = x
  relative,  ///< v = b (1 + x): "mass +-20 %" is uniform on [-0.2, 0.2], relative
  factor,    ///< v = b x: e.g. a log-uniform factor on [0.5, 2]
  offset,    ///< v = b + x: e.g. a start offset
};
const char* apply_name(Apply a) noexcept;

struct Distribution {
  DistributionKind kind = DistributionKind::fixed;
  Apply apply = Apply::absolute;
  double value = 0;            ///< fixed
  double min = 0, max = 0;     ///< uniform, log_uniform, truncated_normal (the truncation)
  double mean = 0, sd = 0;     ///< normal, truncated_normal
  std::vector<double> values;  ///< choice (equally likely)
  /// The support of x, [lo, hi] (normal: infinite).
  std::pair<double, double> support() const noexcept;
};

/// One distributed key: every element of a vector key draws its own number.
struct Variation {
  std::string key;                        ///< the path as written, e.g. "vehicle.inertia_kgm2[2]" or "noise.position_m"
  std::size_t elements = 1;               ///< how many elements the path addresses
  double lo = 0, hi = 0;                  ///< the key's valid range per element
  bool lo_open = false, hi_open = false;  ///< a bound itself excluded ("> 0")
  std::string unit;
  Distribution distribution;
  std::vector<double> base;  ///< the base scenario's value of each element
  /// x is inside the key's valid range (false for NaN).
  bool contains(double x) const noexcept { return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi); }
  /// The range as text, e.g. "(0, inf)" or "[0, 1]".
  std::string range_text() const;
};

/// A pass criterion on a summary metric (docs/simulator.md, "Summary metrics"): the flight fails when the
/// metric is above max (or below min), or null. A fault always fails.
struct PassCriterion {
  std::string metric;
  std::optional<double> max, min;
};

struct CampaignController {
  std::string name;
  ControllerKind kind;
  double control_rate_hz = 0;  ///< the campaign's rate, or this controller's own
};

enum class Trajectories { none, failed, all };
const char* trajectories_name(Trajectories t) noexcept;

struct Campaign {
  std::string origin;  ///< the file (or the name given to parse_campaign)
  std::string name;
  std::string base;         ///< the base scenario as written: a built-in name or a FILE.toml
  std::string base_origin;  ///< "builtin:NAME" or the resolved file path
  Scenario scenario;        ///< the base scenario with the campaign's settings applied
  std::vector<CampaignController> controllers;
  long long flights = 0;
  std::uint64_t seed = 0;
  double transient_s = 20;  ///< the metrics' "after the transient"
  std::vector<Variation> vary;
  std::vector<PassCriterion> pass;
  Trajectories trajectories = Trajectories::none;
  /// 16 hex digits identifying the campaign (its file, the base scenario's text, the bioquad version and
  /// the derived seeds' columns, if any): shard files of different campaigns do not merge.
  std::string fingerprint;
};

/// Reads and validates a campaign file. On failure: nullopt and one line "FILE:LINE:COLUMN: KEY: what"
/// (or "FILE: what" when the file cannot be read).
std::optional<Campaign> load_campaign_file(const std::string& path, std::string& error);
/// The same from text; origin names it in messages, dir resolves a relative base scenario file.
std::optional<Campaign> parse_campaign(const std::string& text, const std::string& origin, const std::string& dir,
                                       std::string& error);

/// Flight i's sampled values (one per element of every Variation, in order), its noise seed (in
/// [0, max_seed]: a scenario file holds it) and the seeds of the base scenario's other random streams
/// (docs/campaign.md, "Randomness"): each is set when the base scenario has that stream (wind: a turbulence
/// severity; imu and position_sensor: the complementary estimator) and the campaign does not distribute its
/// seed key, and lies in [0, 2^53 - 1] (bioquad_sim --set reads a double, exact for every such integer).
struct FlightSample {
  long long flight = 0;
  std::vector<double> values;
  std::uint64_t noise_seed = 0;
  std::optional<std::uint64_t> wind_seed;             ///< wind.seed (Dryden turbulence)
  std::optional<std::uint64_t> imu_seed;              ///< imu.seed
  std::optional<std::uint64_t> position_sensor_seed;  ///< position_sensor.seed
};
FlightSample sample_flight(const Campaign& c, long long flight);

/// Flight i with controller index ci as a scenario, or why it is invalid (a sampled value out of the key's
/// range, or the scenario fails validate()).
std::optional<Scenario> flight_scenario(const Campaign& c, const FlightSample& f, std::size_t ci, std::string& why);

/// Sets one numeric scenario key by the paths a campaign distributes over (docs/scenarios.md): a scalar
/// ("vehicle.mass_kg") or one element ("noise.position_m[2]"); an absent [noise] or [motor] is created with
/// its defaults. false and why (one line) for an unknown path, a whole vector, or a whole-number key (a
/// seed, integrator.substeps: KeyInfo::whole) given a value that is not a whole number in the key's range.
/// No other range check: validate().
bool set_scenario_value(Scenario& s, const std::string& path, double value, std::string& why);

/// The `bioquad_sim` command line that flies exactly this flight alone (one line, shell-quoted).
std::string rerun_command(const Campaign& c, const FlightSample& f, std::size_t ci);

/// The index in c.controllers of the controller called `name`, or nullopt.
std::optional<std::size_t> campaign_controller(const Campaign& c, const std::string& name) noexcept;

/// The complete scenario file of flight f with controller ci (bioquad_campaign --rerun --scenario-out), under
/// a comment naming the flight, the campaign, its fingerprint and the controller; nullopt and `why` for an
/// invalid flight.
std::optional<std::string> flight_scenario_file(const Campaign& c, const FlightSample& f, std::size_t ci,
                                                std::string& why);

/// Which engine flies a campaign's flights (docs/campaign.md, "Engines"): the single-drone simulator, or the
/// batched engine (bioquad/sim/batch.hpp) for the flights it accepts and the simulator for the others.
enum class Engine { scalar, batch };
const char* engine_name(Engine e) noexcept;
/// The engine called `name` ("scalar", "batch"), or nullopt.
std::optional<Engine> engine_by_name(const std::string& name) noexcept;

struct FlightRow {
  long long flight = 0;
  std::size_t controller = 0;  ///< index into Campaign::controllers
  std::string status;          ///< complete, fault, stopped or invalid
  bool pass = false;
  Fault cause = Fault::none;
  std::string reason;  ///< the fault or why the flight is invalid ("" otherwise)
  Metrics metrics;
  RunResult result;                ///< the simulator's (default for an invalid flight)
  Engine engine = Engine::scalar;  ///< what flew it
  long long samples = 0;           ///< control samples flown (drone-steps)
  std::string csv;                 ///< the row, formatted by format_row, ending in '\n'
};

/// Where flight f's trajectory with controller ci goes in dir.
std::string trajectory_path(const Campaign& c, const std::string& dir, long long flight, std::size_t ci);

/// Column names, in order: flight, controller, every sampled element (its key path, vector elements as
/// KEY[j]), noise_seed, the derived seeds the campaign has (wind_seed, imu_seed, position_sensor_seed, each
/// only when FlightSample holds it), status, pass, fault_cause, fault_t_s, t_end_s, samples, with the batch
/// engine `engine` (what flew the flight: batch or scalar; empty for an invalid one), every summary metric,
/// reason.
std::vector<std::string> row_columns(const Campaign& c, Engine engine = Engine::scalar);
/// The header of a rows file: metadata comments ("# key=value": bioquad_campaign version, campaign name,
/// fingerprint, flights, controllers, shard, with the batch engine `engine=batch`) then the line of column
/// names.
std::string row_header(const Campaign& c, const std::string& shard, Engine engine = Engine::scalar);

/// Flies flight f with controller ci on the single-drone simulator; extra (if any) also sees every sample
/// (e.g. a CSV writer). `columns`: the rows' engine (whether the row has the engine column).
FlightRow fly_flight(const Campaign& c, const FlightSample& f, std::size_t ci, SampleObserver* extra = nullptr,
                     Engine columns = Engine::scalar);
/// The row of flight f with controller ci flown (by `flown`) to `result` with `metrics`: its status, pass
/// criteria and text, as fly_flight() makes them.
FlightRow flight_row(const Campaign& c, const FlightSample& f, std::size_t ci, const RunResult& result,
                     const Metrics& metrics, Engine flown, Engine columns);

struct CampaignRun;
/// Flies flights (consecutive, not done, at most CampaignRun::group_flights) with controller ci, row i of
/// flight i; what the batched engine plugs into a run (bioquad/sim/batch.hpp, fly_campaign_group).
using GroupFlier = void (*)(const Campaign& c, std::size_t ci, const std::vector<FlightSample>& flights,
                            const CampaignRun& run, std::vector<FlightRow>& rows);

/// Which flights to fly and where the rows go.
struct CampaignRun {
  long long first = 0, last = 0;  ///< flights [first, last)
  int threads = 1;
  /// Rows already done (resume): skip (flight, controller index) when it returns true.
  std::function<bool(long long, std::size_t)> done;
  /// Receives each finished row, one call at a time (under a lock), in completion order.
  std::function<void(const FlightRow&)> on_row;
  /// Set to stop: flights in progress finish, no new one starts.
  const std::atomic<bool>* stop = nullptr;
  /// Trajectory CSVs (docs/simulator.md, "CSV") of every flight or of the failed ones (flown again with
  /// the CSV writer: the same flight, the same numbers), as DIR/flight<i>_<controller>.csv.
  Trajectories trajectories = Trajectories::none;
  std::string trajectory_dir;
  /// A trajectory that could not be written (one line); the campaign goes on.
  std::function<void(const std::string&)> on_trajectory_error;
  /// A worker thread that could not start (one line); the campaign goes on with the threads it has.
  std::function<void(const std::string&)> on_warning;
  /// Engine::batch: the threads take groups of up to group_flights consecutive flights of one controller
  /// and fly each group by `group` (required then); the rows have the engine column.
  Engine engine = Engine::scalar;
  GroupFlier group = nullptr;
  int group_flights = 4;
};
/// Flight `flight` with controller ci as `run` asks on the single-drone simulator: its trajectory written
/// if asked, out of memory an invalid row (what run_campaign does with each flight; the batched engine's
/// fallback).
FlightRow fly_campaign_flight(const Campaign& c, long long flight, std::size_t ci, const CampaignRun& run);
/// The row of a flight that could not be flown for `why` (out of memory): invalid.
FlightRow invalid_row(const Campaign& c, long long flight, std::size_t ci, const std::string& why, Engine columns);
/// Flies the flights; returns the number of rows delivered. Memory does not grow with the flights. No
/// exception leaves a worker thread: a flight that cannot get its memory is an `invalid` row ("out of
/// memory"); a thread that cannot start leaves the pool smaller (on_warning); any other exception (one
/// thrown by on_row) stops every worker after its flight, and is rethrown here once all have ended, so
/// the rows delivered before it are whole.
long long run_campaign(const Campaign& c, const CampaignRun& run);
/// Every trajectory file `run` may write (all its flights with every controller; none when
/// run.trajectories is none): what a front end checks against its inputs and outputs before flying.
std::vector<std::string> trajectory_paths(const Campaign& c, const CampaignRun& run);

/// Shard k of m (1-based): flights [first, last) of a contiguous, near-equal split. false if not 1 <= k <= m.
bool shard_range(long long flights, long long k, long long m, long long& first, long long& last) noexcept;

}  // namespace bioquad::sim
