// The `crazyflie` preset and the built-in Crazyflie scenarios (crazyflie_scenario.hpp, docs/crazyflie.md).
#include <bioquad/crazyflie.hpp>
#include <bioquad/sim/crazyflie_scenario.hpp>
#include <bioquad/sim/scenario_file.hpp>

#include <bioquad/sim/schema_tables.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string_view>
#include <type_traits>

namespace bioquad::sim {

double thrust_to_weight(const VehicleParams<double>& v) noexcept {
  return 4 * v.thrust_coeff * v.rotor_speed_max_radps * v.rotor_speed_max_radps / (v.mass_kg * v.gravity_mps2);
}

namespace {

/// Walks a gain table of the schema and scales what carries mass or inertia (scale_gains()).
class GainScaler {
 public:
  GainScaler(double mass_ratio, const Vec3<double>& inertia_ratio) : mass_(mass_ratio), inertia_(inertia_ratio) {}

  void number(const schema::Key& k, double& x) const {
    switch (kind(k)) {
      case Kind::force:
        x *= mass_;
        break;
      case Kind::torque:
        x *= inertia_.mean();
        break;
      case Kind::none:
        break;
    }
  }
  template <int N> void vector(const schema::Key& k, Eigen::Matrix<double, N, 1>& x) const {
    switch (kind(k)) {
      case Kind::force:
        x *= mass_;
        break;
      case Kind::torque:
        if constexpr (N == 3) x = x.cwiseProduct(inertia_);
        else x *= inertia_.mean();
        break;
      case Kind::none:
        break;
    }
  }
  void flag(const schema::Key&, bool&) const {}
  template <typename Choice, std::size_t N>
  void choice(const schema::Key&, Choice&, const schema::Named<Choice> (&)[N]) const {}
  template <typename T> void table(const schema::Key& k, T& sub) const {
    if constexpr (std::is_same_v<T, VehicleParams<double>>) {
      return;  // the controller's model: the vehicle itself, not a gain
    } else {
      GainScaler child = *this;
      if (*k.unit != '\0') child.inherited_ = k.unit;  // a filter's B and D are in its unit
      schema::Schema<T>::fields(child, sub);
    }
  }

 private:
  enum class Kind { none, force, torque };
  Kind kind(const schema::Key& k) const {
    std::string_view unit = k.unit;
    if (unit.empty() && inherited_ != nullptr) unit = inherited_;
    if (unit.find("N m") != std::string_view::npos || unit.find("kg m^2") != std::string_view::npos)
      return Kind::torque;
    if (unit.find('N') != std::string_view::npos || unit.find("kg") != std::string_view::npos) return Kind::force;
    return Kind::none;
  }
  double mass_;
  Vec3<double> inertia_;
  const char* inherited_ = nullptr;
};

std::string num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}
std::string vec(const Vec3<double>& v) { return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]"; }

/// A duration rounded to whole 10 ms (the default log period).
double whole_log_periods(double t_s) { return std::round(t_s * default_log_rate_hz) / default_log_rate_hz; }

std::string header(std::string_view name, std::string_view description) {
  return "# bioquad_sim scenario (docs/scenarios.md): the built-in '" + std::string(name) + "' (docs/crazyflie.md)\n" +
         "schema_version = " + std::to_string(scenario_schema_version) + "\npreset = \"crazyflie\"\nname = \"" +
         std::string(name) + "\"\ndescription = \"" + std::string(description) + "\"\n";
}

const Scenario& paper_scenario(std::string_view name) {
  static const Scenario undisturbed = *builtin_scenario("undisturbed");
  static const Scenario disturbed = *builtin_scenario("disturbed");
  return name == "disturbed" ? disturbed : undisturbed;
}

/// [P] Sec. 4.1's helix (the built-in undisturbed), scaled by crazyflie_scaling().
std::string scaled_helix(const CrazyflieScaling& k) {
  const Scenario& p = paper_scenario("undisturbed");
  const Helix<double>& h = std::get<Helix<double>>(p.reference);
  std::string t = "duration_s = " + num(whole_log_periods(p.duration_s * k.time)) + "\n\n";
  t += "[initial_state]\np_W = " + vec(p.initial_state.p_W * k.length) + "\n\n";
  t += "[reference]\nkind = \"helix\"\nradius_m = " + num(h.radius_m * k.length) +
       "\nangular_rate_radps = " + num(h.angular_rate_radps / k.time) + "\nz0_m = " + num(h.z0_m * k.length) +
       "\nclimb_rate_mps = " + num(h.climb_rate_mps * k.length / k.time) + "\npsi_rad = " + num(h.psi_rad) + "\n";
  return t;
}

/// [P] Sec. 4.2's staircase (the built-in disturbed), scaled: forces by k.force, times by k.time.
std::string scaled_staircase(const CrazyflieScaling& k) {
  const Disturbance& d = paper_scenario("disturbed").disturbance.force_W;
  std::string t = "\n[disturbance.force_W]\nsteps = [\n";
  for (const DisturbanceStep& s : d.steps)
    t += "  { t_s = " + num(s.t_s * k.time) + ", value = " + vec(s.value * k.force) + " },\n";
  return t + "]\n";
}

/// A set-point step: hover at the origin, then 0.5 m along x, y and z at t = 1 s, 10 s in all (the
/// firmware's position PID limits the velocity command to 1 m/s, PID_POS_VEL_*_MAX: a step the firmware's
/// own controller is tuned to fly).
std::string hover_step() {
  return "duration_s = 10\n\n[reference]\nkind = \"step\"\np_before_W = [0, 0, 0]\np_after_W = [0.5, 0.5, 0.5]\n"
         "t_s = 1\npsi_rad = 0\n";
}

/// A figure-eight, x = R sin(w t), y = (R / 2) sin(2 w t), R = the scaled helix radius (1 m), flown twice
/// as waypoints every 1/16 of a period with the curve's own p, v and a (the quintics between them stay
/// within 0.2 mm of it), from rest at the origin 2 s before and back to rest there 2 s after. w puts the
/// curve's peak acceleration at a quarter of the Crazyflie's acceleration margin (T/W - 1) g: a brisk
/// figure-eight, unlike the helix's gentle one.
std::string figure_eight(const CrazyflieScaling& k) {
  const VehicleParams<double> cf = crazyflie_vehicle<double>();
  const double R = std::get<Helix<double>>(paper_scenario("undisturbed").reference).radius_m * k.length;
  // peak |a| of the curve per w^2: max over the phase of R sqrt(sin^2 th + 4 sin^2 2th)
  double peak_per_w2 = 0;
  for (int i = 0; i <= 10000; ++i) {
    const double th = 2 * pi<double>() * i / 10000;
    peak_per_w2 = std::max(peak_per_w2, R * std::sqrt(std::pow(std::sin(th), 2) + 4 * std::pow(std::sin(2 * th), 2)));
  }
  const double margin = (thrust_to_weight(cf) - 1) * cf.gravity_mps2;
  const double w = std::sqrt(0.25 * margin / peak_per_w2);
  const double period = 2 * pi<double>() / w, lead = 2;
  std::string t;
  const int per_loop = 16, loops = 2;
  const double t_end = lead + loops * period + lead;
  t += "duration_s = " + num(whole_log_periods(t_end)) +
       "\n\n[reference]\nkind = \"waypoints\"\npsi_rad = 0\nwaypoints = [\n";
  t += "  { t_s = 0, p_W = [0, 0, 0] },\n";
  for (int i = 0; i <= per_loop * loops; ++i) {
    const double s = period * i / per_loop, th = w * s;
    const Vec3<double> p(R * std::sin(th), R / 2 * std::sin(2 * th), 0);
    const Vec3<double> v(R * w * std::cos(th), R * w * std::cos(2 * th), 0);
    const Vec3<double> a(-R * w * w * std::sin(th), -2 * R * w * w * std::sin(2 * th), 0);
    t += "  { t_s = " + num(lead + s) + ", p_W = " + vec(p) + ", v_W = " + vec(v) + ", a_W = " + vec(a) + " },\n";
  }
  t += "  { t_s = " + num(whole_log_periods(t_end)) + ", p_W = [0, 0, 0] },\n]\n";
  return t;
}

}  // namespace

CrazyflieScaling crazyflie_scaling() {
  const VehicleParams<double> paper = default_scenario("paper").vehicle, cf = crazyflie_vehicle<double>();
  const Helix<double>& helix = std::get<Helix<double>>(paper_scenario("undisturbed").reference);
  CrazyflieScaling k;
  k.length = 1.0 / helix.radius_m;  // [P]'s 8 m radius to 1 m, a helix that fits a flight arena
  k.accel = ((thrust_to_weight(cf) - 1) * cf.gravity_mps2) / ((thrust_to_weight(paper) - 1) * paper.gravity_mps2);
  k.time = std::sqrt(k.length / k.accel);
  k.force = cf.mass_kg / paper.mass_kg * k.accel;
  return k;
}

ControllerParams<double> scale_gains(const ControllerParams<double>& gains, const VehicleParams<double>& from,
                                     const VehicleParams<double>& to) {
  ControllerParams<double> out = gains;
  const GainScaler scaler(to.mass_kg / from.mass_kg, to.inertia_kgm2.cwiseQuotient(from.inertia_kgm2));
  schema::Schema<ControllerParams<double>>::fields(scaler, out);
  out.model = to;
  return out;
}

Scenario crazyflie_default_scenario(const std::string& name) {
  using F = CrazyflieFacts;
  Scenario s = default_scenario(name);
  s.preset = ScenarioPreset::crazyflie;
  s.vehicle = crazyflie_vehicle<double>();
  s.controller = scale_gains(s.controller, s.controller.model, s.vehicle);
  if (!parse_controller_kind("bb-fbsmc", s.kind)) throw std::logic_error("bb-fbsmc is not a controller name");
  s.control_rate_hz = F::stabilizer_rate_hz;
  s.loop_rates.position_rate_hz = F::position_rate_hz;
  s.loop_rates.attitude_rate_hz = F::attitude_rate_hz;
  MotorLag lag = schema::motor_defaults(s.vehicle);
  lag.time_constant_s = F::motor_time_constant_s;
  s.motor = lag;
  s.drag = crazyflie_drag<double>();
  return s;
}

const std::vector<CrazyflieBuiltin>& crazyflie_builtins() {
  static const std::vector<CrazyflieBuiltin> builtins = [] {
    const CrazyflieScaling k = crazyflie_scaling();
    std::vector<CrazyflieBuiltin> b;
    auto add = [&b](const char* name, const char* description, const std::string& body) {
      b.push_back({name, description, header(name, description) + body});
    };
    add("crazyflie_helix", "[P] Sec. 4.1's helix scaled to the Crazyflie 2.1 (1 m radius, docs/crazyflie.md)",
        scaled_helix(k));
    add("crazyflie_disturbed", "crazyflie_helix with [P] Sec. 4.2's staircase scaled the same way",
        scaled_helix(k) + scaled_staircase(k));
    add("crazyflie_hover_step", "Crazyflie 2.1: hover, then a 0.5 m step in x, y and z at t = 1 s", hover_step());
    add("crazyflie_figure_eight", "Crazyflie 2.1: a 2 m by 1 m figure-eight, flown twice", figure_eight(k));
    return b;
  }();
  return builtins;
}

}  // namespace bioquad::sim
