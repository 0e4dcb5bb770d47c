// CVODE (Adams or BDF) behind the Integrator interface: set-up, the restart at each input jump, and the
// error messages. The reference integrator of docs/simulator.md.
#include "cvode_stats.hpp"
#include "integrator.hpp"
#if BIOQUAD_SIM_COMPILED_NVECTOR_OPS
#include "serial_ops.hpp"
#endif

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace bioquad::sim {
namespace {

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

class CvodeIntegrator final : public Integrator {
 public:
  CvodeIntegrator(const PlantModel& model, Restart restart)
      : model_(model), bdf_(model.scenario().method == Method::bdf), restart_(restart) {
    try {
      create();
    } catch (...) {
      release();
      throw;
    }
  }
  ~CvodeIntegrator() override { release(); }

  void reset() noexcept override {
    history_valid_ = false;
    next_initial_step_s_ = 0;
    model_.initial_state(N_VGetArrayPointer(y_));
  }

  bool advance(double t0, double t1, SolverStats& stats, IntegratorFailure& why) override {
    bool ok = true;
    if (restart_ != Restart::keep_history || !history_valid_) {
      ok = CVodeReInit(cvode_, t0, y_) == CV_SUCCESS &&
           (restart_ != Restart::reinit_last_step || CVodeSetInitStep(cvode_, next_initial_step_s_) == CV_SUCCESS);
      counters_.restarted();
    }
    if (!ok || CVodeSetStopTime(cvode_, t1) != CV_SUCCESS) {
      why = {t0, std::string("CVODE re-initialisation failed: ") + last_error_};
      return false;
    }
    sunrealtype t_reached = t0;
    const int flag = CVode(cvode_, t1, y_, &t_reached, CV_NORMAL);
    counters_.add_segment(cvode_, bdf_, stats);
    history_valid_ = true;
    if (restart_ == Restart::reinit_last_step) CVodeGetLastStep(cvode_, &next_initial_step_s_);
    if (flag < 0) {
      why = {t_reached, flag_name(flag) + ": " + last_error_};
      return false;
    }
    return true;
  }

  const double* state() const noexcept override { return N_VGetArrayPointer(y_); }

 private:
  void create() {
    const Scenario& s = model_.scenario();
    const sunindextype n = model_.size();
    check(SUNContext_Create(nullptr, &context_) == 0, "SUNContext_Create");
    y_ = N_VNew_Serial(n, context_);
    check(y_ != nullptr, "N_VNew_Serial");
#if BIOQUAD_SIM_COMPILED_NVECTOR_OPS
    use_compiled_serial_ops(y_);  // before anything clones y (serial_ops.hpp: same results, compiled)
#endif
    reset();
    cvode_ = CVodeCreate(bdf_ ? CV_BDF : CV_ADAMS, context_);
    check(cvode_ != nullptr, "CVodeCreate");
    check(CVodeInit(cvode_, rhs, 0.0, y_) == CV_SUCCESS, "CVodeInit");
    check(CVodeSetUserData(cvode_, this) == CV_SUCCESS, "CVodeSetUserData");
    check(CVodeSetErrHandlerFn(cvode_, capture_error, this) == CV_SUCCESS, "CVodeSetErrHandlerFn");
    check(CVodeSStolerances(cvode_, s.rtol, s.atol) == CV_SUCCESS, "CVodeSStolerances");
    check(CVodeSetMaxNumSteps(cvode_, max_steps_per_segment) == CV_SUCCESS, "CVodeSetMaxNumSteps");
    if (bdf_) {
      // Newton iteration (CVODE's default) with a dense difference-quotient Jacobian.
      jacobian_ = SUNDenseMatrix(n, n, context_);
      check(jacobian_ != nullptr, "SUNDenseMatrix");
      linear_solver_ = SUNLinSol_Dense(y_, jacobian_, context_);
      check(linear_solver_ != nullptr, "SUNLinSol_Dense");
      check(CVodeSetLinearSolver(cvode_, linear_solver_, jacobian_) == CV_SUCCESS, "CVodeSetLinearSolver");
    } else {
      // The plant is not stiff: Adams with functional (fixed-point) iteration needs no Jacobian.
      fixed_point_ = SUNNonlinSol_FixedPoint(y_, 0, context_);
      check(fixed_point_ != nullptr, "SUNNonlinSol_FixedPoint");
      check(CVodeSetNonlinearSolver(cvode_, fixed_point_) == CV_SUCCESS, "CVodeSetNonlinearSolver");
    }
  }

  /// Frees whatever exists (each call accepts null).
  void release() noexcept {
    CVodeFree(&cvode_);
    SUNNonlinSolFree(fixed_point_);
    SUNLinSolFree(linear_solver_);
    SUNMatDestroy(jacobian_);
    N_VDestroy(y_);
    SUNContext_Free(&context_);
  }

  static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
    const CvodeIntegrator& self = *static_cast<const CvodeIntegrator*>(user);
    // > 0: recoverable, CVODE retries with a smaller step
    return self.model_.rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot)) ? 0 : 1;
  }

  static void capture_error(int, const char* module, const char* function, char* msg, void* user) {
    CvodeIntegrator& self = *static_cast<CvodeIntegrator*>(user);
    std::snprintf(self.last_error_, sizeof self.last_error_, "%s in %s: %s", module, function, msg);
    std::replace(std::begin(self.last_error_), std::end(self.last_error_), '\n', ' ');  // one-line reports
  }

  const PlantModel& model_;
  const bool bdf_;
  const Restart restart_;
  CvodeCounters counters_;
  bool history_valid_ = false;      ///< CVODE has integrated up to the current state (keep_history)
  double next_initial_step_s_ = 0;  ///< reinit_last_step: the previous segment's last step; 0: estimate
  char last_error_[512] = "";

  SUNContext context_ = nullptr;
  N_Vector y_ = nullptr;
  SUNMatrix jacobian_ = nullptr;              ///< BDF only
  SUNLinearSolver linear_solver_ = nullptr;   ///< BDF only
  SUNNonlinearSolver fixed_point_ = nullptr;  ///< Adams only
  void* cvode_ = nullptr;
};

}  // namespace

std::unique_ptr<Integrator> make_cvode_integrator(const PlantModel& model, Restart restart) {
  return std::make_unique<CvodeIntegrator>(model, restart);
}

}  // namespace bioquad::sim
