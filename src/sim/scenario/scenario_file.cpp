// The scenario file loader (schema: docs/scenarios.md): the schema readers. Structure and types are checked
// here, with the location of every key, through the general TOML reader (toml_reader.hpp); the values
// themselves are checked by validate(), whose keys are located back in the file (source_errors.cpp).
// Files come from disk through scenario_io.cpp; every text passes the ASCII guard (ascii_guard.hpp).
#include <bioquad/sim/scenario_file.hpp>

#include <bioquad/sim/crazyflie_scenario.hpp>
#include <bioquad/sim/external_controller.hpp>
#include <bioquad/sim/input_limits.hpp>

#include "ascii_guard.hpp"
#include <bioquad/sim/schema_tables.hpp>
#include <bioquad/sim/source_errors.hpp>
#include <bioquad/sim/toml_reader.hpp>

#include <set>
#include <utility>
#include <vector>

namespace bioquad::sim {
namespace {

using detail::LoadFailure;
using detail::location_of;
using detail::TableReader;
using text::join;

using schema::Key;
using schema::Named;
using schema::Schema;

template <typename Choice, std::size_t N>
bool choose(TableReader& t, std::string_view key, const Named<Choice> (&choices)[N], Choice& out) {
  std::string text;
  if (!t.text(key, text)) return false;
  std::vector<std::string> names;
  for (const auto& c : choices) {
    if (text == c.name) {
      out = c.value;
      return true;
    }
    names.emplace_back(std::string("\"") + c.name + "\"");
  }
  throw LoadFailure{t.path().empty() ? std::string(key) : t.path() + "." + std::string(key),
                    {},
                    "unknown value \"" + text + "\" (one of: " + join(names) + ")"};
}

/// Reads one table of the schema (schema_tables.hpp) from a TableReader; the table's own rules (required
/// keys, D = -B for a filter given B only) are applied here, the ranges by validate().
class Reader {
 public:
  explicit Reader(TableReader& t) : t_(t) {}

  void number(const Key& k, double& x) { given(k, t_.number(k.name, x)); }
  template <int N> void vector(const Key& k, Eigen::Matrix<double, N, 1>& x) { given(k, t_.vector(k.name, x)); }
  void flag(const Key& k, bool& x) { given(k, t_.flag(k.name, x)); }
  template <typename Choice, std::size_t N> void choice(const Key& k, Choice& x, const Named<Choice> (&names)[N]) {
    given(k, choose(t_, k.name, names, x));
  }
  void optional_number(const Key& k, std::optional<double>& x) {
    double value = 0;
    if (given(k, t_.number(k.name, value))) x = value;
  }
  void count(const Key& k, int& x) {
    long long value = 0;
    if (!given(k, t_.integer(k.name, value))) return;
    if (!(double(value) >= k.bounds.lo && double(value) <= k.bounds.hi))
      t_.fail_value(k.name, "must be a whole number in [" + std::to_string((long long)k.bounds.lo) + ", " +
                                std::to_string((long long)k.bounds.hi) + "] (got " + std::to_string(value) + ")");
    x = int(value);
  }
  void seed(const Key& k, std::uint64_t& x) {
    long long value = 0;
    if (!given(k, t_.integer(k.name, value))) return;
    // a TOML integer is at most 2^63 - 1 = max_seed; a larger one is refused by the parse (seed_overflow)
    if (value < 0)
      t_.fail_value(
          k.name, std::string("must be a whole number in ") + seed_range_text + " (got " + std::to_string(value) + ")");
    x = std::uint64_t(value);
  }
  template <typename T> void table(const Key& k, T& sub) {
    std::optional<TableReader> child = t_.table(k.name);
    if (!given(k, child.has_value())) return;
    read(*child, sub);
  }
  template <typename T> void rows(const Key& k, std::vector<T>& out) {
    std::vector<TableReader> list = t_.tables(k.name);
    if (!given(k, !list.empty())) return;
    out.clear();
    for (TableReader& row : list) {
      T x;
      read(row, x);
      out.push_back(x);
    }
  }

  /// Reads every key of T's table from t, then rejects the keys the table does not have.
  template <typename T> static void read(TableReader& t, T& x) {
    Reader r(t);
    Schema<T>::fields(r, x);
    if constexpr (std::is_same_v<T, ShuntingParams<double>>)
      if (r.given_.count("B") != 0 && r.given_.count("D") == 0) x.D = -x.B;  // the symmetric form [P] uses
    t.done();
  }

 private:
  bool given(const Key& k, bool present) {
    if (present) given_.insert(k.name);
    else if (k.required) t_.missing(k.name);
    return present;
  }
  TableReader& t_;
  std::set<std::string> given_;
};

void read_controller(TableReader& t, Scenario& s) {
  std::string name;
  if (t.text("name", name))
    if (std::optional<std::string> why = set_controller_by_name(s, name))
      throw LoadFailure{"controller.name", {}, *why};
  Reader r(t);
  Schema<LoopRates>::fields(r, s.loop_rates);
  Schema<ControllerParams<double>>::fields(r, s.controller);
  t.done();
}

/// [reference]: its `kind` first, then the table of that kind (schema::reference_kinds).
ReferenceVariant read_reference(TableReader& t) {
  std::string kind;
  if (!t.text("kind", kind)) t.missing("kind");
  std::optional<ReferenceVariant> out;
  std::vector<std::string> names;
  schema::reference_kinds([&](const char* name, const auto& defaults) {
    names.emplace_back(std::string("\"") + name + "\"");
    if (kind != name) return;
    auto x = defaults;
    Reader::read(t, x);
    out = schema::reference_of(std::move(x));
  });
  if (!out) throw LoadFailure{t.path() + ".kind", {}, "unknown value \"" + kind + "\" (one of: " + join(names) + ")"};
  return std::move(*out);
}

/// Keys of schema version 1 that version 2 moved (the split of RateParams by law), old path -> new path.
constexpr std::pair<std::string_view, std::string_view> moved_in_version_2[] = {
    {"controller.rate.a1", "controller.rate.surface.a1"},
    {"controller.rate.a2", "controller.rate.surface.a2"},
    {"controller.rate.k_e", "controller.rate.surface.k_e"},
    {"controller.rate.k_s_sign", "controller.rate.smc.k_s"},
    {"controller.rate.k_s_saturation", "controller.rate.sat.k_s"},
    {"controller.rate.saturation_bound", "controller.rate.sat.bound"},
    {"controller.rate.sliding_filter", "controller.rate.bsmc.filter (and controller.rate.fbsmc.filter)"},
    {"controller.rate.firmware_rate_gain", "controller.rate.fbsmc.rate_gain"},
    {"controller.rate.firmware_integral_gain", "controller.rate.fbsmc.integral_gain"},
    {"controller.rate.firmware_surface_gain", "controller.rate.fbsmc.surface_gain"},
};

/// A file of an older schema version is refused; for version 1 the message names the first key it sets
/// that moved, or says that none did.
[[noreturn]] void refuse_version(const toml::table& root, const toml::node& version_node, long long version) {
  if (version == 1) {
    for (const auto& [from, to] : moved_in_version_2)
      if (const toml::node* n = root.at_path(from).node())
        throw LoadFailure{std::string(from), location_of(*n),
                          "moved to " + std::string(to) + " in schema version 2; rename it and set schema_version = 2"};
    throw LoadFailure{"schema_version", location_of(version_node),
                      "this bioquad_sim reads schema version 2; no key this file sets moved, so "
                      "schema_version = 2 is the only change it needs"};
  }
  throw LoadFailure{"schema_version", location_of(version_node),
                    "this bioquad_sim reads schema version " + std::to_string(scenario_schema_version) + ", not " +
                        std::to_string(version)};
}

/// Reads each section of the schema (schema::scenario_sections) from the file's root table.
class SectionReader {
 public:
  explicit SectionReader(TableReader& root) : root_(root) {}

  template <typename Fields> void section(const schema::Section& sec, schema::ScenarioKeys<Fields, Scenario> k) {
    if (*sec.key == '\0') {
      Reader r(root_);
      Fields::fields(r, k.s);
    } else if (auto t = root_.table(sec.key)) {
      Reader r(*t);
      Fields::fields(r, k.s);
      t->done();
    }
  }
  void section(const schema::Section& sec, schema::ControllerSection<Scenario> c) {
    c.s.controller.model = c.s.vehicle;  // the controller's model is the plant unless [controller.model] says otherwise
    if (auto t = root_.table(sec.key)) read_controller(*t, c.s);
  }
  void section(const schema::Section& sec, ReferenceVariant& r) {
    auto t = root_.table(sec.key);
    if (!t) root_.missing(sec.key);
    r = read_reference(*t);
  }
  template <typename T> void section(const schema::Section& sec, schema::OptionalSection<T> o) {
    if (auto t = root_.table(sec.key)) {
      T x = o.defaults;
      Reader::read(*t, x);
      o.member = x;
    }
  }
  template <typename T> void section(const schema::Section& sec, T& x) {
    if (auto t = root_.table(sec.key)) Reader::read(*t, x);
  }

 private:
  TableReader& root_;
};

/// The file's own keys (schema::file_keys), read from the top-level table.
class FileKeyReader {
 public:
  FileKeyReader(const toml::table& file, TableReader& root) : file_(file), root_(root) {}
  void version(const char* key, const char*) {
    long long version = 0;
    if (!root_.integer(key, version)) root_.missing(key);
    if (version != scenario_schema_version) refuse_version(file_, *file_.get(key), version);
  }
  void text(const char* key, std::string& member, const char*, const char*) { root_.text(key, member); }

 private:
  const toml::table& file_;
  TableReader& root_;
};

void read_scenario(const toml::table& file, TableReader& root, Scenario& s) {
  FileKeyReader keys(file, root);
  schema::file_keys(keys, s);
  // the preset is applied before anything else by parse_scenario; its section reads it here to check it
  SectionReader sections(root);
  schema::scenario_sections(sections, s);
  root.done();
}

}  // namespace
/// What a file does not set: the `paper` preset ([P] Table 1 and 2), bb-bsmc, at rest at the origin,
/// no disturbance, noise, lag or limit, and the measured integrator defaults.
Scenario default_scenario(const std::string& name) {
  const Preset<double> preset = paper_preset<double>();
  Scenario s;
  s.name = name;
  s.vehicle = preset.vehicle;
  s.controller = preset.controller;
  s.control_rate_hz = preset.control_rate_hz;
  s.log_rate_hz = default_log_rate_hz;
  s.method = default_method;
  s.rtol = default_rtol;
  s.atol = default_atol;
  s.substeps = default_substeps;
  return s;
}

Scenario preset_scenario(ScenarioPreset preset, const std::string& name) {
  if (preset == ScenarioPreset::crazyflie) return crazyflie_default_scenario(name);
  return default_scenario(name);
}

std::optional<LoadedScenario> parse_scenario(std::string_view text, const std::string& origin,
                                             const std::string& default_name, std::string& error) {
  LoadedScenario loaded;
  loaded.origin = origin;
  loaded.scenario = default_scenario(default_name);
  if (const auto at = detail::first_non_ascii(text)) {
    error =
        detail::format_error(origin, *at, "", "a non-ASCII character: scenario files are ASCII (docs/scenarios.md)");
    return std::nullopt;
  }
  if (const auto e = check_input_limits(text))
    return error = detail::format_error(origin, {e->line, e->column}, "", e->message), std::nullopt;
  try {
    const toml::table root = toml::parse(text, origin);
    // The preset first: every other key overrides what it sets (an unknown name is refused below).
    if (const std::optional<std::string> preset = root["preset"].value<std::string>())
      for (const auto& p : schema::scenario_presets)
        if (*preset == p.name) loaded.scenario = preset_scenario(p.value, default_name);
    TableReader reader(root, "", loaded);
    read_scenario(root, reader, loaded.scenario);
  } catch (const toml::parse_error& e) {
    error = detail::syntax_error(origin, text, e);
    return std::nullopt;
  } catch (const std::bad_alloc&) {
    error = detail::format_error(origin, {}, "", "out of memory while reading the scenario");
    return std::nullopt;
  } catch (const LoadFailure& f) {
    // A failure without a position (a value read fine but not accepted) is located like a validate() error.
    error =
        f.where.line > 0 ? detail::format_error(origin, f.where, f.key, f.message) : loaded.locate({f.key, f.message});
    return std::nullopt;
  }
  if (auto problem = validate(loaded.scenario)) {
    error = loaded.locate(*problem);
    return std::nullopt;
  }
  return loaded;
}

}  // namespace bioquad::sim
