#include <bioquad/sim/simulator.hpp>
#include <bioquad/sim/external_controller.hpp>
#include <bioquad/sim/text.hpp>

#include "held_disturbance.hpp"
#include "integrator.hpp"
#include "onboard_estimator.hpp"
#include <bioquad/sim/safety_limits.hpp>
#include <bioquad/sim/sensor_noise.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

namespace bioquad::sim {
namespace {

template <typename Derived> std::string vector_text(const Eigen::MatrixBase<Derived>& v) {
  return "(" + text::numbers(v, " ", 9) + ")";
}

std::string state_text(const PlantState<double>& x) {
  return "p_W = " + vector_text(x.p_W) + " v_W = " + vector_text(x.v_W) + " euler = " + vector_text(x.euler) +
         " w_B = " + vector_text(x.w_B);
}

}  // namespace

const char* restart_name(Restart r) noexcept {
  switch (r) {
    case Restart::reinit:
      return "reinit";
    case Restart::reinit_last_step:
      return "reinit_last_step";
    case Restart::keep_history:
      return "keep_history";
  }
  return "unknown";
}

const char* status_name(RunStatus s) noexcept {
  switch (s) {
    case RunStatus::complete:
      return "complete";
    case RunStatus::fault:
      return "fault";
    case RunStatus::stopped:
      return "stopped";
  }
  return "unknown";
}

const char* fault_name(Fault f) noexcept {
  switch (f) {
    case Fault::none:
      return "none";
    case Fault::integrator:
      return "integrator";
    case Fault::non_finite_state:
      return "non_finite_state";
    case Fault::euler_singularity:
      return "euler_singularity";
    case Fault::controller_rejected:
      return "controller_rejected";
    case Fault::altitude_limit:
      return "altitude_limit";
    case Fault::tilt_limit:
      return "tilt_limit";
    case Fault::rotor_saturation:
      return "rotor_saturation";
    case Fault::tracking_error:
      return "tracking_error";
  }
  return "unknown";
}

bool is_safety_limit(Fault f) noexcept {
  return f == Fault::altitude_limit || f == Fault::tilt_limit || f == Fault::rotor_saturation ||
         f == Fault::tracking_error;
}

std::unique_ptr<Integrator> make_integrator(const PlantModel& model, Restart restart) {
  switch (model.scenario().method) {
    case Method::adams:
    case Method::bdf:
      return make_cvode_integrator(model, restart);
    case Method::rk4:
    case Method::dopri5:
      return make_runge_kutta_integrator(model);
  }
  throw std::logic_error("unknown integrator method");
}

bool rotors_at_limits(const MixerOutput<double>& m, double min_radps, double max_radps, double tolerance) noexcept {
  const auto& w = m.rotor_speed_radps.array();
  return m.saturation.any() || (w <= min_radps + tolerance).any() || (w >= max_radps - tolerance).any();
}

/// The controller of a run: the scenario's pair, or its external controller (external_controller.hpp).
class RunController {
 public:
  explicit RunController(const Scenario& s) : pair_(s.kind, controller_params(s)) {
    if (s.external_controller.empty()) return;
    const ExternalControllerEntry* e = find_external_controller(s.external_controller);
    if (e == nullptr) throw std::logic_error("controller '" + s.external_controller + "' is not in this program");
    external_ = e->make(s);
  }
  StepResult update(const ReferenceSample<double>& ref, const PlantState<double>& given, double dt_s) noexcept {
    return external_ ? external_->update(ref, given, dt_s) : pair_.update(ref, given, dt_s);
  }
  const CascadeOutput<double>& output() const noexcept { return external_ ? external_->output() : pair_.output(); }

 private:
  Controller<double> pair_;
  std::unique_ptr<ExternalController> external_;
};

/// What the controller is given at each sample: the truth plus the scenario's [noise], or with
/// estimator = "complementary" the estimate of the onboard estimator (onboard_estimator.hpp).
struct ControllerView {
  explicit ControllerView(const Scenario& s) : noise(s.noise), truth(!s.noise && s.estimator == EstimatorKind::truth) {
    if (s.estimator != EstimatorKind::truth) onboard.emplace(s);
  }
  SensorModel noise;
  std::optional<OnboardEstimator> onboard;
  bool truth;  ///< neither noise nor an estimator: the controller is given the state itself
};

/// The hybrid loop: at each control sample the safety limits, the sensor model and the controller; between
/// samples the integrator, over segments cut at the disturbance breakpoints (and, with drag, the wind's
/// grid points). Each concern has its own unit: plant_model.hpp (the right-hand side), integrator.hpp
/// (CVODE or Runge-Kutta), safety_limits.hpp (the limits and the saturation timer), sensor_noise.hpp and
/// onboard_estimator.hpp (the measured state).
struct Simulator::Impl {
  Scenario scenario;
  PlantModel model;
  std::unique_ptr<Integrator> integrator;
  HeldDisturbance force_held, torque_held;  ///< the disturbances' held parts, stepped forward with the loop
  const double merge_floor_s;               ///< merge_tolerance_s's floor, 1e-9 control periods
  const bool has_state_limits;              ///< an altitude or tilt limit: check_state_limits has work
  const bool has_tracking_limit;            ///< a limit on the distance from the reference
  const bool small_euler_margin;            ///< no euler_margin_rad or one below 0.5 (attitude_singular)
  IntegratorFailure why;                    ///< set by the integrator when a segment fails

  Impl(const Scenario& s, Restart restart)
      : scenario(s),
        model(scenario),
        integrator(make_integrator(model, restart)),
        force_held(scenario.disturbance.force_W),
        torque_held(scenario.disturbance.torque_B),
        merge_floor_s(1e-9 / scenario.control_rate_hz),
        has_state_limits(scenario.limits.altitude_min_m || scenario.limits.altitude_max_m ||
                         scenario.limits.tilt_max_rad),
        has_tracking_limit(scenario.limits.tracking_error_max_m.has_value()),
        small_euler_margin(!scenario.limits.euler_margin_rad || *scenario.limits.euler_margin_rad < 0.5) {}

  PlantState<double> state() const noexcept { return PlantModel::plant_state(integrator->state()); }
  Vec4<double> rotor_speeds() const noexcept { return model.rotor_speeds(integrator->state()); }

  /// Integrates from t0 to exactly t1 with the current input held, then checks the state.
  bool integrate_segment(double t0, double t1, RunResult& r) {
    if (!integrator->advance(t0, t1, r.stats, why)) return fail(r, Fault::integrator, why.t_s, why.what);
    const double* y = integrator->state();
    // all_finite as one vectorised sum: x - x is 0 for a finite x and NaN otherwise, so the sum of the 12
    // differences is 0 exactly when every state is finite, in whatever order it is summed.
    const Eigen::Map<const PlantModel::Packed> x(y);
    if (!((x.array() - x.array()).sum() == 0) || !all_finite(rotor_speeds()))
      return fail(r, Fault::non_finite_state, t1, "the state is not finite");
    // theta: PlantState::Packed order. attitude_singular's own test for |theta| <= 1 first, without the call
    const double theta = y[7];
    if (!(theta * theta <= 1 && small_euler_margin) && attitude_singular(scenario.limits, theta))
      return fail(r, Fault::euler_singularity, t1, "the pitch angle reached the Euler-angle singularity");
    return true;
  }

  /// A rotor command as the plant's motors deliver it: within the plant's own limits, which may differ
  /// from the limits of the controller's model.
  Vec4<double> within_plant_limits(const Vec4<double>& w) const {
    return w.cwiseMax(scenario.vehicle.rotor_speed_min_radps).cwiseMin(scenario.vehicle.rotor_speed_max_radps);
  }

  /// How close two instants must be to count as one when the control samples and the disturbance
  /// breakpoints are merged into segments: 1e-9 control periods, and never less than 16 rounding units of
  /// t (CVODE refuses a segment shorter than about 2 rounding units of t: CV_TOO_CLOSE). Steps written
  /// as decimal sums (0.1 * 3 = 0.30000000000000004) land within a few rounding units of a sample.
  double merge_tolerance_s(double t) const noexcept {
    return std::max(merge_floor_s, 16 * std::numeric_limits<double>::epsilon() * std::abs(t));
  }

  /// Moves both disturbances' held parts to the segment starting at boundary t: every step at or before
  /// t + merge_tolerance_s(t) has happened (a step just after a boundary is merged into it).
  void seek_held(double t) noexcept {
    const double after = t + merge_tolerance_s(t);
    force_held.seek(after);
    torque_held.seek(after);
  }

  /// The disturbances as a sample at t reports them: the held part as the segment starting at t holds it,
  /// so the log shows what the plant is given (seek_held(t) first). The smooth part only where there is
  /// one (its zero sum, added, changes nothing).
  Vec3<double> force_at_sample(double t) const noexcept {
    return force_held.held() + (model.has_smooth_force() ? model.smooth_force_at(t) : Vec3<double>::Zero());
  }
  Vec3<double> torque_at_sample(double t) const noexcept {
    return torque_held.held() + (model.has_smooth_torque() ? model.smooth_torque_at(t) : Vec3<double>::Zero());
  }

  /// WindField::at(t), without the call in still air (where it is zero).
  Vec3<double> wind_at_sample(double t) const noexcept {
    return model.wind().still() ? Vec3<double>::Zero() : model.wind().at(t);
  }

  /// One control period [t0, t1) with the rotor command held (already within the plant's own limits:
  /// within_plant_limits), split at every disturbance step inside it. A segment from boundary t ends at
  /// the first breakpoint (of either disturbance, or with drag a grid point of the wind, where its slope
  /// changes) later than t + merge_tolerance_s(t), or at t1 when that breakpoint is not earlier than
  /// t1 - merge_tolerance_s(t1) (it is then merged into the sample at t1 and starts the next period).
  /// So every segment is longer than the merge tolerance and no step is lost or applied twice.
  /// The held parts must have been moved to t0 already (seek_held(t0): the sample at t0 does it).
  bool integrate_period(double t0, double t1, const Vec4<double>& command, RunResult& r) {
    const double merged_into_t1 = t1 - merge_tolerance_s(t1);
    for (double t = t0; t < t1;) {
      if (t != t0) seek_held(t);  // at t0 the sample has sought it: the same cursor again
      double b = std::min(force_held.next_breakpoint(), torque_held.next_breakpoint());
      if (model.has_drag()) b = std::min(b, model.wind().next_knot_after(t + merge_tolerance_s(t)));
      const double t_next = b < merged_into_t1 ? b : t1;
      model.hold(command, force_held.held(), torque_held.held());
      if (!integrate_segment(t, t_next, r)) return false;
      t = t_next;
    }
    return true;
  }

  /// The specific force R_WB^T (dv_W/dt + g e3) the plant feels at t under the input held up to t (what an
  /// accelerometer reads), from the model's own right-hand side.
  Vec3<double> specific_force_B(double t) const {
    double ydot[PlantModel::plant_size + PlantModel::rotor_size];
    model.rhs(t, integrator->state(), ydot);
    const Vec3<double> a_W = PlantModel::plant_state(ydot).v_W;
    return rotation_W_B(state().attitude()).transpose() * (a_W + Vec3<double>(0, 0, scenario.vehicle.gravity_mps2));
  }

  /// The state the controller is given at sample k (t): false when the estimator rejected a sensor sample.
  /// At k = 0 no command has been held yet, so the IMU reads the vehicle at rest.
  bool measure(ControllerView& view, long long k, double t, const PlantState<double>& x, PlantState<double>& out) {
    if (!view.onboard) {
      view.noise.measure(x, out);
      return true;
    }
    const Vec3<double> f_B = k == 0 ? view.onboard->resting_specific_force_B(x) : specific_force_B(t);
    if (!view.onboard->update(t, x, f_B)) return false;
    out = view.onboard->estimate();
    return true;
  }

  bool fail(RunResult& r, Fault cause, double t_s, const std::string& what) const {
    const std::string when = text::format("at t = %.9g s: ", t_s);
    r.status = RunStatus::fault;
    r.cause = cause;
    r.fault_t_s = t_s;
    r.fault_state = state();
    r.fault = when + what + "; state " + state_text(r.fault_state);
    return false;
  }
  bool fail(RunResult& r, double t_s, const std::optional<LimitBreach>& breach) const {
    return breach ? fail(r, breach->cause, t_s, breach->what) : true;
  }

  RunResult run(SampleObserver& observer) {
    if (stepping) stepping->ended_by_run = true;  // run() moves the plant: a stepped run cannot go on
    RunResult r;
    const auto wall_start = std::chrono::steady_clock::now();
    const double rate = scenario.control_rate_hz, dt_s = 1.0 / rate;
    const long long n = control_steps(scenario);
    const Reference<double>& reference = as_reference(scenario.reference);
    RunController controller(scenario);
    ControllerView view(scenario);
    SaturationTimer saturation(scenario);
    integrator->reset();
    PlantState<double> measured;
    for (long long k = 0; k <= n; ++k) {
      const double t = double(k) / rate;  // never accumulated
      const PlantState<double> x = state();
      if (!view.truth && !measure(view, k, t, x, measured)) {
        fail(r, Fault::controller_rejected, t, "the estimator rejected a sensor sample");
        break;
      }
      const PlantState<double>& given = view.truth ? x : measured;
      const ReferenceSample<double> ref = reference.sample(t);
      if (controller.update(ref, given, dt_s) != StepResult::ok) {
        fail(r, Fault::controller_rejected, t, "the controller rejected its input");
        break;
      }
      seek_held(t);
      const Vec3<double> dv = force_at_sample(t), dtau = torque_at_sample(t), wind = wind_at_sample(t);
      const Vec4<double> command = within_plant_limits(controller.output().mixer.rotor_speed_radps);
      const Vec4<double> rotors = scenario.motor ? rotor_speeds() : command;
      r.t_end_s = t;
      if (!observer.on_sample({k, t, ref, x, given, controller.output(), dv, dtau, rotors, wind})) {
        r.status = RunStatus::stopped;
        break;
      }
      if ((has_state_limits && !fail(r, t, check_state_limits(scenario.limits, x))) ||
          (has_tracking_limit && !fail(r, t, check_tracking_limit(scenario.limits, x, ref))) ||
          !fail(r, t, saturation.update(t, controller.output())))
        break;
      if (k == n || !integrate_period(t, double(k + 1) / rate, command, r)) break;
    }
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    return r;
  }

  /// A run stepped from outside (begin/advance): run()'s loop body, split at the command.
  struct Stepping {
    explicit Stepping(const Scenario& s) : view(s), saturation(s) {}
    SteppedSample sample;
    ControllerView view;
    SaturationTimer saturation;
    long long n = 0;
    bool ended_by_run = false;  ///< run() was called after begin(): advance() refuses until begin()
  };
  std::optional<Stepping> stepping;

  /// Sample k of a stepped run: the state, its measurement, the reference and disturbances, then the
  /// state's safety limits (as run() checks them at every sample).
  const SteppedSample& observe(long long k) {
    Stepping& st = *stepping;
    SteppedSample& s = st.sample;
    const double t = double(k) / scenario.control_rate_hz;
    s.k = k;
    s.t_s = t;
    s.state = state();
    s.reference = as_reference(scenario.reference).sample(t);
    seek_held(t);
    s.dv_W = force_at_sample(t);
    s.dtau_B = torque_at_sample(t);
    s.wind_W = wind_at_sample(t);
    s.rotor_speed_radps = rotor_speeds();  // motor lag: its states; else the command held up to t_k
    s.result.t_end_s = t;
    if (!measure(st.view, k, t, s.state, s.measured)) {
      fail(s.result, Fault::controller_rejected, t, "the estimator rejected a sensor sample");
      s.done = true;
    } else if (!fail(s.result, t, check_state_limits(scenario.limits, s.state)) ||
               !fail(s.result, t, check_tracking_limit(scenario.limits, s.state, s.reference)))
      s.done = true;
    else if (k == st.n) s.done = true;  // status stays complete
    return s;
  }

  const SteppedSample& begin() {
    stepping.emplace(scenario);
    stepping->n = control_steps(scenario);
    integrator->reset();
    model.hold(scenario.motor ? scenario.motor->initial_speed_radps : Vec4<double>::Zero(), Vec3<double>::Zero(),
               Vec3<double>::Zero());
    return observe(0);
  }

  const SteppedSample& advance(const CascadeOutput<double>& command) {
    if (!stepping) throw std::logic_error("call begin() first");
    if (stepping->ended_by_run)
      throw std::logic_error("run() has moved the plant since begin(): call begin() to start again");
    if (stepping->sample.done) throw std::logic_error("the run has ended: call begin() to start again");
    SteppedSample& s = stepping->sample;
    const double t1 = double(s.k + 1) / scenario.control_rate_hz;
    if (!fail(s.result, s.t_s, stepping->saturation.update(s.t_s, command)) ||
        !integrate_period(s.t_s, t1, within_plant_limits(command.mixer.rotor_speed_radps), s.result)) {
      s.done = true;
      return s;
    }
    return observe(s.k + 1);
  }
};

Simulator::Simulator(const Scenario& scenario, Restart restart) : impl_(std::make_unique<Impl>(scenario, restart)) {}
Simulator::~Simulator() = default;
RunResult Simulator::run(SampleObserver& observer) { return impl_->run(observer); }
const SteppedSample& Simulator::begin() { return impl_->begin(); }
const SteppedSample& Simulator::advance(const CascadeOutput<double>& command) { return impl_->advance(command); }

}  // namespace bioquad::sim
