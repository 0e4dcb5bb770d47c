#include <bioquad/sim/scenario.hpp>

#include <cmath>
#include <cstdio>
#include <limits>

namespace bioquad::sim {
namespace {

/// The paper preset with [P] Sec. 4.1's helix, start point and duration.
Scenario paper_helix(std::string name, std::string description) {
  const Preset<double> preset = paper_preset<double>();
  Scenario s;
  s.name = std::move(name);
  s.description = std::move(description);
  s.vehicle = preset.vehicle;
  s.controller = preset.controller;
  s.kind = {PositionLaw::bio_backstepping, RateLaw::bio_sliding_mode};
  // [P] Sec. 4.1: P = [0 0 -8], V = Theta = Omega = 0.
  s.initial_state.p_W = {0, 0, -8};
  // [P] Sec. 4.1: x_d = 8 sin(0.1 t), y_d = 8 sin(0.1 t + pi/2), z_d = -8 + 0.2 t, psi_d = 0 (Helix defaults).
  s.reference = Helix<double>{};
  s.duration_s = 100;  // [P] Sec. 4
  s.control_rate_hz = preset.control_rate_hz;
  s.log_rate_hz = default_log_rate_hz;
  s.method = default_method;
  s.rtol = default_rtol;
  s.atol = default_atol;
  return s;
}

Scenario undisturbed() { return paper_helix("undisturbed", "[P] Sec. 4.1: helix from [0 0 -8] at rest, 100 s"); }

/// DEVIATION: [P] Fig. 7 gives no numbers. Without integral action a static force above m k_V B_V
/// (1.08 N in x, y; 0.864 N in z with Table 2) cannot be rejected (READING item 17); this staircase
/// climbs every 20 s to 74 % (x, y) and 69 % (z) of that.
Scenario disturbed() {
  Scenario s = paper_helix("disturbed", "[P] Sec. 4.2: undisturbed plus a dv staircase, +(0.2 0.2 0.15) N every 20 s");
  s.disturbance.steps = {
      {20, {0.2, 0.2, 0.15}},
      {40, {0.4, 0.4, 0.3}},
      {60, {0.6, 0.6, 0.45}},
      {80, {0.8, 0.8, 0.6}},
  };
  return s;
}

bool positive_finite(double x) noexcept { return std::isfinite(x) && x > 0; }

/// x is a whole number >= 1, up to rounding of the decimal inputs it came from.
bool whole_count(double x) noexcept {
  const double n = std::round(x);
  return n >= 1 && std::abs(x - n) <= 1e-9 * n;
}

std::string format(const char* fmt, double a, double b = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

std::optional<std::string> validate_disturbance(const Disturbance& d) {
  double previous = -std::numeric_limits<double>::infinity();
  for (const DisturbanceStep& step : d.steps) {
    if (!std::isfinite(step.t_s) || !all_finite(step.dv_W)) return "disturbance step is not finite";
    if (!(step.t_s > previous)) return format("disturbance steps are not increasing in time at t = %g s", step.t_s);
    previous = step.t_s;
  }
  return std::nullopt;
}

}  // namespace

Vec3<double> Disturbance::at(double t_s) const noexcept {
  Vec3<double> dv = Vec3<double>::Zero();
  for (const DisturbanceStep& step : steps) {
    if (step.t_s > t_s) break;
    dv = step.dv_W;
  }
  return dv;
}

double Disturbance::next_breakpoint_after(double t_s) const noexcept {
  for (const DisturbanceStep& step : steps)
    if (step.t_s > t_s) return step.t_s;
  return std::numeric_limits<double>::infinity();
}

std::string Disturbance::describe() const {
  if (steps.empty()) return "none";
  std::string out = "dv_W [N] from t [s]:";
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const DisturbanceStep& s = steps[i];
    char buf[128];
    std::snprintf(buf, sizeof buf, "%s %g (%g %g %g)", i == 0 ? "" : ";", s.t_s, s.dv_W.x(), s.dv_W.y(), s.dv_W.z());
    out += buf;
  }
  return out;
}

const char* method_name(Method m) noexcept { return m == Method::bdf ? "bdf" : "adams"; }

const Reference<double>& as_reference(const ReferenceVariant& r) noexcept {
  return std::visit([](const auto& ref) -> const Reference<double>& { return ref; }, r);
}

std::vector<std::string_view> scenario_names() { return {"undisturbed", "disturbed"}; }

std::optional<Scenario> builtin_scenario(std::string_view name) {
  if (name == "undisturbed") return undisturbed();
  if (name == "disturbed") return disturbed();
  return std::nullopt;
}

std::optional<std::string> validate(const Scenario& s) {
  if (!s.vehicle.valid()) return "vehicle parameters are not valid";
  if (!s.controller.model.valid()) return "the controller's vehicle model is not valid";
  if (!positive_finite(s.duration_s)) return format("duration %g s is not a positive finite number", s.duration_s);
  if (!positive_finite(s.control_rate_hz))
    return format("control rate %g Hz is not a positive finite number", s.control_rate_hz);
  if (!positive_finite(s.log_rate_hz)) return format("log rate %g Hz is not a positive finite number", s.log_rate_hz);
  if (s.log_rate_hz > s.control_rate_hz)
    return format("log rate %g Hz exceeds the control rate %g Hz", s.log_rate_hz, s.control_rate_hz);
  if (!whole_count(s.control_rate_hz / s.log_rate_hz))
    return format("log rate %g Hz does not divide the control rate %g Hz into a whole number of steps", s.log_rate_hz,
                  s.control_rate_hz);
  if (!whole_count(s.duration_s * s.log_rate_hz))
    return format("duration %g s is not a whole number of log periods (1/%g s)", s.duration_s, s.log_rate_hz);
  if (!positive_finite(s.rtol)) return format("rtol %g is not a positive finite number", s.rtol);
  if (!positive_finite(s.atol)) return format("atol %g is not a positive finite number", s.atol);
  if (!all_finite(s.initial_state.pack())) return "initial state is not finite";
  if (euler_singular(s.initial_state.euler.y())) return "initial pitch is at the Euler-angle singularity";
  if (!as_reference(s.reference).sample(0).finite()) return "reference is not finite at t = 0";
  return validate_disturbance(s.disturbance);
}

long long control_steps(const Scenario& s) noexcept { return std::llround(s.duration_s * s.control_rate_hz); }

long long log_decimation(const Scenario& s) noexcept { return std::llround(s.control_rate_hz / s.log_rate_hz); }

}  // namespace bioquad::sim
