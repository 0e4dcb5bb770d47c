#pragma once
/// @file cvode_stats.hpp
/// CVODE's work counters are cumulative from the last CVodeReInit, which zeroes them: CvodeCounters adds
/// to a SolverStats what is new since the previous segment. Private to src/sim.

#include <bioquad/sim/simulator.hpp>

namespace bioquad::sim {

class CvodeCounters {
 public:
  /// After a CVodeReInit: CVODE's counters start again from 0.
  void restarted() noexcept { seen_ = {}; }
  /// Adds one segment and the counters' growth since the last call (or restart) to total.
  void add_segment(void* cvode, bool bdf, SolverStats& total) noexcept;

 private:
  struct Counts {
    long steps = 0, rhs_evals = 0, err_test_fails = 0, conv_fails = 0;
    long jacobian_rhs_evals = 0;  ///< RHS evaluations of the difference-quotient Jacobian (BDF)
    long jacobians = 0;           ///< BDF
  };
  Counts seen_;
};

}  // namespace bioquad::sim
