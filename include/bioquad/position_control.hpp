#pragma once
/// @file position_control.hpp
/// Outer loop: conventional backstepping ([P] Eq. (10)) and bio-inspired backstepping ([P] Eq. (11)-(12)),
/// and the map from commanded acceleration to thrust and tilt commands ([P] Eq. (5), G_V).

#include <bioquad/reference.hpp>
#include <bioquad/rotation.hpp>
#include <bioquad/shunting.hpp>
#include <bioquad/vehicle.hpp>

namespace bioquad {

/// The outer loops. position_step() steps [P]'s two; the others have their own step functions, which
/// cascade_step() calls (docs/controllers.md).
enum class PositionLaw {
  conventional_backstepping,  ///< "cb", [P] Eq. (10)
  bio_backstepping,           ///< "bb", [P] Eq. (11)-(12)
  geometric,                  ///< "lee": Lee, Leok and McClamroch 2010, Eq. (15) (geometric_control.hpp)
  px4,                        ///< "px4": PX4-style position P and velocity PID (px4_control.hpp)
  bio_backstepping_integral,  ///< "bbi": bb with a bounded disturbance integral (bio_integral_control.hpp, C15)
};

/// How a commanded acceleration becomes thrust and roll/pitch commands.
enum class TiltMapping {
  exact,   ///< invert T R_WB e3 = m (a + g e3) exactly (paper-notes C3); default
  linear,  ///< [P]'s G_V^-1 = diag(1/g, -1/g, m/k_t), small-angle, rotated by psi
};

template <typename Scalar> struct PositionParams {
  Vec3<Scalar> k_P = Vec3<Scalar>(Scalar(1.48), Scalar(1.48), Scalar(1.2));  ///< k_P [1/s], [P] Eq. (10)-(11), Table 2
  Vec3<Scalar> k_V = Vec3<Scalar>(Scalar(6), Scalar(6), Scalar(4.8));        ///< k_V [1/s], [P] Eq. (10)-(11), Table 2
  /// Shunting filter on e_P: A_P [1/s], B_P = -D_P [m], [P] Eq. (8), (11), Table 2 (A_P sign: paper-notes E1)
  ShuntingParams<Scalar> position_filter =
      ShuntingParams<Scalar>::symmetric(Vec3<Scalar>::Constant(Scalar(0.4)), Vec3<Scalar>::Constant(Scalar(0.8)));
  /// Shunting filter on e_V: A_V [1/s], B_V = -D_V [m/s], [P] Eq. (8), (11), Table 2
  ShuntingParams<Scalar> velocity_filter =
      ShuntingParams<Scalar>::symmetric(Vec3<Scalar>::Constant(Scalar(0.25)), Vec3<Scalar>::Constant(Scalar(1)));
  Scalar k_t = Scalar(0.6);  ///< thrust gain, T_K = k_t u_v3, [P] Eq. (5), Table 2; cancels in T_K (paper-notes E11)
  TiltMapping mapping = TiltMapping::exact;
  /// DEVIATION: [P] only requires |phi|, |theta| < pi/2 (Sec. 2.1); we clamp the commanded tilt to keep
  /// the Euler-angle model away from its singularity when backstepping commands tens of m/s^2.
  Scalar max_tilt_rad = Scalar(1.0471975511965976);  // 60 deg
  /// DEVIATION: rotors cannot pull down; the vertical specific force a_z + g is kept >= this [m/s^2].
  Scalar min_vertical_accel_mps2 = Scalar(0.981);
};

/// What the outer loop derives from its parameters: computed once when the parameters are set
/// (Controller::set_params), not at every step. PositionParams itself stays plain data.
template <typename Scalar> struct PositionDerived {
  Scalar tan_max_tilt = Scalar(0);  ///< tan(PositionParams::max_tilt_rad), the exact map's tilt limit
  static PositionDerived of(const PositionParams<Scalar>& prm) noexcept {
    using std::tan;
    return {tan(prm.max_tilt_rad)};
  }
};

template <typename Scalar> struct PositionState {
  ShuntingState<Scalar> position_filter;  ///< E_P
  ShuntingState<Scalar> velocity_filter;  ///< E_V
};

/// Thrust and attitude commands for the inner loop.
template <typename Scalar> struct AttitudeTarget {
  Vec3<Scalar> euler_c = Vec3<Scalar>::Zero();  ///< (phi_c, theta_c, psi_c) [rad]
  Scalar thrust_N = Scalar(0);                  ///< T_K [N]
  Mask<Scalar> tilt_limited = false;            ///< per drone with lanes (lane.hpp)
};

template <typename Scalar> struct PositionOutput {
  Vec3<Scalar> e_P = Vec3<Scalar>::Zero();    ///< P_d - P [m]
  Vec3<Scalar> v_c_W = Vec3<Scalar>::Zero();  ///< velocity command u_p = V_d [m/s] (paper-notes E8)
  Vec3<Scalar> e_V = Vec3<Scalar>::Zero();    ///< V_d - V [m/s]
  Vec3<Scalar> a_c_W = Vec3<Scalar>::Zero();  ///< commanded acceleration [m/s^2]
  Vec3<Scalar> E_P = Vec3<Scalar>::Zero();    ///< shunting output on e_P (zero for cb)
  Vec3<Scalar> E_V = Vec3<Scalar>::Zero();    ///< shunting output on e_V (zero for cb)
  AttitudeTarget<Scalar> target;
  Mask<Scalar> integral_limited =
      false;  ///< the loop's own integral is at its bound (px4's vertical velocity integral)
};

namespace detail {

/// The `exact` tilt map of acceleration_to_attitude() below: the thrust direction f = (bx, by, f_z) in the yaw
/// frame inverted without the small-angle approximation, the tilt clamped to max_tilt_rad.
template <typename Scalar>
void exact_tilt(const PositionDerived<Scalar>& derived, const VehicleParams<Scalar>& model, Scalar bx, Scalar by,
                Scalar f_z, AttitudeTarget<Scalar>& t) noexcept {
  // float and double: the branches as written (the firmware's code); lanes (lane.hpp): selects
  constexpr bool plain = std::is_floating_point_v<Scalar>;
  const Scalar horiz = elementary::sqrt(bx * bx + by * by), horiz_max = f_z * derived.tan_max_tilt;
  if constexpr (plain) {
    if (horiz > horiz_max) {
      bx *= horiz_max / horiz;
      by *= horiz_max / horiz;
      t.tilt_limited = true;
    }
  } else {
    const Mask<Scalar> over = horiz > horiz_max;
    assign_if(over, bx, bx * (horiz_max / horiz));
    assign_if(over, by, by * (horiz_max / horiz));
    t.tilt_limited = over;
  }
  const Scalar theta = elementary::chosen::atan2(bx, f_z);
  t.euler_c.y() = theta;
  // cos(atan2(bx, f_z)) = f_z / |(bx, f_z)|: the same value as cos(theta) up to rounding, without a cos;
  // double with the C library's functions keeps cos(theta) (elementary::use_own, paper-notes C19)
  Scalar cos_theta;
  if constexpr (sizeof(Scalar) <= 4 || elementary::use_own<Scalar>) {
    const Scalar r_xz = elementary::sqrt(bx * bx + f_z * f_z);
    if constexpr (plain) {
      cos_theta = r_xz > Scalar(0) ? f_z / r_xz : Scalar(1);
    } else {
      cos_theta = select(r_xz > Scalar(0), f_z / r_xz, Scalar(1));
    }
  } else {
    using std::cos;
    cos_theta = cos(theta);
  }
  t.euler_c.x() = elementary::chosen::atan2(-by * cos_theta, f_z);
  t.thrust_N = model.mass_kg * elementary::sqrt(bx * bx + by * by + f_z * f_z);
}

/// [P] Eq. (11), the small-angle map of acceleration_to_attitude() below: u_v1 = theta_c = a_x / g,
/// u_v2 = phi_c = -a_y / g, T_K = k_t u_v3 = m (a_z + g), each angle clamped to max_tilt_rad.
template <typename Scalar>
void small_angle_tilt(const PositionParams<Scalar>& prm, const VehicleParams<Scalar>& model, Scalar bx, Scalar by,
                      Scalar f_z, AttitudeTarget<Scalar>& t) noexcept {
  const Scalar g = model.gravity_mps2;
  Scalar theta = bx / g, phi = -by / g;
  const Scalar lim = prm.max_tilt_rad;
  if constexpr (std::is_floating_point_v<Scalar>) {
    t.tilt_limited = std::abs(theta) > lim || std::abs(phi) > lim;
    theta = theta > lim ? lim : (theta < -lim ? -lim : theta);
    phi = phi > lim ? lim : (phi < -lim ? -lim : phi);
  } else {
    t.tilt_limited = abs(theta) > lim || abs(phi) > lim;
    theta = select(theta > lim, lim, select(theta < -lim, -lim, theta));
    phi = select(phi > lim, lim, select(phi < -lim, -lim, phi));
  }
  t.euler_c.y() = theta;
  t.euler_c.x() = phi;
  const Scalar u_v3 = model.mass_kg / prm.k_t * f_z;
  t.thrust_N = prm.k_t * u_v3;
}

}  // namespace detail

/// [P] Eq. (5)/(10)-(11): u_V = G_V^-1 [a_c + G], G_V = diag(g, -g, k_t/m). x is driven by pitch and y by
/// minus roll (paper-notes E7: [P]'s text swaps u_v1 and u_v2). DEVIATION: the horizontal command is first
/// rotated into the yaw frame (needed for psi != 0), and `exact` inverts the thrust direction without the
/// small-angle approximation; both reduce to G_V^-1 for small angles and psi = 0.
template <typename Scalar>
AttitudeTarget<Scalar> acceleration_to_attitude(const PositionParams<Scalar>& prm,
                                                const PositionDerived<Scalar>& derived,
                                                const VehicleParams<Scalar>& model, const Vec3<Scalar>& a_c_W,
                                                Scalar psi_c) noexcept {
  Vec3<Scalar> f = a_c_W + Vec3<Scalar>(0, 0, model.gravity_mps2);  // specific thrust the rotors must supply [m/s^2]
  // float and double: the branch as written (the firmware's code); lanes (lane.hpp): a select
  if constexpr (std::is_floating_point_v<Scalar>) {
    if (f.z() < prm.min_vertical_accel_mps2) f.z() = prm.min_vertical_accel_mps2;
  } else {
    assign_if(f.z() < prm.min_vertical_accel_mps2, f.z(), prm.min_vertical_accel_mps2);
  }
  const SinCos<Scalar> psi = elementary::chosen::sincos(psi_c);
  const Scalar bx = psi.cos * f.x() + psi.sin * f.y();  // horizontal command in the yaw frame
  const Scalar by = -psi.sin * f.x() + psi.cos * f.y();
  AttitudeTarget<Scalar> t;
  t.euler_c.z() = psi_c;
  if (prm.mapping == TiltMapping::exact) {
    detail::exact_tilt(derived, model, bx, by, f.z(), t);
  } else {
    detail::small_angle_tilt(prm, model, bx, by, f.z(), t);
  }
  return t;
}

/// The same, deriving tan(max_tilt_rad) on the call (for callers without a PositionDerived).
template <typename Scalar>
AttitudeTarget<Scalar> acceleration_to_attitude(const PositionParams<Scalar>& prm, const VehicleParams<Scalar>& model,
                                                const Vec3<Scalar>& a_c_W, Scalar psi_c) noexcept {
  return acceleration_to_attitude(prm, PositionDerived<Scalar>::of(prm), model, a_c_W, psi_c);
}

namespace detail {

/// position_step() below without its checks, for a caller that checks (cascade_step() checks dt_s and every
/// input once). `st` is the state before the step; `next` receives the stepped state (bio_backstepping; cb
/// has none and leaves `next` as it is). `residue` receives the finite_residue() of every value
/// position_step() checks: the filters' inputs and outputs (bb), a_c and the thrust and angle commands;
/// position_step() rejects the step exactly when it is not 0.
template <typename Scalar>
PositionOutput<Scalar> position_update(PositionLaw law, const PositionParams<Scalar>& prm,
                                       const PositionDerived<Scalar>& derived, const VehicleParams<Scalar>& model,
                                       const PositionState<Scalar>& st, PositionState<Scalar>& next,
                                       const ReferenceSample<Scalar>& ref, const Vec3<Scalar>& p_W,
                                       const Vec3<Scalar>& v_W, Scalar dt_s, Scalar& residue) noexcept {
  PositionOutput<Scalar> o;
  o.e_P = ref.p_W - p_W;
  if (law == PositionLaw::conventional_backstepping) {
    // [P] Eq. (10)
    o.v_c_W = ref.v_W + prm.k_P.cwiseProduct(o.e_P);
    o.e_V = o.v_c_W - v_W;
    o.a_c_W = ref.a_W + prm.k_V.cwiseProduct(o.e_V);
    residue = Scalar(0);
  } else {
    // [P] Eq. (8) on e_P, then Eq. (11)
    next.position_filter.E = shunting_update(prm.position_filter, st.position_filter.E, o.e_P, dt_s);
    o.E_P = next.position_filter.E;
    o.v_c_W = ref.v_W + prm.k_P.cwiseProduct(o.E_P);
    o.e_V = o.v_c_W - v_W;
    next.velocity_filter.E = shunting_update(prm.velocity_filter, st.velocity_filter.E, o.e_V, dt_s);
    o.E_V = next.velocity_filter.E;
    o.a_c_W = ref.a_W + prm.k_V.cwiseProduct(o.E_V);
    // what shunting_step() checks: each filter's input and output
    residue = finite_residue(o.e_P) + finite_residue(o.E_P) + finite_residue(o.e_V) + finite_residue(o.E_V);
  }
  o.target = acceleration_to_attitude(prm, derived, model, o.a_c_W, ref.psi);
  residue += finite_residue(o.a_c_W) + finite_residue(o.target.euler_c) + finite_residue(o.target.thrust_N);
  return o;
}

}  // namespace detail

/// One step of the outer loop. Conventional backstepping, [P] Eq. (10):
///   u_p = dP_d + k_P e_P,  e_V = u_p - V,  a_c = ddP_d + k_V e_V.
/// Bio-inspired backstepping, [P] Eq. (11)-(12): e_P and e_V pass through shunting filters first,
///   u_p = dP_d + k_P E_P,  e_V = u_p - V,  a_c = ddP_d + k_V E_V,  |k_P E_P| < k_P B_P, |k_V E_V| < k_V B_V.
/// The filters are stepped exactly over dt_s with their input held, and their updated value is used.
/// `law` must be one of [P]'s two: any other value is stepped as bio_backstepping. The step itself is
/// detail::position_update(); this function checks its inputs and outputs (state and out untouched on any
/// result but ok).
template <typename Scalar>
StepResult position_step(PositionLaw law, const PositionParams<Scalar>& prm, const PositionDerived<Scalar>& derived,
                         const VehicleParams<Scalar>& model, PositionState<Scalar>& st,
                         const ReferenceSample<Scalar>& ref, const Vec3<Scalar>& p_W, const Vec3<Scalar>& v_W,
                         Scalar dt_s, PositionOutput<Scalar>& out) noexcept {
  if (!valid_dt(dt_s)) return StepResult::invalid_dt;
  if (!ref.finite() || !all_finite(p_W) || !all_finite(v_W)) return StepResult::invalid_input;
  PositionState<Scalar> next = st;
  Scalar residue;
  const PositionOutput<Scalar> o =
      detail::position_update(law, prm, derived, model, st, next, ref, p_W, v_W, dt_s, residue);
  if (!(residue == Scalar(0))) return StepResult::invalid_input;
  st = next;
  out = o;
  return StepResult::ok;
}

/// The same, deriving PositionDerived on the call.
template <typename Scalar>
StepResult position_step(PositionLaw law, const PositionParams<Scalar>& prm, const VehicleParams<Scalar>& model,
                         PositionState<Scalar>& st, const ReferenceSample<Scalar>& ref, const Vec3<Scalar>& p_W,
                         const Vec3<Scalar>& v_W, Scalar dt_s, PositionOutput<Scalar>& out) noexcept {
  return position_step(law, prm, PositionDerived<Scalar>::of(prm), model, st, ref, p_W, v_W, dt_s, out);
}

}  // namespace bioquad
