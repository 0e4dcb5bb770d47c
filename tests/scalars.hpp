// The scalar types the typed tests run over: float (what firmware links) and double (what the simulator
// flies). A build that sets BIOQUAD_TEST_DOUBLE_ONLY (the sanitizer build, tests/CMakeLists.txt) runs double
// only: the float instantiations are the same code under another type, and the release build runs them.
#pragma once

#include <gtest/gtest.h>

namespace bioquad::test {

#ifdef BIOQUAD_TEST_DOUBLE_ONLY
using Scalars = ::testing::Types<double>;
#else
using Scalars = ::testing::Types<float, double>;
#endif

/// Calls f(S{}) for each scalar type S of the list: a value-parameterised test that runs in each.
template <class... S, class F> void for_each_scalar(::testing::Types<S...>, F&& f) { (f(S{}), ...); }

}  // namespace bioquad::test
