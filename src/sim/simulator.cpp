#include <bioquad/sim/simulator.hpp>

#include "serial_ops.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace bioquad::sim {
namespace {

using Packed = PlantState<double>::Packed;
constexpr sunindextype state_size = Packed::RowsAtCompileTime;
/// Internal steps CVODE may take within one control period or disturbance segment before giving up.
constexpr long max_steps_per_segment = 100000;

void check(bool ok, const char* what) {
  if (!ok) throw std::runtime_error(std::string("SUNDIALS set-up failed: ") + what);
}

std::string flag_name(int flag) {
  char* name = CVodeGetReturnFlagName(flag);  // malloc'd by CVODE
  std::string out = name != nullptr ? name : "unknown flag";
  std::free(name);
  return out;
}

}  // namespace

const char* status_name(RunStatus s) noexcept {
  switch (s) {
    case RunStatus::complete: return "complete";
    case RunStatus::fault: return "fault";
    case RunStatus::stopped: return "stopped";
  }
  return "unknown";
}

struct Simulator::Impl {
  Scenario scenario;
  Mixer<double> plant_mixer;
  PlantInput<double> input;  ///< held over the current segment; read by the right-hand side
  char last_error[512] = "";

  SUNContext context = nullptr;
  N_Vector y = nullptr;
  SUNMatrix jacobian = nullptr;                ///< BDF only
  SUNLinearSolver linear_solver = nullptr;     ///< BDF only
  SUNNonlinearSolver fixed_point = nullptr;    ///< Adams only
  void* cvode = nullptr;

  explicit Impl(const Scenario& s) : scenario(s), plant_mixer(Mixer<double>::make(s.vehicle)) {
    try {
      create_integrator();
    } catch (...) {
      release();
      throw;
    }
  }
  ~Impl() { release(); }

  void create_integrator() {
    const Scenario& s = scenario;
    check(SUNContext_Create(nullptr, &context) == 0, "SUNContext_Create");
    y = N_VNew_Serial(state_size, context);
    check(y != nullptr, "N_VNew_Serial");
    use_compiled_serial_ops(y);  // before anything clones y (serial_ops.hpp: same results, compiled)
    set_state(s.initial_state);
    cvode = CVodeCreate(s.method == Method::bdf ? CV_BDF : CV_ADAMS, context);
    check(cvode != nullptr, "CVodeCreate");
    check(CVodeInit(cvode, plant_rhs, 0.0, y) == CV_SUCCESS, "CVodeInit");
    check(CVodeSetUserData(cvode, this) == CV_SUCCESS, "CVodeSetUserData");
    check(CVodeSetErrHandlerFn(cvode, capture_error, this) == CV_SUCCESS, "CVodeSetErrHandlerFn");
    check(CVodeSStolerances(cvode, s.rtol, s.atol) == CV_SUCCESS, "CVodeSStolerances");
    check(CVodeSetMaxNumSteps(cvode, max_steps_per_segment) == CV_SUCCESS, "CVodeSetMaxNumSteps");
    if (s.method == Method::bdf) {
      // Newton iteration (CVODE's default) with a dense difference-quotient Jacobian.
      jacobian = SUNDenseMatrix(state_size, state_size, context);
      check(jacobian != nullptr, "SUNDenseMatrix");
      linear_solver = SUNLinSol_Dense(y, jacobian, context);
      check(linear_solver != nullptr, "SUNLinSol_Dense");
      check(CVodeSetLinearSolver(cvode, linear_solver, jacobian) == CV_SUCCESS, "CVodeSetLinearSolver");
    } else {
      // The plant is not stiff: Adams with functional (fixed-point) iteration needs no Jacobian.
      fixed_point = SUNNonlinSol_FixedPoint(y, 0, context);
      check(fixed_point != nullptr, "SUNNonlinSol_FixedPoint");
      check(CVodeSetNonlinearSolver(cvode, fixed_point) == CV_SUCCESS, "CVodeSetNonlinearSolver");
    }
  }

  /// Frees whatever exists (each call accepts null).
  void release() noexcept {
    CVodeFree(&cvode);
    SUNNonlinSolFree(fixed_point);
    SUNLinSolFree(linear_solver);
    SUNMatDestroy(jacobian);
    N_VDestroy(y);
    SUNContext_Free(&context);
  }

  static int plant_rhs(sunrealtype, N_Vector y, N_Vector ydot, void* user) {
    const Impl& self = *static_cast<const Impl*>(user);
    const PlantState<double> x = PlantState<double>::unpack(Eigen::Map<const Packed>(N_VGetArrayPointer(y)));
    const Packed dx = derivative(self.scenario.vehicle, self.plant_mixer, x, self.input).pack();
    Eigen::Map<Packed>(N_VGetArrayPointer(ydot)) = dx;
    return all_finite(dx) ? 0 : 1;  // > 0: recoverable, CVODE retries with a smaller step
  }

  static void capture_error(int, const char* module, const char* function, char* msg, void* user) {
    Impl& self = *static_cast<Impl*>(user);
    std::snprintf(self.last_error, sizeof self.last_error, "%s in %s: %s", module, function, msg);
    std::replace(std::begin(self.last_error), std::end(self.last_error), '\n', ' ');  // one-line reports
  }

  PlantState<double> state() const {
    return PlantState<double>::unpack(Eigen::Map<const Packed>(N_VGetArrayPointer(y)));
  }
  void set_state(const PlantState<double>& x) { Eigen::Map<Packed>(N_VGetArrayPointer(y)) = x.pack(); }

  /// CVodeReInit resets CVODE's counters, so they are added up after every segment.
  void add_stats(SolverStats& total) const {
    long steps = 0, rhs = 0, err_fails = 0, conv_fails = 0, lin_rhs = 0, jac = 0;
    CVodeGetNumSteps(cvode, &steps);
    CVodeGetNumRhsEvals(cvode, &rhs);
    CVodeGetNumErrTestFails(cvode, &err_fails);
    CVodeGetNumNonlinSolvConvFails(cvode, &conv_fails);
    if (scenario.method == Method::bdf) {
      CVodeGetNumLinRhsEvals(cvode, &lin_rhs);
      CVodeGetNumJacEvals(cvode, &jac);
    }
    ++total.segments;
    total.steps += steps;
    total.rhs_evals += rhs + lin_rhs;
    total.err_test_fails += err_fails;
    total.nonlin_conv_fails += conv_fails;
    total.jac_evals += jac;
  }

  /// Integrates from t0 to exactly t1 with the current input held; the inputs jump at t0, so the
  /// multistep history is restarted there.
  bool integrate_segment(double t0, double t1, RunResult& r) {
    if (CVodeReInit(cvode, t0, y) != CV_SUCCESS || CVodeSetStopTime(cvode, t1) != CV_SUCCESS)
      return fail(r, t0, std::string("CVODE re-initialisation failed: ") + last_error);
    sunrealtype t_reached = t0;
    const int flag = CVode(cvode, t1, y, &t_reached, CV_NORMAL);
    add_stats(r.stats);
    if (flag < 0) return fail(r, t_reached, flag_name(flag) + ": " + last_error);
    const PlantState<double> x = state();
    if (!all_finite(x.pack())) return fail(r, t1, "the state is not finite");
    if (euler_singular(x.euler.y())) return fail(r, t1, "the pitch angle reached the Euler-angle singularity");
    return true;
  }

  /// One control period [t0, t1): rotor speeds held, split at every disturbance breakpoint inside it.
  bool integrate_period(double t0, double t1, const Vec4<double>& rotor_speed_radps, RunResult& r) {
    input.rotor_speed_radps = rotor_speed_radps;
    for (double t = t0; t < t1;) {
      const double t_next = std::min(t1, scenario.disturbance.next_breakpoint_after(t));
      input.dv_W = scenario.disturbance.at(t);
      if (!integrate_segment(t, t_next, r)) return false;
      t = t_next;
    }
    return true;
  }

  static bool fail(RunResult& r, double t_s, const std::string& what) {
    char when[64];
    std::snprintf(when, sizeof when, "at t = %.9g s: ", t_s);
    r.status = RunStatus::fault;
    r.fault = when + what;
    return false;
  }

  RunResult run(SampleObserver& observer) {
    RunResult r;
    const auto wall_start = std::chrono::steady_clock::now();
    const double rate = scenario.control_rate_hz, dt_s = 1.0 / rate;
    const long long n = control_steps(scenario);
    const Reference<double>& reference = as_reference(scenario.reference);
    Controller<double> controller(scenario.kind, scenario.controller);
    set_state(scenario.initial_state);
    for (long long k = 0; k <= n; ++k) {
      const double t = double(k) / rate;  // never accumulated
      const PlantState<double> x = state();
      const ReferenceSample<double> ref = reference.sample(t);
      if (controller.update(ref, x, dt_s) != StepResult::ok) {
        fail(r, t, "the controller rejected its input");
        break;
      }
      const Vec3<double> dv = scenario.disturbance.at(t);
      r.t_end_s = t;
      if (!observer.on_sample({k, t, ref, x, controller.output(), dv})) {
        r.status = RunStatus::stopped;
        break;
      }
      if (k == n || !integrate_period(t, double(k + 1) / rate, controller.output().mixer.rotor_speed_radps, r)) break;
    }
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    return r;
  }
};

Simulator::Simulator(const Scenario& scenario) : impl_(std::make_unique<Impl>(scenario)) {}
Simulator::~Simulator() = default;
RunResult Simulator::run(SampleObserver& observer) { return impl_->run(observer); }

}  // namespace bioquad::sim
