#pragma once
// Shared by the hand-computed checks (test_hand_filters.cpp, test_hand_rate.cpp, test_hand_computed.cpp):
// a typed fixture over float and double with a tolerance for comparing with a hand computation in the same
// precision, and [P] Eq. (8)'s exact step written independently as a first-order response.
#include <gtest/gtest.h>

#include "scalars.hpp"

#include <bioquad/shunting.hpp>
#include <cmath>

namespace bioquad::hand {

template <typename Scalar> class HandComputed : public ::testing::Test {
 public:
  static constexpr bool is_float = std::is_same_v<Scalar, float>;
  /// Relative tolerance of a comparison with a hand computation in the same precision.
  static Scalar tol() { return is_float ? Scalar(2e-5) : Scalar(1e-12); }
  static void expect_near(const Vec3<Scalar>& got, const Vec3<Scalar>& want, const char* what, Scalar scale = 1) {
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(got[i], want[i], tol() * (std::abs(want[i]) + scale)) << what << "[" << i << "]";
  }
};

/// The exact held-input step of [P] Eq. (8) written as the closed-form response of a first-order system:
/// E(h) = E_inf + (E0 - E_inf) exp(-lambda h), lambda = A + |e|, E_inf = (B max(e,0) + D max(-e,0)) / lambda.
template <typename Scalar> Scalar shunting_by_hand(Scalar A, Scalar B, Scalar D, Scalar E0, Scalar e, Scalar h) {
  const Scalar lambda = A + std::abs(e);
  const Scalar E_inf = (e > 0 ? B * e : -D * e) / lambda;
  return E_inf + (E0 - E_inf) * std::exp(-lambda * h);
}

using Scalars = bioquad::test::Scalars;

}  // namespace bioquad::hand
