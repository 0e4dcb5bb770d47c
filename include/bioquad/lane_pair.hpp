#pragma once
/// @file lane_pair.hpp
/// The cascade's pairs stepped for N drones at once, with Scalar = Lane<T, N> (lane.hpp): LaneCascade
/// composes an outer and an attitude law whose steps are branch-free (flies_in_lanes: every law of the
/// pair list, controllers.hpp), every loop at the control rate, then the mixer of [P] Eq. (4)
/// lane by lane. The laws are the same templates the scalar cascade steps (laws/*.hpp); only the
/// composition differs from Cascade: a lane whose step is not finite does not stop the other lanes, so
/// update() commits every lane and returns which lanes stepped finitely (the batched simulator stops the
/// others). For Scalar = float or double LaneCascade is the scalar cascade's step with every loop at the
/// control rate, bit for bit (test_lane). Also: lane i of every struct the pairs and the plant use, get and
/// set (get_lane / set_lane).

#include <bioquad/controllers.hpp>
#include <bioquad/lane.hpp>
#include <bioquad/reference.hpp>

#include <type_traits>

namespace bioquad {

/// [P] Eq. (4) inverse with rotor limits, mix()'s policy lane by lane. The common case (no roll/pitch
/// scaling, the whole yaw command fits with the commanded collective, by mix()'s margin) in every lane at
/// once with mix()'s own operations; a lane outside it goes through the scalar mix() itself.
template <typename T, int N>
MixerOutput<Lane<T, N>> mix(const RotorAllocation<Lane<T, N>>& m, const Wrench<Lane<T, N>>& cmd) noexcept {
  using L = Lane<T, N>;
  using M = LaneMask<T, N>;
  MixerOutput<L> out;
  const L lo = m.speed_sq_min, hi = m.speed_sq_max, span = hi - lo;
  const Vec4<L> rp = m.allocation_inverse.col(1) * cmd.tau_B.x() + m.allocation_inverse.col(2) * cmd.tau_B.y();
  const Vec4<L> yaw = m.allocation_inverse.col(3) * cmd.tau_B.z();
  const L commanded = m.allocation_inverse(0, 0) * cmd.thrust_N;
  const L spread = rp.maxCoeff() - rp.minCoeff();
  const L margin = hi * L(std::numeric_limits<T>::epsilon() * T(4096)), in_lo = lo + margin, in_hi = hi - margin;
  M common = !(spread > span);
  for (int i = 0; i < 4; ++i) {
    const L base = commanded + rp[i], w = base + yaw[i];
    common = common && base >= in_lo && base <= in_hi && w >= in_lo && w <= in_hi;
  }
  Vec4<L> speed_sq = ((rp + L(1) * yaw).array() + commanded).matrix().cwiseMax(lo).cwiseMin(hi);
  for (int i = 0; i < 4; ++i) out.rotor_speed_radps[i] = sqrt(speed_sq[i]);
  if (!all(common)) {
    for (int l = 0; l < N; ++l) {
      if (common[l]) continue;
      RotorAllocation<T> a;
      a.allocation = get_lane(m.allocation, l);
      a.allocation_inverse = get_lane(m.allocation_inverse, l);
      a.speed_sq_min = m.speed_sq_min[l];
      a.speed_sq_max = m.speed_sq_max[l];
      const MixerOutput<T> o = mix(a, Wrench<T>{cmd.thrust_N[l], get_lane(cmd.tau_B, l)});
      set_lane(out.rotor_speed_radps, l, o.rotor_speed_radps);
      out.saturation.yaw.set(l, o.saturation.yaw);
      out.saturation.thrust.set(l, o.saturation.thrust);
      out.saturation.roll_pitch.set(l, o.saturation.roll_pitch);
    }
  }
  out.achieved = m.wrench(out.rotor_speed_radps);
  return out;
}

/// Whether a law's step is branch-free on values (select() and masks: it compiles for lanes and steps each
/// lane on its own): the law says so with `static constexpr bool branch_free = true`. A pair flies in lanes
/// when both its laws are.
template <class Law, class = void> struct BranchFree : std::false_type {};
template <class Law>
struct BranchFree<Law, std::void_t<decltype(Law::branch_free)>> : std::bool_constant<Law::branch_free> {};
template <class Outer, class Attitude>
inline constexpr bool flies_in_lanes = std::conjunction_v<BranchFree<Outer>, BranchFree<Attitude>>;

/// An outer law and an attitude law (law.hpp) composed as Cascade<Outer, Attitude, false> composes them,
/// every loop at the control rate, for any Scalar; for Scalar = Lane<T, N> the two laws must fly in lanes.
template <class Outer_, class Attitude_> class LaneCascade {
 public:
  using Outer = Outer_;
  using Attitude = Attitude_;
  using Scalar = typename Outer::Scalar;
  // The composer's own parameters and state (Cascade's), stepped here in the lanes' sequence.
  using Params = typename Cascade<Outer, Attitude, false>::Params;
  using State = typename Cascade<Outer, Attitude, false>::State;

  LaneCascade() noexcept { set_params(Params{}); }
  void set_params(const Params& prm) noexcept {
    params_ = prm;
    allocation_ = RotorAllocation<Scalar>::make(prm.model);
  }
  void reset() noexcept { state_ = State{}; }

  /// One control step of every lane (Cascade::step's sequence with every loop due): the lanes whose
  /// inputs, every value the laws check and the rotor speeds are finite. Every lane is committed.
  Mask<Scalar> update(const ReferenceSample<Scalar>& ref, const PlantState<Scalar>& meas, Scalar dt_s) noexcept {
    Mat3<Scalar> R_WB = Mat3<Scalar>::Identity();
    if constexpr (Attitude::on_so3) R_WB = rotation_W_B(meas.attitude());
    const Measured<Scalar> m{meas, Attitude::on_so3, R_WB};
    OuterOutput<Scalar> outer;
    typename Outer::State outer_next;
    Scalar residue = Outer::update(params_.outer, params_.model, state_.outer, outer_next, ref, m, dt_s, outer);
    if constexpr (Attitude::on_so3) Outer::to_so3(params_.outer, params_.model, ref, outer);
    typename Attitude::Held held;
    typename Attitude::State attitude_next;
    AttitudeOutput<Scalar> attitude;
    const AttitudeInput<Scalar> in{outer, m, LoopDivisors{}, true, true, true, dt_s};
    residue += Attitude::update(params_.attitude, params_.model, state_.attitude, attitude_next, held, in, attitude);
    const MixerOutput<Scalar> mixer = mix(allocation_, attitude.command);
    residue += finite_residue(meas.p_W) + finite_residue(meas.v_W) + finite_residue(meas.euler) +
               finite_residue(meas.w_B) + finite_residue(ref.p_W) + finite_residue(ref.v_W) + finite_residue(ref.a_W) +
               finite_residue(ref.psi) + finite_residue(attitude.w_c_B) + finite_residue(mixer.rotor_speed_radps);
    Outer::commit(state_.outer, outer_next, true, m, mixer);
    Attitude::commit(state_.attitude, attitude_next, mixer);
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
    output_.position_ran = output_.attitude_ran = true;
    return residue == Scalar(0);
  }

  const CascadeOutput<Scalar>& output() const noexcept { return output_; }
  const State& state() const noexcept { return state_; }
  State& state() noexcept { return state_; }
  const Params& params() const noexcept { return params_; }
  const RotorAllocation<Scalar>& allocation() const noexcept { return allocation_; }

 private:
  Params params_;
  RotorAllocation<Scalar> allocation_;
  State state_;
  CascadeOutput<Scalar> output_;
};

namespace detail {
/// The outer law of [P]'s pairs (cb, bb) and of bbi's with [P]'s rate laws.
template <typename Scalar, PositionLaw Position> struct LaneOuter { using type = Backstepping<Scalar, Position>; };
template <typename Scalar> struct LaneOuter<Scalar, PositionLaw::bio_backstepping_integral> {
  using type = BioIntegralBackstepping<Scalar>;
};
}  // namespace detail

/// The pair Position-Rate of [P]'s laws (e.g. bb-fbsmc, bbi-bsmc), every loop at the control rate: for
/// Scalar = float or double FixedPair's step (bbi's: the scalar cascade's with every loop at the control
/// rate), bit for bit (test_lane).
template <typename Scalar, PositionLaw Position, RateLaw Rate>
using LanePair = LaneCascade<typename detail::LaneOuter<Scalar, Position>::type, SlidingMode<Scalar, Rate>>;

// ---- lane i of the structs --------------------------------------------------------------------------------
// One function per struct lists its members once: f(lane member, scalar member) for each. Fields that
// choose a code path (PositionParams::mapping, AngleParams::command_rate_feedforward, lee's feed-forward
// flags and whether its command filter is on) are one value for every lane: same_paths() tells whether
// drones can share a lane group. Flags that are one value for every drone of a group by construction (bbi's
// primed, has_prev, applied_count, lee's, INDI's and PX4's primed: every drone of a group starts at t = 0 and steps
// with the others) are the group's, f.group(lane member, scalar member): set_lane leaves them as they are,
// get_lane reads them.

namespace detail {
template <class A, class B, class F> void fields(ShuntingParams<A>& a, ShuntingParams<B>& b, F&& f) {
  f(a.A, b.A), f(a.B, b.B), f(a.D, b.D);
}
template <class A, class B, class F> void fields(ShuntingState<A>& a, ShuntingState<B>& b, F&& f) { f(a.E, b.E); }
template <class A, class B, class F> void fields(VehicleParams<A>& a, VehicleParams<B>& b, F&& f) {
  f(a.mass_kg, b.mass_kg), f(a.gravity_mps2, b.gravity_mps2), f(a.arm_m, b.arm_m), f(a.thrust_coeff, b.thrust_coeff);
  f(a.drag_coeff, b.drag_coeff), f(a.inertia_kgm2, b.inertia_kgm2), f(a.rotor_inertia_kgm2, b.rotor_inertia_kgm2);
  f(a.rotor_speed_min_radps, b.rotor_speed_min_radps), f(a.rotor_speed_max_radps, b.rotor_speed_max_radps);
}
template <class A, class B, class F> void fields(PlantState<A>& a, PlantState<B>& b, F&& f) {
  f(a.p_W, b.p_W), f(a.v_W, b.v_W), f(a.euler, b.euler), f(a.w_B, b.w_B);
}
template <class A, class B, class F> void fields(PositionParams<A>& a, PositionParams<B>& b, F&& f) {
  f(a.k_P, b.k_P), f(a.k_V, b.k_V);
  fields(a.position_filter, b.position_filter, f), fields(a.velocity_filter, b.velocity_filter, f);
  f(a.k_t, b.k_t), f(a.max_tilt_rad, b.max_tilt_rad), f(a.min_vertical_accel_mps2, b.min_vertical_accel_mps2);
  a.mapping = b.mapping;
}
template <class A, class B, class F> void fields(PositionDerived<A>& a, PositionDerived<B>& b, F&& f) {
  f(a.tan_max_tilt, b.tan_max_tilt);
}
template <class A, class B, class F> void fields(PositionState<A>& a, PositionState<B>& b, F&& f) {
  fields(a.position_filter, b.position_filter, f), fields(a.velocity_filter, b.velocity_filter, f);
}
template <class A, class B, class F> void fields(AngleParams<A>& a, AngleParams<B>& b, F&& f) {
  f(a.k_Theta, b.k_Theta);
  a.command_rate_feedforward = b.command_rate_feedforward;
}
template <class A, class B, class F> void fields(AngleState<A>& a, AngleState<B>& b, F&& f) {
  f(a.euler_c_prev, b.euler_c_prev), f(a.primed, b.primed);
}
template <class A, class B, class F> void fields(RateParams<A>& a, RateParams<B>& b, F&& f) {
  f(a.k_sigma, b.k_sigma), f(a.delta_upper, b.delta_upper), f(a.delta_lower, b.delta_lower);
  f(a.max_command_accel_radps2, b.max_command_accel_radps2);
  f(a.surface.a1, b.surface.a1), f(a.surface.a2, b.surface.a2), f(a.surface.k_e, b.surface.k_e);
  f(a.smc.k_s, b.smc.k_s), f(a.sat.k_s, b.sat.k_s), f(a.sat.bound, b.sat.bound);
  fields(a.bsmc.filter, b.bsmc.filter, f);
  f(a.fbsmc.rate_gain, b.fbsmc.rate_gain), f(a.fbsmc.integral_gain, b.fbsmc.integral_gain);
  f(a.fbsmc.surface_gain, b.fbsmc.surface_gain), fields(a.fbsmc.filter, b.fbsmc.filter, f);
}
template <class A, class B, class F> void fields(RateState<A>& a, RateState<B>& b, F&& f) {
  f(a.e_prev, b.e_prev), f(a.w_c_prev, b.w_c_prev), f(a.e_integral, b.e_integral);
  fields(a.sliding_filter, b.sliding_filter, f);
}
template <class A, class B, class F> void fields(BioIntegralParams<A>& a, BioIntegralParams<B>& b, F&& f) {
  f(a.observer_rate_radps, b.observer_rate_radps), f(a.disturbance_bound_mps2, b.disturbance_bound_mps2);
}
template <class A, class B, class F> void fields(BioIntegralState<A>& a, BioIntegralState<B>& b, F&& f) {
  fields(a.backstepping, b.backstepping, f), f(a.v_hat_W, b.v_hat_W);
  fields(a.disturbance_filter, b.disturbance_filter, f), f.group(a.primed, b.primed);
}
template <class A, class B, class F> void fields(BioIntegralLawState<A>& a, BioIntegralLawState<B>& b, F&& f) {
  fields(a.law, b.law, f), f(a.thrust_prev_N, b.thrust_prev_N), f(a.thrust_axis_prev_W, b.thrust_axis_prev_W);
  f(a.applied_sum_W, b.applied_sum_W), f.group(a.has_prev, b.has_prev), f.group(a.applied_count, b.applied_count);
}

template <class A, class B, class F> void fields(BacksteppingParams<A>& a, BacksteppingParams<B>& b, F&& f) {
  fields(a.position, b.position, f), fields(a.derived, b.derived, f);
}
template <class A, class B, class F> void fields(BioIntegralLawParams<A>& a, BioIntegralLawParams<B>& b, F&& f) {
  fields(a.position, b.position, f), fields(a.bio_integral, b.bio_integral, f), fields(a.derived, b.derived, f);
}
template <class A, class B, class F> void fields(SlidingModeParams<A>& a, SlidingModeParams<B>& b, F&& f) {
  fields(a.angle, b.angle, f), fields(a.rate, b.rate, f);
}
template <class A, class B, class F> void fields(SlidingModeState<A>& a, SlidingModeState<B>& b, F&& f) {
  fields(a.angle, b.angle, f), fields(a.rate, b.rate, f);
}
template <class A, class B, class F> void fields(ThrustVectorLimits<A>& a, ThrustVectorLimits<B>& b, F&& f) {
  f(a.max_tilt_rad, b.max_tilt_rad), f(a.min_vertical_accel_mps2, b.min_vertical_accel_mps2);
}
template <class A, class B, class F> void fields(GeometricPositionParams<A>& a, GeometricPositionParams<B>& b, F&& f) {
  f(a.k_x, b.k_x), f(a.k_v, b.k_v), fields(a.limits, b.limits, f);
}
template <class A, class B, class F> void fields(GeometricAttitudeParams<A>& a, GeometricAttitudeParams<B>& b, F&& f) {
  f(a.k_R, b.k_R), f(a.k_Omega, b.k_Omega), f(a.command_filter_radps, b.command_filter_radps);
  a.command_rate_feedforward = b.command_rate_feedforward;
  a.command_accel_feedforward = b.command_accel_feedforward;
}
template <class A, class B, class F> void fields(GeometricAttitudeState<A>& a, GeometricAttitudeState<B>& b, F&& f) {
  f(a.R_c_prev, b.R_c_prev), f(a.w_c, b.w_c), f(a.dw_c, b.dw_c), f.group(a.primed, b.primed);
}
template <class A, class B, class F> void fields(IndiParams<A>& a, IndiParams<B>& b, F&& f) {
  f(a.k_att, b.k_att), f(a.k_rate, b.k_rate), f(a.filter_cutoff_hz, b.filter_cutoff_hz);
}
template <class A, class B, class F> void fields(IndiState<A>& a, IndiState<B>& b, F&& f) {
  f(a.w_prev_B, b.w_prev_B), f(a.dw_filtered_B, b.dw_filtered_B), f(a.tau_filtered_B, b.tau_filtered_B);
  f(a.tau_applied_B, b.tau_applied_B), f.group(a.primed, b.primed);
}

template <class A, class B, class F> void fields(Px4PositionParams<A>& a, Px4PositionParams<B>& b, F&& f) {
  f(a.k_p, b.k_p), f(a.k_v_p, b.k_v_p), f(a.k_v_i, b.k_v_i), f(a.k_v_d, b.k_v_d);
  f(a.velocity_derivative_cutoff_hz, b.velocity_derivative_cutoff_hz), f(a.max_speed_xy_mps, b.max_speed_xy_mps);
  f(a.max_climb_mps, b.max_climb_mps), f(a.max_descent_mps, b.max_descent_mps), fields(a.limits, b.limits, f);
  f(a.max_vertical_integral_mps2, b.max_vertical_integral_mps2);
}
template <class A, class B, class F> void fields(Px4PositionState<A>& a, Px4PositionState<B>& b, F&& f) {
  f(a.velocity_integral, b.velocity_integral), f(a.v_prev_W, b.v_prev_W), f(a.dv_filtered_W, b.dv_filtered_W);
  f.group(a.primed, b.primed);
}
template <class A, class B, class F> void fields(Px4AttitudeParams<A>& a, Px4AttitudeParams<B>& b, F&& f) {
  f(a.k_att, b.k_att), f(a.yaw_weight, b.yaw_weight), f(a.max_rate_radps, b.max_rate_radps);
}
template <class A, class B, class F> void fields(Px4RateParams<A>& a, Px4RateParams<B>& b, F&& f) {
  f(a.k_p, b.k_p), f(a.k_i, b.k_i), f(a.k_d, b.k_d), f(a.integral_limit, b.integral_limit);
  f(a.derivative_cutoff_hz, b.derivative_cutoff_hz), f(a.torque_scale_Nm, b.torque_scale_Nm);
}
template <class A, class B, class F> void fields(Px4RateState<A>& a, Px4RateState<B>& b, F&& f) {
  f(a.integral, b.integral), f(a.w_prev_B, b.w_prev_B), f(a.dw_filtered_B, b.dw_filtered_B);
  f.group(a.primed, b.primed);
}
template <class A, class B, class F> void fields(MixerSaturationOf<A>& a, MixerSaturationOf<B>& b, F&& f) {
  f(a.yaw, b.yaw), f(a.thrust, b.thrust), f(a.roll_pitch, b.roll_pitch);
}
template <class A, class B, class F> void fields(Px4AttitudeLawParams<A>& a, Px4AttitudeLawParams<B>& b, F&& f) {
  fields(a.attitude, b.attitude, f), fields(a.rate, b.rate, f);
}
template <class A, class B, class F> void fields(Px4AttitudeLawState<A>& a, Px4AttitudeLawState<B>& b, F&& f) {
  fields(a.rate, b.rate, f), fields(a.saturation_prev, b.saturation_prev, f);
}

struct SetLane {
  int i;
  template <class L, class S> void operator()(L& lane, S& value) const noexcept { set_lane(lane, i, value); }
  template <class U> void group(U&, const U&) const noexcept {}
};
struct GetLane {
  int i;
  template <class L, class S> void operator()(L& lane, S& value) const noexcept { value = get_lane(lane, i); }
  template <class U> void group(const U& lanes, U& value) const noexcept { value = lanes; }
};
}  // namespace detail

/// Lane i of a struct of lanes set to a drone's struct (or read into it).
template <template <class> class S, class T, int N>
void set_lane(S<Lane<T, N>>& lanes, int i, const S<T>& drone) noexcept {
  detail::fields(lanes, const_cast<S<T>&>(drone), detail::SetLane{i});  // SetLane only reads the drone's
}
template <template <class> class S, class T, int N> S<T> get_lane(const S<Lane<T, N>>& lanes, int i) noexcept {
  S<T> drone;
  detail::fields(const_cast<S<Lane<T, N>>&>(lanes), drone, detail::GetLane{i});  // GetLane only writes the drone's
  return drone;
}

/// A stateless law's state (lee's position law), for the same calls.
inline void set_lane(Stateless&, int, const Stateless&) noexcept {}

/// Whether two drones' parameters choose the same code paths (so they can share a lane group).
template <typename T> bool same_paths(const PositionParams<T>& a, const PositionParams<T>& b) noexcept {
  return a.mapping == b.mapping;
}
template <typename T> bool same_paths(const AngleParams<T>& a, const AngleParams<T>& b) noexcept {
  return a.command_rate_feedforward == b.command_rate_feedforward;
}
template <typename T>
bool same_paths(const GeometricAttitudeParams<T>& a, const GeometricAttitudeParams<T>& b) noexcept {
  return a.command_rate_feedforward == b.command_rate_feedforward &&
         a.command_accel_feedforward == b.command_accel_feedforward &&
         (a.command_filter_radps > T(0)) == (b.command_filter_radps > T(0));
}

/// [P] Sec. 4.1's helix with per-lane parameters (Helix<Lane<T, N>> itself: reference.hpp), from drones'.
template <typename T, int N> void set_lane(Helix<Lane<T, N>>& h, int i, const Helix<T>& d) noexcept {
  h.radius_m.set(i, d.radius_m);
  h.angular_rate_radps.set(i, d.angular_rate_radps);
  h.z0_m.set(i, d.z0_m);
  h.climb_rate_mps.set(i, d.climb_rate_mps);
  h.psi_rad.set(i, d.psi_rad);
}

}  // namespace bioquad
