#include "cvode_stats.hpp"

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>

namespace bioquad::sim {

void CvodeCounters::add_segment(void* cvode, bool bdf, SolverStats& total) noexcept {
  Counts c;
  CVodeGetNumSteps(cvode, &c.steps);
  CVodeGetNumRhsEvals(cvode, &c.rhs_evals);
  CVodeGetNumErrTestFails(cvode, &c.err_test_fails);
  CVodeGetNumNonlinSolvConvFails(cvode, &c.conv_fails);
  if (bdf) {
    CVodeGetNumLinRhsEvals(cvode, &c.jacobian_rhs_evals);
    CVodeGetNumJacEvals(cvode, &c.jacobians);
  }
  ++total.segments;
  total.steps += c.steps - seen_.steps;
  total.rhs_evals += c.rhs_evals - seen_.rhs_evals + c.jacobian_rhs_evals - seen_.jacobian_rhs_evals;
  total.err_test_fails += c.err_test_fails - seen_.err_test_fails;
  total.nonlin_conv_fails += c.conv_fails - seen_.conv_fails;
  total.jac_evals += c.jacobians - seen_.jacobians;
  seen_ = c;
}

}  // namespace bioquad::sim
