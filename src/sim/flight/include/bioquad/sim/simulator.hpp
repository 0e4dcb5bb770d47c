#pragma once
/// @file simulator.hpp
/// The hybrid simulator: CVODE integrates the continuous plant ([P] Eq. (1)-(4), bioquad::derivative) while
/// the cascade runs at a fixed control rate; rotor speeds are held between control samples (zero-order
/// hold) and the disturbance is held between its breakpoints. Every SUNDIALS object is created once, in
/// the constructor; a run allocates nothing per step.

#include <bioquad/sim/scenario.hpp>

#include <memory>
#include <string>
#include <vector>

namespace bioquad::sim {

/// What the simulator knows at control sample k, t_k = k / control_rate_hz. The commands in `control`
/// are applied over [t_k, t_k+1); `dv_W` and `dtau_B` are the disturbances at t_k.
struct Sample {
  long long k;
  double t_s;
  const ReferenceSample<double>& reference;
  const PlantState<double>& state;     ///< the plant's state
  const PlantState<double>& measured;  ///< what the controller was given: the state plus sensor noise, or the
                                       ///< estimate (estimator = "complementary")
  const CascadeOutput<double>& control;
  const Vec3<double>& dv_W;               ///< force disturbance [N]
  const Vec3<double>& dtau_B;             ///< torque disturbance [N m]
  const Vec4<double>& rotor_speed_radps;  ///< the plant's rotor speeds at t_k (with motor lag, its states)
  const Vec3<double>& wind_W;             ///< the wind (velocity of the air) at t_k, world frame [m/s]
};

/// The rotors count as saturated when the mixer reports saturation or a speed is within `tolerance` of a
/// limit (the metric time_at_rotor_limits_s and the saturation fault use this one definition).
bool rotors_at_limits(const MixerOutput<double>& m, double min_radps, double max_radps, double tolerance) noexcept;
/// The tolerance the simulator's saturation fault uses [rad/s].
inline constexpr double rotor_limit_tolerance_radps = 1e-9;

/// Receives every control sample (CSV writer, metrics, progress). Returning false stops the run.
class SampleObserver {
 public:
  virtual bool on_sample(const Sample& s) = 0;

 protected:
  SampleObserver() = default;
  SampleObserver(const SampleObserver&) = default;
  SampleObserver& operator=(const SampleObserver&) = default;
  ~SampleObserver() = default;
};

/// Forwards each sample to several observers in order; stops at the first that asks to stop.
class ObserverList final : public SampleObserver {
 public:
  void add(SampleObserver& o) { observers_.push_back(&o); }
  bool on_sample(const Sample& s) override {
    for (SampleObserver* o : observers_)
      if (!o->on_sample(s)) return false;
    return true;
  }

 private:
  std::vector<SampleObserver*> observers_;
};

/// CVODE counters summed over every integration segment (CVodeReInit resets them).
struct SolverStats {
  long long segments = 0;           ///< CVode calls: one per control period, plus one per breakpoint inside one
  long long steps = 0;              ///< CVodeGetNumSteps
  long long rhs_evals = 0;          ///< CVodeGetNumRhsEvals + CVodeGetNumLinRhsEvals (difference-quotient Jacobians)
  long long err_test_fails = 0;     ///< CVodeGetNumErrTestFails
  long long nonlin_conv_fails = 0;  ///< CVodeGetNumNonlinSolvConvFails
  long long jac_evals = 0;          ///< CVodeGetNumJacEvals (BDF only)
};

enum class RunStatus {
  complete,  ///< every sample up to duration_s was delivered
  fault,     ///< the run could not go on (see Fault)
  stopped,   ///< an observer asked to stop
};
const char* status_name(RunStatus s) noexcept;

/// Why a run ended as a fault. The first four mean the simulation itself could not go on; the last
/// three, that the vehicle broke a safety limit of the scenario (SafetyLimits).
enum class Fault {
  none,
  integrator,           ///< CVODE returned an error
  non_finite_state,     ///< the state became NaN or Inf
  euler_singularity,    ///< the pitch reached the ZYX singularity (SafetyLimits::euler_margin_rad)
  controller_rejected,  ///< the controller refused its input (bioquad::StepResult)
  altitude_limit,
  tilt_limit,
  rotor_saturation,  ///< the rotors stayed at their limits longer than SafetyLimits::saturation_max_s
  tracking_error,    ///< farther from the reference than SafetyLimits::tracking_error_max_m
};
const char* fault_name(Fault f) noexcept;
/// True for the faults that are a scenario's safety limit rather than a failure of the simulation.
bool is_safety_limit(Fault f) noexcept;

struct RunResult {
  RunStatus status = RunStatus::complete;
  double t_end_s = 0;  ///< time of the last sample delivered to the observer
  Fault cause = Fault::none;
  double fault_t_s = 0;            ///< when the fault was found (fault only)
  PlantState<double> fault_state;  ///< the plant's state then (fault only)
  std::string fault;               ///< one line: "at t = ... s: <what>; state p_W = (...) ..." (fault only)
  SolverStats stats;
  double wall_s = 0;  ///< wall-clock time of run()
};

/// How CVODE is restarted at each control sample, where the held inputs jump. Measured against a
/// tight-tolerance reference in docs/benchmarks.md ("CVODE"); the default follows from that table.
enum class Restart {
  reinit,            ///< CVodeReInit at every jump; CVODE estimates the first step every time
  reinit_last_step,  ///< CVodeReInit, first step = the previous segment's last step (CVodeSetInitStep)
  keep_history,      ///< no restart: the multistep history runs across the jump; only the error test sees it
};
const char* restart_name(Restart r) noexcept;
inline constexpr Restart default_restart = Restart::reinit;

/// A control sample of a run stepped from outside (Simulator::begin, Simulator::advance).
struct SteppedSample {
  long long k = 0;
  double t_s = 0;
  ReferenceSample<double> reference;
  PlantState<double> state;     ///< the plant's state at t_k
  PlantState<double> measured;  ///< the state plus the scenario's sensor noise (drawn as run() draws it), or
                                ///< the estimate (estimator = "complementary")
  Vec3<double> dv_W = Vec3<double>::Zero();               ///< force disturbance at t_k [N]
  Vec3<double> dtau_B = Vec3<double>::Zero();             ///< torque disturbance at t_k [N m]
  Vec3<double> wind_W = Vec3<double>::Zero();             ///< wind at t_k [m/s]
  Vec4<double> rotor_speed_radps = Vec4<double>::Zero();  ///< the plant's rotor speeds at t_k (motor lag: its
                                                          ///< states; else the command held up to t_k)
  bool done = false;  ///< true once the run ended: result.status is complete (k == control_steps) or fault
  RunResult result;   ///< the fault (if any) and the solver statistics so far
};

class Simulator {
 public:
  /// The scenario must pass validate().
  explicit Simulator(const Scenario& scenario, Restart restart = default_restart);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Runs the scenario from its initial state, delivering samples k = 0 .. control_steps() in order.
  RunResult run(SampleObserver& observer);

  /// The same hybrid loop driven from outside, one control period per call (the Python package's
  /// Simulator and Gymnasium environment): begin() restarts from the initial state and returns sample 0;
  /// advance() holds `command`'s rotor speeds (within the plant's limits) over [t_k, t_k+1) with the same
  /// integrator, disturbance segments and sensor noise as run(), and returns sample k+1. The safety limits
  /// are checked as run() checks them: the state's at each sample reached, the saturation time on each
  /// command given (the command at the last sample, which run() also checks, is never given). advance()
  /// throws std::logic_error before begin(), after the run ended, and after a run() since begin() (run()
  /// starts from the initial state and leaves the plant at its own end); begin() starts over.
  const SteppedSample& begin();
  const SteppedSample& advance(const CascadeOutput<double>& command);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bioquad::sim
