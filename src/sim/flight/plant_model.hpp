#pragma once
/// @file plant_model.hpp
/// The continuous plant between two control samples, as every integrator of the simulator sees it: the
/// state vector's layout and the right-hand side with the inputs held (zero-order hold) and the smooth
/// disturbance terms and the wind evaluated at t. Private to src/sim.

#include <bioquad/sim/flatten.hpp>
#include <bioquad/sim/smooth_disturbance.hpp>

#include <bioquad/sim/scenario.hpp>

namespace bioquad::sim {

class PlantModel {
 public:
  using Packed = PlantState<double>::Packed;
  static constexpr int plant_size = Packed::RowsAtCompileTime;  ///< p_W, v_W, euler, w_B
  static constexpr int rotor_size = 4;  ///< with motor lag, the rotor speeds follow the plant's states

  /// s must outlive the model.
  explicit PlantModel(const Scenario& s)
      : scenario_(s),
        mixer_(RotorAllocation<double>::make(s.vehicle)),
        has_smooth_force_(!s.disturbance.force_W.sinusoids.empty() || !s.disturbance.force_W.gusts.empty()),
        has_smooth_torque_(!s.disturbance.torque_B.sinusoids.empty() || !s.disturbance.torque_B.gusts.empty()),
        smooth_force_(s.disturbance.force_W),
        smooth_torque_(s.disturbance.torque_B),
        wind_(s.wind, s.duration_s),
        has_drag_(s.drag.enabled()),
        held_only_(!has_smooth_force_ && !has_smooth_torque_ && !has_drag_) {}

  const Scenario& scenario() const noexcept { return scenario_; }
  /// 12, or 16 with motor lag.
  int size() const noexcept { return plant_size + (scenario_.motor ? rotor_size : 0); }
  bool motor_lag() const noexcept { return scenario_.motor.has_value(); }
  /// The wind of the scenario over the run (a function of t); it acts through the drag only.
  const WindField& wind() const noexcept { return wind_; }
  /// True when the scenario has drag, so the wind reaches the plant: its grid points are then breakpoints.
  bool has_drag() const noexcept { return has_drag_; }
  /// True when the force (torque) disturbance has a smooth term (a sinusoid or a gust).
  bool has_smooth_force() const noexcept { return has_smooth_force_; }
  bool has_smooth_torque() const noexcept { return has_smooth_torque_; }
  /// The smooth terms at t: Disturbance::smooth_at, without the call where it is zero (SmoothDisturbance).
  Vec3<double> smooth_force_at(double t) const noexcept { return smooth_force_.at(t); }
  Vec3<double> smooth_torque_at(double t) const noexcept { return smooth_torque_.at(t); }

  /// The inputs held over the next segment: the rotor command (within the plant's limits; with motor
  /// lag, what the rotor states follow) and the disturbances' constant and step parts.
  void hold(const Vec4<double>& rotor_speed_radps, const Vec3<double>& dv_W, const Vec3<double>& M_d_B) noexcept {
    input_.rotor_speed_radps = rotor_speed_radps;
    input_.dv_W = dv_W;
    input_.M_d_B = M_d_B;
    held_wrench_ = mixer_.wrench(rotor_speed_radps);
  }
  const PlantInput<double>& held() const noexcept { return input_; }

  /// The initial state vector (size() numbers).
  void initial_state(double* y) const noexcept { motor_lag() ? initial_state<true>(y) : initial_state<false>(y); }
  /// The same for a state vector of known layout: Lag must be motor_lag().
  template <bool Lag> void initial_state(double* y) const noexcept {
    Eigen::Map<Packed> plant(y);
    plant = scenario_.initial_state.pack();
    if constexpr (Lag) {
      Eigen::Map<Vec4<double>> rotors(y + plant_size);
      rotors = scenario_.motor->initial_speed_radps;
    }
  }
  static PlantState<double> plant_state(const double* y) noexcept {
    return PlantState<double>::unpack(Eigen::Map<const Packed>(y));
  }
  /// The plant's rotor speeds: its states with motor lag, else the held command.
  Vec4<double> rotor_speeds(const double* y) const noexcept {
    return scenario_.motor ? Vec4<double>(Eigen::Map<const Vec4<double>>(y + plant_size)) : input_.rotor_speed_radps;
  }

  /// [P] Eq. (1)-(4) with the disturbances at t and, with drag, the aerodynamic force of aero.hpp in the
  /// wind at t (derivative_in_air); with motor lag also dw_i/dt = (w_cmd,i - w_i) / tau.
  /// False when a derivative is not finite. The smooth disturbance terms are evaluated only where there
  /// are some (adding their zero sum would change nothing).
  bool rhs(double t, const double* y, double* ydot) const noexcept {
    return motor_lag() ? rhs<true>(t, y, ydot) : rhs<false>(t, y, ydot);
  }
  /// The same for a state vector of known layout: Lag must be motor_lag().
  template <bool Lag> bool rhs(double t, const double* y, double* ydot) const noexcept {
    derivative<Lag>(t, y, ydot);
    return all_finite(Eigen::Map<const Eigen::Matrix<double, plant_size + (Lag ? rotor_size : 0), 1>>(ydot));
  }
  /// rhs() without the finiteness test, for the Runge-Kutta methods: a derivative that is not finite
  /// leaves a state that is not, which the simulator reports after the segment.
  /// One function with the plant's derivative inlined into it ([[gnu::flatten]]): the packed views and the
  /// held inputs stay in registers, and the Runge-Kutta stages call it directly.
  template <bool Lag> BIOQUAD_SIM_FLATTEN void derivative(double t, const double* y, double* ydot) const noexcept {
    if (!Lag && held_only_) {
      // The common case: every input held over the segment, the rotors' wrench with them (hold()).
      bioquad::derivative(scenario_.vehicle, held_wrench_, y, input_, ydot);
      return;
    }
    PlantInput<double> u = input_;
    if (has_smooth_force_) u.dv_W += smooth_force_.at(t);
    if (has_smooth_torque_) u.M_d_B += smooth_torque_.at(t);
    if constexpr (Lag) {
      const Eigen::Map<const Vec4<double>> w(y + plant_size);
      Eigen::Map<Vec4<double>> dw(ydot + plant_size);
      dw = (input_.rotor_speed_radps - w) / scenario_.motor->time_constant_s;
      u.rotor_speed_radps = w;
    }
    if (has_drag_) {
      Eigen::Map<Packed> dx(ydot);
      dx = derivative_in_air(scenario_.vehicle, mixer_, scenario_.drag, plant_state(y), u, wind_.at(t)).pack();
    } else if (Lag) {  // the rotor speeds are states: their wrench changes within the segment
      bioquad::derivative(scenario_.vehicle, mixer_.wrench(u.rotor_speed_radps), y, u, ydot);
    } else {
      bioquad::derivative(scenario_.vehicle, held_wrench_, y, u, ydot);
    }
  }

 private:
  const Scenario& scenario_;
  RotorAllocation<double> mixer_;
  PlantInput<double> input_;
  Wrench<double> held_wrench_;  ///< mixer_.wrench(input_.rotor_speed_radps), set by hold()
  bool has_smooth_force_, has_smooth_torque_;
  SmoothDisturbance smooth_force_, smooth_torque_;
  WindField wind_;
  bool has_drag_;
  bool held_only_;  ///< no smooth disturbance term and no drag: the right-hand side is derivative() alone
};

}  // namespace bioquad::sim
