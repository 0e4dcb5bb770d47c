// src/sim/flight/serial_ops.cpp against SUNDIALS' own serial N_Vector operations: for every operation it replaces,
// over random vectors, every special case of the library's code (a, b = +-1, a == +-b, aliased output)
// and three lengths, the results must be the same bits. Built only with BIOQUAD_SIM_COMPILED_NVECTOR_OPS.
#include <gtest/gtest.h>

#include "serial_ops.hpp"

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <cstring>
#include <functional>
#include <random>
#include <vector>

namespace {

using Real = sunrealtype;

class SerialOps : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_EQ(SUNContext_Create(nullptr, &context_), 0); }
  void TearDown() override {
    for (N_Vector v : owned_) N_VDestroy(v);
    SUNContext_Free(&context_);
  }
  /// A vector of length n with SUNDIALS' operations (compiled = false) or bioquad's (true).
  N_Vector make(sunindextype n, bool compiled) {
    N_Vector v = N_VNew_Serial(n, context_);
    if (compiled) bioquad::sim::use_compiled_serial_ops(v);
    owned_.push_back(v);
    return v;
  }
  /// Random entries over many magnitudes and both signs, with exact zeros and ones mixed in.
  void fill(N_Vector v, std::mt19937& rng, bool nonzero = false) {
    std::uniform_real_distribution<double> mag(-8, 8), unit(0, 1);
    Real* d = NV_DATA_S(v);
    for (sunindextype i = 0; i < NV_LENGTH_S(v); ++i) {
      const double p = unit(rng);
      d[i] = p < 0.05 && !nonzero ? Real(0)
             : p < 0.1            ? Real(1)
                                  : Real((unit(rng) < 0.5 ? -1 : 1) * std::pow(10.0, mag(rng)));
    }
  }
  static void copy(N_Vector from, N_Vector to) {
    std::memcpy(NV_DATA_S(to), NV_DATA_S(from), sizeof(Real) * NV_LENGTH_S(from));
  }
  static bool same_bits(N_Vector a, N_Vector b) {
    return std::memcmp(NV_DATA_S(a), NV_DATA_S(b), sizeof(Real) * NV_LENGTH_S(a)) == 0;
  }
  static bool same_bits(Real a, Real b) { return std::memcmp(&a, &b, sizeof(Real)) == 0; }

  SUNContext context_ = nullptr;
  std::vector<N_Vector> owned_;
};

constexpr sunindextype lengths[] = {1, 12, 37};

TEST_F(SerialOps, EveryReplacedOperationIsReallyReplaced) {
  // Without this, equal results could just mean both sides call the library.
  N_Vector lib = make(12, false), ours = make(12, true);
  const N_Vector_Ops a = lib->ops, b = ours->ops;
  EXPECT_NE(a->nvlinearsum, b->nvlinearsum);
  EXPECT_NE(a->nvconst, b->nvconst);
  EXPECT_NE(a->nvprod, b->nvprod);
  EXPECT_NE(a->nvdiv, b->nvdiv);
  EXPECT_NE(a->nvscale, b->nvscale);
  EXPECT_NE(a->nvabs, b->nvabs);
  EXPECT_NE(a->nvinv, b->nvinv);
  EXPECT_NE(a->nvaddconst, b->nvaddconst);
  EXPECT_NE(a->nvdotprod, b->nvdotprod);
  EXPECT_NE(a->nvdotprodlocal, b->nvdotprodlocal);
  EXPECT_NE(a->nvmaxnorm, b->nvmaxnorm);
  EXPECT_NE(a->nvmaxnormlocal, b->nvmaxnormlocal);
  EXPECT_NE(a->nvwrmsnorm, b->nvwrmsnorm);
  EXPECT_NE(a->nvwsqrsumlocal, b->nvwsqrsumlocal);
  EXPECT_NE(a->nvmin, b->nvmin);
  EXPECT_NE(a->nvminlocal, b->nvminlocal);
  // and clones (what CVODE's workspace is made of) keep the replacement
  N_Vector clone = N_VClone(ours);
  EXPECT_EQ(clone->ops->nvlinearsum, b->nvlinearsum);
  N_VDestroy(clone);
}

TEST_F(SerialOps, LinearSumInEverySpecialCaseAndAliasing) {
  std::mt19937 rng(61);
  const Real coeffs[] = {1, -1, 0, 2.5, -0.75, Real(1) / 3};
  for (sunindextype n : lengths) {
    for (int trial = 0; trial < 20; ++trial) {
      N_Vector x0 = make(n, false), y0 = make(n, false);
      fill(x0, rng);
      fill(y0, rng);
      for (Real a : coeffs)
        for (Real b : coeffs)
          for (int alias = 0; alias < 3; ++alias) {  // z separate, z == y, z == x
            N_Vector lx = make(n, false), ly = make(n, false), lz = make(n, false);
            N_Vector cx = make(n, true), cy = make(n, true), cz = make(n, true);
            copy(x0, lx), copy(y0, ly), copy(x0, cx), copy(y0, cy);
            N_Vector lout = alias == 0 ? lz : alias == 1 ? ly : lx;
            N_Vector cout = alias == 0 ? cz : alias == 1 ? cy : cx;
            lx->ops->nvlinearsum(a, lx, b, ly, lout);
            cx->ops->nvlinearsum(a, cx, b, cy, cout);
            ASSERT_TRUE(same_bits(lout, cout)) << "a=" << a << " b=" << b << " alias=" << alias << " n=" << n;
          }
    }
  }
}

TEST_F(SerialOps, ScaleInEverySpecialCaseAndAliasing) {
  std::mt19937 rng(62);
  for (sunindextype n : lengths)
    for (Real c : {Real(1), Real(-1), Real(0), Real(3.25), Real(-1e-7)})
      for (bool in_place : {false, true}) {
        N_Vector lx = make(n, false), lz = make(n, false), cx = make(n, true), cz = make(n, true);
        fill(lx, rng);
        copy(lx, cx);
        lx->ops->nvscale(c, lx, in_place ? lx : lz);
        cx->ops->nvscale(c, cx, in_place ? cx : cz);
        ASSERT_TRUE(same_bits(in_place ? lx : lz, in_place ? cx : cz)) << "c=" << c << " in place " << in_place;
      }
}

TEST_F(SerialOps, ElementwiseOperations) {
  std::mt19937 rng(63);
  for (sunindextype n : lengths) {
    for (int trial = 0; trial < 50; ++trial) {
      N_Vector lx = make(n, false), ly = make(n, false), lz = make(n, false);
      N_Vector cx = make(n, true), cy = make(n, true), cz = make(n, true);
      fill(lx, rng);
      fill(ly, rng, /*nonzero=*/true);
      copy(lx, cx), copy(ly, cy);
      // each operation runs through the first argument's table: SUNDIALS' on l*, bioquad's on c*
      const auto check = [&](const char* what, const std::function<void(N_Vector, N_Vector, N_Vector)>& op) {
        op(lx, ly, lz);
        op(cx, cy, cz);
        EXPECT_TRUE(same_bits(lz, cz)) << what << " n=" << n;
      };
      check("prod", [](N_Vector x, N_Vector y, N_Vector z) { x->ops->nvprod(x, y, z); });
      check("div", [](N_Vector x, N_Vector y, N_Vector z) { x->ops->nvdiv(x, y, z); });
      check("abs", [](N_Vector x, N_Vector, N_Vector z) { x->ops->nvabs(x, z); });
      check("inv", [](N_Vector, N_Vector y, N_Vector z) { y->ops->nvinv(y, z); });
      for (Real b : {Real(0), Real(-2.5), Real(1e9)}) {
        lx->ops->nvaddconst(lx, b, lz);
        cx->ops->nvaddconst(cx, b, cz);
        EXPECT_TRUE(same_bits(lz, cz)) << "addconst " << b;
        lz->ops->nvconst(b, lz);
        cz->ops->nvconst(b, cz);
        EXPECT_TRUE(same_bits(lz, cz)) << "const " << b;
      }
    }
  }
}

TEST_F(SerialOps, Reductions) {
  std::mt19937 rng(64);
  for (sunindextype n : lengths) {
    for (int trial = 0; trial < 200; ++trial) {
      N_Vector lx = make(n, false), lw = make(n, false), cx = make(n, true), cw = make(n, true);
      fill(lx, rng);
      fill(lw, rng);
      copy(lx, cx), copy(lw, cw);
      const auto* l = lx->ops;
      const auto* c = cx->ops;
      EXPECT_TRUE(same_bits(l->nvdotprod(lx, lw), c->nvdotprod(cx, cw))) << "dotprod n=" << n;
      EXPECT_TRUE(same_bits(l->nvdotprodlocal(lx, lw), c->nvdotprodlocal(cx, cw))) << "dotprodlocal";
      EXPECT_TRUE(same_bits(l->nvmaxnorm(lx), c->nvmaxnorm(cx))) << "maxnorm";
      EXPECT_TRUE(same_bits(l->nvmaxnormlocal(lx), c->nvmaxnormlocal(cx))) << "maxnormlocal";
      EXPECT_TRUE(same_bits(l->nvwrmsnorm(lx, lw), c->nvwrmsnorm(cx, cw))) << "wrmsnorm";
      EXPECT_TRUE(same_bits(l->nvwsqrsumlocal(lx, lw), c->nvwsqrsumlocal(cx, cw))) << "wsqrsumlocal";
      EXPECT_TRUE(same_bits(l->nvmin(lx), c->nvmin(cx))) << "min";
      EXPECT_TRUE(same_bits(l->nvminlocal(lx), c->nvminlocal(cx))) << "minlocal";
    }
  }
}

}  // namespace
