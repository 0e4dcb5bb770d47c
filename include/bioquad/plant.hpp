#pragma once
/// @file plant.hpp
/// The quadrotor rigid body, [P] Eq. (1)-(4), as a pure derivative function used by the simulator's
/// integrator and by the tests alike (Drake-style: the system is a function of its state and input).

#include <bioquad/mixer.hpp>
#include <bioquad/rotation.hpp>

namespace bioquad {

/// The 12-state rigid body. Packed order (for integrators): p_W, v_W, euler (phi, theta, psi), w_B.
template <typename Scalar> struct PlantState {
  Vec3<Scalar> p_W = Vec3<Scalar>::Zero();    ///< position of the centre of mass in W [m]
  Vec3<Scalar> v_W = Vec3<Scalar>::Zero();    ///< velocity in W [m/s]
  Vec3<Scalar> euler = Vec3<Scalar>::Zero();  ///< ZYX Euler angles (phi, theta, psi) [rad]
  Vec3<Scalar> w_B = Vec3<Scalar>::Zero();    ///< body rates (p, q, r) [rad/s]

  using Packed = Eigen::Matrix<Scalar, 12, 1>;
  Packed pack() const noexcept {
    Packed x;
    x << p_W, v_W, euler, w_B;
    return x;
  }
  static PlantState unpack(const Packed& x) noexcept {
    return {x.template segment<3>(0), x.template segment<3>(3), x.template segment<3>(6), x.template segment<3>(9)};
  }
  Euler<Scalar> attitude() const noexcept { return Euler<Scalar>::from(euler); }
};

/// Inputs held by the simulator over a control period (zero-order hold).
template <typename Scalar> struct PlantInput {
  Vec4<Scalar> rotor_speed_radps = Vec4<Scalar>::Zero();  ///< w_1..w_4, [P] Eq. (4)
  Vec3<Scalar> dv_W = Vec3<Scalar>::Zero();               ///< external disturbance force dv [N], [P] Eq. (1), Sec. 4.2
  Vec3<Scalar> F_d_W = Vec3<Scalar>::Zero();  ///< aerodynamic force F_d [N]; [P] gives none (paper-notes C2)
  Vec3<Scalar> M_d_B = Vec3<Scalar>::Zero();  ///< aerodynamic moment M_d [N m]; [P] gives none
};

namespace detail {

/// A packed state vector (PlantState::Packed order) seen as PlantState's members, without a copy.
template <typename Scalar, typename Vec> struct PackedPlantView {
  Vec p_W, v_W, euler, w_B;
  template <typename Pointer>
  explicit PackedPlantView(Pointer x) noexcept : p_W(x), v_W(x + 3), euler(x + 6), w_B(x + 9) {}
  Euler<Scalar> attitude() const noexcept { return {euler[0], euler[1], euler[2]}; }
};

/// The body of derivative() below for any X and DX with PlantState's members (PlantState itself, or
/// PackedPlantView on the integrators' vectors): one set of operations in one order for both forms.
/// `trig` holds the sines and cosines of x's Euler angles (shared by R_WB e3 and R_Theta).
template <typename Scalar, typename X, typename DX>
void plant_derivative(const VehicleParams<Scalar>& v, const Wrench<Scalar>& w, const EulerTrig<Scalar>& trig,
                      const X& x, const PlantInput<Scalar>& u, DX& dx) noexcept {
  const Euler<Scalar> att = x.attitude();
  // [P] Eq. (1), line 1
  dx.p_W = x.v_W;
  // [P] Eq. (1), line 2 (printed as dTheta/dt: paper-notes E3), with T_B = T e3 - m g R^T e3
  dx.v_W = (w.thrust_N * thrust_axis_W(trig) + u.F_d_W + u.dv_W) / v.mass_kg - Vec3<Scalar>(0, 0, v.gravity_mps2);
  // [P] Eq. (1), line 3 with Eq. (3)
  dx.euler = euler_rate_matrix(trig, att.theta) * x.w_B;
  // [P] Eq. (1), line 4
  const Vec4<Scalar>& s = u.rotor_speed_radps;
  const Scalar rotor_net = s[0] - s[1] + s[2] - s[3];
  const Vec3<Scalar> G_a = v.rotor_inertia_kgm2 * rotor_net * Vec3<Scalar>(x.w_B.y(), -x.w_B.x(), Scalar(0));
  const Vec3<Scalar> Iw = v.inertia_kgm2.cwiseProduct(x.w_B);
  dx.w_B = (w.tau_B + G_a - x.w_B.cross(Iw) + u.M_d_B).cwiseQuotient(v.inertia_kgm2);
}
template <typename Scalar, typename X, typename DX>
void plant_derivative(const VehicleParams<Scalar>& v, const Wrench<Scalar>& w, const X& x, const PlantInput<Scalar>& u,
                      DX& dx) noexcept {
  plant_derivative(v, w, EulerTrig<Scalar>::of(x.attitude()), x, u, dx);
}

}  // namespace detail

/// [P] Eq. (1) with the corrected Eq. (2) (rotation.hpp) and the rotor model of Eq. (4) (mixer.hpp):
///   dp_W/dt  = v_W
///   dv_W/dt  = m^-1 [R_WB T_B + F_d + dv],  R_WB T_B = T R_WB e3 - m g e3   (paper-notes E3, F1)
///   dTheta/dt = R_Theta w_B                                                [P] Eq. (3)
///   dw_B/dt  = I^-1 [tau_B + G_a - w_B x (I w_B) + M_d]
/// G_a = J_r (w1 - w2 + w3 - w4) [q, -p, 0] is the rotors' gyroscopic torque (spin directions in types.hpp;
/// zero with the default J_r = 0). At |theta| = pi/2 dTheta/dt is unbounded: check euler_singular().
/// `w` is the rotors' wrench allocation.wrench(u.rotor_speed_radps), Eq. (4): an integrator that holds the
/// rotor speeds over a step computes it once for every evaluation (the overload below computes it).
template <typename Scalar>
PlantState<Scalar> derivative(const VehicleParams<Scalar>& v, const Wrench<Scalar>& w, const PlantState<Scalar>& x,
                              const PlantInput<Scalar>& u) noexcept {
  PlantState<Scalar> dx;
  detail::plant_derivative(v, w, x, u, dx);
  return dx;
}
/// The same on packed states (PlantState::Packed order), for integrators: reads x[0..11], writes
/// dx[0..11] (the two must not overlap), without a PlantState on either side. The same numbers as the
/// overload above, bit for bit (test_plant).
template <typename Scalar>
void derivative(const VehicleParams<Scalar>& v, const Wrench<Scalar>& w, const Scalar* x, const PlantInput<Scalar>& u,
                Scalar* dx) noexcept {
  const detail::PackedPlantView<Scalar, Eigen::Map<const Vec3<Scalar>>> in(x);
  detail::PackedPlantView<Scalar, Eigen::Map<Vec3<Scalar>>> out(dx);
  detail::plant_derivative(v, w, in, u, out);
}
template <typename Scalar>
PlantState<Scalar> derivative(const VehicleParams<Scalar>& v, const RotorAllocation<Scalar>& allocation,
                              const PlantState<Scalar>& x, const PlantInput<Scalar>& u) noexcept {
  return derivative(v, allocation.wrench(u.rotor_speed_radps), x, u);
}

/// One classical Runge-Kutta 4 step of derivative() over h_s with the input held. A fixed-step integrator
/// for examples, tests and software-in-the-loop runs; the simulator uses CVODE instead.
template <typename Scalar>
PlantState<Scalar> rk4_step(const VehicleParams<Scalar>& v, const RotorAllocation<Scalar>& allocation,
                            const PlantState<Scalar>& x, const PlantInput<Scalar>& u, Scalar h_s) noexcept {
  using Packed = typename PlantState<Scalar>::Packed;
  const auto f = [&](const Packed& s) { return derivative(v, allocation, PlantState<Scalar>::unpack(s), u).pack(); };
  const Packed x0 = x.pack();
  const Packed k1 = f(x0);
  const Packed k2 = f(x0 + h_s / Scalar(2) * k1);
  const Packed k3 = f(x0 + h_s / Scalar(2) * k2);
  const Packed k4 = f(x0 + h_s * k3);
  return PlantState<Scalar>::unpack(x0 + h_s / Scalar(6) * (k1 + Scalar(2) * k2 + Scalar(2) * k3 + k4));
}

/// Rotational kinetic energy and body angular momentum (for conservation tests).
template <typename Scalar> Scalar rotational_energy(const VehicleParams<Scalar>& v, const Vec3<Scalar>& w_B) noexcept {
  return Scalar(0.5) * w_B.dot(v.inertia_kgm2.cwiseProduct(w_B));
}

}  // namespace bioquad
