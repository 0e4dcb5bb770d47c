// Lanes (lane.hpp, lane_pair.hpp): the lane-wise elementary functions against the C library's, the
// selection helpers against their scalar meaning, the lanes' quaternion of a rotation against Eigen's,
// LaneCascade against the scalar cascade of every pair it is tested with (bit for bit for float and double:
// bb-fbsmc, bbi with [P]'s rate laws, lee, cb-lee, bbi-lee, lee-indi, px4, px4-indi), and a lane of N drones
// against N scalar flights of those pairs on the helix (bounds below).
#include <gtest/gtest.h>

#include "scalars.hpp"

#include <bioquad/lane_pair.hpp>
#include <bioquad/presets.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

namespace {

using namespace bioquad;

template <typename T> class LaneTest : public ::testing::Test {};
using Scalars = bioquad::test::Scalars;
TYPED_TEST_SUITE(LaneTest, Scalars);

template <typename T> constexpr int width = 32 / int(sizeof(T));  // one AVX2 register
template <typename T> using L = Lane<T, width<T>>;

/// |a - b| in units of the last place of b (the C library's value, in T).
template <typename T> double ulps(T a, T b) {
  if (a == b) return 0;
  const double scale =
      std::ldexp(1.0, std::ilogb(b == T(0) ? std::numeric_limits<T>::min() : b) - std::numeric_limits<T>::digits + 1);
  return std::abs(double(a) - double(b)) / scale;
}

TYPED_TEST(LaneTest, ElementaryFunctionsAreTheCLibrarysWithinAFewUlpsLaneByLane) {
  using T = TypeParam;
  constexpr int N = width<T>;
  // GIVEN seeded arguments over the laws' ranges, and the special values
  std::mt19937_64 rng(24);
  std::uniform_real_distribution<double> wide(-100, 100), unit(-1, 1);
  double worst_sin = 0, worst_cos = 0, worst_atan2 = 0;
  for (int k = 0; k < 20000; ++k) {
    L<T> x, y, z;
    for (int i = 0; i < N; ++i) {
      x.set(i, T(wide(rng)));
      y.set(i, T(unit(rng) * std::pow(10.0, 3 * unit(rng))));
      z.set(i, T(unit(rng) * std::pow(10.0, 3 * unit(rng))));
    }
    // WHEN every function is taken lane-wise
    const SinCos<L<T>> sc = sincos(x);
    const L<T> a = atan2(y, z), r = sqrt(abs(y));
    // THEN each lane is within the bound of the C library's value (elementary.hpp's own bounds, plus one ulp
    // for the single reduction round), and sqrt exactly
    for (int i = 0; i < N; ++i) {
      worst_sin = std::max(worst_sin, ulps<T>(sc.sin[i], std::sin(x[i])) * (std::abs(std::sin(x[i])) > T(1e-3)));
      worst_cos = std::max(worst_cos, ulps<T>(sc.cos[i], std::cos(x[i])) * (std::abs(std::cos(x[i])) > T(1e-3)));
      worst_atan2 = std::max(worst_atan2, ulps<T>(a[i], std::atan2(y[i], z[i])));
      ASSERT_EQ(r[i], std::sqrt(std::abs(y[i])));
    }
  }
  std::printf("worst ulps: sin %.2f cos %.2f atan2 %.2f\n", worst_sin, worst_cos, worst_atan2);
  EXPECT_LE(worst_sin, 3.0);
  EXPECT_LE(worst_cos, 3.0);
  EXPECT_LE(worst_atan2, 3.0);
  // special values: the C library's own, lane by lane
  const T inf = std::numeric_limits<T>::infinity(), nan = std::numeric_limits<T>::quiet_NaN();
  const T ys[] = {T(0), T(-0.0), T(1), T(-1), inf, -inf, nan, T(0)};
  const T xs[] = {T(0), T(-0.0), inf, -inf, T(1), T(-1), T(1), T(-0.0)};
  for (int k = 0; k<8; k += N> 8 ? 8 : N) {
    L<T> y = T(0), x = T(1);
    for (int i = 0; i < N && k + i < 8; ++i) y.set(i, ys[k + i]), x.set(i, xs[k + i]);
    const L<T> a = atan2(y, x);
    const SinCos<L<T>> sc = sincos(y);
    for (int i = 0; i < N && k + i < 8; ++i) {
      const T want = std::atan2(ys[k + i], xs[k + i]);
      EXPECT_TRUE(std::memcmp(&want, &a.v[i], sizeof(T)) == 0 || (std::isnan(want) && std::isnan(a[i]))) << k + i;
      EXPECT_EQ(std::isnan(sc.sin[i]), std::isnan(std::sin(ys[k + i]))) << k + i;
      if (std::isfinite(ys[k + i])) {
        EXPECT_EQ(std::signbit(sc.sin[i]), std::signbit(ys[k + i])) << k + i;
      }
    }
  }
}

TYPED_TEST(LaneTest, SinCosNearAnAngleIsSinCosOfTheAngleWithinAFewUlpsOfOne) {
  using T = TypeParam;
  constexpr int N = width<T>;
  // GIVEN seeded angles a and steps d from them: most within the series' 2^-5, some beyond, some NaN
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> angle(-4, 4), unit(-1, 1);
  double worst = 0;
  int beyond = 0;
  for (int k = 0; k < 20000; ++k) {
    L<T> a, x;
    for (int i = 0; i < N; ++i) {
      const double d = k % 10 == 0 ? 0.2 * unit(rng) : std::ldexp(unit(rng), -5 - int(20 * std::abs(unit(rng))));
      a.set(i, T(angle(rng)));
      x.set(i, T(double(a[i]) + d));
      beyond += std::abs(double(x[i]) - double(a[i])) > std::ldexp(1.0, -5);
    }
    if (k == 7) x.set(N - 1, std::numeric_limits<T>::quiet_NaN());
    // WHEN sin and cos of x are taken from those of a
    const SinCos<L<T>> near = sincos_near(sincos(a), a, x), full = sincos(x);
    // THEN each lane is sincos(x) to a few ulps of 1 (absolute), NaN for NaN
    for (int i = 0; i < N; ++i) {
      if (std::isnan(x[i])) {
        EXPECT_TRUE(std::isnan(near.sin[i]) && std::isnan(near.cos[i]));
        continue;
      }
      const double one_ulp = std::numeric_limits<T>::epsilon();
      worst = std::max(worst, std::abs(double(near.sin[i]) - double(full.sin[i])) / one_ulp);
      worst = std::max(worst, std::abs(double(near.cos[i]) - double(full.cos[i])) / one_ulp);
    }
  }
  std::printf("sincos_near: worst %.2f ulps of 1, %d lanes beyond the series\n", worst, beyond);
  EXPECT_GT(beyond, 1000);
  EXPECT_LE(worst, 2.0);
}

TYPED_TEST(LaneTest, LogIsTheCLibrarysWithinOneUlpLaneByLane) {
  using T = TypeParam;
  constexpr int N = width<T>;
  // GIVEN seeded arguments: Box-Muller's 1 - u of (0, 1], and magnitudes over the whole normal range
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0, 1), exponent(-1000, 1000);
  double worst = 0;
  for (int k = 0; k < 20000; ++k) {
    L<T> x;
    for (int i = 0; i < N; ++i) {
      const double v =
          k % 2 ? 1 - unit(rng) : std::pow(2.0, std::is_same_v<T, double> ? exponent(rng) : exponent(rng) / 8);
      x.set(i, T(v));
    }
    // WHEN the logarithm is taken lane-wise
    const L<T> r = log(x);
    // THEN each lane is within one ulp of the C library's
    for (int i = 0; i < N; ++i) worst = std::max(worst, ulps<T>(r[i], std::log(x[i])));
  }
  std::printf("log: worst %.2f ulps\n", worst);
  EXPECT_LE(worst, 1.0);
  // special values, and the lanes e_log.c's method leaves to the C library: its own values
  const T specials[] = {T(1),
                        T(0),
                        T(-0.0),
                        T(-1),
                        std::numeric_limits<T>::denorm_min(),
                        std::numeric_limits<T>::infinity(),
                        std::numeric_limits<T>::quiet_NaN(),
                        T(2)};
  for (int k = 0; k < 8; k += N) {
    L<T> x = T(1);
    for (int i = 0; i < N && k + i < 8; ++i) x.set(i, specials[k + i]);
    const L<T> r = log(x);
    for (int i = 0; i < N && k + i < 8; ++i) {
      const T want = std::log(specials[k + i]);
      EXPECT_TRUE(r[i] == want || (std::isnan(want) && std::isnan(r[i]))) << specials[k + i];
    }
  }
}

TYPED_TEST(LaneTest, SelectionIsTheScalarTernaryLaneByLane) {
  using T = TypeParam;
  constexpr int N = width<T>;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int k = 0; k < 1000; ++k) {
    L<T> a, b, c;
    for (int i = 0; i < N; ++i) a.set(i, T(u(rng))), b.set(i, T(u(rng))), c.set(i, T(u(rng)));
    const L<T> mn = min(a, b), mx = max(a, b), cl = clamp(c, mn, mx), s = select(a < b, c, a), w = wrap_pi(a * T(5));
    Vec3<L<T>> v(a, b - b, c);
    const Vec3<L<T>> sg = sgn(v);
    L<T> d = a;
    assign_if(c > T(0), d, b);
    for (int i = 0; i < N; ++i) {
      EXPECT_EQ(mn[i], std::min(a[i], b[i]));
      EXPECT_EQ(mx[i], std::max(a[i], b[i]));
      EXPECT_EQ(cl[i], std::clamp(c[i], mn[i], mx[i]));
      EXPECT_EQ(s[i], a[i] < b[i] ? c[i] : a[i]);
      EXPECT_EQ(w[i], wrap_pi(T(a[i] * T(5))));
      EXPECT_EQ(d[i], c[i] > T(0) ? b[i] : a[i]);
      const Vec3<T> want = sgn(Vec3<T>(a[i], T(0), c[i]));
      for (int j = 0; j < 3; ++j) EXPECT_EQ(sg[j][i], want[j]);
    }
  }
}

TYPED_TEST(LaneTest, QuaternionOfARotationIsEigensLaneByLane) {
  using T = TypeParam;
  constexpr int N = width<T>;
  // GIVEN seeded rotations of every angle up to pi about random axes (trace > 0 and each largest diagonal)
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(-1, 1);
  int cases[4] = {};
  for (int trial = 0; trial < 2000; ++trial) {
    Mat3<L<T>> R;
    Mat3<T> r[N];
    for (int i = 0; i < N; ++i) {
      const Vec3<double> axis = Vec3<double>(u(rng), u(rng), u(rng)).normalized();
      const double angle = 3.14159 * (0.5 + 0.5 * u(rng));
      r[i] = Eigen::AngleAxis<double>(angle, axis).toRotationMatrix().cast<T>();
      set_lane(R, i, r[i]);
      const T t = r[i].trace();
      ++cases[t > T(0) ? 0
                       : 1 + int(std::max_element(r[i].diagonal().data(), r[i].diagonal().data() + 3) -
                                 r[i].diagonal().data())];
    }
    const Eigen::Quaternion<L<T>> q = detail::quaternion_of(R);
    // THEN lane i is Eigen's quaternion of rotation i, to the last bit (the same operations)
    for (int i = 0; i < N; ++i) {
      const Eigen::Quaternion<T> want(r[i]);
      for (int a = 0; a < 4; ++a) ASSERT_EQ(q.coeffs()[a][i], want.coeffs()[a]) << trial << " lane " << i << " " << a;
    }
  }
  for (int c : cases) EXPECT_GT(c, 100);  // every one of Eigen's four formulas was taken
}

TYPED_TEST(LaneTest, BbiUpdateFlagsExactlyTheLanesWhoseAppliedAccelerationIsNotFinite) {
  using T = TypeParam;
  constexpr int N = width<T>;
  const ControllerParams<T> c = firmware_preset<T>().controller;
  const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
  // GIVEN N bbi drones whose applied acceleration a_m is NaN, +Inf or -Inf in one component in lanes 1, 2, 3
  // (mod 4) and finite in the others, on the observer's first step (which ignores a_m but checks it, as
  // bio_integral_position_step() always has) and on the next one
  PositionParams<L<T>> bb;
  PositionDerived<L<T>> derived;
  BioIntegralParams<L<T>> prm;
  VehicleParams<L<T>> model;
  Vec3<L<T>> p_W, v_W, a_W;
  const T bad[] = {T(0.5), nan, inf, -inf};
  for (int i = 0; i < N; ++i) {
    set_lane(bb, i, c.position);
    set_lane(derived, i, PositionDerived<T>::of(c.position));
    set_lane(prm, i, c.bio_integral);
    set_lane(model, i, c.model);
    set_lane(p_W, i, Vec3<T>(T(0.3), T(-0.2), T(0.1 * i)));
    set_lane(v_W, i, Vec3<T>(T(0.1), T(0.05 * i), T(-0.2)));
    Vec3<T> a(T(0.5), T(-1), T(0.2));
    a[i % 3] = bad[i % 4];
    set_lane(a_W, i, a);
  }
  const ReferenceSample<L<T>> ref;
  BioIntegralState<L<T>> st;
  for (int step = 0; step < 2; ++step) {
    // WHEN bio_integral_update() steps all lanes at once
    BioIntegralState<L<T>> next;
    BioIntegralOutput<L<T>> obs;
    L<T> residue;
    detail::bio_integral_update(bb, derived, prm, model, st, next, ref, p_W, v_W, a_W, L<T>(T(1e-3)), obs, residue);
    // THEN the residue is NaN in exactly the lanes with a non-finite a_m, and 0 in the others
    for (int i = 0; i < N; ++i) {
      if (i % 4 == 0) {
        EXPECT_EQ(residue[i], T(0)) << "step " << step << " lane " << i;
      } else {
        EXPECT_TRUE(std::isnan(residue[i])) << "step " << step << " lane " << i;
      }
    }
    st = next;
  }
  // and the scalar step rejects such an a_m on its first step too, with its state untouched
  BioIntegralState<T> scalar;
  PositionOutput<T> out;
  BioIntegralOutput<T> obs;
  for (const T x : {nan, inf, -inf}) {
    EXPECT_EQ(bio_integral_position_step(c.position, c.bio_integral, c.model, scalar, ReferenceSample<T>{},
                                         Vec3<T>(T(0.3), T(-0.2), T(0.1)), Vec3<T>(T(0.1), T(0), T(-0.2)),
                                         Vec3<T>(x, T(0), T(0)), T(1e-3), out, obs),
              StepResult::invalid_input);
    EXPECT_FALSE(scalar.primed);
  }
}

/// The pairs the lane tests fly, each as PairOf<Scalar> (a LaneCascade).
template <PositionLaw P, RateLaw R> struct EulerPair { template <typename S> using type = LanePair<S, P, R>; };
template <typename S> using BbFbsmc = LanePair<S, PositionLaw::bio_backstepping, RateLaw::bio_sliding_mode_firmware>;
template <typename S>
using BbiFbsmc = LanePair<S, PositionLaw::bio_backstepping_integral, RateLaw::bio_sliding_mode_firmware>;
template <typename S> using Lee = LaneCascade<GeometricPosition<S>, GeometricAttitude<S>>;
template <typename S>
using CbLee = LaneCascade<Backstepping<S, PositionLaw::conventional_backstepping>, GeometricAttitude<S>>;
template <typename S> using BbiLee = LaneCascade<BioIntegralBackstepping<S>, GeometricAttitude<S>>;
template <typename S> using LeeIndi = LaneCascade<GeometricPosition<S>, Indi<S>>;
template <typename S> using Px4 = LaneCascade<Px4Position<S>, Px4Attitude<S>>;
template <typename S> using Px4Indi = LaneCascade<Px4Position<S>, Indi<S>>;

/// The scalar cascade of the same laws with every loop at the control rate (FixedPair for cb and bb).
template <template <class> class PairOf, typename T>
using ScalarPair = Cascade<typename PairOf<T>::Outer, typename PairOf<T>::Attitude, false>;

template <template <class> class PairOf, typename T>
typename PairOf<T>::Params pair_params(const ControllerParams<T>& c) {
  using Laws = PairOf<T>;
  return {c.model, Laws::Outer::params_of(c), Laws::Attitude::params_of(c)};
}
/// Lane i of a pair's parameters set to a drone's.
template <template <class> class PairOf, typename T, int N>
void set_pair_lane(typename PairOf<Lane<T, N>>::Params& lanes, int i, const typename PairOf<T>::Params& d) {
  set_lane(lanes.model, i, d.model);
  set_lane(lanes.outer, i, d.outer);
  set_lane(lanes.attitude, i, d.attitude);
}

/// 3 s of the pair at 1 kHz on the helix against a constant force, as the scalar cascade and as
/// LaneCascade<T>, the plant by rk4_step: the rotor speeds and the disturbance estimate at every step.
template <template <class> class PairOf, typename T> void expect_lane_pair_is_the_scalar_pair() {
  const Preset<T> preset = firmware_preset<T>();
  ScalarPair<PairOf, T> fixed(preset.controller);
  PairOf<T> lane;
  lane.set_params(pair_params<PairOf, T>(preset.controller));
  const Helix<T> helix;
  const RotorAllocation<T> plant_mixer = RotorAllocation<T>::make(preset.vehicle);
  PlantState<T> x;
  x.p_W = {T(0.5), T(7), T(-8)};
  const T h = T(1) / T(1000);
  const char* name = controller_name(kind_of<ScalarPair<PairOf, T>>());
  for (int k = 0; k < 3000; ++k) {
    const ReferenceSample<T> ref = helix.sample(T(k) * h);
    ASSERT_EQ(fixed.update(ref, x, h), StepResult::ok) << name << " step " << k;
    ASSERT_TRUE(lane.update(ref, x, h)) << name << " step " << k;
    // THEN the rotor speeds, bbi's estimate and the SO(3) command agree to the last bit at every step
    ASSERT_EQ(std::memcmp(fixed.output().mixer.rotor_speed_radps.data(), lane.output().mixer.rotor_speed_radps.data(),
                          4 * sizeof(T)),
              0)
        << name << " step " << k;
    ASSERT_EQ(std::memcmp(fixed.output().d_hat_W.data(), lane.output().d_hat_W.data(), 3 * sizeof(T)), 0) << k;
    ASSERT_EQ(std::memcmp(fixed.output().attitude_c_R.data(), lane.output().attitude_c_R.data(), 9 * sizeof(T)), 0)
        << name << " step " << k;
    PlantInput<T> u;
    u.rotor_speed_radps = fixed.output().mixer.rotor_speed_radps;
    u.dv_W = {T(0.05), T(-0.03), T(0.02)};
    x = rk4_step(preset.vehicle, plant_mixer, x, u, h);
  }
  if constexpr (PairOf<T>::Outer::estimates_disturbance) {
    // and the observer has estimated the force (the plant is the model here): it is not a zero
    EXPECT_GT(lane.output().d_hat_W.norm(), T(0.1) * T(0.06) / preset.vehicle.mass_kg);
  }
  if constexpr (PairOf<T>::Attitude::on_so3) {
    // and the command on SO(3) is a rotation away from the identity (the helix turns it)
    EXPECT_GT((lane.output().attitude_c_R - Mat3<T>::Identity()).norm(), T(0.01));
  }
}

TYPED_TEST(LaneTest, LanePairIsTheScalarPairBitForBitForAScalar) {
  using T = TypeParam;
  // GIVEN bb-fbsmc and bbi with each of [P]'s rate laws at 1 kHz on the helix, the plant by rk4_step
  expect_lane_pair_is_the_scalar_pair<BbFbsmc, T>();
  constexpr PositionLaw bbi = PositionLaw::bio_backstepping_integral;
  expect_lane_pair_is_the_scalar_pair<EulerPair<bbi, RateLaw::sliding_mode_sign>::type, T>();
  expect_lane_pair_is_the_scalar_pair<EulerPair<bbi, RateLaw::sliding_mode_saturation>::type, T>();
  expect_lane_pair_is_the_scalar_pair<EulerPair<bbi, RateLaw::bio_sliding_mode>::type, T>();
  expect_lane_pair_is_the_scalar_pair<BbiFbsmc, T>();
  // AND lee's laws, [P]'s and bbi's outer laws with lee's attitude law, and INDI (the pairs on SO(3))
  expect_lane_pair_is_the_scalar_pair<Lee, T>();
  expect_lane_pair_is_the_scalar_pair<CbLee, T>();
  expect_lane_pair_is_the_scalar_pair<BbiLee, T>();
  expect_lane_pair_is_the_scalar_pair<LeeIndi, T>();
  // AND PX4's laws (quaternions, the PIDs' limits and anti-windup)
  expect_lane_pair_is_the_scalar_pair<Px4, T>();
  expect_lane_pair_is_the_scalar_pair<Px4Indi, T>();
}

/// N flights of bb-fbsmc (or bbi-fbsmc) on the helix, each with its own vehicle, gains, start and
/// disturbance: lane i against the same flight with Scalar = T. Returns the largest position difference
/// over the flight [m].
template <template <class> class PairOf, typename T>
double lane_against_scalar(int steps, bool saturate, int* saturated_steps = nullptr) {
  constexpr int N = width<T>;
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(-1, 1);
  PairOf<L<T>> lanes;
  typename PairOf<L<T>>::Params lp;
  VehicleParams<L<T>> plant_l;
  PlantState<L<T>> x_l;
  Vec3<L<T>> dv_l;
  Helix<L<T>> helix_l;
  PairOf<T> scalar[N];
  VehicleParams<T> plant[N];
  PlantState<T> x[N];
  Vec3<T> dv[N];
  Helix<T> helix[N];
  for (int i = 0; i < N; ++i) {
    Preset<T> p = firmware_preset<T>();
    p.vehicle.mass_kg *= T(1 + 0.2 * u(rng));
    p.vehicle.inertia_kgm2 *= T(1 + 0.2 * u(rng));
    p.controller.position.k_P *= T(1 + 0.2 * u(rng));
    p.controller.rate.fbsmc.rate_gain *= T(1 + 0.2 * u(rng));
    p.controller.bio_integral.observer_rate_radps *= T(1 + 0.2 * u(rng));
    p.controller.geometric_position.k_x *= T(1 + 0.2 * u(rng));
    p.controller.geometric_attitude.k_R *= T(1 + 0.2 * u(rng));
    p.controller.indi.k_rate *= T(1 + 0.2 * u(rng));
    p.controller.px4_position.k_v_p *= T(1 + 0.2 * u(rng));
    p.controller.px4_rate.k_p *= T(1 + 0.2 * u(rng));
    x[i].p_W = {T(u(rng)), T(8 + u(rng)), T(-8 + u(rng))};
    x[i].euler = {T(0.1 * u(rng)), T(0.1 * u(rng)), T(0.3 * u(rng))};
    dv[i] = {T(0.05 * u(rng)), T(0.05 * u(rng)), T(0)};
    if (saturate && i % 2 == 0) {  // tumbling at the start: the rotor limits
      x[i].euler = {T(1), T(-0.8), T(0.5)};
      x[i].w_B = {T(20), T(-20), T(8)};
    }
    helix[i].radius_m = T(8 + u(rng));
    plant[i] = p.vehicle;
    const typename PairOf<T>::Params sp = pair_params<PairOf, T>(p.controller);
    scalar[i].set_params(sp);
    set_pair_lane<PairOf, T, N>(lp, i, sp);
    set_lane(plant_l, i, plant[i]);
    set_lane(x_l, i, x[i]);
    set_lane(dv_l, i, dv[i]);
    set_lane(helix_l, i, helix[i]);
  }
  lanes.set_params(lp);
  const RotorAllocation<L<T>> mixer_l = RotorAllocation<L<T>>::make(plant_l);
  const T h = T(1) / T(1000);
  double worst = 0;
  for (int k = 0; k < steps; ++k) {
    const T t = T(k) * h;
    const auto ok = lanes.update(helix_l.sample(L<T>(t)), x_l, L<T>(h));
    EXPECT_TRUE(all(ok));
    PlantInput<L<T>> in;
    in.rotor_speed_radps = lanes.output().mixer.rotor_speed_radps;
    in.dv_W = dv_l;
    x_l = rk4_step(plant_l, mixer_l, x_l, in, L<T>(h));
    if (saturated_steps != nullptr) *saturated_steps += any(lanes.output().mixer.saturation.any());
    for (int i = 0; i < N; ++i) {
      EXPECT_EQ(scalar[i].update(helix[i].sample(t), x[i], h), true);
      PlantInput<T> si;
      si.rotor_speed_radps = scalar[i].output().mixer.rotor_speed_radps;
      si.dv_W = dv[i];
      x[i] = rk4_step(plant[i], RotorAllocation<T>::make(plant[i]), x[i], si, h);
      worst = std::max(worst, double((get_lane(x_l.p_W, i) - x[i].p_W).norm()));
    }
  }
  return worst;
}

TYPED_TEST(LaneTest, ALaneOfNDronesFliesAsNScalarFlights) {
  using T = TypeParam;
  // GIVEN 10 s of N different converging flights of bb-fbsmc, and the same with half of them tumbling at the
  // start (the rotor limits, the mixer's lane-by-lane path)
  // THEN every drone's position stays within the bound of its scalar flight: the lanes differ from the
  // scalar code by rounding only (own sin/cos/atan2 against the C library's in double, the longest phi1
  // series, Eigen's summation order in the lane mixer's wrench)
  const double bound = std::is_same_v<T, double> ? 1e-12 : 1e-4;
  int saturated_steps = 0;
  const double converging = lane_against_scalar<BbFbsmc, T>(10000, false),
               limited = lane_against_scalar<BbFbsmc, T>(3000, true, &saturated_steps);
  EXPECT_GT(saturated_steps, 10);  // the mixer's lane-by-lane path was flown
  std::printf("largest |p_lane - p_scalar|: converging %.3g m, limited %.3g m (bound %.3g m), %d steps saturated\n",
              converging, limited, bound, saturated_steps);
  EXPECT_LE(converging, bound);
  EXPECT_LE(limited, bound);
}

TYPED_TEST(LaneTest, ALaneOfNBbiDronesFliesAsNScalarFlights) {
  using T = TypeParam;
  // GIVEN the same flights of bbi-fbsmc (each drone with its own observer rate), converging and tumbling
  // THEN every drone's position stays within the same bound of its scalar flight
  const double bound = std::is_same_v<T, double> ? 1e-12 : 1e-4;
  int saturated_steps = 0;
  const double converging = lane_against_scalar<BbiFbsmc, T>(10000, false),
               limited = lane_against_scalar<BbiFbsmc, T>(3000, true, &saturated_steps);
  EXPECT_GT(saturated_steps, 10);
  std::printf(
      "bbi: largest |p_lane - p_scalar|: converging %.3g m, limited %.3g m (bound %.3g m), %d steps saturated\n",
      converging, limited, bound, saturated_steps);
  EXPECT_LE(converging, bound);
  EXPECT_LE(limited, bound);
}

/// The flights of lane_against_scalar for pair PairOf: converging (10 s) and half of them tumbling (3 s).
template <template <class> class PairOf, typename T>
void expect_lanes_fly_as_scalar_flights(const char* name, bool tumbling = true) {
  const double bound = std::is_same_v<T, double> ? 1e-12 : 1e-4;
  int saturated_steps = 0;
  const double converging = lane_against_scalar<PairOf, T>(10000, false),
               limited = tumbling ? lane_against_scalar<PairOf, T>(3000, true, &saturated_steps) : 0.0;
  if (tumbling) {
    EXPECT_GT(saturated_steps, 10) << name;
  }
  std::printf("%s: largest |p_lane - p_scalar|: converging %.3g m, limited %.3g m (bound %.3g m), %d steps saturated\n",
              name, converging, limited, bound, saturated_steps);
  EXPECT_LE(converging, bound) << name;
  EXPECT_LE(limited, bound) << name;
}

TYPED_TEST(LaneTest, ALaneOfNDronesOnSo3FliesAsNScalarFlights) {
  using T = TypeParam;
  // GIVEN the same flights of lee, cb-lee, bbi-lee, lee-indi, px4 and px4-indi (each drone with its own gains
  // of lee's, INDI's and PX4's laws), converging and tumbling: the thrust-vector limits, PX4's velocity and
  // rate limits and its integrators' bounds in some lanes and not in others
  // THEN every drone's position stays within the same bound of its scalar flight
  expect_lanes_fly_as_scalar_flights<Lee, T>("lee");
  expect_lanes_fly_as_scalar_flights<CbLee, T>("cb-lee");
  expect_lanes_fly_as_scalar_flights<BbiLee, T>("bbi-lee");
  expect_lanes_fly_as_scalar_flights<LeeIndi, T>("lee-indi");
  // px4 tumbling: not a bound of rounding. At its third step one drone's command sits where mix() is not
  // continuous (roll/pitch scaled, no yaw fraction fits by rounding, the collective moved to the nearest
  // candidate): thrusts one ulp apart give rotor speeds up to 137 rad/s apart, in the scalar mix() itself.
  expect_lanes_fly_as_scalar_flights<Px4, T>("px4", false);
  expect_lanes_fly_as_scalar_flights<Px4Indi, T>("px4-indi");
}

}  // namespace
