// bioquad._core: the nanobind extension behind the Python package `bioquad` (docs/python.md). A thin layer:
// every computation is the C++ that bioquad_sim runs (bioquad_simcore and the header-only library); this
// file only converts arguments and results.
#include <bioquad/bioquad.hpp>
#include <bioquad/sim/batch.hpp>
#include <bioquad/sim/campaign.hpp>
#include <bioquad/sim/csv.hpp>
#include <bioquad/sim/external_controller.hpp>
#include <bioquad/sim/metrics.hpp>
#include <bioquad/sim/overrides.hpp>
#include <bioquad/sim/scenario_file.hpp>
#include <bioquad/sim/schema.hpp>
#include <bioquad/sim/simulator.hpp>
#include <bioquad/sim/summary.hpp>
#include <bioquad/sim/text.hpp>

#include "array_like.hpp"
#ifdef BIOQUAD_WITH_CRAZYFLIE
#include "crazyflie_controllers.hpp"  // GPL-3.0: the Crazyflie firmware's controllers (docs/crazyflie.md)
#endif
#include "params.hpp"

#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/filesystem.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace nb = nanobind;
using namespace nb::literals;

namespace bioquad::python {
namespace {

using sim::LoadedScenario;
using sim::Scenario;
using sim::text::join;

using In3 = ArrayLike<3>;
using In4 = ArrayLike<4>;
Vec3<double> in3(const In3& a, const char* name) { return vector_of(a, name, "numbers"); }
Vec3<double> in3(const std::optional<In3>& a, const char* name) { return a ? in3(*a, name) : Vec3<double>::Zero(); }
Vec4<double> speeds(const In4& a, const char* name) { return vector_of(a, name, "rotor speeds"); }

/// A scenario that cannot run or be read: the CLI's one-line message ("FILE:LINE:COLUMN: KEY: why").
struct ScenarioError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The pair called `name`, or the CLI's message for an unknown one.
ControllerKind kind_of(const std::string& name) {
  ControllerKind kind;
  if (!parse_controller_kind(name.c_str(), kind))
    throw std::invalid_argument("unknown controller '" + name + "' (one of: " + join(sim::controller_names()) + ")");
  return kind;
}

/// What --scenario accepts: a file when the name ends in ".toml", else a built-in (overrides.hpp).
LoadedScenario load(const std::string& name) {
  std::string error;
  std::optional<LoadedScenario> loaded = sim::resolve_scenario(name, error);
  if (!loaded) throw ScenarioError(error);
  return std::move(*loaded);
}

/// A path object (os.PathLike) is always a file, whatever its suffix: only a str follows the CLI's rule.
LoadedScenario load_path(const std::filesystem::path& path) {
  std::string error;
  std::optional<LoadedScenario> loaded = sim::load_scenario_file(path.string(), error);
  if (!loaded) throw ScenarioError(error);
  return std::move(*loaded);
}

LoadedScenario parse(const std::string& text, const std::string& origin) {
  std::string error;
  std::optional<LoadedScenario> loaded = sim::parse_scenario(text, origin, "scenario", error);
  if (!loaded) throw ScenarioError(error);
  return std::move(*loaded);
}

std::string dump(const std::string& name) {
  if (auto text = sim::builtin_scenario_text(name)) return *text;
  throw ScenarioError("unknown scenario '" + name + "' (one of: " + join(sim::scenario_names()) + ")");
}

/// A numeric key of the scenario schema by its path ("vehicle.mass_kg", "initial_state.p_W[2]", ...).
sim::KeyInfo key_info(const Scenario& s, const std::string& path) {
  sim::ScenarioError why;
  std::optional<sim::KeyInfo> info = sim::numeric_key(s, path, &why);
  if (!info) throw ScenarioError(why.what());
  return *info;
}

nb::object get_key(const LoadedScenario& loaded, const std::string& path) {
  const sim::KeyInfo info = key_info(loaded.scenario, path);
  std::vector<double> values(info.elements);
  for (std::size_t i = 0; i < info.elements; ++i)
    if (!sim::get_numeric(loaded.scenario, path, i, values[i])) return nb::none();  // e.g. a limit that is not set
  if (info.elements == 1) return nb::float_(values[0]);
  return nb::cast(values);
}

/// The numeric keys of one section (Scenario.sections()): {path: value}, in schema order.
nb::dict section_keys(const LoadedScenario& loaded, const std::string& name) {
  std::string known;
  bool found = false;
  for (const auto& section : scenario_sections()) {
    found = found || section.first == name;
    known += (known.empty() ? "" : ", ") + section.first;
  }
  if (!found) throw ScenarioError("unknown section '" + name + "' (one of: " + known + ")");
  nb::dict out;
  for (const sim::KeyInfo& k : sim::numeric_keys(loaded.scenario)) {
    const std::size_t dot = k.path.find('.');
    const std::string section = dot == std::string::npos ? "top" : k.path.substr(0, dot);
    if (section == name) out[k.path.c_str()] = get_key(loaded, k.path);
  }
  return out;
}

/// The shortest text that reads back to x (as the CLI prints numbers).
std::string shortest(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

/// Sets a key and validates the scenario: a value validate() refuses is not kept, and the message is validate()'s.
void set_key(LoadedScenario& loaded, const std::string& path, nb::handle value) {
  const sim::KeyInfo info = key_info(loaded.scenario, path);
  // A value that is not a number (or, for a vector key, a sequence of numbers) is a TypeError naming the key.
  const auto number = [&path](nb::handle h, const std::string& where) {
    double x = 0;
    if (nb::isinstance<nb::str>(h) || !nb::try_cast<double>(h, x))
      throw nb::type_error((where + ": expected a number, got " + nb::type_name(h.type()).c_str()).c_str());
    return x;
  };
  std::vector<double> values;
  if (info.elements == 1) {
    values.push_back(number(value, path));
  } else {
    if (!PySequence_Check(value.ptr()) || nb::isinstance<nb::str>(value))
      throw nb::type_error((path + ": expected " + std::to_string(info.elements) + " numbers, got " +
                            nb::type_name(value.type()).c_str())
                               .c_str());
    const std::size_t n = nb::len(value);
    for (std::size_t i = 0; i < n; ++i) {
      const nb::object item = value[nb::int_(i)];
      values.push_back(number(item, path + "[" + std::to_string(i) + "]"));
    }
  }
  if (values.size() != info.elements)
    throw ScenarioError(path + ": expected " + std::to_string(info.elements) + " numbers, got " +
                        std::to_string(values.size()));
  // set_numeric() would truncate 33.2 to 33 (and make an out-of-range seed 0) without a word: refused, as
  // bioquad_sim --set refuses it.
  if (info.whole)
    for (double v : values)
      if (!(v == std::floor(v) && info.contains(v)))
        throw ScenarioError(path + ": " + shortest(v) + " is not a whole number in [" + shortest(info.lo) + ", " +
                            shortest(info.hi) + "]");
  Scenario changed = loaded.scenario;
  for (std::size_t i = 0; i < values.size(); ++i) sim::set_numeric(changed, path, i, values[i]);
  if (auto problem = sim::validate(changed)) throw ScenarioError(problem->what());
  loaded.scenario = std::move(changed);
}

/// A scenario for pickle (process pools, Dask, copy.deepcopy): its complete file text (scenario_toml(), which
/// reads back to the same scenario), its origin and where its file set each key (for the messages of later edits).
using PickledScenario = std::tuple<std::string, std::string, std::vector<std::tuple<std::string, unsigned, unsigned>>>;
PickledScenario pickle_scenario(const LoadedScenario& s) {
  std::vector<std::tuple<std::string, unsigned, unsigned>> keys;
  for (const auto& [path, where] : s.keys) keys.emplace_back(path, where.line, where.column);
  return {sim::scenario_toml(s.scenario), s.origin, std::move(keys)};
}
void unpickle_scenario(LoadedScenario* out, const PickledScenario& state) {
  LoadedScenario loaded = parse(std::get<0>(state), std::get<1>(state));
  loaded.keys.clear();
  for (const auto& [path, line, column] : std::get<2>(state)) loaded.keys[path] = sim::SourceLocation{line, column};
  new (out) LoadedScenario(std::move(loaded));
}

/// The flag-like overrides of simulate(), applied and validated as bioquad_sim applies its flags.
struct Overrides {
  std::optional<std::string> controller;
  std::optional<double> duration, rate, log_rate, rtol, atol;
  std::optional<std::uint64_t> seed;
  std::optional<std::string> integrator;  ///< --integrator
  std::optional<long long> substeps;      ///< --substeps
};

Scenario configure(const LoadedScenario& loaded, const Overrides& o) {
  sim::ScenarioOverrides v;  // applied and mapped back to the keyword as bioquad_sim does (overrides.hpp)
  if (o.controller) {        // an unknown name is the caller's error, as before; the rest apply_overrides() reports
    Scenario named;
    if (std::optional<std::string> why = sim::set_controller_by_name(named, *o.controller, '\''))
      throw std::invalid_argument(*why);
    v.controller = *o.controller;
  }
  v.duration_s = o.duration;
  v.control_rate_hz = o.rate;
  v.log_rate_hz = o.log_rate;
  v.rtol = o.rtol;
  v.atol = o.atol;
  if (o.integrator) {
    v.method = sim::parse_method(*o.integrator);
    if (!v.method)
      throw ScenarioError("integrator: unknown method '" + *o.integrator + "' (one of: " + join(sim::method_names()) +
                          ")");
  }
  if (o.substeps) {
    if (!sim::substeps_range.contains(double(*o.substeps)))
      throw ScenarioError("substeps: " + std::to_string(*o.substeps) + " is not a whole number in [1, 10000]");
    v.substeps = int(*o.substeps);
  }
  v.seed = o.seed;
  sim::OverrideNames names;
  names.duration = "duration", names.rate = "rate", names.log_rate = "log_rate", names.rtol = "rtol";
  names.atol = "atol", names.substeps = "substeps", names.seed = "seed";
  Scenario s;
  if (std::optional<std::string> problem = sim::apply_overrides(loaded, v, s, names)) throw ScenarioError(*problem);
  return s;
}

/// Every CSV column of every logged sample (the CSV's decimation), column-major.
class ColumnCollector final : public sim::SampleObserver {
 public:
  explicit ColumnCollector(const Scenario& s) : decimation_(sim::log_decimation(s)), width_(sim::csv_columns().size()) {
    rows_.reserve(std::size_t(sim::control_steps(s) / decimation_ + 1) * width_);
  }
  bool on_sample(const sim::Sample& s) override {
    if (s.k % decimation_ == 0) {
      const std::size_t n = rows_.size();
      rows_.resize(n + width_);
      sim::csv_values(s, rows_.data() + n);
    }
    return true;
  }
  std::size_t rows() const noexcept { return rows_.size() / width_; }
  /// Column-major copy: column c is the contiguous block [c * rows, (c + 1) * rows).
  double* release_columns() const {
    const std::size_t n = rows();
    auto* out = new double[width_ * n];
    for (std::size_t r = 0; r < n; ++r)
      for (std::size_t c = 0; c < width_; ++c) out[c * n + r] = rows_[r * width_ + c];
    return out;
  }

 private:
  long long decimation_;
  std::size_t width_;
  std::vector<double> rows_;
};

/// The summary JSON exactly as bioquad_sim --summary writes it (through the same writer).
std::string summary_json(const sim::RunSummary& summary) {
  std::FILE* f = std::tmpfile();
  if (f == nullptr) throw std::runtime_error("cannot create a temporary file for the summary");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> guard(f, &std::fclose);
  sim::BufferedWriter out(fileno(f));
  sim::write_summary_json(out, summary);
  if (!out.flush()) throw std::runtime_error("cannot write the summary to a temporary file");
  std::string text;
  std::rewind(f);
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
  return text;
}

/// simulate(): runs like bioquad_sim without --out; the columns are the CSV's, the summary its JSON.
nb::dict simulate(const LoadedScenario& loaded, const Overrides& o) {
  const Scenario s = configure(loaded, o);
  ColumnCollector columns(s);
  sim::RunResult result;
  sim::Metrics metrics;
  std::string summary;
  {
    nb::gil_scoped_release unlocked;
    sim::ObserverList observers;
    observers.add(columns);
    sim::MetricsAccumulator accumulator(sim::metrics_config(s));
    observers.add(accumulator);
    result = sim::Simulator(s).run(observers);
    metrics = accumulator.result();
    summary = summary_json({s, result, metrics});
  }
  const std::size_t rows = columns.rows(), width = sim::csv_columns().size();
  double* data = columns.release_columns();
  nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<double*>(p); });
  nb::dict out;
  out["columns"] = sim::csv_columns();
  out["data"] = nb::ndarray<nb::numpy, double, nb::ndim<2>>(data, {width, rows}, owner);
  out["summary_json"] = summary;
  return out;
}

/// A campaign file's text (docs/campaign.md) as bioquad_campaign reads it; ScenarioError with its one-line
/// message (FILE:LINE:COLUMN: KEY: what) when it is not valid. `dir` resolves a relative base scenario file.
sim::Campaign campaign_of(const std::string& text, const std::string& origin, const std::string& dir) {
  std::string error;
  std::optional<sim::Campaign> c = sim::parse_campaign(text, origin, dir, error);
  if (!c) throw ScenarioError(error);
  return std::move(*c);
}

nb::dict campaign_info(const std::string& text, const std::string& origin, const std::string& dir) {
  const sim::Campaign c = campaign_of(text, origin, dir);
  std::vector<std::string> controllers;
  for (const sim::CampaignController& k : c.controllers) controllers.push_back(k.name);
  nb::dict out;
  out["name"] = c.name;
  out["flights"] = c.flights;
  out["controllers"] = controllers;
  out["fingerprint"] = c.fingerprint;
  out["columns"] = sim::row_columns(c);
  return out;
}

/// Shard k of m of a campaign (bioquad_campaign FILE --shard K/M): the rows file's text, metadata, header and
/// rows in completion order, byte for byte what the CLI writes. The GIL is released while it flies.
std::string campaign_shard(const std::string& text, const std::string& origin, const std::string& dir, long long k,
                           long long m, int threads, const std::string& engine) {
  const sim::Campaign c = campaign_of(text, origin, dir);
  sim::CampaignRun run;
  if (engine == "batch") {
    if (const std::optional<std::string> why = sim::batch_campaign_unsupported(c))
      throw std::invalid_argument("engine 'batch': the batched engine flies no flight of this campaign (" + *why + ")");
    run.engine = sim::Engine::batch;
    run.group = sim::fly_campaign_group;
  } else if (engine != "scalar") {
    throw std::invalid_argument("engine: '" + engine + "' is not an engine (scalar or batch)");
  }
  if (!sim::shard_range(c.flights, k, m, run.first, run.last))
    throw std::invalid_argument("shard " + std::to_string(k) + "/" + std::to_string(m) + ": not 1 <= K <= M");
  if (threads < 1) throw std::invalid_argument("threads: must be >= 1 (got " + std::to_string(threads) + ")");
  run.threads = threads;
  std::string rows = sim::row_header(c, std::to_string(k) + "/" + std::to_string(m), run.engine);
  {
    nb::gil_scoped_release unlocked;
    run.on_row = [&rows](const sim::FlightRow& r) { rows += r.csv; };
    sim::run_campaign(c, run);
  }
  return rows;
}

/// bioquad.Simulator: a scenario stepped one control period at a time (sim::Simulator::begin/advance). A
/// rate override sets the log rate too (stepping logs nothing; the log rate must only divide the rate).
class SteppedSimulator {
 public:
  SteppedSimulator(const LoadedScenario& loaded, const Overrides& o) : base_(configure(loaded, o)) { reset({}, {}); }

  /// Restarts from the scenario's initial state, offset by `offset` [m], with the noise reseeded if given.
  /// A copy flies the same: the original's reset replayed with every command since (copy.deepcopy, a
  /// Gymnasium env's copies). The simulator is deterministic, so the copy's state is the original's, bit for bit.
  SteppedSimulator(const SteppedSimulator& o) : base_(o.base_) {
    restart(o.offset_, o.seed_);
    for (const CascadeOutput<double>& c : o.commands_) step(c);
  }
  SteppedSimulator(SteppedSimulator&&) = default;
  SteppedSimulator& operator=(const SteppedSimulator&) = delete;

  void reset(const std::optional<In3>& offset, const std::optional<std::uint64_t>& seed) {
    restart(offset ? in3(*offset, "initial_offset_m") : Vec3<double>::Zero(), seed);
  }
  void restart(const Vec3<double>& offset, const std::optional<std::uint64_t>& seed) {
    Scenario s = base_;
    s.initial_state.p_W += offset;
    if (seed) {
      if (!s.noise)
        throw ScenarioError("seed: scenario '" + s.name + "' has no sensor noise to seed (no [noise] table)");
      s.noise->seed = *seed;
    }
    if (auto problem = sim::validate(s)) throw ScenarioError(problem->what());
    sim_.reset();
    sim_ = std::make_unique<sim::Simulator>(s);
    sample_ = &sim_->begin();
    offset_ = offset;
    seed_ = seed;
    commands_.clear();
  }
  /// The rule of Controller.update: a NaN or Inf is refused (here ValueError; the state is untouched); a
  /// finite speed outside the plant's limits is clipped to them, as the plant clips any command.
  void step_speeds(const In4& rotor_speed_radps) {
    CascadeOutput<double> command;
    command.mixer.rotor_speed_radps = speeds(rotor_speed_radps, "rotor_speed_radps");
    for (int i = 0; i < 4; ++i)
      if (!std::isfinite(command.mixer.rotor_speed_radps[i]))
        throw nb::value_error(("rotor_speed_radps[" + std::to_string(i) + "] is " +
                               shortest(command.mixer.rotor_speed_radps[i]) + ": rotor speeds must be finite")
                                  .c_str());
    command.mixer.achieved =
        RotorAllocation<double>::make(base_.controller.model).wrench(command.mixer.rotor_speed_radps);
    step(command);
  }
  void step(const CascadeOutput<double>& command) {
    if (sample_->done) throw std::logic_error("the flight has ended (" + status() + "): call reset()");
    commands_.push_back(command);
    nb::gil_scoped_release unlocked;
    sample_ = &sim_->advance(command);
  }
  const sim::SteppedSample& sample() const noexcept { return *sample_; }
  const Scenario& scenario() const noexcept { return base_; }
  std::string status() const {
    return sample_->done ? sim::status_name(sample_->result.status) : std::string("running");
  }

 private:
  Scenario base_;
  std::unique_ptr<sim::Simulator> sim_;
  const sim::SteppedSample* sample_ = nullptr;
  Vec3<double> offset_ = Vec3<double>::Zero();  ///< the last reset's, for copies
  std::optional<std::uint64_t> seed_;
  std::vector<CascadeOutput<double>> commands_;  ///< every command since that reset, for copies
};

/// One controller step's outputs, copied (a rejected step carries the previous outputs, unchanged).
struct StepOutput {
  StepResult result = StepResult::ok;
  CascadeOutput<double> out;
};

/// Builds a PlantState from the packed 12-vector [p_W, v_W, euler, w_B].
PlantState<double> state_from(const ArrayLike<12>& x) {
  return PlantState<double>::unpack(vector_of(x, "x", "numbers ([p_W, v_W, euler, w_B])"));
}

/// "[1, 2, 3]" with %.6g numbers: the reprs of the value types.
template <typename Derived> std::string text_of(const Eigen::MatrixBase<Derived>& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + sim::text::format("%.6g", double(v[i]));
  return out + "]";
}
std::string repr_of(const PlantState<double>& x) {
  return "PlantState(p_W=" + text_of(x.p_W) + ", v_W=" + text_of(x.v_W) + ", euler=" + text_of(x.euler) +
         ", w_B=" + text_of(x.w_B) + ")";
}
std::string repr_of(const ReferenceSample<double>& r) {
  return "ReferenceSample(p_W=" + text_of(r.p_W) + ", v_W=" + text_of(r.v_W) + ", a_W=" + text_of(r.a_W) +
         ", psi=" + sim::text::format("%.6g", r.psi) + ")";
}

/// A vector member as a property: reads give a numpy copy, writes take any array-like of 3 numbers.
template <typename C, typename Class>
void vec3_member(Class& cls, const char* name, Vec3<double> C::*member, const char* doc) {
  cls.def_prop_rw(
      name, [member](const C& c) { return Vec3<double>(c.*member); },
      [member, name](C& c, const In3& a) { c.*member = in3(a, name); }, doc);
}

}  // namespace
}  // namespace bioquad::python

NB_MODULE(_core, m) {
  using namespace bioquad;
  using namespace bioquad::python;
#ifdef BIOQUAD_WITH_CRAZYFLIE
  sim::register_crazyflie_controllers();
#endif
  using Vec3d = Vec3<double>;
  using Vec4d = Vec4<double>;
  m.doc() = "bioquad's controllers and simulator (the C++ of bioquad_sim, bound with nanobind)";
  m.attr("__version__") = BIOQUAD_VERSION_STRING;

  nb::exception<ScenarioError>(m, "ScenarioError", PyExc_ValueError);

  nb::enum_<StepResult>(m, "StepResult", "Outcome of a controller step; anything but ok leaves the state untouched")
      .value("ok", StepResult::ok)
      .value("invalid_dt", StepResult::invalid_dt, "dt is zero, negative or not finite")
      .value("invalid_input", StepResult::invalid_input, "a measurement or reference is NaN or Inf");

  const auto strings = [](const std::vector<std::string_view>& names) {
    return std::vector<std::string>(names.begin(), names.end());
  };
  m.def(
      "controller_names", [strings] { return strings(sim::controller_names()); },
      "Every controller pair's name (bioquad::controller_kinds), in order");
  m.def(
      "external_controller_names", [strings] { return strings(sim::external_controller_names()); },
      "The controllers this build flies beside the pairs: the Crazyflie firmware's (cf-*), when it is built in");
  m.def(
      "external_code_notice", [] { return sim::external_code_notice(); },
      "What this module links beyond bioquad's own code ('' when nothing): the Crazyflie firmware's GPL-3.0 code");
  m.def(
      "scenario_names", [strings] { return strings(sim::scenario_names()); }, "The built-in scenarios' names");

  // --- parameters -------------------------------------------------------------------------------------
  // Every parameter struct of the scenario schema (src/sim/scenario/include/bioquad/sim/schema_tables.hpp), nested
  // tables first.
  bind_params<ShuntingParams<double>>(m, "ShuntingParams", "A shunting filter, [P] Eq. (8)");
  bind_params<VehicleParams<double>>(m, "VehicleParams", "A vehicle: [P] Table 1 by default (SI units)")
      .def("hover_rotor_speed", &VehicleParams<double>::hover_rotor_speed, "Rotor speed that holds hover [rad/s]");
  bind_params<PositionParams<double>>(m, "PositionParams", "The position loop, [P] Eq. (10)-(12)");
  bind_params<AngleParams<double>>(m, "AngleParams", "The angle loop");
  bind_params<SlidingSurfaceParams<double>>(m, "SlidingSurfaceParams", "[P] Eq. (13)'s sliding surface");
  bind_params<SmcGains<double>>(m, "SmcGains", "Sliding mode with sign, [P] Eq. (19)");
  bind_params<SatGains<double>>(m, "SatGains", "Sliding mode with saturation, [P] Eq. (20)");
  bind_params<BsmcGains<double>>(m, "BsmcGains", "Bio-inspired sliding mode, [P] Eq. (21)");
  bind_params<FbsmcGains<double>>(m, "FbsmcGains", "The firmware-rate bio-inspired sliding mode");
  bind_params<RateParams<double>>(m, "RateParams", "The rate loop, [P] Eq. (13)-(21), every law's gains");
  bind_params<BioIntegralParams<double>>(m, "BioIntegralParams", "bbi's bounded disturbance integral");
  bind_params<ThrustVectorLimits<double>>(m, "ThrustVectorLimits", "Tilt and vertical limits of a thrust vector");
  bind_params<GeometricPositionParams<double>>(m, "GeometricPositionParams", "lee's position loop, [L] Eq. (15)");
  bind_params<GeometricAttitudeParams<double>>(m, "GeometricAttitudeParams", "lee's attitude law, [L] Eq. (10)-(16)");
  bind_params<Px4PositionParams<double>>(m, "Px4PositionParams", "px4's position P and velocity PID");
  bind_params<Px4AttitudeParams<double>>(m, "Px4AttitudeParams", "px4's quaternion attitude P");
  bind_params<Px4RateParams<double>>(m, "Px4RateParams", "px4's rate PID");
  bind_params<IndiParams<double>>(m, "IndiParams", "the INDI attitude law (Smeur et al. 2016)");
  bind_params<ControllerParams<double>>(m, "ControllerParams",
                                        "A cascade's gains and its own model of the vehicle ([P] Table 2 by default)");
  nb::class_<Preset<double>>(m, "Preset", "A named parameter set: vehicle, controller and the rate it was designed for")
      .def_prop_ro("name", [](const Preset<double>& p) { return std::string(p.name); })
      .def_rw("vehicle", &Preset<double>::vehicle, "The plant")
      .def_rw("controller", &Preset<double>::controller, "The controller's gains and model")
      .def_rw("control_rate_hz", &Preset<double>::control_rate_hz, "Control rate [Hz]");
  m.def(
      "preset",
      [](const std::string& name) {
        if (name == "paper") return paper_preset<double>();
        if (name == "firmware") return firmware_preset<double>();
        throw std::invalid_argument("unknown preset '" + name + "' (one of: paper, firmware)");
      },
      "name"_a, "A preset: 'paper' ([P] Tables 1-2 at 10 kHz) or 'firmware' (the same at 1 kHz)");

  // --- references and states ----------------------------------------------------------------------------
  auto reference_class =
      nb::class_<ReferenceSample<double>>(m, "ReferenceSample", "A reference at one instant (world frame W, z up)");
  reference_class.def(nb::init<>())
      .def(
          "__init__",
          [](ReferenceSample<double>* r, const In3& p_W, const std::optional<In3>& v_W, const std::optional<In3>& a_W,
             double psi) {
            new (r) ReferenceSample<double>{in3(p_W, "p_W"), in3(v_W, "v_W"), in3(a_W, "a_W"), psi};
          },
          "p_W"_a, "v_W"_a = nb::none(), "a_W"_a = nb::none(), "psi"_a = 0.0)
      .def_rw("psi", &ReferenceSample<double>::psi, "Yaw [rad]")
      .def("__repr__", [](const ReferenceSample<double>& r) { return repr_of(r); });
  vec3_member(reference_class, "p_W", &ReferenceSample<double>::p_W, "Position [m]");
  vec3_member(reference_class, "v_W", &ReferenceSample<double>::v_W, "Velocity [m/s]");
  vec3_member(reference_class, "a_W", &ReferenceSample<double>::a_W, "Acceleration [m/s^2]");
  nb::class_<Helix<double>>(m, "Helix", "[P] Sec. 4.1's helix reference")
      .def(nb::init<>())
      .def("sample", &Helix<double>::sample, "t_s"_a, "The reference at t [s]");

  auto state_class =
      nb::class_<PlantState<double>>(m, "PlantState",
                                     "The rigid body's state: p_W [m], v_W [m/s], ZYX euler (phi, theta, psi) [rad], "
                                     "body rates w_B [rad/s]");
  state_class.def(nb::init<>())
      .def(
          "__init__",
          [](PlantState<double>* x, const In3& p_W, const std::optional<In3>& v_W, const std::optional<In3>& euler,
             const std::optional<In3>& w_B) {
            new (x) PlantState<double>{in3(p_W, "p_W"), in3(v_W, "v_W"), in3(euler, "euler"), in3(w_B, "w_B")};
          },
          "p_W"_a, "v_W"_a = nb::none(), "euler"_a = nb::none(), "w_B"_a = nb::none())
      .def("pack", &PlantState<double>::pack, "[p_W, v_W, euler, w_B] as one 12-vector")
      .def_static("unpack", &state_from, "x"_a, "From [p_W, v_W, euler, w_B]")
      .def("__repr__", [](const PlantState<double>& x) { return repr_of(x); });
  vec3_member(state_class, "p_W", &PlantState<double>::p_W, "Position of the centre of mass in W [m]");
  vec3_member(state_class, "v_W", &PlantState<double>::v_W, "Velocity in W [m/s]");
  vec3_member(state_class, "euler", &PlantState<double>::euler, "ZYX Euler angles (phi, theta, psi) [rad]");
  vec3_member(state_class, "w_B", &PlantState<double>::w_B, "Body rates (p, q, r) in B [rad/s]");

  // --- the controller -------------------------------------------------------------------------------------
  nb::class_<StepOutput>(m, "ControllerOutput", "What one controller step computed (SI units, frames in names)")
      .def_ro("result", &StepOutput::result, "StepResult: ok, or why the step was rejected (outputs then unchanged)")
      .def_prop_ro("ok", [](const StepOutput& o) { return o.result == StepResult::ok; })
      .def_prop_ro(
          "rotor_speed_radps", [](const StepOutput& o) { return o.out.mixer.rotor_speed_radps; },
          "Rotor speeds w1..w4 to apply [rad/s] (rotor numbering: docs/python.md)")
      .def_prop_ro(
          "thrust_N", [](const StepOutput& o) { return o.out.command.thrust_N; }, "Commanded thrust [N]")
      .def_prop_ro(
          "tau_B", [](const StepOutput& o) { return o.out.command.tau_B; }, "Commanded torque [N m]")
      .def_prop_ro(
          "achieved_thrust_N", [](const StepOutput& o) { return o.out.mixer.achieved.thrust_N; },
          "Thrust the rotor speeds produce [N]")
      .def_prop_ro(
          "achieved_tau_B", [](const StepOutput& o) { return o.out.mixer.achieved.tau_B; },
          "Torque the rotor speeds produce [N m]")
      .def_prop_ro(
          "saturated", [](const StepOutput& o) { return o.out.mixer.saturation.any(); },
          "The mixer had to give up part of the command")
      .def_prop_ro(
          "v_c_W", [](const StepOutput& o) { return o.out.position.v_c_W; }, "Velocity command [m/s]")
      .def_prop_ro(
          "a_c_W", [](const StepOutput& o) { return o.out.position.a_c_W; }, "Acceleration command [m/s^2]")
      .def_prop_ro(
          "euler_c", [](const StepOutput& o) { return o.out.position.target.euler_c; },
          "Attitude command (phi, theta, psi) [rad]")
      .def_prop_ro(
          "w_c_B", [](const StepOutput& o) { return o.out.rate.w_c_B; }, "Rate command [rad/s]")
      .def_prop_ro(
          "e_P", [](const StepOutput& o) { return o.out.position.e_P; }, "Position error P_d - P [m]")
      .def_prop_ro(
          "e_V", [](const StepOutput& o) { return o.out.position.e_V; }, "Velocity error [m/s]")
      .def_prop_ro(
          "E_P", [](const StepOutput& o) { return o.out.position.E_P; }, "Shunting filter on e_P [m]")
      .def_prop_ro(
          "E_V", [](const StepOutput& o) { return o.out.position.E_V; }, "Shunting filter on e_V [m/s]")
      .def_prop_ro(
          "S", [](const StepOutput& o) { return o.out.rate.S; }, "Sliding surface")
      .def_prop_ro(
          "E_S", [](const StepOutput& o) { return o.out.rate.E_S; }, "Shunting filter on S [N m]");

  nb::class_<Controller<double>>(m, "Controller",
                                 "A cascade (position law, angle loop, rate law, mixer) for one controller pair")
      .def(
          "__init__",
          [](Controller<double>* c, const std::string& kind, const ControllerParams<double>& params) {
            new (c) Controller<double>(kind_of(kind), params);
          },
          "kind"_a, "params"_a = paper_preset<double>().controller)
      .def_prop_ro("kind", [](const Controller<double>& c) { return std::string(controller_name(c.kind())); })
      .def("__repr__",
           [](const Controller<double>& c) {
             return "<bioquad.Controller '" + std::string(controller_name(c.kind())) + "'>";
           })
      .def_prop_ro("params", &Controller<double>::params)
      .def("set_params", &Controller<double>::set_params, "params"_a)
      .def("reset", &Controller<double>::reset, "Zero every filter, integral and difference memory")
      .def(
          "update",
          [](Controller<double>& c, const ReferenceSample<double>& ref, const PlantState<double>& x, double dt_s) {
            const StepResult r = c.update(ref, x, dt_s);
            return StepOutput{r, c.output()};
          },
          "reference"_a, "state"_a, "dt"_a,
          "One control step of dt [s]. A rejected step (NaN/Inf input, bad dt) raises nothing: its result says "
          "why and the outputs are the previous ones");

  // --- plant and mixer --------------------------------------------------------------------------------------
  m.def(
      "derivative",
      [](const VehicleParams<double>& v, const PlantState<double>& x, const In4& rotor_speed_radps,
         const std::optional<In3>& dv_W, const std::optional<In3>& M_d_B) {
        PlantInput<double> u;
        u.rotor_speed_radps = speeds(rotor_speed_radps, "rotor_speed_radps");
        u.dv_W = in3(dv_W, "dv_W");
        u.M_d_B = in3(M_d_B, "M_d_B");
        return derivative(v, RotorAllocation<double>::make(v), x, u);
      },
      "vehicle"_a, "state"_a, "rotor_speed_radps"_a, "dv_W"_a = nb::none(), "M_d_B"_a = nb::none(),
      "[P] Eq. (1)-(4): the state's time derivative with the rotor speeds and disturbances held");
  m.def(
      "mix",
      [](const VehicleParams<double>& v, double thrust_N, const In3& tau_B) {
        const MixerOutput<double> o =
            mix(RotorAllocation<double>::make(v), Wrench<double>{thrust_N, in3(tau_B, "tau_B")});
        return std::make_pair(Vec4d(o.rotor_speed_radps), o.saturation.any());
      },
      "vehicle"_a, "thrust_N"_a, "tau_B"_a,
      "[P] Eq. (4) inverted with the saturation policy: (rotor speeds [rad/s], saturated)");
  m.def(
      "wrench",
      [](const VehicleParams<double>& v, const In4& rotor_speed_radps) {
        const Wrench<double> w =
            RotorAllocation<double>::make(v).wrench(speeds(rotor_speed_radps, "rotor_speed_radps"));
        return std::make_pair(w.thrust_N, Vec3d(w.tau_B));
      },
      "vehicle"_a, "rotor_speed_radps"_a, "[P] Eq. (4): (thrust [N], torque tau_B [N m]) at the rotor speeds");

  // --- scenarios and the simulator -----------------------------------------------------------------------
  nb::class_<LoadedScenario>(m, "Scenario", "A scenario (docs/scenarios.md), read from a file or a built-in")
      .def_prop_ro("name", [](const LoadedScenario& s) { return s.scenario.name; })
      .def_prop_ro("description", [](const LoadedScenario& s) { return s.scenario.description; })
      .def_prop_ro(
          "origin", [](const LoadedScenario& s) { return s.origin; }, "The path, or builtin:NAME")
      .def_prop_ro("controller", [](const LoadedScenario& s) { return std::string(controller_name(s.scenario.kind)); })
      .def_prop_ro("duration_s", [](const LoadedScenario& s) { return s.scenario.duration_s; })
      .def_prop_ro("control_rate_hz", [](const LoadedScenario& s) { return s.scenario.control_rate_hz; })
      .def_prop_ro("log_rate_hz", [](const LoadedScenario& s) { return s.scenario.log_rate_hz; })
      .def_prop_ro(
          "vehicle", [](const LoadedScenario& s) { return s.scenario.vehicle; }, "The plant (a copy)")
      .def_prop_ro(
          "controller_params", [](const LoadedScenario& s) { return controller_params(s.scenario); },
          "The controller's gains and model (a copy)")
      .def("__repr__",
           [](const LoadedScenario& s) { return "<bioquad.Scenario '" + s.scenario.name + "' from " + s.origin + ">"; })
      .def(
          "keys",
          [](const LoadedScenario& s) {
            std::vector<std::string> out;
            for (const sim::KeyInfo& k : sim::numeric_keys(s.scenario)) out.push_back(k.path);
            return out;
          },
          "Every numeric key path of the scenario schema, in schema order (docs/scenarios.md)")
      .def_static(
          "sections",
          [] {
            std::vector<std::string> out;
            for (const auto& section : scenario_sections()) out.push_back(section.first);
            return out;
          },
          "The sections of a scenario file in file order: 'top' (the keys at its top level), then its tables "
          "(docs/scenarios.md)")
      .def("section", &section_keys, "name"_a,
           "Every numeric key of one section (a name of sections()) with its value, e.g. s.section('motor'); "
           "None for a limit that is not set")
      .def("__getitem__", &get_key, "path"_a,
           "A numeric key by its path, e.g. s['vehicle.mass_kg'], s['initial_state.p_W'], s['noise.seed']; "
           "None for a limit that is not set")
      .def("__setitem__", &set_key, "path"_a, "value"_a,
           "Set a numeric key (validated: a value the scenario cannot run with raises ScenarioError and is not kept)")
      .def(
          "unit", [](const LoadedScenario& s, const std::string& path) { return key_info(s.scenario, path).unit; },
          "path"_a, "The key's SI unit")
      .def("copy", [](const LoadedScenario& s) { return LoadedScenario(s); })
      .def("__getstate__", &pickle_scenario)
      .def("__setstate__", &unpickle_scenario)
      .def(
          "to_toml", [](const LoadedScenario& s) { return sim::scenario_toml(s.scenario); },
          "The scenario as a complete scenario file (every key, with its unit and meaning)");
  m.def("load_scenario", &load, "name"_a,
        "A scenario file (a name ending in .toml) or a built-in by name, as bioquad_sim --scenario reads it. "
        "Raises ScenarioError with the CLI's one-line message (FILE:LINE:COLUMN: KEY: why)");
  m.def("load_scenario", &load_path, "path"_a,
        "A scenario file given as a path object (pathlib.Path, os.PathLike): always a file, whatever its suffix");
  m.def("parse_scenario", &parse, "text"_a, "origin"_a = "<string>", "A scenario from TOML text");
  m.def("dump_scenario", &dump, "name"_a, "A built-in scenario as a file to start from (bioquad_sim --dump-scenario)");
  nb::class_<SteppedSimulator>(m, "Simulator",
                               "A scenario flown one control period at a time: the same integrator, disturbances, "
                               "sensor noise, safety limits and faults as simulate() and bioquad_sim")
      .def(
          "__init__",
          [](SteppedSimulator* p, const LoadedScenario& s, std::optional<double> duration, std::optional<double> rate,
             std::optional<double> rtol, std::optional<double> atol) {
            new (p) SteppedSimulator(
                s, {std::nullopt, duration, rate, rate, rtol, atol, std::nullopt, std::nullopt, std::nullopt});
          },
          "scenario"_a, "duration"_a = nb::none(), "rate"_a = nb::none(), "rtol"_a = nb::none(), "atol"_a = nb::none())
      .def(
          "__init__",
          [](SteppedSimulator* p, const std::string& name, std::optional<double> duration, std::optional<double> rate,
             std::optional<double> rtol, std::optional<double> atol) {
            new (p) SteppedSimulator(
                load(name), {std::nullopt, duration, rate, rate, rtol, atol, std::nullopt, std::nullopt, std::nullopt});
          },
          "scenario"_a, "duration"_a = nb::none(), "rate"_a = nb::none(), "rtol"_a = nb::none(), "atol"_a = nb::none(),
          "A built-in scenario by name or a FILE.toml")
      .def(
          "__init__",
          [](SteppedSimulator* p, const std::filesystem::path& path, std::optional<double> duration,
             std::optional<double> rate, std::optional<double> rtol, std::optional<double> atol) {
            new (p) SteppedSimulator(load_path(path), {std::nullopt, duration, rate, rate, rtol, atol, std::nullopt,
                                                       std::nullopt, std::nullopt});
          },
          "scenario"_a, "duration"_a = nb::none(), "rate"_a = nb::none(), "rtol"_a = nb::none(), "atol"_a = nb::none(),
          "A scenario file given as a path object (always a file, whatever its suffix)")
      .def("__copy__", [](const SteppedSimulator& p) { return SteppedSimulator(p); })
      .def(
          "__deepcopy__", [](const SteppedSimulator& p, nb::handle) { return SteppedSimulator(p); }, "memo"_a,
          "A simulator at the same point of the same flight (the flight so far replayed)")
      .def("reset", &SteppedSimulator::reset, "initial_offset_m"_a = nb::none(), "seed"_a = nb::none(),
           "Back to the scenario's initial state (offset in p_W by initial_offset_m [m]; sensor noise reseeded)")
      .def(
          "step", [](SteppedSimulator& p, const StepOutput& o) { p.step(o.out); }, "command"_a,
          "Hold a controller step's output (its rotor speeds; its saturation counts for the saturation limit)")
      .def("step", &SteppedSimulator::step_speeds, "rotor_speed_radps"_a,
           "Hold these rotor speeds [rad/s] (rotors 1..4) for one control period. A NaN or Inf raises "
           "ValueError (nothing is flown); a finite speed outside the plant's limits is clipped to them")
      .def_prop_ro(
          "k", [](const SteppedSimulator& p) { return p.sample().k; }, "Index of the current sample")
      .def_prop_ro(
          "t_s", [](const SteppedSimulator& p) { return p.sample().t_s; }, "Time of the current sample [s]")
      .def_prop_ro(
          "dt", [](const SteppedSimulator& p) { return 1.0 / p.scenario().control_rate_hz; }, "The control period [s]")
      .def_prop_ro(
          "steps", [](const SteppedSimulator& p) { return sim::control_steps(p.scenario()); },
          "Control periods in the flight")
      .def_prop_ro(
          "state", [](const SteppedSimulator& p) { return p.sample().state; }, "The plant's state")
      .def_prop_ro(
          "measured", [](const SteppedSimulator& p) { return p.sample().measured; },
          "What a controller is given: the state plus the scenario's sensor noise, or the estimate "
          "(estimator = \"complementary\")")
      .def_prop_ro("reference", [](const SteppedSimulator& p) { return p.sample().reference; })
      .def_prop_ro(
          "dv_W", [](const SteppedSimulator& p) { return p.sample().dv_W; }, "Force disturbance [N]")
      .def_prop_ro(
          "dtau_B", [](const SteppedSimulator& p) { return p.sample().dtau_B; }, "Torque disturbance [N m]")
      .def_prop_ro(
          "wind_W", [](const SteppedSimulator& p) { return p.sample().wind_W; },
          "Wind at the vehicle, mean plus turbulence, world frame [m/s] (zero without [wind])")
      .def_prop_ro(
          "rotor_speed_radps", [](const SteppedSimulator& p) { return p.sample().rotor_speed_radps; },
          "The plant's rotor speeds (motor lag: its states; else the command held)")
      .def_prop_ro("done", [](const SteppedSimulator& p) { return p.sample().done; })
      .def_prop_ro("status", &SteppedSimulator::status, "running, complete or fault")
      .def_prop_ro(
          "fault",
          [](const SteppedSimulator& p) -> std::optional<std::string> {
            const sim::RunResult& r = p.sample().result;
            if (r.status != sim::RunStatus::fault) return std::nullopt;
            return r.fault;
          },
          "The one-line reason of a fault, else None")
      .def_prop_ro("fault_cause",
                   [](const SteppedSimulator& p) -> std::optional<std::string> {
                     const sim::RunResult& r = p.sample().result;
                     if (r.status != sim::RunStatus::fault) return std::nullopt;
                     return std::string(sim::fault_name(r.cause));
                   })
      .def_prop_ro("has_noise", [](const SteppedSimulator& p) { return p.scenario().noise.has_value(); })
      .def_prop_ro("vehicle", [](const SteppedSimulator& p) { return p.scenario().vehicle; })
      .def(
          "controller",
          [](const SteppedSimulator& p) {
            return Controller<double>(p.scenario().kind, controller_params(p.scenario()));
          },
          "A new controller with the scenario's pair and gains");

  m.def(
      "_simulate",
      [](const LoadedScenario& s, std::optional<std::string> controller, std::optional<double> duration,
         std::optional<double> rate, std::optional<double> log_rate, std::optional<std::uint64_t> seed,
         std::optional<double> rtol, std::optional<double> atol, std::optional<std::string> integrator,
         std::optional<long long> substeps) {
        return simulate(s, {controller, duration, rate, log_rate, rtol, atol, seed, integrator, substeps});
      },
      "scenario"_a, "controller"_a = nb::none(), "duration"_a = nb::none(), "rate"_a = nb::none(),
      "log_rate"_a = nb::none(), "seed"_a = nb::none(), "rtol"_a = nb::none(), "atol"_a = nb::none(),
      "integrator"_a = nb::none(), "substeps"_a = nb::none());

  m.def("_campaign_info", &campaign_info, "text"_a, "origin"_a, "dir"_a,
        "A campaign's name, flights, controllers, fingerprint and row columns; ScenarioError if it is not valid");
  m.def("_campaign_shard", &campaign_shard, "text"_a, "origin"_a, "dir"_a, "k"_a, "m"_a, "threads"_a = 1,
        "engine"_a = "scalar",
        "Shard k of m of a campaign: the text of its rows file, as bioquad_campaign --shard k/m [--engine E] "
        "writes it");

  // --- the batched engine (bioquad/sim/batch.hpp): bioquad.gym.QuadrotorVectorEnv's core -----------------
  nb::class_<sim::BatchEnv>(m, "_BatchEnv", "N drones of one scenario stepped by one call (sim::BatchEnv)")
      .def(
          "__init__",
          [](sim::BatchEnv* p, const LoadedScenario& s, int n, const std::string& action,
             std::optional<double> duration, std::optional<double> rate, double start_spread_m, double max_rate_radps,
             unsigned threads) {
            const Scenario flown = configure(s, {std::nullopt, duration, rate, rate, std::nullopt, std::nullopt,
                                                 std::nullopt, std::string("rk4"), std::nullopt});
            sim::BatchEnv::Options o;
            if (action == "rotor_speeds") {
              o.action = sim::BatchAction::rotor_speeds;
            } else if (action == "thrust_rates") {
              o.action = sim::BatchAction::thrust_rates;
            } else {
              throw std::invalid_argument("action: '" + action + "' is not one of rotor_speeds, thrust_rates");
            }
            o.start_spread_m = start_spread_m;
            o.max_rate_radps = max_rate_radps;
            o.threads = threads;
            new (p) sim::BatchEnv(flown, n, o);
          },
          "scenario"_a, "n"_a, "action"_a, "duration"_a = nb::none(), "rate"_a = nb::none(), "start_spread_m"_a = 0.5,
          "max_rate_radps"_a = 10.0, "threads"_a = 1)
      .def_prop_ro("size", &sim::BatchEnv::size)
      .def(
          "reset",
          [](sim::BatchEnv& e,
             std::optional<nb::ndarray<const std::uint8_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>> mask,
             std::optional<nb::ndarray<const std::uint64_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>> seeds) {
            const std::size_t n = std::size_t(e.size());
            if ((mask && mask->shape(0) != n) || (seeds && seeds->shape(0) != n))
              throw std::invalid_argument("reset: mask and seeds need one entry per drone (" + std::to_string(n) + ")");
            e.reset(mask ? mask->data() : nullptr, seeds ? seeds->data() : nullptr);
          },
          "mask"_a = nb::none(), "seeds"_a = nb::none())
      .def(
          "step",
          [](sim::BatchEnv& e, nb::ndarray<const float, nb::ndim<2>, nb::c_contig, nb::device::cpu> actions) {
            if (actions.shape(0) != std::size_t(e.size()) ||
                actions.shape(1) != std::size_t(sim::BatchEnv::action_size))
              throw std::invalid_argument("step: actions must be (" + std::to_string(e.size()) + ", 4) float32");
            nb::gil_scoped_release unlocked;
            e.step(actions.data());
          },
          "actions"_a)
      .def(
          "_views",
          [](nb::handle self) {
            const sim::BatchEnv& e = nb::cast<const sim::BatchEnv&>(self);
            const std::size_t n = std::size_t(e.size());
            using Obs = nb::ndarray<nb::numpy, const float, nb::ndim<2>>;
            using Doubles = nb::ndarray<nb::numpy, const double, nb::ndim<1>>;
            using Flags = nb::ndarray<nb::numpy, const bool, nb::ndim<1>>;
            return nb::make_tuple(
                Obs(e.observations(), {n, std::size_t(sim::BatchEnv::observation_size)}, self),
                Doubles(e.rewards(), {n}, self), Flags(reinterpret_cast<const bool*>(e.terminated()), {n}, self),
                Flags(reinterpret_cast<const bool*>(e.truncated()), {n}, self), Doubles(e.times(), {n}, self));
          },
          "The outputs as read-only numpy views of the engine's buffers (observations, rewards, terminated, "
          "truncated, times), valid for the engine's life and rewritten by each reset/step");
}
