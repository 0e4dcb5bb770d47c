#include <bioquad/sim/summary.hpp>

#include <cmath>
#include <cstdio>
#include <variant>

namespace bioquad::sim {
namespace {

/// One table drives both the text and the JSON form.
struct MetricField {
  const char* key;    ///< JSON key
  const char* label;  ///< text label
  const char* unit;
  std::variant<double Metrics::*, std::optional<double> Metrics::*> member;

  std::optional<double> of(const Metrics& m) const {
    return std::visit([&m](auto p) -> std::optional<double> { return m.*p; }, member);
  }
};

const MetricField metric_fields[] = {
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
};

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

void put_json_string(BufferedWriter& out, std::string_view s) {
  out.put('"');
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out.put('\\').put(c);
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", unsigned(c));
      out.put(std::string_view(esc));
    } else {
      out.put(c);
    }
  }
  out.put('"');
}

void put_json_number(BufferedWriter& out, const std::optional<double>& v) {
  if (v && std::isfinite(*v)) out.put(*v);
  else out.put("null");
}

/// `"key": ` with the separator of a member that is not the first.
BufferedWriter& key(BufferedWriter& out, const char* k, bool first = false) {
  out.put(first ? "\n  " : ",\n  ");
  put_json_string(out, k);
  return out.put(": ");
}

}  // namespace

std::string format_summary(const RunSummary& s) {
  std::string out = "bioquad_sim: " + s.scenario.name + " / " + controller_name(s.scenario.kind) + ": " +
                    status_name(s.result.status);
  char buf[200];
  std::snprintf(buf, sizeof buf, " at t = %g s, %lld samples, wall %.3g s\n", s.result.t_end_s, s.metrics.samples,
                s.result.wall_s);
  out += buf;
  for (const MetricField& f : metric_fields) out += line(f.label, f.of(s.metrics), f.unit);
  const SolverStats& st = s.result.stats;
  std::snprintf(buf, sizeof buf,
                "  CVODE (%s)  steps %lld, rhs %lld, err-test fails %lld, conv fails %lld, jac %lld\n",
                method_name(s.scenario.method), st.steps, st.rhs_evals, st.err_test_fails, st.nonlin_conv_fails,
                st.jac_evals);
  out += buf;
  return out;
}

void write_summary_json(BufferedWriter& out, const RunSummary& s) {
  out.put('{');
  key(out, "bioquad_version", true);
  put_json_string(out, BIOQUAD_VERSION_STRING);
  key(out, "scenario");
  put_json_string(out, s.scenario.name);
  key(out, "controller");
  put_json_string(out, controller_name(s.scenario.kind));
  key(out, "status");
  put_json_string(out, status_name(s.result.status));
  const bool failed = s.result.status == RunStatus::fault;
  key(out, "fault");
  if (failed) put_json_string(out, s.result.fault);
  else out.put("null");
  key(out, "fault_cause");
  if (failed) put_json_string(out, fault_name(s.result.cause));
  else out.put("null");
  key(out, "fault_t_s");
  put_json_number(out, failed ? std::optional<double>(s.result.fault_t_s) : std::nullopt);
  key(out, "t_end_s").put(s.result.t_end_s);
  key(out, "samples").put(s.metrics.samples);
  key(out, "control_rate_hz").put(s.scenario.control_rate_hz);
  key(out, "log_rate_hz").put(s.scenario.log_rate_hz);
  key(out, "duration_s").put(s.scenario.duration_s);
  key(out, "integrator");
  put_json_string(out, method_name(s.scenario.method));
  key(out, "rtol").put(s.scenario.rtol);
  key(out, "atol").put(s.scenario.atol);
  key(out, "noise_seed");
  if (s.scenario.noise) out.put(std::string_view(std::to_string(s.scenario.noise->seed)));
  else out.put("null");
  key(out, "wall_time_s").put(s.result.wall_s);
  key(out, "metrics").put('{');
  const char* sep = "\n    ";
  for (const MetricField& f : metric_fields) {
    out.put(sep);
    put_json_string(out, f.key);
    out.put(": ");
    put_json_number(out, f.of(s.metrics));
    sep = ",\n    ";
  }
  out.put("\n  }");
  key(out, "cvode").put('{');
  sep = "\n    ";
  for (const StatField& f : stat_fields) {
    out.put(sep);
    put_json_string(out, f.key);
    out.put(": ").put(s.result.stats.*f.value);
    sep = ",\n    ";
  }
  out.put("\n  }\n}\n");
}

}  // namespace bioquad::sim
