#pragma once
/// @file cascade.hpp
/// The cascade of [P] Fig. 3 as a composition of types (docs/architecture.md): Cascade<Outer, Attitude>
/// steps any outer law (position -> attitude target or thrust vector) with any attitude law (-> torque),
/// then the mixer, each loop at its own rate (LoopDivisors). The laws are types with their own Params,
/// State, step and commit (law.hpp); the composer holds only its two laws' parameters and states, and has
/// no branch for a law.

#include <cstring>
#include <type_traits>

#include <bioquad/law.hpp>

namespace bioquad {

/// What a cascade step computed, for every pair alike (the simulator logs it).
template <typename Scalar> struct CascadeOutput {
  PositionOutput<Scalar> position;  ///< e_P, v_c, a_c, E_P, E_V, thrust and angle commands
  /// The attitude command as a rotation R_WB_c, for the SO(3) laws (lee, px4). [P]'s Euler path does not
  /// form it: there it stays the identity and position.target.euler_c is the command
  /// (rotation_W_B(euler_c) is the same attitude).
  Mat3<Scalar> attitude_c_R = Mat3<Scalar>::Identity();
  Vec3<Scalar> thrust_vector_W = Vec3<Scalar>::Zero();  ///< specific thrust commanded (SO(3) laws) [m/s^2]
  Vec3<Scalar> d_hat_W = Vec3<Scalar>::Zero();          ///< bbi's disturbance estimate [m/s^2] (zero for the others)
  Vec3<Scalar> w_c_B = Vec3<Scalar>::Zero();            ///< rate command [rad/s] (lee: R^T R_c Omega_c)
  RateOutput<Scalar> rate;                              ///< S, E_S, torque command ([P]'s laws); tau_B for every law
  Mask<Scalar> rate_integral_limited = false;           ///< px4's rate integral at its bound on an axis ([P]'s: none)
  Wrench<Scalar> command;                               ///< thrust and torque commanded (before rotor limits)
  MixerOutput<Scalar> mixer;                            ///< rotor speeds to apply, what they achieve, saturation
  bool position_ran = false;                            ///< the position loop ran at this step
  bool attitude_ran = false;                            ///< the attitude loop ran at this step
};

namespace detail {

/// Every input of a cascade step finite: the measured state and the reference, with one comparison.
/// Flattened, so that its eight finite_residue() are always inlined into it: left to the inliner, they were
/// inlined or not depending on where a large unit (the firmware's, with every pair) reached GCC's
/// inline-unit-growth limit, and two out-of-line calls cost Controller<float>'s step 7 instructions on the
/// Cortex-M4F (docs/firmware.md) when an unrelated law grew.
template <typename Scalar>
[[gnu::flatten]] bool inputs_finite(const ReferenceSample<Scalar>& ref, const PlantState<Scalar>& meas) noexcept {
  return finite_residue(meas.p_W) + finite_residue(meas.v_W) + finite_residue(meas.euler) + finite_residue(meas.w_B) +
             finite_residue(ref.p_W) + finite_residue(ref.v_W) + finite_residue(ref.a_W) + finite_residue(ref.psi) ==
         Scalar(0);
}

/// Loops at their own rates: the divisors, steps until each loop runs again, and what each loop last
/// commanded (zero-order hold). LoopRates<false, ...> is a cascade with every loop at the control rate:
/// empty, its divisors the constant 1.
template <bool PerLoop, typename Scalar, class Held> struct LoopRates {
  LoopDivisors divisors;
  unsigned position_countdown = 0;
  unsigned attitude_countdown = 0;
  bool position_new = false;  ///< the position loop ran since the attitude loop did
  OuterOutput<Scalar> outer;  ///< the position loop's last output (its disturbance estimate is not held)
  Held attitude;              ///< what the attitude law holds between its steps

  LoopDivisors loops() const noexcept { return divisors; }
  bool position_due() const noexcept { return position_countdown == 0; }
  bool attitude_due() const noexcept { return attitude_countdown == 0; }
  bool fresh(bool position_ran) const noexcept { return position_ran || position_new; }
  void held_outer(OuterOutput<Scalar>& o) const noexcept {
    o.position = outer.position;
    o.f_W = outer.f_W;
    o.R_c = outer.R_c;
  }
  Held held_attitude() const noexcept { return attitude; }
  void advance(bool position_ran, bool attitude_ran, bool was_fresh, const OuterOutput<Scalar>& o,
               const Held& held) noexcept {
    position_countdown = position_ran ? divisors.position - 1 : position_countdown - 1;
    attitude_countdown = attitude_ran ? divisors.attitude - 1 : attitude_countdown - 1;
    position_new = !attitude_ran && was_fresh;
    attitude = held;
    if (divisors.position > 1 && position_ran) held_outer_from(o);
  }
  void restart() noexcept {
    const LoopDivisors d = divisors;
    *this = LoopRates{};
    divisors = d;
  }

 private:
  void held_outer_from(const OuterOutput<Scalar>& o) noexcept {
    outer.position = o.position;
    outer.f_W = o.f_W;
    outer.R_c = o.R_c;
  }
};
template <typename Scalar, class Held> struct LoopRates<false, Scalar, Held> {
  static constexpr LoopDivisors loops() noexcept { return {}; }
  static constexpr bool position_due() noexcept { return true; }
  static constexpr bool attitude_due() noexcept { return true; }
  static constexpr bool fresh(bool) noexcept { return true; }
  static void held_outer(OuterOutput<Scalar>&) noexcept {}
  static Held held_attitude() noexcept { return {}; }
  static void advance(bool, bool, bool, const OuterOutput<Scalar>&, const Held&) noexcept {}
  static void restart() noexcept {}
};

}  // namespace detail

/// An outer law composed with an attitude law, then the mixer: one control step per update(). With
/// PerLoop (the default) each loop runs every LoopDivisors steps with its own period, its output held in
/// between; with PerLoop = false every loop runs at every step and the cascade holds nothing more than its
/// laws' parameters and states (the type for a flight firmware, docs/firmware.md). The measured state is
/// the plant's (full-state feedback, as in [P]). On any result but ok, the state and output() are left
/// untouched: keep applying the previous rotor speeds or disarm. Drive it directly or through the
/// flight-controller interface (flight_controller.hpp).
template <class Outer, class Attitude, bool PerLoop = true>
class Cascade : private detail::LoopRates<PerLoop, typename Outer::Scalar, typename Attitude::Held> {
  using Rates = detail::LoopRates<PerLoop, typename Outer::Scalar, typename Attitude::Held>;

 public:
  using Scalar = typename Outer::Scalar;
  using OuterLaw = Outer;
  using AttitudeLaw = Attitude;
  static_assert(std::is_same_v<Scalar, typename Attitude::Scalar>, "both laws of a cascade have one Scalar");
  static constexpr bool per_loop = PerLoop;

  /// The vehicle model the laws use (it may differ from the simulated plant's) and each law's parameters.
  struct Params {
    VehicleParams<Scalar> model;
    typename Outer::Params outer;
    typename Attitude::Params attitude;
  };
  struct State {
    typename Outer::State outer;
    typename Attitude::State attitude;
  };

  Cascade() noexcept { set_params(Params{}); }
  /// From every law's parameters (ControllerParams): this pair's part, and its LoopDivisors if PerLoop.
  template <class All, class = decltype(std::declval<const All&>().loops)> explicit Cascade(const All& all) noexcept {
    set_params(all);
  }

  void set_params(const Params& prm) noexcept {
    params_ = prm;
    allocation_ = RotorAllocation<Scalar>::make(prm.model);
  }
  template <class All, class = decltype(std::declval<const All&>().loops)> void set_params(const All& all) noexcept {
    set_params(Params{all.model, Outer::params_of(all), Attitude::params_of(all)});
    if constexpr (PerLoop) {
      const LoopDivisors now = Rates::loops();
      if (now.position != all.loops.position || now.attitude != all.loops.attitude) set_loops(all.loops);
    }
  }
  /// The loops' rates (PerLoop only); the loops start again on their next step.
  void set_loops(LoopDivisors loops) noexcept {
    static_assert(PerLoop, "a cascade with every loop at the control rate has no divisors");
    this->divisors = loops;
    Rates::restart();
  }
  /// Zero every filter, integral and difference memory (e.g. on arming).
  void reset() noexcept {
    state_ = State{};
    Rates::restart();
  }

  StepResult update(const ReferenceSample<Scalar>& ref, const PlantState<Scalar>& meas, Scalar dt_s) noexcept {
    if (!valid_dt(dt_s)) return StepResult::invalid_dt;
    if (!Rates::loops().valid()) return StepResult::invalid_input;
    if (!detail::inputs_finite(ref, meas)) return StepResult::invalid_input;
    return step(ref, meas, dt_s);
  }

  const CascadeOutput<Scalar>& output() const noexcept { return output_; }
  const State& state() const noexcept { return state_; }
  const Params& params() const noexcept { return params_; }
  const RotorAllocation<Scalar>& allocation() const noexcept { return allocation_; }
  LoopDivisors loops() const noexcept { return Rates::loops(); }

 private:
  /// The step on checked inputs: the outer law (if due) or its held output, the attitude law, the mixer;
  /// every value the laws check is summed into one residue, tested once before anything is written.
  StepResult step(const ReferenceSample<Scalar>& ref, const PlantState<Scalar>& meas, Scalar dt_s) noexcept {
    const LoopDivisors loops = Rates::loops();
    const bool position_ran = Rates::position_due(), attitude_ran = Rates::attitude_due();
    const Measured<Scalar> m{meas, Attitude::on_so3,
                             Attitude::on_so3 ? rotation_W_B(meas.attitude()) : Mat3<Scalar>::Identity().eval()};
    OuterOutput<Scalar> outer;
    typename Outer::State outer_next;
    Scalar residue = Scalar(0);
    if (position_ran) {
      residue = Outer::update(params_.outer, params_.model, state_.outer, outer_next, ref, m,
                              dt_s * Scalar(loops.position), outer);
      if constexpr (Attitude::on_so3) Outer::to_so3(params_.outer, params_.model, ref, outer);
    } else {
      Rates::held_outer(outer);
    }
    const bool fresh = Rates::fresh(position_ran);
    typename Attitude::Held held = Rates::held_attitude();
    typename Attitude::State attitude_next;
    AttitudeOutput<Scalar> attitude;
    const AttitudeInput<Scalar> in{outer, m, loops, position_ran, attitude_ran, fresh, dt_s};
    residue += Attitude::update(params_.attitude, params_.model, state_.attitude, attitude_next, held, in, attitude);
    const MixerOutput<Scalar> mixer = mix(allocation_, attitude.command);
    if (!(residue + finite_residue(attitude.w_c_B) + finite_residue(mixer.rotor_speed_radps) == Scalar(0)))
      return StepResult::invalid_input;
    Outer::commit(state_.outer, outer_next, position_ran, m, mixer);
    Attitude::commit(state_.attitude, attitude_next, mixer);
    Rates::advance(position_ran, attitude_ran, fresh, outer, held);
    write_output(outer, attitude, mixer, position_ran, attitude_ran);
    return StepResult::ok;
  }

  void write_output(const OuterOutput<Scalar>& outer, const AttitudeOutput<Scalar>& attitude,
                    const MixerOutput<Scalar>& mixer, bool position_ran, bool attitude_ran) noexcept {
    output_.position = outer.position;
    if constexpr (Attitude::on_so3) {
      output_.attitude_c_R = outer.R_c;
      output_.thrust_vector_W = outer.f_W;
    }
    if constexpr (Outer::estimates_disturbance) output_.d_hat_W = outer.d_hat_W;
    output_.w_c_B = attitude.w_c_B;
    output_.rate = attitude.rate;
    output_.rate_integral_limited = attitude.rate_integral_limited;
    output_.command = attitude.command;
    output_.mixer = mixer;
    output_.position_ran = position_ran;
    output_.attitude_ran = attitude_ran;
  }

  Params params_;
  RotorAllocation<Scalar> allocation_;
  State state_;
  CascadeOutput<Scalar> output_;
};

}  // namespace bioquad
