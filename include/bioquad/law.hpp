#pragma once
/// @file law.hpp
/// What a law of the cascade is (docs/architecture.md): the inputs and outputs Cascade<Outer, Attitude>
/// (cascade.hpp) passes to its two laws. A law is a type with its own Params, State, step and commit:
///
/// Outer law (position -> attitude target or thrust vector), e.g. laws/backstepping.hpp:
///   using Params; using State;
///   static constexpr const char* name;              // "cb": the first half of a pair's name
///   static constexpr PositionLaw position_law;       // ControllerKind::position
///   template <class All> static Params params_of(const All&);   // its tables of ControllerParams
///   static Scalar update(const Params&, const VehicleParams&, const State& st, State& next,
///                        const ReferenceSample&, const Measured&, Scalar period_s, OuterOutput&);
///       one step of the loop into `next` and the output; returns the finite_residue() of what it checks
///       (0: accepted, NaN: the cascade rejects the step with nothing written)
///   static void to_so3(const Params&, const VehicleParams&, const ReferenceSample&, OuterOutput&);
///       fills f_W and R_c when an attitude law on SO(3) follows (a no-op where update() did)
///   static void commit(State& st, const State& next, bool ran, const Measured&, const MixerOutput&);
///       after an accepted control step: `ran` says whether update() ran at this step
///
/// Attitude law (attitude target -> body torque):
///   using Params; using State; using Held;            // Held: what it keeps between its own steps
///   static constexpr const char* name;               // "bsmc": the second half of a pair's name
///   static constexpr RateLaw rate_law;                // ControllerKind::rate ([P]'s rate laws)
///   static constexpr bool on_so3;                     // reads R_c, f_W and R_WB rather than [P]'s Euler target
///   template <class All> static Params params_of(const All&);
///   static Scalar update(const Params&, const VehicleParams&, const State& st, State& next, Held& held,
///                        const AttitudeInput&, AttitudeOutput&);   // every control step
///   static void commit(State& st, const State& next, const MixerOutput&);
///
/// Either law may also say `static constexpr bool branch_free = true;`: its step branches on no value (it
/// selects, lane.hpp), so a pair of two such laws flies for many drones at once (lane_pair.hpp).

#include <bioquad/attitude_control.hpp>
#include <bioquad/mixer.hpp>
#include <bioquad/plant.hpp>
#include <bioquad/position_control.hpp>
#include <bioquad/so3.hpp>
#include <bioquad/thrust_vector.hpp>

#include <limits>

namespace bioquad {

/// How often each loop runs, in control steps (cascade steps): the rate loop every step (the fastest
/// rate), the attitude loop every `attitude` steps and the position loop every `position` steps. Each
/// loop's output is held in between (zero-order hold), and each loop is stepped with its own period.
/// All 1 (the default): every loop at the control rate, bit for bit the cascade of a single rate.
struct LoopDivisors {
  unsigned position = 1;  ///< position loop period / control period, >= 1
  unsigned attitude = 1;  ///< attitude loop period / control period, >= 1 ([P]'s angle loop, PX4's attitude P)
  bool valid() const noexcept { return position >= 1 && attitude >= 1; }
};

/// The measured state as the laws see it: R_WB is formed once, when the attitude law works on SO(3).
template <typename Scalar> struct Measured {
  const PlantState<Scalar>& x;
  bool has_rotation;
  Mat3<Scalar> R_WB;  ///< rotation_W_B(x.attitude()) if has_rotation, else the identity
};

/// What an outer law gives: [P]'s PositionOutput (errors, commands, the Euler target and thrust), and on
/// SO(3) the specific thrust vector and the attitude command built from it.
template <typename Scalar> struct OuterOutput {
  PositionOutput<Scalar> position;
  Vec3<Scalar> f_W = Vec3<Scalar>::Zero();      ///< specific thrust vector [m/s^2]
  Mat3<Scalar> R_c = Mat3<Scalar>::Identity();  ///< attitude command R_WB_c
  Vec3<Scalar> d_hat_W = Vec3<Scalar>::Zero();  ///< disturbance estimate (bbi) [m/s^2]
};

/// What an attitude law is given at each control step.
template <typename Scalar> struct AttitudeInput {
  const OuterOutput<Scalar>& outer;  ///< the outer loop's output (new or held)
  const Measured<Scalar>& measured;
  LoopDivisors loops;
  bool position_ran;  ///< the outer loop ran at this step
  bool attitude_ran;  ///< the attitude loop runs at this step
  bool fresh;         ///< a new outer command since the attitude loop last ran
  Scalar dt_s;        ///< the control period [s]
};

/// What an attitude law gives.
template <typename Scalar> struct AttitudeOutput {
  Vec3<Scalar> w_c_B = Vec3<Scalar>::Zero();   ///< rate command [rad/s]
  RateOutput<Scalar> rate;                     ///< [P]'s rate-loop terms; w_c_B, e_Omega and tau_B for every law
  Mask<Scalar> rate_integral_limited = false;  ///< a rate integral at its bound on an axis (px4)
  Wrench<Scalar> command;                      ///< thrust and torque commanded
};

/// A step function's result as a residue: 0 for ok, NaN otherwise (laws that check inside their step).
template <typename Scalar> Scalar residue_of(StepResult r) noexcept {
  return r == StepResult::ok ? Scalar(0) : std::numeric_limits<Scalar>::quiet_NaN();
}

/// An empty Held, for attitude laws that keep nothing between their steps.
struct NothingHeld {};

}  // namespace bioquad
