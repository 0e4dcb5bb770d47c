// The campaign file loader (format: docs/campaign.md). Every problem is one line
// "FILE:LINE:COLUMN: KEY: what", located at the key (or its table) in the file.
#include <bioquad/sim/campaign.hpp>
#include <bioquad/sim/external_controller.hpp>

#include <bioquad/sim/input_limits.hpp>
#include <bioquad/sim/read_file.hpp>
#include <bioquad/sim/scenario_file.hpp>
#include <bioquad/sim/summary.hpp>

#include <bioquad/sim/schema.hpp>

#include <bioquad/sim/source_errors.hpp>
#include <bioquad/sim/toml_reader.hpp>

#include <toml++/toml.h>

#include <cmath>
#include <cstring>
#include <set>

namespace bioquad::sim {
namespace {

using detail::LoadFailure;
using detail::location_of;
using Reader = detail::TableReader;

std::string g(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

/// FNV-1a, 64 bits: the campaign's fingerprint (not a security property, an identity).
std::uint64_t fnv1a(std::string_view s, std::uint64_t h = 0xcbf29ce484222325ULL) {
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

Distribution read_distribution(Reader& r, const std::string& key) {
  Distribution d;
  const toml::node* kind_node = r.take("distribution");
  if (kind_node == nullptr) r.missing("distribution");
  const auto* kind = kind_node->as_string();
  bool known = false;
  if (kind != nullptr)
    for (DistributionKind k :
         {DistributionKind::fixed, DistributionKind::uniform, DistributionKind::normal,
          DistributionKind::truncated_normal, DistributionKind::log_uniform, DistributionKind::choice})
      if (kind->get() == distribution_name(k)) {
        d.kind = k;
        known = true;
      }
  if (!known)
    r.fail("distribution", *kind_node,
           "must be one of \"fixed\", \"uniform\", \"normal\", \"truncated_normal\", \"log_uniform\", \"choice\"");
  if (const toml::node* a = r.take("apply")) {
    const auto* s = a->as_string();
    bool ok = false;
    for (Apply x : {Apply::absolute, Apply::relative, Apply::factor, Apply::offset})
      if (s != nullptr && s->get() == apply_name(x)) {
        d.apply = x;
        ok = true;
      }
    if (!ok)
      r.fail("apply", *a,
             "must be \"absolute\", \"relative\" (base (1 + x)), \"factor\" (base x) or \"offset\" (base + x)");
  }
  auto need = [&](std::string_view k) {
    std::optional<double> x = r.number(k);
    if (!x) r.missing(k);
    return *x;
  };
  const toml::node& at = *kind_node;
  switch (d.kind) {
    case DistributionKind::fixed:
      d.value = need("value");
      break;
    case DistributionKind::uniform:
    case DistributionKind::log_uniform:
      d.min = need("min");
      d.max = need("max");
      if (!(d.min <= d.max)) r.fail("max", *r.take("max"), "must be >= min (" + g(d.max) + " < " + g(d.min) + ")");
      if (d.kind == DistributionKind::uniform && !std::isfinite(d.max - d.min))  // min + (max - min) u
        r.fail("max", *r.take("max"), "max - min must be a finite number (" + g(d.max) + " - " + g(d.min) + ")");
      if (d.kind == DistributionKind::log_uniform && !(d.min > 0))
        r.fail("min", *r.take("min"), "must be > 0 for a log-uniform distribution (got " + g(d.min) + ")");
      break;
    case DistributionKind::normal:
    case DistributionKind::truncated_normal:
      d.mean = need("mean");
      d.sd = need("sd");
      if (!(d.sd >= 0)) r.fail("sd", *r.take("sd"), "must be >= 0 (got " + g(d.sd) + ")");
      if (d.kind == DistributionKind::truncated_normal) {
        d.min = need("min");
        d.max = need("max");
        if (!(d.min <= d.max)) r.fail("max", *r.take("max"), "must be >= min (" + g(d.max) + " < " + g(d.min) + ")");
        const auto cdf = [&](double x) {
          return d.sd > 0 ? 0.5 * std::erfc(-(x - d.mean) / (d.sd * std::sqrt(2.0))) : (x >= d.mean ? 1.0 : 0.0);
        };
        if (cdf(d.max) - cdf(d.min) < 1e-3 && !(d.sd == 0 && d.mean >= d.min && d.mean <= d.max))
          r.fail("min", *r.take("min"),
                 "the truncation [" + g(d.min) + ", " + g(d.max) + "] holds less than 0.1 % of N(" + g(d.mean) + ", " +
                     g(d.sd) + "^2)");
      }
      break;
    case DistributionKind::choice: {
      const toml::node* v = r.take("values");
      if (v == nullptr) r.missing("values");
      const toml::array* a = v->as_array();
      if (a == nullptr || a->empty()) r.fail("values", *v, "must be a non-empty array of numbers");
      for (const toml::node& x : *a) d.values.push_back(r.number_of(x, "values"));
      break;
    }
  }
  (void)at;
  (void)key;
  return d;
}

void read_controllers(Reader& root, Campaign& c, double rate_hz) {
  const toml::node* n = root.take("controllers");
  if (n == nullptr) root.missing("controllers");
  auto add = [&](const std::string& name, const toml::node& at, std::optional<double> rate) {
    CampaignController k;
    k.name = name;
    Scenario named;
    if (std::optional<std::string> why = set_controller_by_name(named, name))
      throw LoadFailure{"controllers", location_of(at), *why};
    k.kind = named.kind;
    for (const CampaignController& other : c.controllers)
      if (other.name == name) throw LoadFailure{"controllers", location_of(at), "\"" + name + "\" is listed twice"};
    k.control_rate_hz = rate.value_or(rate_hz);
    c.controllers.push_back(k);
  };
  if (const auto* s = n->as_string()) {
    if (s->get() != "all") root.fail("controllers", *n, "must be \"all\" or an array of controller names");
    for (const auto& x : controller_kinds) add(x.name, *n, std::nullopt);
    return;
  }
  const toml::array* a = n->as_array();
  if (a == nullptr || a->empty()) root.fail("controllers", *n, "must be \"all\" or a non-empty array");
  for (const toml::node& e : *a) {
    if (const auto* s = e.as_string()) {
      add(s->get(), e, std::nullopt);
    } else if (const auto* t = e.as_table()) {
      Reader r(*t, "controllers");
      const std::optional<std::string> name = r.text("name");
      if (!name) r.missing("name");
      const std::optional<double> rate = r.number("control_rate_hz");
      if (rate && !control_rate_range.contains(*rate))
        r.fail("control_rate_hz", *r.take("control_rate_hz"), g(*rate) + " is out of range [1, 1e+06]");
      r.done();
      add(*name, e, rate);
    } else {
      root.fail("controllers", e, "each entry must be a controller name or { name = ..., control_rate_hz = ... }");
    }
  }
}

void read_campaign(Reader& root, Campaign& c, const std::string& dir, std::string& base_text) {
  const std::optional<long long> version = root.integer("schema_version");
  if (!version) root.missing("schema_version");
  if (*version != campaign_schema_version)
    root.fail("schema_version", *root.take("schema_version"),
              "this bioquad_campaign reads schema version " + std::to_string(campaign_schema_version) + ", not " +
                  std::to_string(*version));
  if (auto name = root.text("name")) c.name = *name;
  const std::optional<std::string> base = root.text("scenario");
  if (!base) root.missing("scenario");
  c.base = *base;
  std::string error;
  std::optional<LoadedScenario> loaded;
  if (c.base.size() > 5 && c.base.compare(c.base.size() - 5, 5, ".toml") == 0) {
    c.base_origin = c.base[0] == '/' || dir.empty() ? c.base : dir + "/" + c.base;
    if (auto text = read_regular_file(c.base_origin, error, "scenario", input_limits.max_bytes)) {
      base_text = *text;
      loaded = parse_scenario(*text, c.base_origin, c.base.substr(c.base.find_last_of('/') + 1), error);
    }
  } else if (auto text = builtin_scenario_text(c.base)) {
    c.base_origin = "builtin:" + c.base;
    base_text = *text;
    loaded = parse_scenario(*text, c.base_origin, c.base, error);
  } else {
    std::string names;
    for (auto n : scenario_names()) names += (names.empty() ? "" : ", ") + std::string(n);
    error = "unknown scenario \"" + c.base + "\" (one of: " + names + ", or a FILE.toml)";
  }
  if (!loaded) root.fail("scenario", *root.take("scenario"), error);
  Scenario& s = c.scenario = loaded->scenario;

  const std::optional<long long> flights = root.integer("flights");
  if (!flights) root.missing("flights");
  if (*flights < 1 || *flights > (1LL << 40))
    root.fail("flights", *root.take("flights"), "must be in [1, 2^40] (got " + std::to_string(*flights) + ")");
  c.flights = *flights;
  const std::optional<long long> seed = root.integer("seed");
  if (!seed) root.missing("seed");
  if (*seed < 0)
    root.fail("seed", *root.take("seed"),
              std::string("must be a whole number in ") + seed_range_text + " (got " + std::to_string(*seed) + ")");
  c.seed = std::uint64_t(*seed);

  // Settings of the base scenario the campaign overrides (each checked by validate() below).
  if (auto x = root.number("duration_s")) s.duration_s = *x;
  if (auto x = root.number("control_rate_hz")) s.control_rate_hz = *x;
  if (auto x = root.number("log_rate_hz")) s.log_rate_hz = *x;
  s.method = Method::rk4;  // campaigns fly rk4 unless they say otherwise (docs/simulator.md, "Integrators")
  s.substeps = default_substeps;
  if (const toml::node* m = root.take("integrator")) {
    const auto* name = m->as_string();
    bool ok = false;
    for (Method x : {Method::adams, Method::bdf, Method::rk4, Method::dopri5})
      if (name != nullptr && name->get() == method_name(x)) {
        s.method = x;
        ok = true;
      }
    if (!ok) root.fail("integrator", *m, "must be \"rk4\", \"dopri5\", \"adams\" or \"bdf\"");
  }
  if (auto n = root.integer("substeps")) {
    if (!substeps_range.contains(double(*n)))
      root.fail("substeps", *root.take("substeps"),
                "must be a whole number in [1, 10000] (got " + std::to_string(*n) + ")");
    s.substeps = int(*n);
  }
  if (auto x = root.number("rtol")) s.rtol = *x;
  if (auto x = root.number("atol")) s.atol = *x;
  if (auto t = root.text("trajectories")) {
    bool ok = false;
    for (Trajectories x : {Trajectories::none, Trajectories::failed, Trajectories::all})
      if (*t == trajectories_name(x)) {
        c.trajectories = x;
        ok = true;
      }
    if (!ok) root.fail("trajectories", *root.take("trajectories"), "must be \"none\", \"failed\" or \"all\"");
  }
  read_controllers(root, c, s.control_rate_hz);
  for (const CampaignController& k : c.controllers) {
    Scenario check = s;
    set_controller_by_name(check, k.name);  // read_controllers() took the name
    check.control_rate_hz = k.control_rate_hz;
    if (std::optional<ScenarioError> problem = validate(check)) {
      // A setting of the campaign file is reported at its own value; the rest at the controllers.
      for (const auto& [setting, scenario_key] : {std::pair<const char*, const char*>{"duration_s", "duration_s"},
                                                  {"control_rate_hz", "control_rate_hz"},
                                                  {"log_rate_hz", "log_rate_hz"},
                                                  {"rtol", "integrator.rtol"},
                                                  {"atol", "integrator.atol"}})
        if (problem->key == scenario_key && root.toml_table().get(setting) != nullptr &&
            !(problem->key == "control_rate_hz" && k.control_rate_hz != s.control_rate_hz))
          root.fail(setting, *root.toml_table().get(setting), "with " + k.name + ": " + problem->what());
      root.fail(problem->key == "control_rate_hz" || problem->key == "log_rate_hz" || problem->key == "duration_s"
                    ? "controllers"
                    : "scenario",
                *root.take("controllers"), "with " + k.name + ": " + problem->what());
    }
  }

  if (const toml::node* v = root.take("vary")) {
    // The vector (or scalar) each [[vary]] addresses and its elements [first, first + count): two tables
    // may not set the same element ("a.b" whole and "a.b[2]", or "a.b[2]" and "a.b[02]").
    struct Target {
      std::string path;
      std::size_t first, count;
    };
    std::vector<Target> targets;
    const toml::array* a = v->as_array();
    if (a == nullptr) root.fail("vary", *v, "must be an array of tables ([[vary]])");
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::table* t = (*a)[i].as_table();
      const std::string path = "vary[" + std::to_string(i) + "]";
      if (t == nullptr) throw LoadFailure{path, location_of((*a)[i]), "must be a table"};
      Reader r(*t, path);
      const std::optional<std::string> key = r.text("key");
      if (!key) r.missing("key");
      ScenarioError why;
      const std::optional<KeyInfo> info = numeric_key(s, *key, &why);
      if (!info) r.fail("key", *r.take("key"), "\"" + *key + "\" is not a numeric scenario key (docs/scenarios.md)");
      if (*key == "noise.seed")
        r.fail("key", *r.take("key"),
               "\"noise.seed\" cannot be distributed: each flight's noise seed is drawn from the campaign's seed "
               "(docs/campaign.md, \"Randomness\")");
      Target target{*key, 0, info->elements};
      if (info->elements == 1 && key->back() == ']') {
        const std::size_t open = key->rfind('[');
        const std::optional<KeyInfo> vector = numeric_key(s, std::string_view(*key).substr(0, open));
        if (vector && vector->elements > 1) target = {key->substr(0, open), std::stoul(key->substr(open + 1)), 1};
      }
      for (std::size_t j = 0; j < targets.size(); ++j)
        if (targets[j].path == target.path && target.first < targets[j].first + targets[j].count &&
            targets[j].first < target.first + target.count)
          r.fail("key", *r.take("key"),
                 "\"" + *key + "\" is distributed twice" +
                     (c.vary[j].key == *key ? std::string()
                                            : " (vary[" + std::to_string(j) + "] sets \"" + c.vary[j].key + "\")"));
      targets.push_back(target);
      Variation var;
      var.key = *key;
      var.elements = info->elements;
      var.lo = info->lo;
      var.hi = info->hi;
      var.lo_open = info->lo_open;
      var.hi_open = info->hi_open;
      var.unit = info->unit;
      var.distribution = read_distribution(r, path);
      r.done();
      for (std::size_t e = 0; e < var.elements; ++e) {
        double b = 0;
        if (!get_numeric(s, var.key, e, b) && var.distribution.apply != Apply::absolute)  // an unset limit
          r.fail("apply", *r.take("apply"),
                 "\"" + std::string(apply_name(var.distribution.apply)) + "\" needs the base scenario's value, and " +
                     var.key + " is not set there (use \"absolute\")");
        var.base.push_back(b);
      }
      // A whole-number key (a seed, a count) takes only whole numbers: the simulator would truncate others.
      if (info->whole) {
        const Distribution& d = var.distribution;
        bool whole =
            d.apply == Apply::absolute && (d.kind == DistributionKind::fixed || d.kind == DistributionKind::choice);
        for (double x : d.kind == DistributionKind::fixed ? std::vector<double>{d.value} : d.values)
          whole = whole && x == std::floor(x);
        if (!whole)
          r.fail("distribution", *r.take("distribution"),
                 var.key +
                     " is a whole number: only \"fixed\" or \"choice\" of whole numbers (apply \"absolute\") "
                     "can set it");
      }
      // A bounded support must stay inside the key's range for every element.
      const Distribution& d = var.distribution;
      if (d.kind != DistributionKind::normal) {
        const auto [xlo, xhi] = d.support();
        for (std::size_t e = 0; e < var.elements; ++e) {
          const double b = var.base[e];
          const auto value = [&](double x) {
            switch (d.apply) {
              case Apply::absolute:
                return x;
              case Apply::relative:
                return b * (1 + x);
              case Apply::factor:
                return b * x;
              case Apply::offset:
                return b + x;
            }
            return x;
          };
          double vlo = value(xlo), vhi = value(xhi);
          if (vlo > vhi) std::swap(vlo, vhi);
          if (!var.contains(vlo) || !var.contains(vhi))
            r.fail("distribution", *r.take("distribution"),
                   "its values [" + g(vlo) + ", " + g(vhi) + "]" +
                       (var.elements > 1 ? " (element " + std::to_string(e) + ")" : "") + " leave the valid range of " +
                       var.key + ", " + var.range_text());
        }
      }
      c.vary.push_back(std::move(var));
    }
  }

  if (const toml::node* p = root.take("pass")) {
    const toml::table* t = p->as_table();
    if (t == nullptr) root.fail("pass", *p, "must be a table of metric = { max = ... } or { min = ... }");
    for (const auto& [k, node] : *t) {
      const std::string metric(k.str());
      bool known = false;
      for (const MetricField& m : summary_metrics()) known = known || metric == m.key;
      if (!known)
        throw LoadFailure{"pass." + metric, location_of(node),
                          "unknown metric (docs/simulator.md, \"Summary metrics\")"};
      const toml::table* bound = node.as_table();
      if (bound == nullptr)
        throw LoadFailure{"pass." + metric, location_of(node), "must be { max = ... } and/or { min = ... }"};
      Reader r(*bound, "pass." + metric);
      PassCriterion crit{metric, r.number("max"), r.number("min")};
      if (!crit.max && !crit.min) throw LoadFailure{"pass." + metric, location_of(node), "needs max or min"};
      if (crit.max && crit.min && *crit.min > *crit.max)
        r.fail("min", *r.take("min"),
               "must be <= max (" + g(*crit.min) + " > " + g(*crit.max) + "): no flight could pass");
      r.done();
      c.pass.push_back(crit);
    }
  }
}

}  // namespace

std::optional<Campaign> parse_campaign(const std::string& text, const std::string& origin, const std::string& dir,
                                       std::string& error) {
  Campaign c;
  c.origin = origin;
  c.name = origin.substr(origin.find_last_of('/') + 1);
  c.name = c.name.substr(0, c.name.rfind('.'));
  unsigned line = 1, column = 1;
  for (char ch : text) {
    if (static_cast<unsigned char>(ch) >= 0x80) {
      error = origin + ":" + std::to_string(line) + ":" + std::to_string(column) +
              ": a non-ASCII character: campaign files are ASCII (docs/campaign.md)";
      return std::nullopt;
    }
    if (ch == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  if (const auto e = check_input_limits(text)) {
    error = origin + ":" + std::to_string(e->line) + ":" + std::to_string(e->column) + ": " + e->message;
    return std::nullopt;
  }
  std::string base_text;
  try {
    const toml::table root = toml::parse(text, origin);
    Reader reader(root, "");
    read_campaign(reader, c, dir, base_text);
    reader.done();
  } catch (const toml::parse_error& e) {
    if (const std::optional<detail::IntegerOverflow> o = detail::integer_overflow(text, e)) {
      error = detail::format_error(origin, o->at, o->key, o->message());
      return std::nullopt;
    }
    std::string what(e.description());
    for (char& ch : what)
      if (ch == '\n') ch = ' ';
    error = origin + ":" + std::to_string(e.source().begin.line) + ":" + std::to_string(e.source().begin.column) +
            ": TOML syntax error: " + what;
    return std::nullopt;
  } catch (const std::bad_alloc&) {
    error = origin + ": out of memory while reading the campaign";
    return std::nullopt;
  } catch (const LoadFailure& f) {
    std::string where = origin;
    if (f.where.line > 0) where += ":" + std::to_string(f.where.line) + ":" + std::to_string(f.where.column);
    std::string message = f.message;
    for (char& ch : message)
      if (ch == '\n') ch = ' ';
    error = where + ": " + f.key + ": " + message;
    return std::nullopt;
  }
  std::uint64_t h = fnv1a(BIOQUAD_VERSION_STRING, fnv1a(base_text, fnv1a(text)));
  // A campaign whose flights have derived seeds (wind_seed, ...) is another one than the same file flown
  // by a bioquad_campaign that kept the base scenario's seeds in every flight: their rows do not mix. A
  // campaign without them keeps its fingerprint.
  for (const std::string& col : row_columns(c))
    if (col == "wind_seed" || col == "imu_seed" || col == "position_sensor_seed") h = fnv1a("," + col, h);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  c.fingerprint = hex;
  return c;
}

std::optional<Campaign> load_campaign_file(const std::string& path, std::string& error) {
  const std::optional<std::string> text = read_regular_file(path, error, "campaign", input_limits.max_bytes);
  if (!text) return std::nullopt;
  const std::size_t slash = path.find_last_of('/');
  return parse_campaign(*text, path, slash == std::string::npos ? std::string() : path.substr(0, slash), error);
}

}  // namespace bioquad::sim
