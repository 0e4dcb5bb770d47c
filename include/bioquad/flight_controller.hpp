#pragma once
/// @file flight_controller.hpp
/// The flight-controller interface (flight_controller.h) on the C++ side: its plain-C structs for a Scalar,
/// the conversions to and from bioquad's types, flight_controller_of() to put any bioquad controller behind
/// it, and reset()/step() to drive any controller that is behind it (a bioquad cascade or a flight stack's
/// own C controller) with bioquad's types.
///
/// A bioquad controller `C` fits when it has, for its Scalar:
///   void reset() noexcept;
///   StepResult update(const ReferenceSample<Scalar>&, const PlantState<Scalar>&, Scalar dt_s) noexcept;
///   const Output& output() const noexcept;   // with flight_output(const Output&) -> FlightOutput<Scalar>
/// where update() leaves its state and output() untouched on any result but StepResult::ok.

#include <bioquad/flight_controller.h>
#include <bioquad/mixer.hpp>
#include <bioquad/plant.hpp>
#include <bioquad/reference.hpp>
#include <bioquad/types.hpp>

namespace bioquad {

static_assert(int(StepResult::ok) == BQ_STEP_OK && int(StepResult::invalid_dt) == BQ_STEP_INVALID_DT &&
                  int(StepResult::invalid_input) == BQ_STEP_INVALID_INPUT,
              "bq_step_result mirrors StepResult");

/// What a flight controller gives at each step: the rotor speeds to apply, and the thrust and body torques
/// it commanded (before the rotor limits), for logging.
template <typename Scalar> struct FlightOutput {
  Vec4<Scalar> rotor_speed_radps = Vec4<Scalar>::Zero();
  Wrench<Scalar> command;
};

/// The plain-C structs of flight_controller.h for a Scalar.
template <typename Scalar> struct FlightC;
template <> struct FlightC<double> {
  using Reference = bq_reference_f64;
  using Measured = bq_measured_state_f64;
  using Output = bq_output_f64;
  using Controller = bq_flight_controller_f64;
};
template <> struct FlightC<float> {
  using Reference = bq_reference_f32;
  using Measured = bq_measured_state_f32;
  using Output = bq_output_f32;
  using Controller = bq_flight_controller_f32;
};
template <typename Scalar> using FlightControllerC = typename FlightC<Scalar>::Controller;

namespace detail {
template <typename Scalar> Vec3<Scalar> vec3_of(const Scalar (&a)[3]) noexcept { return {a[0], a[1], a[2]}; }
template <typename Scalar, int N> void copy_to(Scalar (&a)[N], const Eigen::Matrix<Scalar, N, 1>& v) noexcept {
  for (int i = 0; i < N; ++i) a[i] = v[i];
}
}  // namespace detail

template <typename Scalar> ReferenceSample<Scalar> from_c(const typename FlightC<Scalar>::Reference& r) noexcept {
  return {detail::vec3_of(r.p_W), detail::vec3_of(r.v_W), detail::vec3_of(r.a_W), r.psi};
}
template <typename Scalar> PlantState<Scalar> from_c(const typename FlightC<Scalar>::Measured& m) noexcept {
  return {detail::vec3_of(m.p_W), detail::vec3_of(m.v_W), detail::vec3_of(m.euler), detail::vec3_of(m.w_B)};
}
template <typename Scalar> FlightOutput<Scalar> from_c(const typename FlightC<Scalar>::Output& o) noexcept {
  FlightOutput<Scalar> y;
  for (int i = 0; i < 4; ++i) y.rotor_speed_radps[i] = o.rotor_speed_radps[i];
  y.command = {o.thrust_N, detail::vec3_of(o.tau_B)};
  return y;
}
template <typename Scalar> typename FlightC<Scalar>::Reference to_c(const ReferenceSample<Scalar>& r) noexcept {
  typename FlightC<Scalar>::Reference c{};
  detail::copy_to(c.p_W, r.p_W);
  detail::copy_to(c.v_W, r.v_W);
  detail::copy_to(c.a_W, r.a_W);
  c.psi = r.psi;
  return c;
}
template <typename Scalar> typename FlightC<Scalar>::Measured to_c(const PlantState<Scalar>& m) noexcept {
  typename FlightC<Scalar>::Measured c{};
  detail::copy_to(c.p_W, m.p_W);
  detail::copy_to(c.v_W, m.v_W);
  detail::copy_to(c.euler, m.euler);
  detail::copy_to(c.w_B, m.w_B);
  return c;
}
template <typename Scalar> typename FlightC<Scalar>::Output to_c(const FlightOutput<Scalar>& y) noexcept {
  typename FlightC<Scalar>::Output c{};
  detail::copy_to(c.rotor_speed_radps, y.rotor_speed_radps);
  c.thrust_N = y.command.thrust_N;
  detail::copy_to(c.tau_B, y.command.tau_B);
  return c;
}

/// The flight output of any output that has the mixer's rotor speeds and the commanded wrench (a cascade's).
template <typename Output>
auto flight_output(const Output& o) noexcept -> FlightOutput<typename decltype(o.mixer.rotor_speed_radps)::Scalar> {
  return {o.mixer.rotor_speed_radps, o.command};
}

namespace detail {
template <typename Scalar, typename C> struct FlightAdapter {
  using Io = FlightC<Scalar>;
  static void reset(void* self) noexcept { static_cast<C*>(self)->reset(); }
  static bq_step_result step(void* self, const typename Io::Reference* reference, const typename Io::Measured* measured,
                             Scalar dt_s, typename Io::Output* out) noexcept {
    if (reference == nullptr || measured == nullptr || out == nullptr) return BQ_STEP_INVALID_INPUT;
    C& c = *static_cast<C*>(self);
    const StepResult r = c.update(from_c<Scalar>(*reference), from_c<Scalar>(*measured), dt_s);
    if (r == StepResult::ok) *out = to_c<Scalar>(flight_output(c.output()));
    return static_cast<bq_step_result>(r);
  }
};
}  // namespace detail

/// `controller` behind the C interface (it must outlive the returned struct, which points at it).
template <typename Scalar, typename C> FlightControllerC<Scalar> flight_controller_of(C& controller) noexcept {
  return {&controller, &detail::FlightAdapter<Scalar, C>::reset, &detail::FlightAdapter<Scalar, C>::step};
}

namespace detail {
template <typename Scalar>
StepResult step_c(const FlightControllerC<Scalar>& fc, const ReferenceSample<Scalar>& reference,
                  const PlantState<Scalar>& measured, Scalar dt_s, FlightOutput<Scalar>& out) noexcept {
  const typename FlightC<Scalar>::Reference r = to_c(reference);
  const typename FlightC<Scalar>::Measured m = to_c(measured);
  typename FlightC<Scalar>::Output o = to_c(out);
  const bq_step_result result = fc.step(fc.self, &r, &m, dt_s, &o);
  if (result == BQ_STEP_OK) out = from_c<Scalar>(o);
  return static_cast<StepResult>(result);
}
}  // namespace detail

/// Drive any controller behind the C interface with bioquad's types. On any result but ok, `out` is untouched.
inline void reset(const bq_flight_controller_f64& fc) noexcept { fc.reset(fc.self); }
inline void reset(const bq_flight_controller_f32& fc) noexcept { fc.reset(fc.self); }
inline StepResult step(const bq_flight_controller_f64& fc, const ReferenceSample<double>& reference,
                       const PlantState<double>& measured, double dt_s, FlightOutput<double>& out) noexcept {
  return detail::step_c<double>(fc, reference, measured, dt_s, out);
}
inline StepResult step(const bq_flight_controller_f32& fc, const ReferenceSample<float>& reference,
                       const PlantState<float>& measured, float dt_s, FlightOutput<float>& out) noexcept {
  return detail::step_c<float>(fc, reference, measured, dt_s, out);
}

}  // namespace bioquad
