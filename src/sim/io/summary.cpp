#include <bioquad/sim/summary.hpp>

#include <bioquad/sim/escape.hpp>
#include <bioquad/sim/external_controller.hpp>

#include <bioquad/sim/schema_tables.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <variant>

namespace bioquad::sim {
namespace {

const MetricField metric_table[] = {
    {"rms_position_error_m", "position error, RMS", "m", &Metrics::rms_position_error_m},
    {"max_position_error_m", "position error, max", "m", &Metrics::max_position_error_m},
    {"rms_position_error_after_transient_m", "position error after 20 s, RMS", "m",
     &Metrics::rms_position_error_after_transient_m},
    {"max_position_error_after_transient_m", "position error after 20 s, max", "m",
     &Metrics::max_position_error_after_transient_m},
    {"first_within_radius_s", "first within 0.1 m", "s", &Metrics::first_within_radius_s},
    {"settled_within_radius_s", "within 0.1 m for good from", "s", &Metrics::settled_within_radius_s},
    {"peak_velocity_command_mps", "velocity command, peak", "m/s", &Metrics::peak_velocity_command_mps},
    {"peak_velocity_command_error_mps", "|v_c - v_ref|, peak", "m/s", &Metrics::peak_velocity_command_error_mps},
    {"max_velocity_command_jump_mps", "velocity command jump, max", "m/s", &Metrics::max_velocity_command_jump_mps},
    {"velocity_command_total_variation_mps2", "velocity command total variation", "m/s^2",
     &Metrics::velocity_command_total_variation_mps2},
    {"peak_tilt_rad", "tilt, peak", "rad", &Metrics::peak_tilt_rad},
    {"torque_total_variation_Nmps", "torque total variation", "N m/s", &Metrics::torque_total_variation_Nmps},
    {"torque_reversals_per_s", "torque increment reversals", "1/s", &Metrics::torque_reversals_per_s},
    {"torque_effort_N2m2s", "torque effort, int |tau|^2 dt", "N^2 m^2 s", &Metrics::torque_effort_N2m2s},
    {"thrust_effort_N2s", "thrust effort, int T^2 dt", "N^2 s", &Metrics::thrust_effort_N2s},
    {"mean_rotor_power_W", "rotor power, mean", "W", &Metrics::mean_rotor_power_W},
    {"time_at_rotor_limits_s", "time at rotor limits", "s", &Metrics::time_at_rotor_limits_s},
    {"time_at_tilt_limit_s", "time at the tilt limit", "s", &Metrics::time_at_tilt_limit_s},
    {"time_at_position_integral_limit_s", "time at outer integral bound", "s",
     &Metrics::time_at_position_integral_limit_s},
    {"time_at_rate_integral_limit_s", "time at rate integral bound", "s", &Metrics::time_at_rate_integral_limit_s},
};
const MetricFields metric_fields{std::begin(metric_table), std::end(metric_table)};

struct StatField {
  const char* key;
  long long SolverStats::*value;
};

const StatField stat_fields[] = {
    {"segments", &SolverStats::segments},
    {"steps", &SolverStats::steps},
    {"rhs_evals", &SolverStats::rhs_evals},
    {"err_test_fails", &SolverStats::err_test_fails},
    {"nonlin_conv_fails", &SolverStats::nonlin_conv_fails},
    {"jac_evals", &SolverStats::jac_evals},
};

std::string line(const char* label, const std::optional<double>& v, const char* unit) {
  char buf[160];
  if (v) std::snprintf(buf, sizeof buf, "  %-32s %12.6g %s\n", label, *v, unit);
  else std::snprintf(buf, sizeof buf, "  %-32s %12s\n", label, "n/a");
  return buf;
}

/// A metric or a number that may not exist: null means only that (docs/simulator.md, "Summary metrics").
/// JSON has no inf or nan, so those are the strings "inf", "-inf" and "nan", as the CSV and the rows
/// spell them.
nlohmann::ordered_json number_or_null(const std::optional<double>& v) {
  if (!v) return nullptr;
  if (std::isfinite(*v)) return *v;
  return std::isnan(*v) ? "nan" : *v > 0 ? "inf" : "-inf";
}

/// The run settings of the schema (schema::run_settings) as JSON members, by their output names.
struct RunSettingsJson {
  nlohmann::ordered_json& j;
  void number(const schema::Key& k, double x) { j[k.output_name()] = x; }
  void count(const schema::Key& k, int n) { j[k.output_name()] = n; }
  template <typename Choice, std::size_t N>
  void choice(const schema::Key& k, Choice x, const schema::Named<Choice> (&names)[N]) {
    for (const auto& n : names)
      if (n.value == x) j[k.output_name()] = n.name;
  }
};

}  // namespace

const MetricFields& summary_metrics() noexcept { return metric_fields; }

std::string format_summary(const RunSummary& s) {
  std::string out = "bioquad_sim: " + one_line(s.scenario.name) + " / " + scenario_controller_name(s.scenario) + ": " +
                    status_name(s.result.status);
  char buf[200];
  std::snprintf(buf, sizeof buf, " at t = %g s, %lld samples, wall %.3g s\n", s.result.t_end_s, s.metrics.samples,
                s.result.wall_s);
  out += buf;
  for (const MetricField& f : metric_fields) out += line(f.label, f.of(s.metrics), f.unit);
  const SolverStats& st = s.result.stats;
  std::snprintf(buf, sizeof buf, "  %s (%s)  steps %lld, rhs %lld, err-test fails %lld, conv fails %lld, jac %lld\n",
                is_cvode(s.scenario.method) ? "CVODE" : "Runge-Kutta", method_name(s.scenario.method), st.steps,
                st.rhs_evals, st.err_test_fails, st.nonlin_conv_fails, st.jac_evals);
  out += buf;
  return out;
}

void write_summary_json(BufferedWriter& out, const RunSummary& s) {
  using Json = nlohmann::ordered_json;  // members in the documented order
  const bool failed = s.result.status == RunStatus::fault;
  Json j;
  j["bioquad_version"] = BIOQUAD_VERSION_STRING;
  j["scenario"] = s.scenario.name;
  j["controller"] = scenario_controller_name(s.scenario);
  j["status"] = status_name(s.result.status);
  j["fault"] = failed ? Json(s.result.fault) : Json(nullptr);
  j["fault_cause"] = failed ? Json(fault_name(s.result.cause)) : Json(nullptr);
  j["fault_t_s"] = number_or_null(failed ? std::optional<double>(s.result.fault_t_s) : std::nullopt);
  j["t_end_s"] = number_or_null(s.result.t_end_s);
  j["samples"] = s.metrics.samples;
  RunSettingsJson settings{j};
  schema::run_settings(settings, s.scenario);
  j["noise_seed"] = s.scenario.noise ? Json(s.scenario.noise->seed) : Json(nullptr);
  j["wall_time_s"] = number_or_null(s.result.wall_s);
  Json& metrics = j["metrics"] = Json::object();
  for (const MetricField& f : metric_fields) metrics[f.key] = number_or_null(f.of(s.metrics));
  Json& cvode = j["cvode"] = Json::object();
  for (const StatField& f : stat_fields) cvode[f.key] = s.result.stats.*f.value;
  // Invalid UTF-8 (none reaches here: scenario files are ASCII) would be replaced, never thrown on.
  out.put(std::string_view(j.dump(2, ' ', false, Json::error_handler_t::replace))).put('\n');
}

}  // namespace bioquad::sim
