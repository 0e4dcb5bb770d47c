// aero.hpp: rotor drag (Faessler et al. 2018, thrust-scaled) and quadratic body drag, in a wind.
#include <gtest/gtest.h>

#include "scalars.hpp"

#include <bioquad/aero.hpp>
#include <random>

namespace {

using bioquad::AeroParams;
using bioquad::Mat3;
using bioquad::PlantInput;
using bioquad::PlantState;
using bioquad::RotorAllocation;
using bioquad::Vec3;
using bioquad::VehicleParams;

template <typename Scalar> class AeroTest : public ::testing::Test {
 protected:
  VehicleParams<Scalar> vehicle;
  RotorAllocation<Scalar> allocation = RotorAllocation<Scalar>::make(vehicle);
  PlantInput<Scalar> hover() const {
    PlantInput<Scalar> u;
    u.rotor_speed_radps.setConstant(vehicle.hover_rotor_speed());
    return u;
  }
  static Scalar tol() { return std::is_same_v<Scalar, float> ? Scalar(1e-5) : Scalar(1e-12); }
};
using Scalars = bioquad::test::Scalars;
TYPED_TEST_SUITE(AeroTest, Scalars);

TYPED_TEST(AeroTest, OffByDefaultEqualsStillAirBitForBit) {
  using S = TypeParam;
  // GIVEN default AeroParams WHEN the vehicle flies fast in a strong wind THEN nothing changes at all.
  PlantState<S> x;
  x.v_W = Vec3<S>(S(3), S(-2), S(1));
  x.euler = Vec3<S>(S(0.2), S(-0.3), S(1.0));
  x.w_B = Vec3<S>(S(0.5), S(0.1), S(-0.2));
  const PlantInput<S> u = this->hover();
  const auto a =
      bioquad::derivative_in_air(this->vehicle, this->allocation, AeroParams<S>{}, x, u, Vec3<S>(S(10), S(5), S(-2)));
  const auto b = bioquad::derivative(this->vehicle, this->allocation, x, u);
  EXPECT_TRUE((a.pack().array() == b.pack().array()).all());
}

TYPED_TEST(AeroTest, StillVehicleInStillAirWithDragOnIsUnchanged) {
  using S = TypeParam;
  AeroParams<S> aero{S(0.05), S(0.01), S(0.02)};
  PlantState<S> x;  // v_W = 0, level
  const auto a = bioquad::derivative_in_air(this->vehicle, this->allocation, aero, x, this->hover(), Vec3<S>::Zero());
  const auto b = bioquad::derivative(this->vehicle, this->allocation, x, this->hover());
  EXPECT_TRUE((a.pack().array() == b.pack().array()).all());
}

TYPED_TEST(AeroTest, HandComputedRotorAndBodyDrag) {
  using S = TypeParam;
  const VehicleParams<S>& v = this->vehicle;
  const Mat3<S> I = Mat3<S>::Identity();
  const S hover_thrust = v.mass_kg * v.gravity_mps2;
  // GIVEN level hover thrust, v_air = (2, 0, 1), k_d = 0.1, k_z = 0.02 THEN F = -(0.2, 0, 0.02).
  const Vec3<S> f =
      bioquad::aero_force_W(AeroParams<S>{S(0.1), S(0.02), S(0)}, v, I, hover_thrust, Vec3<S>(S(2), S(0), S(1)));
  EXPECT_NEAR(f.x(), S(-0.2), this->tol());
  EXPECT_NEAR(f.y(), S(0), this->tol());
  EXPECT_NEAR(f.z(), S(-0.02), this->tol());
  // twice the thrust, twice the rotor drag
  const Vec3<S> f2 =
      bioquad::aero_force_W(AeroParams<S>{S(0.1), S(0), S(0)}, v, I, S(2) * hover_thrust, Vec3<S>(S(2), S(0), S(0)));
  EXPECT_NEAR(f2.x(), S(-0.4), this->tol());
  // no thrust (or a negative one): no rotor drag
  EXPECT_EQ(bioquad::aero_force_W(AeroParams<S>{S(0.1), S(0), S(0)}, v, I, S(-1), Vec3<S>(S(2), S(0), S(0))).norm(),
            S(0));
  // body drag c = 0.01 kg/m, v_air = (3, 4, 0): F = -0.01 * 5 * (3, 4, 0)
  const Vec3<S> fb =
      bioquad::aero_force_W(AeroParams<S>{S(0), S(0), S(0.01)}, v, I, hover_thrust, Vec3<S>(S(3), S(4), S(0)));
  EXPECT_NEAR(fb.x(), S(-0.15), this->tol());
  EXPECT_NEAR(fb.y(), S(-0.2), this->tol());
  // and the derivative sees F / m on top of hover
  PlantState<S> x;
  x.v_W = Vec3<S>(S(2), S(0), S(0));
  const auto d = bioquad::derivative_in_air(v, this->allocation, AeroParams<S>{S(0.1), S(0), S(0)}, x, this->hover(),
                                            Vec3<S>::Zero());
  EXPECT_NEAR(d.v_W.x(), S(-0.2) / v.mass_kg, S(100) * this->tol());
}

TYPED_TEST(AeroTest, RotorDragLiesInTheRotorPlaneAndIsFrameConsistent) {
  using S = TypeParam;
  // GIVEN a rolled and yawed vehicle, k_z = 0 THEN the rotor drag is orthogonal to the thrust axis, and its
  // body-frame value is -k_d times the body-frame air velocity in x and y.
  const bioquad::Euler<S> e{S(0.5), S(-0.3), S(1.2)};
  const Mat3<S> R = bioquad::rotation_W_B(e);
  const Vec3<S> v_air(S(1.5), S(-0.7), S(2.0));
  const S T = this->vehicle.mass_kg * this->vehicle.gravity_mps2;
  const Vec3<S> f = bioquad::aero_force_W(AeroParams<S>{S(0.1), S(0), S(0)}, this->vehicle, R, T, v_air);
  EXPECT_NEAR(f.dot(R.col(2)), S(0), this->tol());
  const Vec3<S> f_B = R.transpose() * f, v_B = R.transpose() * v_air;
  EXPECT_NEAR(f_B.x(), S(-0.1) * v_B.x(), this->tol());
  EXPECT_NEAR(f_B.y(), S(-0.1) * v_B.y(), this->tol());
}

TYPED_TEST(AeroTest, DragOpposesAirRelativeVelocityAndWindIsRelative) {
  using S = TypeParam;
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const AeroParams<S> aero{S(0.08), S(0.02), S(0.01)};
  for (int k = 0; k < 500; ++k) {
    PlantState<S> x;
    x.v_W = Vec3<S>(S(5 * u(rng)), S(5 * u(rng)), S(5 * u(rng)));
    x.euler = Vec3<S>(S(u(rng)), S(u(rng)), S(3 * u(rng)));
    const Vec3<S> wind(S(8 * u(rng)), S(8 * u(rng)), S(2 * u(rng)));
    const Vec3<S> v_air = x.v_W - wind;
    const Vec3<S> f = bioquad::aero_force_W(aero, this->vehicle, bioquad::rotation_W_B(x.attitude()),
                                            this->vehicle.mass_kg * this->vehicle.gravity_mps2, v_air);
    ASSERT_LE(f.dot(v_air), S(1e-6)) << "drag must dissipate";
    // a moving vehicle in still air = a still vehicle in the opposite wind
    PlantState<S> still = x;
    still.v_W.setZero();
    const auto a = bioquad::derivative_in_air(this->vehicle, this->allocation, aero, x, this->hover(), wind);
    const auto b = bioquad::derivative_in_air(this->vehicle, this->allocation, aero, still, this->hover(), -v_air);
    ASSERT_TRUE(a.v_W.isApprox(b.v_W, S(10) * this->tol()));
  }
}

}  // namespace

template struct bioquad::AeroParams<float>;
template struct bioquad::AeroParams<double>;
