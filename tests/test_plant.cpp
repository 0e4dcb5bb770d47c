// [P] Eq. (1)-(4): the rigid-body plant, its attitude kinematics and the rotor model, checked against
// physics computed independently here wherever possible (rotor geometry, Eigen::AngleAxis rotations,
// conservation laws), not against the formulas of the headers.
#include <gtest/gtest.h>

#include "scalars.hpp"

#include <bioquad/plant.hpp>
#include <cstring>
#include <random>

namespace {

using bioquad::Euler;
using bioquad::Mat3;
using bioquad::PlantInput;
using bioquad::PlantState;
using bioquad::RotorAllocation;
using bioquad::Vec3;
using bioquad::Vec4;
using bioquad::VehicleParams;

template <typename Scalar> constexpr bool is_float = std::is_same_v<Scalar, float>;

/// R_WB = Rz(psi) Ry(theta) Rx(phi) from Eigen's own rotations: an independent reference for [P] Eq. (2).
template <typename Scalar> Mat3<Scalar> reference_rotation(Scalar phi, Scalar theta, Scalar psi) {
  using AA = Eigen::AngleAxis<Scalar>;
  return (AA(psi, Vec3<Scalar>::UnitZ()) * AA(theta, Vec3<Scalar>::UnitY()) * AA(phi, Vec3<Scalar>::UnitX()))
      .toRotationMatrix();
}

/// ZYX angles (phi, theta, psi) of a rotation matrix, |theta| < pi/2.
template <typename Scalar> Vec3<Scalar> extract_zyx(const Mat3<Scalar>& R) {
  return {std::atan2(R(2, 1), R(2, 2)), std::asin(-R(2, 0)), std::atan2(R(1, 0), R(0, 0))};
}

template <typename Scalar> Scalar wrapped(Scalar a) { return std::atan2(std::sin(a), std::cos(a)); }

/// Body torque of the four rotors from the layout in types.hpp, summed rotor by rotor: r_i x (0, 0, b w_i^2)
/// plus the drag reaction, +k w_i^2 e3 for the clockwise rotors 1 and 3, -k w_i^2 e3 for 2 and 4.
template <typename Scalar> Vec3<Scalar> geometric_torque(const VehicleParams<Scalar>& v, const Vec4<Scalar>& w) {
  const Scalar d = v.arm_m;
  const Vec3<Scalar> r[4] = {{-d, d, 0}, {-d, -d, 0}, {d, -d, 0}, {d, d, 0}};
  const Scalar spin_reaction[4] = {1, -1, 1, -1};
  Vec3<Scalar> tau = Vec3<Scalar>::Zero();
  for (int i = 0; i < 4; ++i) {
    const Scalar w2 = w[i] * w[i];
    tau += r[i].cross(Vec3<Scalar>(0, 0, v.thrust_coeff * w2));
    tau.z() += spin_reaction[i] * v.drag_coeff * w2;
  }
  return tau;
}

/// Rotor angular momentum in B for rotors spinning as types.hpp states (1, 3 clockwise seen from above: -z).
template <typename Scalar> Vec3<Scalar> rotor_momentum_B(Scalar J_r, const Vec4<Scalar>& w) {
  return {0, 0, J_r * (-w[0] + w[1] - w[2] + w[3])};
}

template <typename Scalar> class PlantTest : public ::testing::Test {
 protected:
  VehicleParams<Scalar> veh;
  RotorAllocation<Scalar> mixer = RotorAllocation<Scalar>::make(veh);
  std::mt19937 rng{20240611};

  Scalar uniform(double lo, double hi) { return Scalar(std::uniform_real_distribution<double>(lo, hi)(rng)); }
  Vec3<Scalar> uniform3(double lo, double hi) { return {uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)}; }
  /// Random attitude with |phi|, |theta| <= max_tilt and any yaw.
  Vec3<Scalar> random_euler(double max_tilt) {
    return {uniform(-max_tilt, max_tilt), uniform(-max_tilt, max_tilt), uniform(-3.1, 3.1)};
  }
  PlantState<Scalar> random_state(double max_rate) {
    PlantState<Scalar> x;
    x.p_W = uniform3(-5, 5);
    x.v_W = uniform3(-3, 3);
    x.euler = random_euler(1.2);
    x.w_B = uniform3(-max_rate, max_rate);
    return x;
  }
  Vec4<Scalar> random_speeds(double lo, double hi) {
    return {uniform(lo, hi), uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)};
  }
  void set_vehicle(const VehicleParams<Scalar>& v) {
    veh = v;
    mixer = RotorAllocation<Scalar>::make(veh);
  }
  PlantState<Scalar> d(const PlantState<Scalar>& x, const PlantInput<Scalar>& u) const {
    return bioquad::derivative(veh, mixer, x, u);
  }
};
using Scalars = bioquad::test::Scalars;
TYPED_TEST_SUITE(PlantTest, Scalars);

// ---------------------------------------------------------------------------------------------------------
// Derivative against finite differences and known motions
// ---------------------------------------------------------------------------------------------------------

TYPED_TEST(PlantTest, PackedOrderIsPositionVelocityEulerRates) {
  using S = TypeParam;
  PlantState<S> x;
  x.p_W = Vec3<S>(1, 2, 3);
  x.v_W = Vec3<S>(4, 5, 6);
  x.euler = Vec3<S>(S(0.7), S(0.8), S(0.9));
  x.w_B = Vec3<S>(10, 11, 12);
  const auto packed = x.pack();
  EXPECT_EQ(packed[0], S(1));
  EXPECT_EQ(packed[5], S(6));
  EXPECT_EQ(packed[7], S(0.8));
  EXPECT_EQ(packed[11], S(12));
  const PlantState<S> y = PlantState<S>::unpack(packed);
  EXPECT_EQ(y.p_W, x.p_W);
  EXPECT_EQ(y.v_W, x.v_W);
  EXPECT_EQ(y.euler, x.euler);
  EXPECT_EQ(y.w_B, x.w_B);
}

TYPED_TEST(PlantTest, PackedDerivativeIsThePlantStateDerivativeBitForBit) {
  // GIVEN random states and inputs with every term of Eq. (1) present (disturbance force and moment, an
  // aerodynamic force, a rotor inertia), and states with exact zeros of either sign
  using S = TypeParam;
  VehicleParams<S> v = this->veh;
  v.rotor_inertia_kgm2 = S(3e-5);
  this->set_vehicle(v);
  for (int i = 0; i < 200; ++i) {
    PlantState<S> x = this->random_state(4);
    if (i % 4 == 1) x.w_B = Vec3<S>(S(0), S(-0.0), S(0));
    if (i % 4 == 2) x.euler.x() = S(-0.0);
    PlantInput<S> u;
    u.rotor_speed_radps = this->random_speeds(0, 700);
    if (i % 2 == 0) {
      u.dv_W = this->uniform3(-0.5, 0.5);
      u.F_d_W = this->uniform3(-0.1, 0.1);
      u.M_d_B = this->uniform3(-0.01, 0.01);
    }
    const bioquad::Wrench<S> w = this->mixer.wrench(u.rotor_speed_radps);
    // WHEN the derivative is taken on the packed state (as the simulator's integrators do)
    const typename PlantState<S>::Packed x_packed = x.pack();
    S dx_packed[12];
    bioquad::derivative(this->veh, w, x_packed.data(), u, dx_packed);
    // THEN it is the PlantState form's, bit for bit (the same operations in the same order)
    const typename PlantState<S>::Packed expected = bioquad::derivative(this->veh, w, x, u).pack();
    for (int k = 0; k < 12; ++k) {
      S e = expected[k], got = dx_packed[k];
      ASSERT_EQ(0, std::memcmp(&e, &got, sizeof(S)))
          << "i = " << i << ", component " << k << ": " << e << " vs " << got;
    }
  }
}

TYPED_TEST(PlantTest, DerivativeEqualsNewtonEulerWithRotationMatrices) {
  using S = TypeParam;
  // GIVEN random states and held inputs (rotors, dv, F_d, M_d; J_r > 0 so every term is active)
  // THEN derivative() equals [P] Eq. (1) written another way, with nothing taken from the headers:
  //  - translation: m dv/dt = sum_i b w_i^2 R e3 + F_d + dv - m g e3, R from Eigen's AngleAxis;
  //  - rotation: the total angular momentum in B, H = I w + h_rotors, obeys dH/dt + w x H = tau_B + M_d
  //    with tau_B summed rotor by rotor (geometric_torque) and h_rotors from the spin directions;
  //  - attitude: Euler rates are the rates of the ZYX angles of R(t) under dR/dt = R [w]x, by a central
  //    difference of R exp(+-[w]x h) (not Eq. (3)'s matrix).
  VehicleParams<S> v;
  v.rotor_inertia_kgm2 = S(3e-6);
  v.inertia_kgm2 = Vec3<S>(S(2.5e-4), S(3.1e-4), S(3.738e-4));  // asymmetric: w x I w in every axis
  this->set_vehicle(v);
  const Vec3<S> I = v.inertia_kgm2;
  const S h = is_float<S> ? S(1e-3) : S(1e-6);
  for (int k = 0; k < 200; ++k) {
    const PlantState<S> x = this->random_state(3);
    PlantInput<S> u;
    u.rotor_speed_radps = this->random_speeds(340, 440);
    u.dv_W = this->uniform3(-1, 1);
    u.F_d_W = this->uniform3(-0.3, 0.3);
    u.M_d_B = this->uniform3(-1e-3, 1e-3);
    const PlantState<S> d = this->d(x, u);
    const Mat3<S> R = reference_rotation(x.euler[0], x.euler[1], x.euler[2]);
    S thrust = 0;
    for (int i = 0; i < 4; ++i) thrust += v.thrust_coeff * u.rotor_speed_radps[i] * u.rotor_speed_radps[i];
    const Vec3<S> a_W =
        (thrust * R * Vec3<S>::UnitZ() + u.F_d_W + u.dv_W) / v.mass_kg - v.gravity_mps2 * Vec3<S>::UnitZ();
    // The rotors spin at constant speed (held input): dh/dt = 0 in B, so I dw/dt = tau + M_d - w x (I w + h).
    const Vec3<S> h_rot = rotor_momentum_B(v.rotor_inertia_kgm2, u.rotor_speed_radps);
    const Vec3<S> H = I.cwiseProduct(x.w_B) + h_rot;
    const Vec3<S> w_dot = (geometric_torque(v, u.rotor_speed_radps) + u.M_d_B - x.w_B.cross(H)).cwiseQuotient(I);
    const Eigen::AngleAxis<S> turn(x.w_B.norm() * h, x.w_B.normalized());
    const Vec3<S> fwd = extract_zyx(Mat3<S>(R * turn.toRotationMatrix()));
    const Vec3<S> bwd = extract_zyx(Mat3<S>(R * turn.toRotationMatrix().transpose()));
    Vec3<S> euler_dot;
    for (int i = 0; i < 3; ++i) euler_dot[i] = wrapped(fwd[i] - bwd[i]) / (S(2) * h);

    const S tol = is_float<S> ? S(2e-5) : S(1e-11);
    ASSERT_EQ(d.p_W, x.v_W) << "sample " << k;
    ASSERT_LT((d.v_W - a_W).norm(), tol * (S(1) + a_W.norm())) << "sample " << k;
    ASSERT_LT((d.w_B - w_dot).norm(), tol * (S(1) + w_dot.norm()) * S(10))
        << "sample " << k << ": " << d.w_B.transpose() << " vs " << w_dot.transpose();
    // the central difference is O(h^2) accurate: |w| <= 5.2 rad/s, h = 1e-6 (double) or 1e-3 (float)
    const S etol = is_float<S> ? S(2e-2) : S(1e-7);
    ASSERT_LT((d.euler - euler_dot).norm(), etol * (S(1) + euler_dot.norm()))
        << "sample " << k << ": " << d.euler.transpose() << " vs " << euler_dot.transpose();
  }
}

TYPED_TEST(PlantTest, FixedAttitudeGivesConstantAccelerationAlongTheTiltedThrustAxis) {
  using S = TypeParam;
  // GIVEN a fixed attitude (w_B = 0, equal rotors: no torque), thrust T, force dv + F_d
  // THEN dv_W/dt = (T R e3 + dv + F_d)/m - g e3 with R from AngleAxis, and rk4 reproduces the parabola
  //      p(t) = p0 + v0 t + a t^2 / 2 (exact for a polynomial of degree 2).
  for (int k = 0; k < 20; ++k) {
    PlantState<S> x;
    x.p_W = this->uniform3(-2, 2);
    x.v_W = this->uniform3(-2, 2);
    x.euler = this->random_euler(1.2);
    PlantInput<S> u;
    u.rotor_speed_radps = Vec4<S>::Constant(this->uniform(0, 700));
    u.dv_W = this->uniform3(-1, 1);
    u.F_d_W = this->uniform3(-0.5, 0.5);
    const Mat3<S> R = reference_rotation(x.euler[0], x.euler[1], x.euler[2]);
    const S thrust = S(4) * this->veh.thrust_coeff * u.rotor_speed_radps[0] * u.rotor_speed_radps[0];
    const Vec3<S> a =
        (thrust * R.col(2) + u.dv_W + u.F_d_W) / this->veh.mass_kg - Vec3<S>(0, 0, this->veh.gravity_mps2);
    const PlantState<S> dx = this->d(x, u);
    const S tol = is_float<S> ? S(2e-5) : S(1e-12);
    EXPECT_TRUE(dx.v_W.isApprox(a, tol)) << dx.v_W.transpose() << " vs " << a.transpose();
    EXPECT_EQ(dx.p_W, x.v_W);
    EXPECT_LT(dx.euler.norm(), tol);
    EXPECT_LT(dx.w_B.norm(), tol * S(1e3)) << "rounding of a zero torque over I ~ 3e-4";

    PlantState<S> y = x;
    const S h = S(0.01);
    for (int n = 0; n < 100; ++n) y = bioquad::rk4_step(this->veh, this->mixer, y, u, h);
    const Vec3<S> p_exact = x.p_W + x.v_W + a / S(2);  // t = 1 s
    const S ptol = is_float<S> ? S(2e-4) : S(1e-10);
    EXPECT_LT((y.p_W - p_exact).norm(), ptol * (S(1) + p_exact.norm()));
    EXPECT_LT((y.v_W - (x.v_W + a)).norm(), ptol * (S(1) + a.norm()));
  }
}

TYPED_TEST(PlantTest, EulerRatesForSingleAxisBodyRates) {
  using S = TypeParam;
  const S tol = is_float<S> ? S(1e-6) : S(1e-14);
  PlantInput<S> u;  // rotors off: only the kinematic rows matter here
  // GIVEN level attitude, any yaw, and a pure body yaw rate r THEN psi_dot = r, phi_dot = theta_dot = 0.
  PlantState<S> x;
  x.euler = Vec3<S>(0, 0, S(0.6));
  x.w_B = Vec3<S>(0, 0, S(1.7));
  EXPECT_TRUE(this->d(x, u).euler.isApprox(Vec3<S>(0, 0, S(1.7)), tol));
  // GIVEN theta = 0 and a pure roll rate p, any roll THEN phi_dot = p only.
  x.euler = Vec3<S>(S(-0.9), 0, S(2.0));
  x.w_B = Vec3<S>(S(-2.3), 0, 0);
  EXPECT_TRUE(this->d(x, u).euler.isApprox(Vec3<S>(S(-2.3), 0, 0), tol));
  // GIVEN roll phi, pitch theta and a pure body pitch rate q THEN (sin(phi) tan(theta), cos(phi), sin(phi)/cos(theta))
  // q: the body y axis, tilted by the roll, projects onto all three Euler axes.
  const S phi = S(0.5), theta = S(0.3), q = S(1.1);
  x.euler = Vec3<S>(phi, theta, S(-1));
  x.w_B = Vec3<S>(0, q, 0);
  const Vec3<S> expected(std::sin(phi) * std::tan(theta) * q, std::cos(phi) * q, std::sin(phi) / std::cos(theta) * q);
  EXPECT_TRUE(this->d(x, u).euler.isApprox(expected, tol));
}

TYPED_TEST(PlantTest, ConstantYawRateIntegratesToLinearYaw) {
  using S = TypeParam;
  // GIVEN level attitude and w_B = (0, 0, r) with no torque (rotors off; r about a principal axis, so
  // w x I w = 0) WHEN integrated for 2 s THEN psi(t) = psi0 + r t and roll, pitch stay zero.
  PlantState<S> x;
  x.euler = Vec3<S>(0, 0, S(0.25));
  x.w_B = Vec3<S>(0, 0, S(0.8));
  const PlantInput<S> u;
  for (int n = 0; n < 200; ++n) x = bioquad::rk4_step(this->veh, this->mixer, x, u, S(0.01));
  const S tol = is_float<S> ? S(1e-5) : S(1e-12);
  EXPECT_NEAR(x.euler[2], S(0.25) + S(0.8) * S(2), tol);
  EXPECT_NEAR(x.euler[0], S(0), tol);
  EXPECT_NEAR(x.euler[1], S(0), tol);
  EXPECT_TRUE(x.w_B.isApprox(Vec3<S>(0, 0, S(0.8)), tol));
}

// ---------------------------------------------------------------------------------------------------------
// Equilibria and free motion
// ---------------------------------------------------------------------------------------------------------

TYPED_TEST(PlantTest, HoverSpeedHoldsTheVehicleLevelAndStill) {
  using S = TypeParam;
  // paper-notes E6: with b = 2.9e-6 and m g = 0.18 * 9.81 N, hover is about 390 rad/s per rotor.
  const S w_hover = this->veh.hover_rotor_speed();
  EXPECT_NEAR(w_hover, S(390.16), S(0.05));
  EXPECT_NEAR(S(4) * this->veh.thrust_coeff * w_hover * w_hover, this->veh.mass_kg * this->veh.gravity_mps2,
              is_float<S> ? S(1e-6) : S(1e-14));
  // GIVEN level attitude (any yaw), zero rates, any velocity and the four rotors at hover speed
  // THEN v_dot = 0, Euler rates = 0, w_dot = 0 and p_dot = v.
  for (S psi : {S(0), S(1.3), S(-2.9)}) {
    PlantState<S> x;
    x.v_W = Vec3<S>(S(0.5), S(-1), S(0.2));
    x.euler = Vec3<S>(0, 0, psi);
    PlantInput<S> u;
    u.rotor_speed_radps = Vec4<S>::Constant(w_hover);
    const PlantState<S> dx = this->d(x, u);
    const S tol = is_float<S> ? S(1e-5) : S(1e-12);
    // The zero torque is a cancellation of four rotor moments of l b w^2 ~ 0.1 N m each, over I ~ 2.5e-4.
    const S rel = is_float<S> ? S(1e-6) : S(1e-14);
    const S w_dot_tol =
        rel * S(4) * this->veh.arm_m * this->veh.thrust_coeff * w_hover * w_hover / this->veh.inertia_kgm2.minCoeff();
    EXPECT_LT(dx.v_W.cwiseAbs().maxCoeff(), tol) << dx.v_W.transpose();
    EXPECT_LT(dx.w_B.cwiseAbs().maxCoeff(), w_dot_tol) << dx.w_B.transpose();
    EXPECT_EQ(dx.euler, Vec3<S>::Zero());
    EXPECT_EQ(dx.p_W, x.v_W);
  }
  // Not a tautology: 1 % more speed climbs, 1 % less sinks.
  PlantState<S> x;
  PlantInput<S> u;
  u.rotor_speed_radps = Vec4<S>::Constant(S(1.01) * w_hover);
  EXPECT_GT(this->d(x, u).v_W.z(), S(0.19));
  u.rotor_speed_radps = Vec4<S>::Constant(S(0.99) * w_hover);
  EXPECT_LT(this->d(x, u).v_W.z(), S(-0.19));
}

TYPED_TEST(PlantTest, RotorsOffFallFreelyAtAnyAttitude) {
  using S = TypeParam;
  // GIVEN zero rotor speeds, any attitude, velocity and rates THEN v_dot = -g e3;
  // with a disturbance force dv only, v_dot = dv / m - g e3 ([P] Eq. (1)).
  const S tol = is_float<S> ? S(1e-5) : S(1e-13);
  for (int k = 0; k < 100; ++k) {
    const PlantState<S> x = this->random_state(5);
    PlantInput<S> u;
    EXPECT_TRUE(this->d(x, u).v_W.isApprox(Vec3<S>(0, 0, -this->veh.gravity_mps2), tol));
    u.dv_W = this->uniform3(-2, 2);
    const Vec3<S> expected = u.dv_W / this->veh.mass_kg - Vec3<S>(0, 0, this->veh.gravity_mps2);
    EXPECT_TRUE(this->d(x, u).v_W.isApprox(expected, tol)) << "sample " << k;
  }
}

TYPED_TEST(PlantTest, TorqueFreeRotationConservesEnergyAndAngularMomentum) {
  using S = TypeParam;
  // GIVEN an asymmetric body (Ixx < Iyy < Izz), zero gravity, rotors off, spinning mostly about its
  // major axis (stable, so theta stays far from the Euler singularity)
  // WHEN integrated by rk4 for 2 s
  // THEN |I w|, 1/2 w^T I w and the world-frame momentum R_WB I w stay constant, while w_B itself precesses.
  VehicleParams<S> v;
  v.gravity_mps2 = S(0);
  v.inertia_kgm2 = Vec3<S>(S(2.5e-4), S(3.1e-4), S(3.738e-4));
  this->set_vehicle(v);
  const Vec3<S> I = v.inertia_kgm2;
  const PlantInput<S> u;
  const S h = S(1e-3);
  const S tol = is_float<S> ? S(2e-4) : S(1e-9);
  for (int k = 0; k < 3; ++k) {
    PlantState<S> x;
    x.euler = this->random_euler(0.3);
    x.w_B = Vec3<S>(this->uniform(-1.5, 1.5), this->uniform(-1.5, 1.5), this->uniform(4, 8));
    const Vec3<S> w0 = x.w_B;
    const S E0 = bioquad::rotational_energy(v, x.w_B);
    EXPECT_NEAR(E0, S(0.5) * (I.array() * w0.array().square()).sum(), E0 * S(1e-6));
    const S H0 = I.cwiseProduct(x.w_B).norm();
    const Vec3<S> L0 = bioquad::rotation_W_B(x.attitude()) * I.cwiseProduct(x.w_B);
    S max_precession = 0;
    for (int n = 0; n < 2000; ++n) {
      x = bioquad::rk4_step(v, this->mixer, x, u, h);
      ASSERT_FALSE(bioquad::euler_singular(x.euler[1]));
      max_precession = std::max(max_precession, (x.w_B - w0).norm());
      const Vec3<S> L = bioquad::rotation_W_B(x.attitude()) * I.cwiseProduct(x.w_B);
      ASSERT_LT((L - L0).norm(), tol * H0) << "world momentum, step " << n;
    }
    EXPECT_NEAR(bioquad::rotational_energy(v, x.w_B), E0, tol * E0);
    EXPECT_NEAR(I.cwiseProduct(x.w_B).norm(), H0, tol * H0);
    EXPECT_GT(max_precession, S(0.5)) << "w_B must move, or the test proves nothing";
    EXPECT_TRUE(x.pack().allFinite());
  }
}

TYPED_TEST(PlantTest, WorldMomentumRateEqualsAppliedTorque) {
  using S = TypeParam;
  // Newton-Euler in W, independent of the body-frame form in plant.hpp: d/dt (R_WB I w_B) = R_WB tau_B,
  // with tau_B from the rotor geometry plus M_d. Checked by central differences of the rk4 flow.
  const Vec3<S> I = this->veh.inertia_kgm2;
  const S h = is_float<S> ? S(2e-3) : S(1e-5);
  const S tol = is_float<S> ? S(1e-2) : S(1e-6);
  for (int k = 0; k < 100; ++k) {
    const PlantState<S> x = this->random_state(4);
    PlantInput<S> u;
    u.rotor_speed_radps = this->random_speeds(340, 440);
    u.M_d_B = this->uniform3(-2e-3, 2e-3);
    const auto L_W = [&](const PlantState<S>& y) -> Vec3<S> {
      return reference_rotation(y.euler[0], y.euler[1], y.euler[2]) * I.cwiseProduct(y.w_B);
    };
    const Vec3<S> rate = (L_W(bioquad::rk4_step(this->veh, this->mixer, x, u, h)) -
                          L_W(bioquad::rk4_step(this->veh, this->mixer, x, u, S(-h)))) /
                         (S(2) * h);
    const Vec3<S> torque_W = reference_rotation(x.euler[0], x.euler[1], x.euler[2]) *
                             (geometric_torque(this->veh, u.rotor_speed_radps) + u.M_d_B);
    ASSERT_LT((rate - torque_W).norm(), tol * (torque_W.norm() + S(1e-4))) << "sample " << k;
  }
}

// ---------------------------------------------------------------------------------------------------------
// Attitude kinematics, [P] Eq. (2)-(3)
// ---------------------------------------------------------------------------------------------------------

TYPED_TEST(PlantTest, RotationIsOrthonormalAndEqualsRzRyRx) {
  using S = TypeParam;
  const S tol = is_float<S> ? S(2e-6) : S(1e-14);
  for (int k = 0; k < 500; ++k) {
    // theta over the full (-pi/2, pi/2) range, roll and yaw over the full circle
    const Euler<S> e{this->uniform(-3.14, 3.14), this->uniform(-1.57, 1.57), this->uniform(-3.14, 3.14)};
    const Mat3<S> R = bioquad::rotation_W_B(e);
    EXPECT_TRUE((R * R.transpose()).isApprox(Mat3<S>::Identity(), tol)) << "sample " << k;
    EXPECT_NEAR(R.determinant(), S(1), tol);
    // [P] Eq. (2) as corrected by paper-notes E4 equals the product of the three elementary rotations
    EXPECT_LT((R - reference_rotation(e.phi, e.theta, e.psi)).cwiseAbs().maxCoeff(), tol) << "sample " << k;
    EXPECT_LT((bioquad::thrust_axis_W(e) - R.col(2)).cwiseAbs().maxCoeff(), tol);
    // and its ZYX angles are the ones it was built from
    const Vec3<S> back = extract_zyx(R);
    if (std::abs(e.theta) < S(1.5)) {
      EXPECT_NEAR(wrapped(back[0] - e.phi), S(0), tol * S(100));
      EXPECT_NEAR(back[1], e.theta, tol * S(100));
      EXPECT_NEAR(wrapped(back[2] - e.psi), S(0), tol * S(100));
    }
  }
}

TYPED_TEST(PlantTest, EulerRateMatrixMatchesRotationKinematics) {
  using S = TypeParam;
  // GIVEN R(t) for random angles and a random body rate w_B
  // WHEN R evolves as dR/dt = R [w_B]x, i.e. R(t +- h) = R exp(+-[w_B]x h), and ZYX angles are extracted
  // THEN their central difference equals R_Theta(phi, theta) w_B, [P] Eq. (3).
  const S h = is_float<S> ? S(1e-3) : S(1e-6);
  const S tol = is_float<S> ? S(3e-3) : S(1e-7);
  for (int k = 0; k < 500; ++k) {
    const Vec3<S> ang(this->uniform(-3.0, 3.0), this->uniform(-1.3, 1.3), this->uniform(-3.0, 3.0));
    const Vec3<S> w = this->uniform3(-3, 3);
    const Mat3<S> R = reference_rotation(ang[0], ang[1], ang[2]);
    const Eigen::AngleAxis<S> step(w.norm() * h, w.normalized());
    const Vec3<S> fwd = extract_zyx(Mat3<S>(R * step.toRotationMatrix()));
    const Vec3<S> bwd = extract_zyx(Mat3<S>(R * step.toRotationMatrix().transpose()));
    Vec3<S> fd;
    for (int i = 0; i < 3; ++i) fd[i] = wrapped(fwd[i] - bwd[i]) / (S(2) * h);
    const Vec3<S> rates = bioquad::euler_rate_matrix(ang[0], ang[1]) * w;
    ASSERT_LT((fd - rates).norm(), tol * (S(1) + rates.norm()))
        << "sample " << k << ": " << fd.transpose() << " vs " << rates.transpose();
  }
}

TYPED_TEST(PlantTest, EulerRateMatrixInverseAndSingularity) {
  using S = TypeParam;
  const S tol = is_float<S> ? S(1e-5) : S(1e-12);
  for (int k = 0; k < 500; ++k) {
    const S phi = this->uniform(-3.14, 3.14), theta = this->uniform(-1.4, 1.4);
    const Mat3<S> M = bioquad::euler_rate_matrix(phi, theta);
    const Mat3<S> Minv = bioquad::euler_rate_matrix_inverse(phi, theta);
    EXPECT_LT((M * Minv - Mat3<S>::Identity()).cwiseAbs().maxCoeff(), tol * M.norm()) << phi << " " << theta;
    EXPECT_LT((Minv * M - Mat3<S>::Identity()).cwiseAbs().maxCoeff(), tol * M.norm()) << phi << " " << theta;
  }
  // The inverse maps Euler rates to body rates: a pure psi_dot at roll phi, pitch theta is the world z axis
  // seen in B, i.e. R_WB^T e3 times psi_dot.
  const S phi = S(0.4), theta = S(-0.7);
  const Mat3<S> R = reference_rotation(phi, theta, S(1.0));
  EXPECT_TRUE((bioquad::euler_rate_matrix_inverse(phi, theta) * Vec3<S>(0, 0, 2))
                  .isApprox(R.transpose() * Vec3<S>(0, 0, 2), tol));
  const S half_pi = bioquad::pi<S>() / S(2);
  EXPECT_TRUE(bioquad::euler_singular(half_pi));
  EXPECT_TRUE(bioquad::euler_singular(-half_pi));
  EXPECT_FALSE(bioquad::euler_singular(S(1.5)));
  EXPECT_FALSE(bioquad::euler_singular(S(-1.5)));
  EXPECT_FALSE(bioquad::euler_singular(S(0)));
}

// ---------------------------------------------------------------------------------------------------------
// Rotor model, [P] Eq. (4), and the gyroscopic term G_a
// ---------------------------------------------------------------------------------------------------------

TYPED_TEST(PlantTest, TorqueSignsFollowTheRotorLayout) {
  using S = TypeParam;
  const S w_h = this->veh.hover_rotor_speed(), up = w_h + S(40);
  const S small = is_float<S> ? S(1e-7) : S(1e-15);  // rounding of a zero torque [N m]
  PlantState<S> x;
  PlantInput<S> u;
  // Rotors 1 and 4 (+y side) faster: positive roll torque, nothing else.
  u.rotor_speed_radps = Vec4<S>(up, w_h, w_h, up);
  Vec3<S> tau = this->veh.inertia_kgm2.cwiseProduct(this->d(x, u).w_B);
  EXPECT_GT(tau.x(), S(1e-3));
  EXPECT_NEAR(tau.y(), S(0), small);
  EXPECT_NEAR(tau.z(), S(0), small);
  // Rotors 1 and 2 (rear, -x) faster: nose down, positive pitch torque.
  u.rotor_speed_radps = Vec4<S>(up, up, w_h, w_h);
  tau = this->veh.inertia_kgm2.cwiseProduct(this->d(x, u).w_B);
  EXPECT_GT(tau.y(), S(1e-3));
  EXPECT_NEAR(tau.x(), S(0), small);
  EXPECT_NEAR(tau.z(), S(0), small);
  // Rotors 1 and 3 (clockwise) faster: positive yaw torque from their drag.
  u.rotor_speed_radps = Vec4<S>(up, w_h, up, w_h);
  tau = this->veh.inertia_kgm2.cwiseProduct(this->d(x, u).w_B);
  EXPECT_GT(tau.z(), S(1e-5));
  EXPECT_NEAR(tau.x(), S(0), small);
  EXPECT_NEAR(tau.y(), S(0), small);

  // And for arbitrary speeds, the torque equals sum r_i x F_i + drag reactions (rotor by rotor).
  for (int k = 0; k < 200; ++k) {
    u.rotor_speed_radps = this->random_speeds(0, 700);
    const Vec3<S> expected = geometric_torque(this->veh, u.rotor_speed_radps);
    tau = this->veh.inertia_kgm2.cwiseProduct(this->d(x, u).w_B);
    EXPECT_LT((tau - expected).cwiseAbs().maxCoeff(), is_float<S> ? S(1e-6) : S(1e-14))
        << "sample " << k << ": " << tau.transpose() << " vs " << expected.transpose();
  }
}

TYPED_TEST(PlantTest, RollingRightDrivesTheVehicleTowardMinusY) {
  using S = TypeParam;
  // GIVEN hover WHEN the +y rotors (1, 4) spin faster for 0.3 s THEN the vehicle rolls positive (right side
  // down, types.hpp: y left) and accelerates toward -y ([P] G_V, paper-notes E7: y is driven by minus roll).
  PlantState<S> x;
  PlantInput<S> u;
  const S w_h = this->veh.hover_rotor_speed();
  u.rotor_speed_radps = Vec4<S>(w_h + S(2), w_h - S(2), w_h - S(2), w_h + S(2));
  for (int n = 0; n < 300; ++n) x = bioquad::rk4_step(this->veh, this->mixer, x, u, S(1e-3));
  EXPECT_GT(x.euler[0], S(0.05));
  EXPECT_LT(x.v_W.y(), S(-0.01));
  EXPECT_NEAR(x.v_W.x(), S(0), S(1e-5));
}

TYPED_TEST(PlantTest, GyroscopicTermIsRotorMomentumCrossBodyRate) {
  using S = TypeParam;
  // GIVEN J_r > 0, unequal rotor speeds and random body rates THEN the change in w_dot caused by J_r is
  // J_r (w1 - w2 + w3 - w4) (q, -p, 0) / I, and equals -w_B x h_r / I with h_r the rotor momentum of
  // types.hpp's spin directions (1, 3 clockwise: -z_B).
  VehicleParams<S> v;
  v.rotor_inertia_kgm2 = S(6e-5);
  const RotorAllocation<S> mixer = RotorAllocation<S>::make(v);
  const S tol = is_float<S> ? S(1e-4) : S(1e-11);
  for (int k = 0; k < 200; ++k) {
    const PlantState<S> x = this->random_state(4);
    PlantInput<S> u;
    u.rotor_speed_radps = this->random_speeds(200, 600);
    const Vec3<S> with = bioquad::derivative(v, mixer, x, u).w_B;
    const Vec3<S> without = this->d(x, u).w_B;  // fixture vehicle: J_r = 0, otherwise the same
    const Vec4<S>& s = u.rotor_speed_radps;
    const S p = x.w_B.x(), q = x.w_B.y();
    const Vec3<S> expected =
        (v.rotor_inertia_kgm2 * (s[0] - s[1] + s[2] - s[3]) * Vec3<S>(q, -p, 0)).cwiseQuotient(v.inertia_kgm2);
    const Vec3<S> from_momentum =
        (-x.w_B.cross(rotor_momentum_B(v.rotor_inertia_kgm2, s))).cwiseQuotient(v.inertia_kgm2);
    EXPECT_LT((with - without - expected).norm(), tol * (S(1) + expected.norm() + without.norm())) << "sample " << k;
    EXPECT_TRUE(expected.isApprox(from_momentum, tol)) << "sample " << k;
  }
}

TYPED_TEST(PlantTest, GyroscopicCouplingConservesTotalAngularMomentum) {
  using S = TypeParam;
  // GIVEN rotors at constant, unequal speeds (J_r > 0) with M_d cancelling their torque, zero gravity
  // WHEN integrated by rk4 for 1 s
  // THEN body + rotor momentum in W, R_WB (I w_B + h_r), is conserved and 1/2 w^T I w too (G_a is
  // perpendicular to w_B, so it does no work). The wrong sign of G_a breaks both.
  VehicleParams<S> v;
  v.gravity_mps2 = S(0);
  v.inertia_kgm2 = Vec3<S>(S(2.5e-4), S(3.1e-4), S(3.738e-4));
  v.rotor_inertia_kgm2 = S(5e-6);
  const RotorAllocation<S> mixer = RotorAllocation<S>::make(v);
  PlantInput<S> u;
  u.rotor_speed_radps = Vec4<S>(450, 330, 420, 360);  // w1 - w2 + w3 - w4 = 180 rad/s
  u.M_d_B = -geometric_torque(v, u.rotor_speed_radps);
  const Vec3<S> h_r = rotor_momentum_B(v.rotor_inertia_kgm2, u.rotor_speed_radps);
  PlantState<S> x;
  x.euler = Vec3<S>(S(0.1), S(-0.2), S(0.3));
  x.w_B = Vec3<S>(S(1.0), S(-0.8), S(5.0));
  const Vec3<S> w0 = x.w_B;
  const auto L_W = [&](const PlantState<S>& y) -> Vec3<S> {
    return bioquad::rotation_W_B(y.attitude()) * (v.inertia_kgm2.cwiseProduct(y.w_B) + h_r);
  };
  const Vec3<S> L0 = L_W(x);
  const S E0 = bioquad::rotational_energy(v, x.w_B);
  const S tol = is_float<S> ? S(5e-4) : S(1e-8);
  S max_change = 0;
  for (int n = 0; n < 1000; ++n) {
    x = bioquad::rk4_step(v, mixer, x, u, S(1e-3));
    ASSERT_FALSE(bioquad::euler_singular(x.euler[1]));
    max_change = std::max(max_change, (x.w_B - w0).norm());
    ASSERT_LT((L_W(x) - L0).norm(), tol * L0.norm()) << "step " << n;
  }
  EXPECT_NEAR(bioquad::rotational_energy(v, x.w_B), E0, tol * E0);
  EXPECT_GT(max_change, S(0.5)) << "the gyroscopic coupling must visibly move w_B";
}

}  // namespace
