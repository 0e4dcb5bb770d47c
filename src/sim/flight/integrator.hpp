#pragma once
/// @file integrator.hpp
/// What the simulator's loop needs from an integrator: integrate the plant model from t0 to exactly t1
/// with its inputs held. The loop splits every control period at the disturbance breakpoints, so an
/// integrator never steps over a jump of its inputs. Implementations: CVODE (cvode_integrator.cpp, the
/// reference) and explicit Runge-Kutta (runge_kutta.cpp). Private to src/sim.

#include "plant_model.hpp"

#include <bioquad/sim/simulator.hpp>

#include <memory>
#include <string>

namespace bioquad::sim {

/// Why advance() stopped short of t1.
struct IntegratorFailure {
  double t_s = 0;    ///< how far it got
  std::string what;  ///< one line
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  /// Sets the state to the model's initial state and forgets any history.
  virtual void reset() noexcept = 0;
  /// Integrates from t0 (the current state's time) to exactly t1 with the model's held inputs, which jump
  /// at t0. Adds its work to stats; false (and why) if it could not reach t1.
  virtual bool advance(double t0, double t1, SolverStats& stats, IntegratorFailure& why) = 0;
  /// The current state vector (model.size() numbers).
  virtual const double* state() const noexcept = 0;

 protected:
  Integrator() = default;
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;
};

/// The integrator the scenario's [integrator] table selects (method, tolerances, substeps). The model
/// must outlive it.
std::unique_ptr<Integrator> make_integrator(const PlantModel& model, Restart restart);

/// CVODE, Adams or BDF (cvode_integrator.cpp).
std::unique_ptr<Integrator> make_cvode_integrator(const PlantModel& model, Restart restart);
/// Classical RK4 with a fixed number of equal substeps per control period, or Dormand-Prince 5(4) with
/// error control inside each period (runge_kutta.cpp).
std::unique_ptr<Integrator> make_runge_kutta_integrator(const PlantModel& model);

}  // namespace bioquad::sim
