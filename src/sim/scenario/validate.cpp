// validate(): whether a scenario can run. Section by section in the order of the file (schema_tables.hpp,
// scenario_sections), each value against its range in the schema's tables, then the rules that relate
// the section's keys; then the rules between sections. The first problem is reported with its key path.
#include <bioquad/sim/external_controller.hpp>
#include <bioquad/sim/scenario.hpp>
#include <bioquad/sim/text.hpp>

#include <bioquad/sim/schema_tables.hpp>

#include <cmath>
#include <limits>

namespace bioquad::sim {
namespace {

using text::format;
using text::number;
using text::numbers;

/// x is a whole number >= 1, up to rounding of the decimal inputs it came from: within 8 rounding units
/// (a product or quotient of two decimals is off by at most about 2), so 0.3 s at 10 Hz is 3 steps but
/// 10000.000001 s at 1 Hz is refused instead of being run as 10000 s.
bool whole_count(double x) noexcept {
  const double n = std::round(x);
  return n >= 1 && std::abs(x - n) <= 8 * std::numeric_limits<double>::epsilon() * n;
}

/// Collects the first failed requirement; later ones are not evaluated.
class Checks {
 public:
  Checks& require(bool ok, const std::string& key, const std::string& message) {
    if (!error_ && !ok) error_ = ScenarioError{key, message};
    return *this;
  }
  bool failed() const noexcept { return error_.has_value(); }
  std::optional<ScenarioError> result() { return std::move(error_); }

 private:
  std::optional<ScenarioError> error_;
};

using schema::Bounds;
using schema::Key;
using schema::Schema;

/// The message of a value outside its schema bounds (schema_tables.hpp).
std::string bound_text(const Bounds& b, bool vector) {
  const bool lo = std::isfinite(b.lo), hi = std::isfinite(b.hi);
  if (b.text != nullptr)
    return std::string("must be in ") + b.text + (vector ? " in every element" : "") +
           (b.why ? std::string(": ") + b.why : "");
  if (vector) {
    if (!lo && !hi) return "must be finite in every element";
    if (lo && !hi) return std::string("must be ") + (b.lo_open ? "> " : ">= ") + number(b.lo) + " in every element";
    if (!lo && hi) return std::string("must be ") + (b.hi_open ? "< " : "<= ") + number(b.hi) + " in every element";
    return "must be in " + std::string(b.lo_open ? "(" : "[") + number(b.lo) + ", " + number(b.hi) +
           (b.hi_open ? ")" : "]") + " in every element";
  }
  if (lo && !hi) return std::string("must be a finite number ") + (b.lo_open ? "> " : ">= ") + number(b.lo);
  if (!lo && hi) return std::string("must be a finite number ") + (b.hi_open ? "< " : "<= ") + number(b.hi);
  return "must be a finite number";
}

/// Checks every value of a table against its schema bounds, with its full key path in the message.
class BoundsCheck {
 public:
  BoundsCheck(Checks& c, std::string prefix) : c_(c), prefix_(std::move(prefix)) {}

  // Each check builds its message only when it fails (a campaign validates every flight's scenario).
  void number(const Key& k, double x) {
    const Bounds& b = k.bounds;
    if (c_.failed() || b.contains(x)) return;
    const std::string key = prefix_ + k.name;
    if (b.text == nullptr && std::isfinite(b.lo) && std::isfinite(b.hi)) {  // a closed range of numbers
      c_.require(std::isfinite(x), key, "must be a finite number (got " + number_text(x) + ")");
      c_.require(b.contains(x), key,
                 number_text(x) + " is out of range [" + number_text(b.lo) + ", " + number_text(b.hi) + "]");
      return;
    }
    c_.require(b.contains(x), key, bound_text(b, false) + " (got " + number_text(x) + ")");
  }
  template <int N> void vector(const Key& k, const Eigen::Matrix<double, N, 1>& v) {
    bool ok = true;
    for (int i = 0; i < N; ++i) ok = ok && k.bounds.contains(v[i]);
    if (ok || c_.failed()) return;
    c_.require(ok, prefix_ + k.name, bound_text(k.bounds, true) + " (got " + numbers(v) + ")");
  }
  void flag(const Key&, bool) {}
  template <typename Choice, std::size_t N> void choice(const Key&, Choice, const schema::Named<Choice> (&)[N]) {}
  void seed(const Key& k, std::uint64_t x) {
    if (c_.failed() || x <= max_seed) return;
    c_.require(x <= max_seed, prefix_ + k.name,
               std::string("must be a whole number in ") + seed_range_text + " (got " + std::to_string(x) + ")");
  }
  void count(const Key& k, int x) {
    if (c_.failed() || k.bounds.contains(double(x))) return;
    c_.require(k.bounds.contains(double(x)), prefix_ + k.name,
               "must be a whole number in [" + number_text(k.bounds.lo) + ", " + number_text(k.bounds.hi) + "] (got " +
                   std::to_string(x) + ")");
  }
  void optional_number(const Key& k, const std::optional<double>& x) {
    if (x) number(k, *x);
  }
  template <typename T> void table(const Key& k, const T& sub) {
    BoundsCheck child(c_, prefix_ + k.name + ".");
    Schema<T>::fields(child, sub);
  }
  template <typename T> void rows(const Key& k, const std::vector<T>& list) {
    for (std::size_t i = 0; i < list.size(); ++i) {
      BoundsCheck child(c_, prefix_ + k.name + "[" + std::to_string(i) + "].");
      Schema<T>::fields(child, list[i]);
    }
  }

 private:
  static std::string number_text(double x) { return text::number(x); }
  Checks& c_;
  std::string prefix_;
};

/// Every bound of T's table, under prefix ("vehicle." or "").
template <typename T> void check_bounds(Checks& c, const std::string& prefix, const T& x) {
  BoundsCheck b(c, prefix);
  Schema<T>::fields(b, x);
}

/// The rule of VehicleParams that relates two keys (the ranges are its table's).
void check_rotor_speeds(Checks& c, const std::string& p, const VehicleParams<double>& v) {
  if (v.rotor_speed_max_radps > v.rotor_speed_min_radps) return;
  c.require(v.rotor_speed_max_radps > v.rotor_speed_min_radps, p + "rotor_speed_max_radps",
            "must exceed rotor_speed_min_radps (" + number(v.rotor_speed_max_radps) +
                " <= " + number(v.rotor_speed_min_radps) + ")");
}

/// [P] Eq. (8): the filter starts at E = 0 and stays inside [D, B] only if D <= 0 <= B (the bounds), D < B.
void check_filter(Checks& c, const std::string& p, const ShuntingParams<double>& f) {
  if ((f.D.array() < f.B.array()).all()) return;
  c.require((f.D.array() < f.B.array()).all(), p + ".D",
            "must be below B in every element, so the filter starts inside [D, B] (got D = " + numbers(f.D) +
                ", B = " + numbers(f.B) + ")");
}

void check_controller(Checks& c, const ControllerParams<double>& k) {
  check_rotor_speeds(c, "controller.model.", k.model);
  check_filter(c, "controller.position.position_filter", k.position.position_filter);
  check_filter(c, "controller.position.velocity_filter", k.position.velocity_filter);
  const RateParams<double>& r = k.rate;
  if (!(r.delta_lower.array() <= r.delta_upper.array()).all())
    c.require(false, "controller.rate.delta_lower",
              "must not exceed delta_upper in any element (got " + numbers(r.delta_lower) + ")");
  check_filter(c, "controller.rate.bsmc.filter", r.bsmc.filter);
  check_filter(c, "controller.rate.fbsmc.filter", r.fbsmc.filter);
}

/// Each outer loop's rate divides the control rate into a whole number of steps (LoopRates).
void check_loop_rates(Checks& c, const Scenario& s) {
  const auto check = [&](const std::optional<double>& hz, const char* key) {
    if (!hz || c.failed()) return;
    c.require(*hz <= s.control_rate_hz, key,
              format("%g Hz exceeds the control rate %g Hz (the rate loop runs at the control rate)", *hz,
                     s.control_rate_hz));
    c.require(whole_count(s.control_rate_hz / *hz), key,
              format("%.15g Hz does not divide the control rate %.15g Hz into a whole number of steps", *hz,
                     s.control_rate_hz));
  };
  check(s.loop_rates.position_rate_hz, "controller.position_rate_hz");
  check(s.loop_rates.attitude_rate_hz, "controller.attitude_rate_hz");
}

/// The rules between the timing keys (their ranges are the table's).
void check_timing(Checks& c, const Scenario& s) {
  if (c.failed()) return;
  c.require(s.log_rate_hz <= s.control_rate_hz, "log_rate_hz",
            format("log rate %g Hz exceeds the control rate %g Hz", s.log_rate_hz, s.control_rate_hz));
  c.require(whole_count(s.control_rate_hz / s.log_rate_hz), "log_rate_hz",
            format("log rate %.15g Hz does not divide the control rate %.15g Hz into a whole number of steps",
                   s.log_rate_hz, s.control_rate_hz));
  c.require(whole_count(s.duration_s * s.log_rate_hz), "duration_s",
            format("duration %.15g s is not a whole number of log periods (1/%.15g s)", s.duration_s, s.log_rate_hz));
}

/// A waypoint the reference holds (before the first, after the last) must be at rest, or v and a jump.
void check_hold(Checks& c, const std::string& key, const Waypoint& w, const char* when) {
  c.require(w.v_W.isZero(0) && w.a_W.isZero(0), key + (w.v_W.isZero(0) ? ".a_W" : ".v_W"),
            std::string("the reference holds this waypoint ") + when +
                ", so its v_W and a_W must be 0 or the reference's derivatives jump there (got v_W = " +
                numbers(w.v_W) + ", a_W = " + numbers(w.a_W) + ")");
}

void check_waypoints(Checks& c, const Waypoints& ref, double duration_s) {
  const std::vector<Waypoint>& w = ref.waypoints();
  c.require(w.size() >= 2, "reference.waypoints", "needs at least 2 waypoints (got " + std::to_string(w.size()) + ")");
  for (std::size_t i = 0; i < w.size() && !c.failed(); ++i) {
    const std::string key = "reference.waypoints[" + std::to_string(i) + "]";
    check_bounds(c, key + ".", w[i]);
    if (i > 0)
      c.require(w[i].t_s > w[i - 1].t_s, key + ".t_s",
                format("must be after the previous waypoint's (%g s <= %g s)", w[i].t_s, w[i - 1].t_s));
  }
  if (c.failed()) return;
  if (w.front().t_s > 0) check_hold(c, "reference.waypoints[0]", w.front(), "from t = 0 until its t_s");
  if (w.back().t_s < duration_s)
    check_hold(c, "reference.waypoints[" + std::to_string(w.size() - 1) + "]", w.back(),
               "from its t_s to the end of the run");
  for (const Waypoint& p : w)
    c.require(ref.sample(p.t_s).finite(), "reference.waypoints", "the path through these waypoints overflows");
}

void check_reference(Checks& c, const ReferenceVariant& reference, double duration_s) {
  if (const auto* helix = std::get_if<Helix<double>>(&reference)) {
    check_bounds(c, "reference.", *helix);
  } else if (const auto* hover = std::get_if<Hover<double>>(&reference)) {
    check_bounds(c, "reference.", *hover);
  } else if (const auto* step = std::get_if<Step>(&reference)) {
    check_bounds(c, "reference.", *step);
  } else {
    const auto& waypoints = std::get<Waypoints>(reference);
    c.require(std::isfinite(waypoints.psi_rad()), "reference.psi_rad",
              "must be a finite number (got " + number(waypoints.psi_rad()) + ")");
    check_waypoints(c, waypoints, duration_s);
  }
  c.require(c.failed() || as_reference(reference).sample(0).finite(), "reference", "is not finite at t = 0");
}

void check_disturbance(Checks& c, const std::string& p, const Disturbance& d) {
  check_bounds(c, p + ".", d);
  double previous = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < d.steps.size(); ++i) {
    c.require(d.steps[i].t_s > previous, p + ".steps[" + std::to_string(i) + "].t_s",
              format("steps must be increasing in time (%g s after %g s)", d.steps[i].t_s, previous));
    previous = d.steps[i].t_s;
  }
}

void check_limits(Checks& c, const SafetyLimits& l) {
  if (l.altitude_min_m && l.altitude_max_m)
    c.require(*l.altitude_min_m < *l.altitude_max_m, "limits.altitude_max_m",
              format("must be above altitude_min_m (%g m <= %g m)", *l.altitude_max_m, *l.altitude_min_m));
}

/// The initial state is finite, off the singularity and inside every safety limit.
void check_initial_state(Checks& c, const Scenario& s) {
  const PlantState<double>& x = s.initial_state;
  if (c.failed()) return;
  c.require(!attitude_singular(s.limits, x.euler.y()), "initial_state.euler",
            "the pitch " + number(x.euler.y()) + " rad is at or past the Euler-angle singularity");
  const SafetyLimits& l = s.limits;
  const double z = x.p_W.z();
  if (l.altitude_min_m)
    c.require(z >= *l.altitude_min_m, "initial_state.p_W",
              format("z = %g m starts below limits.altitude_min_m = %g m", z, *l.altitude_min_m));
  if (l.altitude_max_m)
    c.require(z <= *l.altitude_max_m, "initial_state.p_W",
              format("z = %g m starts above limits.altitude_max_m = %g m", z, *l.altitude_max_m));
  if (l.tilt_max_rad)
    c.require(tilt_rad(x.euler) <= *l.tilt_max_rad, "initial_state.euler",
              format("the tilt %g rad starts above limits.tilt_max_rad = %g rad", tilt_rad(x.euler), *l.tilt_max_rad));
}

/// The start within limits.tracking_error_max_m of the reference (after the reference is checked).
void check_start_near_reference(Checks& c, const Scenario& s) {
  if (c.failed() || !s.limits.tracking_error_max_m) return;
  const double e = (s.initial_state.p_W - as_reference(s.reference).sample(0).p_W).norm();
  c.require(e <= *s.limits.tracking_error_max_m, "initial_state.p_W",
            format("the distance %g m from the reference at t = 0 is above limits.tracking_error_max_m = %g m", e,
                   *s.limits.tracking_error_max_m));
}

void check_motor(Checks& c, const MotorLag& m, const VehicleParams<double>& plant) {
  c.require((m.initial_speed_radps.array() >= plant.rotor_speed_min_radps).all() &&
                (m.initial_speed_radps.array() <= plant.rotor_speed_max_radps).all(),
            "motor.initial_speed_radps",
            "must lie within the plant's rotor speed limits [" + number(plant.rotor_speed_min_radps) + ", " +
                number(plant.rotor_speed_max_radps) + "] rad/s (got " + numbers(m.initial_speed_radps) + ")");
}

void check_wind(Checks& c, const WindParams& w) {
  if (w.severity != TurbulenceSeverity::none)
    c.require(w.airspeed_mps > 0 || w.mean_W.norm() > 0, "wind.airspeed_mps",
              "turbulence needs an airspeed > 0 m/s for Taylor's frozen-turbulence hypothesis: set wind.mean_W "
              "or wind.airspeed_mps");
}

void check_estimator(Checks& c, const Scenario& s) {
  if (s.estimator == EstimatorKind::truth) return;
  c.require(!s.noise, "noise",
            "cannot be combined with an estimator: the sensors' errors are set in [imu] and "
            "[position_sensor]");
}

void check_sensor_rate(Checks& c, const std::string& key, double rate_hz, double control_rate_hz) {
  c.require(
      whole_count(control_rate_hz / rate_hz), key,
      format("must divide control_rate_hz = %g Hz (a whole number of control periods per sample)", control_rate_hz));
}

void check_position_sensor(Checks& c, const Scenario& s) {
  const PositionSensorParams& p = s.position_sensor;
  check_sensor_rate(c, "position_sensor.rate_hz", p.rate_hz, s.control_rate_hz);
  const double window_s = estimator_history / s.imu.rate_hz;
  c.require(p.delay_s + s.imu.latency_s < window_s, "position_sensor.delay_s",
            format("plus imu.latency_s must stay below the estimator's history, %g IMU samples = %g s",
                   double(estimator_history), window_s));
}

/// Each section (schema::scenario_sections) in the order of the file: the bounds of its table, then the
/// rules between its keys. A section the run does not read (Section::read_by) is not checked.
class SectionChecks {
 public:
  SectionChecks(Checks& c, const Scenario& s) : c_(c), s_(s) {}

  template <typename Fields> void section(const schema::Section& sec, schema::ScenarioKeys<Fields, const Scenario> k) {
    BoundsCheck b(c_, sec.prefix());
    Fields::fields(b, k.s);
    if constexpr (std::is_same_v<Fields, schema::TimingKeys>) check_timing(c_, s_);
    if constexpr (std::is_same_v<Fields, schema::EstimatorKeys>) check_estimator(c_, s_);
  }
  void section(const schema::Section& sec, schema::ControllerSection<const Scenario> k) {
    check_bounds(c_, sec.prefix(), k.s.controller);
    check_controller(c_, k.s.controller);
    check_bounds(c_, sec.prefix(), k.s.loop_rates);
    check_loop_rates(c_, k.s);
  }
  void section(const schema::Section&, const ReferenceVariant& r) { check_reference(c_, r, s_.duration_s); }
  void section(const schema::Section& sec, const Disturbances& d) {
    check_disturbance(c_, sec.prefix() + "force_W", d.force_W);
    check_disturbance(c_, sec.prefix() + "torque_B", d.torque_B);
  }
  template <typename T> void section(const schema::Section& sec, schema::OptionalSection<const T> o) {
    if (!o.member) return;
    check_bounds(c_, sec.prefix(), *o.member);
    rules(*o.member);
  }
  template <typename T> void section(const schema::Section& sec, const T& x) {
    if (sec.read_by == schema::ReadBy::estimator && s_.estimator == EstimatorKind::truth) return;
    check_bounds(c_, sec.prefix(), x);
    rules(x);
  }

 private:
  // The rules between the keys of one table (their ranges are the table's).
  void rules(const VehicleParams<double>& v) { check_rotor_speeds(c_, "vehicle.", v); }
  void rules(const MotorLag& m) { check_motor(c_, m, s_.vehicle); }
  void rules(const SafetyLimits& l) { check_limits(c_, l); }
  void rules(const WindParams& w) { check_wind(c_, w); }
  void rules(const ImuModelParams& i) { check_sensor_rate(c_, "imu.rate_hz", i.rate_hz, s_.control_rate_hz); }
  void rules(const PositionSensorParams&) { check_position_sensor(c_, s_); }
  template <typename T> void rules(const T&) {}

  Checks& c_;
  const Scenario& s_;
};

}  // namespace

std::optional<ScenarioError> validate(const Scenario& s) {
  Checks c;
  SectionChecks sections(c, s);
  schema::scenario_sections(sections, s);
  // the rules between sections: the start inside the limits, then near the reference
  check_initial_state(c, s);
  check_start_near_reference(c, s);
  if (std::optional<ScenarioError> first = c.result()) return first;
  if (!s.external_controller.empty()) {  // an external controller's own requirements (external_controller.hpp)
    const ExternalControllerEntry* e = find_external_controller(s.external_controller);
    Scenario named = s;
    if (e == nullptr)
      return ScenarioError{"controller.name", set_controller_by_name(named, s.external_controller).value_or("")};
    if (e->check) return e->check(s);
  }
  return std::nullopt;
}

}  // namespace bioquad::sim
