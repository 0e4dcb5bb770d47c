// Scenario resolution and overrides shared by the front ends. docs/simulator.md, "Command line".
#include <bioquad/sim/overrides.hpp>

#include <bioquad/sim/campaign.hpp>
#include <bioquad/sim/external_controller.hpp>
#include <bioquad/sim/schema.hpp>
#include <bioquad/sim/text.hpp>

#include <charconv>
#include <cmath>

namespace bioquad::sim {
namespace {

std::string shortest(double x) {
  char buffer[32];
  return std::string(buffer, std::to_chars(buffer, buffer + sizeof buffer, x).ptr);
}

bool is_digit(char c) { return c >= '0' && c <= '9'; }

}  // namespace

bool is_scenario_file(const std::string& name) {
  return name.size() > 5 && name.compare(name.size() - 5, 5, ".toml") == 0;
}

std::optional<LoadedScenario> resolve_scenario(const std::string& name, std::string& error) {
  if (is_scenario_file(name)) return load_scenario_file(name, error);
  if (auto text = builtin_scenario_text(name)) return parse_scenario(*text, "builtin:" + name, name, error);
  error = "unknown scenario '" + name + "' (one of: " + text::join(scenario_names()) + ", or a FILE.toml)";
  return std::nullopt;
}

std::optional<std::uint64_t> parse_whole(std::string_view t) {
  std::size_t i = 0;
  const bool negative = i < t.size() && t[i] == '-';
  if (negative) ++i;
  std::string digits;  // the significand's digits; value = digits x 10^exponent
  long long exponent = 0;
  while (i < t.size() && is_digit(t[i])) digits += t[i++];
  if (i < t.size() && t[i] == '.')
    for (++i; i < t.size() && is_digit(t[i]); --exponent) digits += t[i++];
  if (digits.empty()) return std::nullopt;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    if (++i < t.size() && t[i] == '+') ++i;
    long long e = 0;
    const auto [end, ec] = std::from_chars(t.data() + i, t.data() + t.size(), e);
    if (ec != std::errc() || end == t.data() + i || e < -100000 || e > 100000) return std::nullopt;
    i = std::size_t(end - t.data());
    exponent += e;
  }
  if (i != t.size()) return std::nullopt;
  digits.erase(0, std::min(digits.find_first_not_of('0'), digits.size()));
  if (digits.empty()) return std::uint64_t(0);  // "0", "-0", "0.000e7"
  if (negative) return std::nullopt;
  while (digits.back() == '0') {
    digits.pop_back();
    ++exponent;
  }
  if (exponent < 0 || std::size_t(exponent) + digits.size() > 20) return std::nullopt;  // a fraction, or too big
  std::uint64_t n = 0;
  constexpr std::uint64_t max = ~std::uint64_t(0);
  for (const char c : digits) {
    if (n > (max - std::uint64_t(c - '0')) / 10) return std::nullopt;
    n = n * 10 + std::uint64_t(c - '0');
  }
  for (long long k = 0; k < exponent; ++k) {
    if (n > max / 10) return std::nullopt;
    n *= 10;
  }
  return n;
}

bool apply_setting(Scenario& s, const std::string& a, std::string& why) {
  const std::size_t eq = a.find('=');
  const std::string key = eq == std::string::npos ? a : a.substr(0, eq);
  const std::string value = eq == std::string::npos ? "" : a.substr(eq + 1);
  const std::optional<KeyInfo> info = eq == 0 ? std::nullopt : numeric_key(s, key);
  if (info && info->whole && info->elements == 1 && !value.empty()) {
    // Read as an integer: a double would round 2^53 + 1 to 2^53, and 0.99999999999999999 to 1.
    const std::optional<std::uint64_t> n = parse_whole(value);
    constexpr std::uint64_t exact = std::uint64_t(1) << 53;  // every KeyInfo bound is a double
    if (!n || *n > exact || !info->contains(double(*n))) {
      why = key + ": " + value + " is not a whole number in [" + shortest(info->lo) + ", " + shortest(info->hi) + "]";
      return false;
    }
    return set_scenario_value(s, key, double(*n), why);
  }
  double x = 0;
  const char* b = a.data() + (eq == std::string::npos ? a.size() : eq + 1);
  const auto [end, ec] = std::from_chars(b, a.data() + a.size(), x);
  if (eq == std::string::npos || eq == 0 || ec != std::errc() || end != a.data() + a.size() || b == end ||
      !std::isfinite(x)) {
    why = "'" + a + "' is not KEY=NUMBER (a finite number)";
    return false;
  }
  return set_scenario_value(s, key, x, why);
}

std::optional<std::string> apply_overrides(const LoadedScenario& loaded, const ScenarioOverrides& o, Scenario& s,
                                           const OverrideNames& names) {
  s = loaded.scenario;
  if (o.controller)
    if (std::optional<std::string> why = set_controller_by_name(s, *o.controller, '\''))
      return std::string(names.controller) + ": " + *why;
  if (o.duration_s) s.duration_s = *o.duration_s;
  if (o.control_rate_hz) s.control_rate_hz = *o.control_rate_hz;
  if (o.log_rate_hz) s.log_rate_hz = *o.log_rate_hz;
  if (o.method) s.method = *o.method;
  if (o.substeps) s.substeps = *o.substeps;
  for (const std::string& a : o.sets) {
    std::string why;
    if (!apply_setting(s, a, why)) return std::string(names.set) + ": " + why;
  }
  if (o.rtol) s.rtol = *o.rtol;
  if (o.atol) s.atol = *o.atol;
  if (o.seed) {
    if (!s.noise)
      return std::string(names.seed) + ": scenario '" + s.name + "' has no sensor noise to seed (no [noise] table)";
    s.noise->seed = *o.seed;
  }
  const std::optional<ScenarioError> problem = validate(s);
  if (!problem) return std::nullopt;
  struct Flag {
    bool given;
    const char *key, *name;
  };
  const Flag flags[] = {{o.duration_s.has_value(), "duration_s", names.duration},
                        {o.control_rate_hz.has_value(), "control_rate_hz", names.rate},
                        {o.log_rate_hz.has_value(), "log_rate_hz", names.log_rate},
                        {o.rtol.has_value(), "integrator.rtol", names.rtol},
                        {o.atol.has_value(), "integrator.atol", names.atol},
                        {o.substeps.has_value(), "integrator.substeps", names.substeps}};
  for (const Flag& f : flags)
    if (f.given && problem->key == f.key) return std::string(f.name) + ": " + problem->message;
  for (const std::string& a : o.sets)
    if (a.substr(0, a.find('=')) == problem->key) return std::string(names.set) + " " + problem->what();
  return loaded.locate(*problem);
}

}  // namespace bioquad::sim
