// elementary::chosen (docs/paper-notes.md C19): what the library's call sites get. float: bioquad's own
// functions always; double: the C library's, unless the build defines BIOQUAD_ELEMENTARY_DOUBLE=1 (the CMake
// option BIOQUAD_ELEMENTARY_DOUBLE). Built twice (tests/CMakeLists.txt): test_elementary_choice with the
// build's setting, test_elementary_choice_own with the define set, each told what to expect by
// BIOQUAD_TEST_EXPECT_OWN_DOUBLE. A flipped default, or an option that does not reach the compiler, fails.
#include <gtest/gtest.h>

#include <bioquad/elementary.hpp>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#ifndef BIOQUAD_TEST_EXPECT_OWN_DOUBLE
#error "BIOQUAD_TEST_EXPECT_OWN_DOUBLE must be set by tests/CMakeLists.txt"
#endif

namespace {

namespace el = bioquad::elementary;
constexpr bool expect_own = BIOQUAD_TEST_EXPECT_OWN_DOUBLE != 0;

template <typename S> bool same_bits(S a, S b) { return std::memcmp(&a, &b, sizeof(S)) == 0; }

/// Arguments over the ranges the call sites see (angles, tilt-map components, shunting exponents).
template <typename S> std::vector<S> samples(S lo, S hi, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d{static_cast<double>(lo), static_cast<double>(hi)};
  std::vector<S> v(4000);
  for (S& x : v) x = S(d(rng));
  return v;
}

TEST(ElementaryChoice, UseOwnFollowsTheBuildSetting) {
  EXPECT_TRUE(el::use_own<float>);
  EXPECT_EQ(el::use_own<double>, expect_own);
}

/// chosen:: gives, bit for bit, bioquad's own function where use_own and the C library's expression
/// otherwise; and the two differ on some of the arguments, so the test tells them apart.
template <typename S, typename Chosen, typename Own, typename Libm>
void check(const std::vector<S>& xs, bool own, Chosen chosen, Own mine, Libm libm, const char* what) {
  int differ = 0;
  for (S x : xs) {
    const S o = mine(x), l = libm(x), c = chosen(x);
    differ += !same_bits(o, l);
    ASSERT_TRUE(same_bits(c, own ? o : l)) << what << "(" << x << "): chosen " << c << ", own " << o << ", libm " << l;
  }
  EXPECT_GT(differ, 0) << what << ": own and libm agree everywhere here, the test cannot tell them apart";
}

template <typename S> void check_all(bool own) {
  const auto angles = samples<S>(S(-4), S(4), 1), small = samples<S>(S(0), S(0.25), 2);
  check(
      angles, own, [](S x) { return el::chosen::sincos(x).sin; }, [](S x) { return el::sincos(x).sin; },
      [](S x) { return S(std::sin(x)); }, "sin");
  check(
      angles, own, [](S x) { return el::chosen::sincos(x).cos; }, [](S x) { return el::sincos(x).cos; },
      [](S x) { return S(std::cos(x)); }, "cos");
  check(
      angles, own, [](S x) { return el::chosen::atan2(x, S(0.7)); }, [](S x) { return el::atan2(x, S(0.7)); },
      [](S x) { return S(std::atan2(x, S(0.7))); }, "atan2");
  check(
      small, own, [](S x) { return el::chosen::one_minus_exp_neg(x); }, [](S x) { return el::one_minus_exp_neg(x); },
      [](S x) { return S(-std::expm1(-x)); }, "one_minus_exp_neg");
  check(
      small, own, [](S x) { return el::chosen::exp_neg(x); }, [](S x) { return el::exp_neg(x); },
      [](S x) { return S(std::exp(-x)); }, "exp_neg");
}

TEST(ElementaryChoice, FloatCallSitesUseBioquadsOwn) { check_all<float>(true); }
TEST(ElementaryChoice, DoubleCallSitesFollowTheBuildSetting) { check_all<double>(expect_own); }

}  // namespace
