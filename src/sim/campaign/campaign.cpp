// Campaign flights: per-flight sampling (counter-based), the flight's scenario, flying it, its row, and
// the multi-threaded runner. The file format is read by campaign_file.cpp. docs/campaign.md.
#include <bioquad/sim/campaign.hpp>
#include <bioquad/sim/external_controller.hpp>

#include <bioquad/sim/csv.hpp>
#include <bioquad/sim/escape.hpp>
#include <bioquad/sim/output.hpp>
#include <bioquad/sim/summary.hpp>

#include <bioquad/sim/schema.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <exception>
#include <mutex>
#include <new>
#include <stdexcept>
#include <thread>

namespace bioquad::sim {
namespace {

constexpr std::uint64_t golden = 0x9e3779b97f4a7c15ULL;

/// SplitMix64's output function (Steele, Lea, Flood, "Fast splittable pseudorandom number generators",
/// OOPSLA 2014): a bijection of 64-bit words with good avalanche.
constexpr std::uint64_t mix(std::uint64_t z) noexcept {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// Counter-based draws: number j of stream `key` is mix(key + (j + 1) golden), independent of any other
/// draw. Flight i's key is mix(mix(seed) + i); element e of the variations draws from stream
/// mix(flight key + (e + 1) golden); the noise seed is draw 0 of the flight key itself, its top 63 bits
/// (flight_noise_seed). The seeds of the base scenario's other random streams (wind.seed, imu.seed,
/// position_sensor.seed) are draw 0 of stream mix(flight key ^ C), one odd constant C per seed kind
/// (derived_seeds), its top 53 bits (flight_derived_seed): a stream of its own per kind, apart from the
/// variations' and the noise seed's, so adding a [[vary]] or a section changes no other flight value.
class Stream {
 public:
  explicit Stream(std::uint64_t key) noexcept : key_(key) {}
  std::uint64_t next() noexcept { return mix(key_ + (++n_) * golden); }
  /// Uniform on [0, 1): the top 53 bits.
  double uniform() noexcept { return double(next() >> 11) * 0x1p-53; }
  /// N(0, 1) by Box-Muller (the cosine branch; two draws per number).
  double normal() noexcept {
    const double u1 = 1 - uniform(), u2 = uniform();
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * pi<double>() * u2);
  }

 private:
  std::uint64_t key_;
  std::uint64_t n_ = 0;
};

std::uint64_t flight_key(std::uint64_t seed, long long flight) noexcept {
  return mix(mix(seed) + std::uint64_t(flight));
}

/// Flight `key`'s noise seed: the top 63 bits of its first draw, so it lies in [0, max_seed] (a TOML
/// integer, which a scenario file can hold; docs/campaign.md).
std::uint64_t flight_noise_seed(std::uint64_t key) noexcept { return Stream(key).next() >> 1; }
static_assert((~std::uint64_t(0) >> 1) == max_seed);

/// A seed key of the scenario that a campaign derives per flight when the base scenario has its stream.
struct DerivedSeed {
  const char* key;       ///< the scenario key, as a [[vary]] would name it
  const char* column;    ///< the rows file's column
  std::uint64_t stream;  ///< C of the stream mix(flight key ^ C): odd, distinct per kind
  bool (*present)(const Scenario&);
  std::uint64_t& (*seed)(Scenario&);
  std::optional<std::uint64_t> FlightSample::*sample;
};
const DerivedSeed derived_seeds[] = {
    {"wind.seed", "wind_seed", 0x2545f4914f6cdd1dULL,
     [](const Scenario& s) { return s.wind.severity != TurbulenceSeverity::none; },
     [](Scenario& s) -> std::uint64_t& { return s.wind.seed; }, &FlightSample::wind_seed},
    {"imu.seed", "imu_seed", 0x5851f42d4c957f2dULL,
     [](const Scenario& s) { return s.estimator != EstimatorKind::truth; },
     [](Scenario& s) -> std::uint64_t& { return s.imu.seed; }, &FlightSample::imu_seed},
    {"position_sensor.seed", "position_sensor_seed", 0xd1342543de82ef95ULL,
     [](const Scenario& s) { return s.estimator != EstimatorKind::truth; },
     [](Scenario& s) -> std::uint64_t& { return s.position_sensor.seed; }, &FlightSample::position_sensor_seed},
};

/// The campaign derives this seed: the base scenario has its stream and no [[vary]] sets its key (that
/// one keeps the distributed value).
bool derives(const Campaign& c, const DerivedSeed& d) {
  if (!d.present(c.scenario)) return false;
  for (const Variation& v : c.vary)
    if (v.key == d.key) return false;
  return true;
}

/// Flight `key`'s seed of stream C: the top 53 bits of draw 0, so it lies in [0, 2^53 - 1], where a double
/// holds every integer: the re-run command passes it as `--set KEY=N`, which bioquad_sim reads as a double.
std::uint64_t flight_derived_seed(std::uint64_t key, std::uint64_t stream) noexcept {
  return Stream(mix(key ^ stream)).next() >> 11;
}

/// Max attempts of the truncated normal's rejection sampler; the loader refuses a truncation whose
/// probability is below 1e-3, so 10,000 attempts all fail with probability below 1e-4.
constexpr int truncation_attempts = 10000;

double draw(const Distribution& d, Stream& s) noexcept {
  switch (d.kind) {
    case DistributionKind::fixed:
      return d.value;
    case DistributionKind::uniform:
      return d.min + (d.max - d.min) * s.uniform();
    case DistributionKind::normal:
      return d.mean + d.sd * s.normal();
    case DistributionKind::truncated_normal:
      for (int i = 0; i < truncation_attempts; ++i) {
        const double x = d.mean + d.sd * s.normal();
        if (x >= d.min && x <= d.max) return x;
      }
      return std::numeric_limits<double>::quiet_NaN();  // marks the flight invalid
    case DistributionKind::log_uniform:
      return std::exp(std::log(d.min) + (std::log(d.max) - std::log(d.min)) * s.uniform());
    case DistributionKind::choice: {
      const std::size_t i = std::min(d.values.size() - 1, std::size_t(s.uniform() * double(d.values.size())));
      return d.values[i];
    }
  }
  return 0;
}

double applied(Apply a, double x, double base) noexcept {
  switch (a) {
    case Apply::absolute:
      return x;
    case Apply::relative:
      return base * (1 + x);
    case Apply::factor:
      return base * x;
    case Apply::offset:
      return base + x;
  }
  return x;
}

std::string number(double x) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return ec == std::errc() ? std::string(buf, end) : std::string("nan");
}

std::string element_name(const Variation& v, std::size_t e) {
  return v.elements == 1 ? v.key : v.key + "[" + std::to_string(e) + "]";
}

/// CSV field: quoted, with quotes doubled (reasons contain commas).
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c == '\n' ? ' ' : c;
  }
  return out + "\"";
}

std::string shell_quoted(const std::string& s) {
  bool plain = !s.empty();
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) ||
          std::string_view("-_./=:[]+,").find(c) != std::string_view::npos))
      plain = false;
  if (plain) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

const char* distribution_name(DistributionKind k) noexcept {
  switch (k) {
    case DistributionKind::fixed:
      return "fixed";
    case DistributionKind::uniform:
      return "uniform";
    case DistributionKind::normal:
      return "normal";
    case DistributionKind::truncated_normal:
      return "truncated_normal";
    case DistributionKind::log_uniform:
      return "log_uniform";
    case DistributionKind::choice:
      return "choice";
  }
  return "unknown";
}

const char* apply_name(Apply a) noexcept {
  switch (a) {
    case Apply::absolute:
      return "absolute";
    case Apply::relative:
      return "relative";
    case Apply::factor:
      return "factor";
    case Apply::offset:
      return "offset";
  }
  return "unknown";
}

const char* engine_name(Engine e) noexcept {
  switch (e) {
    case Engine::scalar:
      return "scalar";
    case Engine::batch:
      return "batch";
  }
  return "unknown";
}

const char* trajectories_name(Trajectories t) noexcept {
  switch (t) {
    case Trajectories::none:
      return "none";
    case Trajectories::failed:
      return "failed";
    case Trajectories::all:
      return "all";
  }
  return "unknown";
}

std::string Variation::range_text() const {
  return std::string(lo_open || std::isinf(lo) ? "(" : "[") + number(lo) + ", " + number(hi) +
         (hi_open || std::isinf(hi) ? ")" : "]");
}

std::pair<double, double> Distribution::support() const noexcept {
  constexpr double inf = std::numeric_limits<double>::infinity();
  switch (kind) {
    case DistributionKind::fixed:
      return {value, value};
    case DistributionKind::uniform:
    case DistributionKind::truncated_normal:
    case DistributionKind::log_uniform:
      return {min, max};
    case DistributionKind::normal:
      return {-inf, inf};
    case DistributionKind::choice: {
      double lo = inf, hi = -inf;
      for (double v : values) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      return {lo, hi};
    }
  }
  return {-inf, inf};
}

FlightSample sample_flight(const Campaign& c, long long flight) {
  FlightSample f;
  f.flight = flight;
  const std::uint64_t key = flight_key(c.seed, flight);
  f.noise_seed = flight_noise_seed(key);
  for (const DerivedSeed& d : derived_seeds)
    if (derives(c, d)) f.*d.sample = flight_derived_seed(key, d.stream);
  std::uint64_t element = 0;
  for (const Variation& v : c.vary)
    for (std::size_t e = 0; e < v.elements; ++e) {
      Stream s(mix(key + (++element) * golden));
      f.values.push_back(applied(v.distribution.apply, draw(v.distribution, s), v.base[e]));
    }
  return f;
}

std::optional<Scenario> flight_scenario(const Campaign& c, const FlightSample& f, std::size_t ci, std::string& why) {
  Scenario s = c.scenario;
  const CampaignController& k = c.controllers[ci];
  set_controller_by_name(s, k.name);  // read_controllers() took the name
  s.control_rate_hz = k.control_rate_hz;
  std::vector<NumericSetting> settings;
  settings.reserve(f.values.size());
  std::size_t j = 0;
  for (const Variation& v : c.vary)
    for (std::size_t e = 0; e < v.elements; ++e, ++j) {
      const double x = f.values[j];
      if (!v.contains(x)) {  // NaN too
        why = element_name(v, e) + " = " + number(x) + " is outside its valid range " + v.range_text();
        return std::nullopt;
      }
      settings.push_back({v.key, e, x});
    }
  set_numerics(s, settings);  // the loader resolved every key against the base scenario
  if (s.noise) s.noise->seed = f.noise_seed;
  for (const DerivedSeed& d : derived_seeds)
    if (const std::optional<std::uint64_t>& seed = f.*d.sample) d.seed(s) = *seed;
  if (std::optional<ScenarioError> problem = validate(s)) {
    why = problem->what();
    return std::nullopt;
  }
  return s;
}

bool set_scenario_value(Scenario& s, const std::string& path, double value, std::string& why) {
  ScenarioError error;
  const std::optional<KeyInfo> info = numeric_key(s, path, &error);
  if (!info) {
    why = error.what();
    return false;
  }
  if (info->elements != 1) {
    why = path + ": a vector of " + std::to_string(info->elements) + " elements: set " + path + "[0] ... one by one";
    return false;
  }
  // set_numeric() would truncate 33.2 to 33 (and make an out-of-range seed 0) without a word.
  if (info->whole && !(value == std::floor(value) && info->contains(value))) {
    why =
        path + ": " + number(value) + " is not a whole number in [" + number(info->lo) + ", " + number(info->hi) + "]";
    return false;
  }
  return set_numeric(s, path, 0, value);
}

std::optional<Engine> engine_by_name(const std::string& name) noexcept {
  for (Engine e : {Engine::scalar, Engine::batch})
    if (name == engine_name(e)) return e;
  return std::nullopt;
}

std::optional<std::size_t> campaign_controller(const Campaign& c, const std::string& name) noexcept {
  for (std::size_t i = 0; i < c.controllers.size(); ++i)
    if (c.controllers[i].name == name) return i;
  return std::nullopt;
}

std::optional<std::string> flight_scenario_file(const Campaign& c, const FlightSample& f, std::size_t ci,
                                                std::string& why) {
  const std::optional<Scenario> s = flight_scenario(c, f, ci, why);
  if (!s) return std::nullopt;
  return "# flight " + std::to_string(f.flight) + " of campaign '" + one_line(c.name) + "' (fingerprint " +
         c.fingerprint + ") with " + c.controllers[ci].name + "\n" + scenario_toml(*s);
}

std::string rerun_command(const Campaign& c, const FlightSample& f, std::size_t ci) {
  const CampaignController& k = c.controllers[ci];
  const Scenario& s = c.scenario;
  std::string cmd =
      "bioquad_sim --scenario " + shell_quoted(c.base_origin.rfind("builtin:", 0) == 0 ? c.base : c.base_origin);
  cmd += " --controller " + k.name + " --rate " + number(k.control_rate_hz) + " --duration " + number(s.duration_s) +
         " --log-rate " + number(s.log_rate_hz) + " --integrator " + method_name(s.method);
  if (s.method == Method::rk4) cmd += " --substeps " + std::to_string(s.substeps);
  else cmd += " --rtol " + number(s.rtol) + " --atol " + number(s.atol);
  std::size_t j = 0;
  for (const Variation& v : c.vary)
    for (std::size_t e = 0; e < v.elements; ++e, ++j)
      cmd += " --set " + shell_quoted(element_name(v, e) + "=" + number(f.values[j]));
  Scenario flown = s;
  for (const Variation& v : c.vary) set_numeric(flown, v.key, 0, v.base[0]);  // creates [noise] if distributed
  for (const DerivedSeed& d : derived_seeds)
    if (const std::optional<std::uint64_t>& seed = f.*d.sample)
      cmd += " --set " + std::string(d.key) + "=" + std::to_string(*seed);
  if (flown.noise) cmd += " --seed " + std::to_string(f.noise_seed);
  return cmd;
}

std::vector<std::string> row_columns(const Campaign& c, Engine engine) {
  std::vector<std::string> cols = {"flight", "controller"};
  for (const Variation& v : c.vary)
    for (std::size_t e = 0; e < v.elements; ++e) cols.push_back(element_name(v, e));
  cols.emplace_back("noise_seed");
  for (const DerivedSeed& d : derived_seeds)
    if (derives(c, d)) cols.emplace_back(d.column);
  for (const char* k : {"status", "pass", "fault_cause", "fault_t_s", "t_end_s", "samples"}) cols.emplace_back(k);
  if (engine == Engine::batch) cols.emplace_back("engine");
  for (const MetricField& m : summary_metrics()) cols.emplace_back(m.key);
  cols.emplace_back("reason");
  return cols;
}

std::string row_header(const Campaign& c, const std::string& shard, Engine engine) {
  std::string h = std::string("# bioquad_campaign=") + BIOQUAD_VERSION_STRING +
                  "\n# campaign=" + metadata_value(c.name) + "\n# fingerprint=" + c.fingerprint +
                  "\n# flights=" + std::to_string(c.flights) + "\n# controllers=";
  for (std::size_t i = 0; i < c.controllers.size(); ++i) h += (i ? " " : "") + c.controllers[i].name;
  h += "\n# shard=" + shard + "\n";
  if (engine == Engine::batch) h += "# engine=batch\n";
  const std::vector<std::string> cols = row_columns(c, engine);
  for (std::size_t i = 0; i < cols.size(); ++i) h += (i ? "," : "") + cols[i];
  return h + "\n";
}

namespace {

/// fault_t_s: written for a fault only; t_end_s: for a flight that ran.
void format_row(const Campaign& c, const FlightSample& f, double fault_t_s, double t_end_s, Engine columns,
                FlightRow& r) {
  std::string& o = r.csv;
  o = std::to_string(r.flight) + "," + c.controllers[r.controller].name;
  for (double x : f.values) o += "," + number(x);
  const bool ran = r.status != "invalid";
  o += "," + std::to_string(f.noise_seed);
  for (const DerivedSeed& d : derived_seeds)
    if (const std::optional<std::uint64_t>& seed = f.*d.sample) o += "," + std::to_string(*seed);
  o += "," + r.status + "," + (r.pass ? "true" : "false") + ",";
  if (r.cause != Fault::none) o += fault_name(r.cause);
  o += ",";
  if (r.cause != Fault::none) o += number(fault_t_s);
  o += ",";
  if (ran) o += number(t_end_s);
  o += "," + std::to_string(ran ? r.samples : 0);
  if (columns == Engine::batch) o += std::string(",") + (ran ? engine_name(r.engine) : "");
  for (const MetricField& m : summary_metrics()) {
    o += ",";
    if (const std::optional<double> v = m.of(r.metrics); ran && v) o += number(*v);
  }
  o += "," + quoted(r.reason) + "\n";
}

}  // namespace

FlightRow flight_row(const Campaign& c, const FlightSample& f, std::size_t ci, const RunResult& result,
                     const Metrics& metrics, Engine flown, Engine columns) {
  FlightRow r;
  r.flight = f.flight;
  r.controller = ci;
  r.engine = flown;
  r.result = result;
  r.metrics = metrics;
  r.samples = r.metrics.samples;
  r.status = status_name(result.status);
  r.cause = result.cause;
  r.reason = result.fault;
  r.pass = result.status == RunStatus::complete;
  for (const PassCriterion& p : c.pass) {
    std::optional<double> v;
    for (const MetricField& m : summary_metrics())
      if (p.metric == m.key) v = m.of(r.metrics);
    if (!v || (p.max && !(*v <= *p.max)) || (p.min && !(*v >= *p.min))) r.pass = false;
  }
  format_row(c, f, result.fault_t_s, result.t_end_s, columns, r);
  return r;
}

FlightRow fly_flight(const Campaign& c, const FlightSample& f, std::size_t ci, SampleObserver* extra, Engine columns) {
  std::string why;
  const std::optional<Scenario> s = flight_scenario(c, f, ci, why);
  if (!s) {
    FlightRow r;
    r.flight = f.flight;
    r.controller = ci;
    r.status = "invalid";
    r.reason = why;
    format_row(c, f, 0, 0, columns, r);
    return r;
  }
  MetricsAccumulator metrics(metrics_config(*s));
  ObserverList observers;
  if (extra != nullptr) {
    observers.add(metrics);
    observers.add(*extra);
  }
  // The metrics alone are given every sample directly, without the list's loop and second call.
  const RunResult result = Simulator(*s).run(extra != nullptr ? static_cast<SampleObserver&>(observers) : metrics);
  return flight_row(c, f, ci, result, metrics.result(), Engine::scalar, columns);
}

bool shard_range(long long flights, long long k, long long m, long long& first, long long& last) noexcept {
  if (m < 1 || k < 1 || k > m || flights < 0) return false;
  // floor(flights (k - 1) / m) and floor(flights k / m) in 128 bits: exact for every k <= m < 2^63
  // (--shard takes any such M; the products of 64-bit terms overflowed for M above about 2^23).
  __extension__ typedef unsigned __int128 wide;  // GCC and Clang
  first = (long long)(wide(flights) * wide(k - 1) / wide(m));
  last = (long long)(wide(flights) * wide(k) / wide(m));
  return true;
}

std::string trajectory_path(const Campaign& c, const std::string& dir, long long flight, std::size_t ci) {
  return (dir.empty() ? std::string(".") : dir) + "/flight" + std::to_string(flight) + "_" + c.controllers[ci].name +
         ".csv";
}

namespace {

/// Flies f with the trajectory CSV written to its file; the row as without it.
FlightRow fly_with_trajectory(const Campaign& c, const FlightSample& f, std::size_t ci, const CampaignRun& run) {
  std::string why, error;
  const std::optional<Scenario> s = flight_scenario(c, f, ci, why);
  if (!s) return fly_flight(c, f, ci, nullptr, run.engine);
  const std::string path = trajectory_path(c, run.trajectory_dir, f.flight, ci);
  std::optional<OutputFile> file = OutputFile::create(path, error);
  if (!file) {
    if (run.on_trajectory_error) run.on_trajectory_error(error);
    return fly_flight(c, f, ci, nullptr, run.engine);
  }
  BufferedWriter out(file->fd());
  CsvWriter csv(out, *s);
  FlightRow row = fly_flight(c, f, ci, &csv, run.engine);
  if (!csv.finish(row.result)) error = "cannot write '" + path + "': " + std::strerror(out.error());
  if (error.empty()) file->commit(error);
  if (!error.empty() && run.on_trajectory_error) run.on_trajectory_error(error);
  return row;
}

}  // namespace

FlightRow invalid_row(const Campaign& c, long long flight, std::size_t ci, const std::string& why, Engine columns) {
  FlightRow r;
  r.flight = flight;
  r.controller = ci;
  r.status = "invalid";
  r.reason = why;
  format_row(c, sample_flight(c, flight), 0, 0, columns, r);
  return r;
}

FlightRow fly_campaign_flight(const Campaign& c, long long flight, std::size_t ci, const CampaignRun& run) {
  FlightRow row;
  try {
    const FlightSample f = sample_flight(c, flight);
    row = run.trajectories == Trajectories::all ? fly_with_trajectory(c, f, ci, run)
                                                : fly_flight(c, f, ci, nullptr, run.engine);
  } catch (const std::bad_alloc&) {
    return invalid_row(c, flight, ci, "out of memory", run.engine);
  }
  if (run.trajectories == Trajectories::failed && !row.pass && row.status != "invalid") {
    try {
      fly_with_trajectory(c, sample_flight(c, flight), ci, run);
    } catch (const std::bad_alloc&) {
      if (run.on_trajectory_error)
        run.on_trajectory_error("cannot write '" + trajectory_path(c, run.trajectory_dir, flight, ci) +
                                "': out of memory");
    }
  }
  return row;
}

std::vector<std::string> trajectory_paths(const Campaign& c, const CampaignRun& run) {
  std::vector<std::string> paths;
  if (run.trajectories == Trajectories::none) return paths;
  for (long long flight = run.first; flight < run.last; ++flight)
    for (std::size_t ci = 0; ci < c.controllers.size(); ++ci)
      paths.push_back(trajectory_path(c, run.trajectory_dir, flight, ci));
  return paths;
}

long long run_campaign(const Campaign& c, const CampaignRun& run) {
  const std::size_t nc = c.controllers.size();
  // Each flight's controllers are taken costliest first (the highest control rate: the most samples), so
  // the threads end their shard together instead of one finishing a 5 kHz flight alone. The order only
  // decides when a row is flown, never what is in it.
  std::vector<std::size_t> order(nc);
  for (std::size_t i = 0; i < nc; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&c](std::size_t a, std::size_t b) {
    return c.controllers[a].control_rate_hz > c.controllers[b].control_rate_hz;
  });
  if (run.engine == Engine::batch && run.group == nullptr)
    throw std::invalid_argument("run_campaign: Engine::batch needs CampaignRun::group (bioquad/sim/batch.hpp)");
  // The batched engine: an item is a group of up to `per` consecutive flights of one controller.
  const long long per = run.engine == Engine::batch ? std::max(1, run.group_flights) : 1;
  const long long blocks = (std::max(0LL, run.last - run.first) + per - 1) / per;
  const long long units = blocks * (long long)nc;
  std::atomic<long long> next{0};
  std::atomic<long long> delivered{0};
  std::atomic<bool> failed{false};
  std::exception_ptr failure;  // the first exception of a worker, rethrown once every worker has ended
  std::mutex lock;
  auto worker = [&]() noexcept {
    try {
      for (;;) {
        if ((run.stop != nullptr && run.stop->load()) || failed.load()) return;
        const long long n = next.fetch_add(1);
        if (n >= units) return;
        const std::size_t ci = order[std::size_t(n % (long long)nc)];
        if (per == 1) {
          const long long flight = run.first + n / (long long)nc;
          if (run.done && run.done(flight, ci)) continue;
          const FlightRow row = fly_campaign_flight(c, flight, ci, run);
          std::lock_guard<std::mutex> guard(lock);
          if (run.on_row) run.on_row(row);
          ++delivered;
          continue;
        }
        const long long begin = run.first + n / (long long)nc * per, end = std::min(run.last, begin + per);
        std::vector<FlightRow> rows;
        try {
          std::vector<FlightSample> flights;
          for (long long flight = begin; flight < end; ++flight)
            if (!run.done || !run.done(flight, ci)) flights.push_back(sample_flight(c, flight));
          if (flights.empty()) continue;
          run.group(c, ci, flights, run, rows);
        } catch (const std::bad_alloc&) {
          rows.clear();
          for (long long flight = begin; flight < end; ++flight)
            if (!run.done || !run.done(flight, ci))
              rows.push_back(invalid_row(c, flight, ci, "out of memory", run.engine));
        }
        std::lock_guard<std::mutex> guard(lock);
        for (const FlightRow& row : rows) {
          if (run.on_row) run.on_row(row);
          ++delivered;
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> guard(lock);
      if (!failure) failure = std::current_exception();
      failed.store(true);
    }
  };
  const int threads = std::max(1, run.threads);
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) {
    try {
      if (pool.empty()) pool.reserve(std::size_t(threads - 1));
      pool.emplace_back(worker);
    } catch (const std::exception& e) {  // std::system_error (EAGAIN: a process or memory limit), bad_alloc
      if (run.on_warning)
        run.on_warning("only " + std::to_string(i) + " of " + std::to_string(threads) +
                       " worker threads could start (" + e.what() + "); the campaign goes on with " +
                       std::to_string(i));
      break;
    }
  }
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  return delivered.load();
}

}  // namespace bioquad::sim
