// elementary.hpp: bioquad's inline sin/cos, atan2 and phi1 (docs/paper-notes.md, C19) against a reference
// of higher precision (long double for double, double for float), in ulps of the exact result, over the
// ranges the library uses and past the fallback boundaries; identities; signed zeros, Inf and NaN.
#include <gtest/gtest.h>

#include "scalars.hpp"

#include <bioquad/elementary.hpp>
#include <bioquad/types.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <type_traits>

namespace {

namespace el = bioquad::elementary;

/// The reference: long double for double, double for float (libm's double is good to 2^-52 relative,
/// 2^-29 of a float ulp).
template <typename S> using Ref = std::conditional_t<std::is_same_v<S, float>, double, long double>;

template <typename S> Ref<S> ref_sin(Ref<S> x) { return std::sin(x); }
template <typename S> Ref<S> ref_cos(Ref<S> x) { return std::cos(x); }
template <typename S> Ref<S> ref_atan2(Ref<S> y, Ref<S> x) { return std::atan2(y, x); }
template <typename S> Ref<S> ref_phi1(Ref<S> z) { return z == 0 ? Ref<S>(1) : std::expm1(z) / z; }

/// |got - exact| in units of the last place of S at the exact value (the spacing of S at |exact|; the
/// smallest subnormal at zero).
template <typename S> double ulps(S got, Ref<S> exact) {
  const S e = static_cast<S>(std::abs(exact));
  const Ref<S> ulp = e < std::numeric_limits<S>::min()
                         ? Ref<S>(std::numeric_limits<S>::denorm_min())
                         : std::ldexp(Ref<S>(1), std::ilogb(e) - std::numeric_limits<S>::digits + 1);
  return static_cast<double>(std::abs(static_cast<Ref<S>>(got) - exact) / ulp);
}

/// Bit-for-bit equality that also holds for NaN and tells -0 from +0.
template <typename S> bool same(S a, S b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return a == b && std::signbit(a) == std::signbit(b);
}

template <typename S> struct Limits;
template <> struct Limits<double> {
  static constexpr double reduction_limit = 0x1.921fb4p+20;  // elementary.hpp's medium_limit
  static constexpr double sincos_ulps = 1.0, atan2_ulps = 2.0, phi1_ulps = 1.0, near_zero_ulps = 1.0;
};
template <> struct Limits<float> {
  static constexpr float reduction_limit = 8192.0f;
  static constexpr double sincos_ulps = 2.0, atan2_ulps = 2.5, phi1_ulps = 1.0, near_zero_ulps = 1.0;
};

/// The measured figure, printed for docs/paper-notes.md C19 (the assertion is the bound).
template <typename S> void report(const char* what, double worst) {
  std::printf("measured %-6s %-40s %.3f\n", std::is_same_v<S, float> ? "float" : "double", what, worst);
}

template <typename S> class ElementaryTest : public ::testing::Test {};
using Scalars = bioquad::test::Scalars;
TYPED_TEST_SUITE(ElementaryTest, Scalars);

/// Largest ulp error of sin and cos over n uniform samples of [lo, hi].
template <typename S> std::pair<double, double> sincos_error(S lo, S hi, int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(static_cast<double>(lo), static_cast<double>(hi));
  double es = 0, ec = 0;
  for (int i = 0; i < n; ++i) {
    const S x = static_cast<S>(d(rng));
    const bioquad::SinCos<S> r = el::sincos(x);
    es = std::max(es, ulps(r.sin, ref_sin<S>(x)));
    ec = std::max(ec, ulps(r.cos, ref_cos<S>(x)));
  }
  return {es, ec};
}

TYPED_TEST(ElementaryTest, SinCosWithinUlpBoundOverTheLibrarysRange) {
  using S = TypeParam;
  // GIVEN seeded uniform samples on the kernel's interval (no reduction), on the angles a controller and
  // the plant see (|x| <= 4, Euler angles and yaw), on the helix phase w t of a long flight (|x| <= 100)
  // THEN sin and cos are within the documented ulp bound of the exact value.
  for (const auto& [lo, hi, seed] :
       {std::tuple<S, S, unsigned>{S(-0.785), S(0.785), 1u}, {S(-4), S(4), 2u}, {S(-100), S(100), 3u}}) {
    const auto [es, ec] = sincos_error<S>(lo, hi, 100000, seed);
    report<S>(hi < S(1) ? "sin ulps |x| <= pi/4" : hi < S(10) ? "sin ulps |x| <= 4" : "sin ulps |x| <= 100", es);
    report<S>(hi < S(1) ? "cos ulps |x| <= pi/4" : hi < S(10) ? "cos ulps |x| <= 4" : "cos ulps |x| <= 100", ec);
    EXPECT_LE(es, Limits<S>::sincos_ulps) << "sin on [" << lo << ", " << hi << "]";
    EXPECT_LE(ec, Limits<S>::sincos_ulps) << "cos on [" << lo << ", " << hi << "]";
  }
}

TYPED_TEST(ElementaryTest, SinCosAccurateUpToTheReductionLimitAndLibmBeyond) {
  using S = TypeParam;
  const S lim = Limits<S>::reduction_limit;
  // GIVEN |x| up to the limit of the exact reduction THEN the error stays within 1e-3 of the value's
  // scale (ulps of 1): far from the origin the zeros of sin and cos are where the reduced argument loses
  // relative, not absolute, precision (a float near 8000 is itself 2^-11 wide).
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> d(-static_cast<double>(lim), static_cast<double>(lim));
  double worst = 0;
  for (int i = 0; i < 100000; ++i) {
    const S x = static_cast<S>(d(rng));
    const bioquad::SinCos<S> r = el::sincos(x);
    const Ref<S> eps = std::numeric_limits<S>::epsilon();
    worst = std::max({worst, static_cast<double>(std::abs(r.sin - ref_sin<S>(x)) / eps),
                      static_cast<double>(std::abs(r.cos - ref_cos<S>(x)) / eps)});
  }
  report<S>("sin/cos error / epsilon up to the limit", worst);
  EXPECT_LE(worst, 1.0) << "largest error in units of epsilon";
  // AND beyond the limit (and at it from above) the result is std::'s own, bit for bit
  for (S x : {std::nextafter(lim, S(2) * lim), S(2) * lim, S(1e7), S(-3e9), std::numeric_limits<S>::max()}) {
    EXPECT_TRUE(same(el::sincos(x).sin, static_cast<S>(std::sin(x)))) << x;
    EXPECT_TRUE(same(el::sincos(x).cos, static_cast<S>(std::cos(x)))) << x;
  }
}

TYPED_TEST(ElementaryTest, SinCosNearMultiplesOfHalfPi) {
  using S = TypeParam;
  // GIVEN the S nearest to k pi/2 (and its neighbours), where x - n pi/2 cancels to a few bits: the reduction's
  // second and third rounds (double) and the three-part constant (float) THEN the one of sin and cos that is
  // near zero is right to the bound in ulps of itself up to |x| = 100 (k <= 63), its absolute error stays
  // below 2^-32 up to k = 4000, and the other one is within the bound.
  double worst_small = 0, worst_large = 0, worst_abs = 0;
  for (int k = 1; k <= 4000; ++k) {
    const S x0 = static_cast<S>(static_cast<Ref<S>>(k) * std::acos(Ref<S>(-1)) / 2);
    for (S x : {x0, std::nextafter(x0, S(0)), std::nextafter(x0, S(1e9)), S(-x0)}) {
      const bioquad::SinCos<S> r = el::sincos(x);
      const double es = ulps(r.sin, ref_sin<S>(x)), ec = ulps(r.cos, ref_cos<S>(x));
      if (k <= 63) worst_small = std::max(worst_small, k % 2 == 0 ? es : ec);
      worst_abs = std::max(worst_abs, static_cast<double>(k % 2 == 0 ? std::abs(r.sin - ref_sin<S>(x))
                                                                     : std::abs(r.cos - ref_cos<S>(x))));
      worst_large = std::max(worst_large, k % 2 == 0 ? ec : es);
    }
  }
  report<S>("sin/cos ulps, the zero one at k pi/2, k <= 63", worst_small);
  report<S>("sin/cos abs. error x 2^30, the zero one, k <= 4000", std::ldexp(worst_abs, 30));
  report<S>("sin/cos ulps, the other one at k pi/2", worst_large);
  EXPECT_LE(worst_small, Limits<S>::near_zero_ulps);
  EXPECT_LE(worst_abs, std::ldexp(1.0, -32));
  EXPECT_LE(worst_large, Limits<S>::sincos_ulps);
}

TYPED_TEST(ElementaryTest, SinCosIdentitiesAndSymmetry) {
  using S = TypeParam;
  const S eps = std::numeric_limits<S>::epsilon();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> d(-50.0, 50.0);
  for (int i = 0; i < 20000; ++i) {
    const S x = static_cast<S>(d(rng));
    const bioquad::SinCos<S> p = el::sincos(x), m = el::sincos(-x);
    // sin^2 + cos^2 = 1 to rounding
    EXPECT_LE(std::abs(p.sin * p.sin + p.cos * p.cos - S(1)), S(4) * eps) << x;
    // sin odd and cos even, exactly (the reduction and the kernels are symmetric in x)
    EXPECT_TRUE(same(m.sin, S(-p.sin))) << x;
    EXPECT_TRUE(same(m.cos, p.cos)) << x;
  }
  // the quadrants: sin and cos at the multiples of pi/2 have the right signs and magnitudes
  const S half_pi = bioquad::pi<S>() / S(2);
  const S expect_sin[4] = {0, 1, 0, -1}, expect_cos[4] = {1, 0, -1, 0};
  for (int k = -8; k <= 8; ++k) {
    const bioquad::SinCos<S> r = el::sincos(S(k) * half_pi);
    const int q = ((k % 4) + 4) % 4;
    EXPECT_NEAR(r.sin, expect_sin[q], S(16) * eps * S(1 + std::abs(k))) << k;
    EXPECT_NEAR(r.cos, expect_cos[q], S(16) * eps * S(1 + std::abs(k))) << k;
  }
}

TYPED_TEST(ElementaryTest, SinCosSpecialValues) {
  using S = TypeParam;
  constexpr S inf = std::numeric_limits<S>::infinity(), nan = std::numeric_limits<S>::quiet_NaN();
  // signed zero and the smallest numbers: sin x = x, cos x = 1
  for (S x : {S(0), S(-0.0), std::numeric_limits<S>::denorm_min(), -std::numeric_limits<S>::min(), S(1e-30)}) {
    EXPECT_TRUE(same(el::sincos(x).sin, x)) << x;
    EXPECT_EQ(el::sincos(x).cos, S(1)) << x;
  }
  // Inf and NaN give NaN, as std::sin and std::cos
  for (S x : {inf, -inf, nan}) {
    EXPECT_TRUE(std::isnan(el::sincos(x).sin)) << x;
    EXPECT_TRUE(std::isnan(el::sincos(x).cos)) << x;
  }
}

TYPED_TEST(ElementaryTest, SqrtIsTheCorrectlyRoundedSquareRootBitForBit) {
  using S = TypeParam;
  // GIVEN squares, sums of squares and arbitrary magnitudes (seeded), and the special values
  // THEN elementary::sqrt is std::sqrt bit for bit (on the firmware a VSQRT.F32; IEEE 754 rounds both
  // correctly), and x*x back: sqrt(x*x) = |x| for every x whose square is exact in range
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> exponent(-60.0, 60.0), mantissa(1.0, 2.0);
  for (int i = 0; i < 200000; ++i) {
    const S x = S(mantissa(rng) * std::exp2(exponent(rng)));
    ASSERT_TRUE(same(el::sqrt(x), std::sqrt(x))) << x;
    const S y = S(mantissa(rng) * std::exp2(exponent(rng) / 4));
    ASSERT_TRUE(same(el::sqrt(x * x + y * y), std::sqrt(x * x + y * y))) << x << " " << y;
  }
  for (S x : {S(1), S(2), S(3), S(0.5), S(700)}) EXPECT_EQ(el::sqrt(x * x), x);
  constexpr S inf = std::numeric_limits<S>::infinity(), nan = std::numeric_limits<S>::quiet_NaN();
  for (S x : {S(0), S(-0.0), std::numeric_limits<S>::denorm_min(), std::numeric_limits<S>::min(),
              std::numeric_limits<S>::max(), inf, nan})
    EXPECT_TRUE(same(el::sqrt(x), std::sqrt(x))) << x;
  EXPECT_TRUE(std::isnan(el::sqrt(S(-1))));  // NaN as std::sqrt (errno aside)
}

TYPED_TEST(ElementaryTest, Atan2WithinUlpBound) {
  using S = TypeParam;
  // GIVEN (y, x) with uniform direction and magnitudes over many decades, and the ratios about the
  // branch points tan(pi/8), 1 and tan(3pi/8) of the reduction THEN atan2 is within the documented bound.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(-3.2, 3.2), decade(-6.0, 6.0), near(-1e-3, 1e-3);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const double a = angle(rng), r = std::pow(10.0, decade(rng));
    const S y = static_cast<S>(r * std::sin(a)), x = static_cast<S>(r * std::cos(a));
    worst = std::max(worst, ulps(el::atan2(y, x), ref_atan2<S>(y, x)));
  }
  for (double t : {0.41421356237309503, 1.0, 2.414213562373095}) {
    for (int i = 0; i < 20000; ++i) {
      const double ratio = t * (1 + near(rng));
      for (const auto& [sy, sx] : {std::pair{1.0, 1.0}, {1.0, -1.0}, {-1.0, 1.0}, {-1.0, -1.0}}) {
        const S y = static_cast<S>(sy * ratio), x = static_cast<S>(sx);
        worst = std::max(worst, ulps(el::atan2(y, x), ref_atan2<S>(y, x)));
      }
    }
  }
  report<S>("atan2 ulps", worst);
  EXPECT_LE(worst, Limits<S>::atan2_ulps);
  // AND a small tilt, the controller's common case (atan2(b_x, f_z) with f_z near g)
  double small = 0;
  std::uniform_real_distribution<double> bx(-3.0, 3.0);
  for (int i = 0; i < 20000; ++i) {
    const S y = static_cast<S>(bx(rng)), x = S(9.81);
    small = std::max(small, ulps(el::atan2(y, x), ref_atan2<S>(y, x)));
  }
  report<S>("atan2 ulps, small tilt", small);
  EXPECT_LE(small, Limits<S>::atan2_ulps);
}

TYPED_TEST(ElementaryTest, Atan2NearTheBaseAnglesIsCorrectlyRounded) {
  using S = TypeParam;
  // GIVEN directions within a small delta of pi/4, pi/2, 3pi/4 and pi (either sign of y), where the result
  // is the base angle's hi + lo plus a small atan(u) THEN it is correctly rounded (within half an ulp and
  // the little that atan(u)'s own rounding adds): the lo parts of the base angles are right, sign included.
  const Ref<S> pi_l = std::acos(Ref<S>(-1));
  const double delta = std::is_same_v<S, float> ? 0x1p-14 : 0x1p-24;
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> d(-delta, delta);
  double worst = 0;
  for (int k = 1; k <= 4; ++k) {
    for (int i = 0; i < 4000; ++i) {
      const Ref<S> a = Ref<S>(k) * pi_l / 4 + Ref<S>(d(rng));
      const S y = static_cast<S>((i % 2 == 0 ? 1 : -1) * std::sin(a)), x = static_cast<S>(std::cos(a));
      worst = std::max(worst, ulps(el::atan2(y, x), ref_atan2<S>(y, x)));
    }
  }
  report<S>("atan2 ulps near k pi/4", worst);
  EXPECT_LE(worst, 0.501);
}

TYPED_TEST(ElementaryTest, Atan2QuadrantsSignedZerosInfinitiesAndNaN) {
  using S = TypeParam;
  constexpr S inf = std::numeric_limits<S>::infinity(), nan = std::numeric_limits<S>::quiet_NaN();
  const S big = std::numeric_limits<S>::max(), tiny = std::numeric_limits<S>::denorm_min();
  // C99 Annex F: every special case std::atan2 has, bit for bit (these results are exact angles rounded)
  const S values[] = {S(0), S(-0.0), S(1), S(-1), S(2.5), S(-0.3), inf, -inf, big, -big, tiny, -tiny};
  for (S y : values) {
    for (S x : values) {
      const S got = el::atan2(y, x), want = std::atan2(y, x);
      if (y == S(0) || x == S(0) || std::isinf(y) || std::isinf(x) || y == x || y == -x) {
        EXPECT_TRUE(same(got, want)) << "atan2(" << y << ", " << x << ") = " << got << ", libm " << want;
      } else {
        EXPECT_LE(ulps(got, ref_atan2<S>(y, x)), Limits<S>::atan2_ulps) << "atan2(" << y << ", " << x << ")";
      }
    }
  }
  // the sign of the result is the sign of y; |result| > pi/2 exactly when x < 0
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> d(-10.0, 10.0);
  for (int i = 0; i < 10000; ++i) {
    const S y = static_cast<S>(d(rng)), x = static_cast<S>(d(rng));
    const S a = el::atan2(y, x);
    EXPECT_EQ(std::signbit(a), std::signbit(y));
    EXPECT_EQ(std::abs(a) > bioquad::pi<S>() / S(2), x < S(0)) << y << " " << x;
  }
  // NaN in either argument
  for (S v : {S(0), S(1), S(-1), inf, -inf}) {
    EXPECT_TRUE(std::isnan(el::atan2(nan, v)));
    EXPECT_TRUE(std::isnan(el::atan2(v, nan)));
  }
  EXPECT_TRUE(std::isnan(el::atan2(nan, nan)));
}

TYPED_TEST(ElementaryTest, Phi1WithinUlpBoundAndLibmBeyondTheSeries) {
  using S = TypeParam;
  // GIVEN z on both sides of each series tier (2^-10, 1/64, 1/4), log-uniform in |z|, both signs
  // THEN phi1(z) = (exp(z) - 1) / z within the bound, and phi1(0) = 1 exactly.
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> log_z(-14.0, std::log(0.25)), sign(-1.0, 1.0);
  double worst = 0;
  for (int i = 0; i < 100000; ++i) {
    const S z = static_cast<S>(std::copysign(std::exp(log_z(rng)), sign(rng)));
    worst = std::max(worst, ulps(el::phi1(z), ref_phi1<S>(z)));
  }
  for (double edge : {1.0 / 1024, 1.0 / 64, 0.25}) {
    for (S z : {static_cast<S>(edge), static_cast<S>(-edge), std::nextafter(static_cast<S>(edge), S(0))}) {
      worst = std::max(worst, ulps(el::phi1(z), ref_phi1<S>(z)));
    }
  }
  report<S>("phi1 ulps |z| <= 1/4", worst);
  EXPECT_LE(worst, Limits<S>::phi1_ulps);
  EXPECT_EQ(el::phi1(S(0)), S(1));
  EXPECT_EQ(el::phi1(S(-0.0)), S(1));
  // beyond the series: expm1(z) / z itself
  for (S z : {std::nextafter(S(0.25), S(1)), S(-0.3), S(2), S(-40)}) EXPECT_EQ(el::phi1(z), std::expm1(z) / z) << z;
  EXPECT_TRUE(std::isnan(el::phi1(std::numeric_limits<S>::quiet_NaN())));
  // 1 - exp(-x) = x phi1(-x) and exp(-x) = 1 - x phi1(-x), within an ulp more for the product; libm beyond
  double worst_1m = 0, worst_e = 0;
  for (int i = 0; i < 20000; ++i) {
    const S x = static_cast<S>(std::copysign(std::exp(log_z(rng)), sign(rng)));
    worst_1m = std::max(worst_1m, ulps(el::one_minus_exp_neg(x), -std::expm1(-static_cast<Ref<S>>(x))));
    worst_e = std::max(worst_e, ulps(el::exp_neg(x), std::exp(-static_cast<Ref<S>>(x))));
  }
  report<S>("1 - exp(-x) ulps |x| <= 1/4", worst_1m);
  report<S>("exp(-x) ulps |x| <= 1/4", worst_e);
  EXPECT_LE(worst_1m, Limits<S>::phi1_ulps + 1);
  EXPECT_LE(worst_e, Limits<S>::phi1_ulps + 1);
  for (S x : {S(0.3), S(-2), S(7)}) {
    EXPECT_EQ(el::one_minus_exp_neg(x), -std::expm1(-x)) << x;
    EXPECT_EQ(el::exp_neg(x), std::exp(-x)) << x;
  }
  EXPECT_EQ(el::phi1(-std::numeric_limits<S>::infinity()), S(0));
}

}  // namespace
