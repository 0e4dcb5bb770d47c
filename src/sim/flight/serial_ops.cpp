#include "serial_ops.hpp"

#include <cmath>

// Each operation below does exactly what SUNDIALS 6.4.1's nvector_serial.c specifies (the operation and
// its special cases), one loop per case, so results are bit-identical to the library's. This file is
// compiled with -ffp-contract=off (src/sim/CMakeLists.txt): a fused multiply-add would change the bits.

namespace bioquad::sim {
namespace {

using Real = sunrealtype;
using Index = sunindextype;

Real* data(N_Vector v) noexcept { return NV_DATA_S(v); }
Index length(N_Vector v) noexcept { return NV_LENGTH_S(v); }

void linear_sum(Real a, N_Vector x, Real b, N_Vector y, N_Vector z) {
  const Index n = length(x);
  Real *xd = data(x), *yd = data(y), *zd = data(z);
  // y <- a x + y and x <- b y + x (BLAS axpy), with a (or b) = +1 and -1 as their own cases
  const auto axpy = [n](Real c, const Real* u, Real* w) {
    if (c == 1) {
      for (Index i = 0; i < n; ++i) w[i] += u[i];
    } else if (c == -1) {
      for (Index i = 0; i < n; ++i) w[i] -= u[i];
    } else {
      for (Index i = 0; i < n; ++i) w[i] += c * u[i];
    }
  };
  if (b == 1 && z == y) return axpy(a, xd, yd);
  if (a == 1 && z == x) return axpy(b, yd, xd);
  if (a == 1 && b == 1) {
    for (Index i = 0; i < n; ++i) zd[i] = xd[i] + yd[i];
    return;
  }
  if (a == 1 && b == -1) {
    for (Index i = 0; i < n; ++i) zd[i] = xd[i] - yd[i];
    return;
  }
  if (a == -1 && b == 1) {
    for (Index i = 0; i < n; ++i) zd[i] = yd[i] - xd[i];
    return;
  }
  if (a == 1) {  // b y + x
    for (Index i = 0; i < n; ++i) zd[i] = b * yd[i] + xd[i];
    return;
  }
  if (b == 1) {  // a x + y
    for (Index i = 0; i < n; ++i) zd[i] = a * xd[i] + yd[i];
    return;
  }
  if (a == -1) {  // b y - x
    for (Index i = 0; i < n; ++i) zd[i] = b * yd[i] - xd[i];
    return;
  }
  if (b == -1) {  // a x - y
    for (Index i = 0; i < n; ++i) zd[i] = a * xd[i] - yd[i];
    return;
  }
  if (a == b) {
    for (Index i = 0; i < n; ++i) zd[i] = a * (xd[i] + yd[i]);
    return;
  }
  if (a == -b) {
    for (Index i = 0; i < n; ++i) zd[i] = a * (xd[i] - yd[i]);
    return;
  }
  for (Index i = 0; i < n; ++i) zd[i] = (a * xd[i]) + (b * yd[i]);
}

void constant(Real c, N_Vector z) {
  const Index n = length(z);
  Real* zd = data(z);
  for (Index i = 0; i < n; ++i) zd[i] = c;
}

void prod(N_Vector x, N_Vector y, N_Vector z) {
  const Index n = length(x);
  const Real *xd = data(x), *yd = data(y);
  Real* zd = data(z);
  for (Index i = 0; i < n; ++i) zd[i] = xd[i] * yd[i];
}

void div(N_Vector x, N_Vector y, N_Vector z) {
  const Index n = length(x);
  const Real *xd = data(x), *yd = data(y);
  Real* zd = data(z);
  for (Index i = 0; i < n; ++i) zd[i] = xd[i] / yd[i];
}

void scale(Real c, N_Vector x, N_Vector z) {
  const Index n = length(x);
  Real *xd = data(x), *zd = data(z);
  if (z == x) {
    for (Index i = 0; i < n; ++i) xd[i] *= c;
  } else if (c == 1) {
    for (Index i = 0; i < n; ++i) zd[i] = xd[i];
  } else if (c == -1) {
    for (Index i = 0; i < n; ++i) zd[i] = -xd[i];
  } else {
    for (Index i = 0; i < n; ++i) zd[i] = c * xd[i];
  }
}

void abs(N_Vector x, N_Vector z) {
  const Index n = length(x);
  const Real* xd = data(x);
  Real* zd = data(z);
  for (Index i = 0; i < n; ++i) zd[i] = std::fabs(xd[i]);
}

void inv(N_Vector x, N_Vector z) {
  const Index n = length(x);
  const Real* xd = data(x);
  Real* zd = data(z);
  for (Index i = 0; i < n; ++i) zd[i] = Real(1) / xd[i];
}

void add_const(N_Vector x, Real b, N_Vector z) {
  const Index n = length(x);
  const Real* xd = data(x);
  Real* zd = data(z);
  for (Index i = 0; i < n; ++i) zd[i] = xd[i] + b;
}

Real dot_prod(N_Vector x, N_Vector y) {
  const Index n = length(x);
  const Real *xd = data(x), *yd = data(y);
  Real sum = 0;
  for (Index i = 0; i < n; ++i) sum += xd[i] * yd[i];
  return sum;
}

Real max_norm(N_Vector x) {
  const Index n = length(x);
  const Real* xd = data(x);
  Real max = 0;
  for (Index i = 0; i < n; ++i)
    if (std::fabs(xd[i]) > max) max = std::fabs(xd[i]);
  return max;
}

Real wsqr_sum(N_Vector x, N_Vector w) {
  const Index n = length(x);
  const Real *xd = data(x), *wd = data(w);
  Real sum = 0;
  for (Index i = 0; i < n; ++i) {
    const Real p = xd[i] * wd[i];
    sum += p * p;
  }
  return sum;
}

Real wrms_norm(N_Vector x, N_Vector w) { return std::sqrt(wsqr_sum(x, w) / Real(length(x))); }

Real min(N_Vector x) {
  const Index n = length(x);
  const Real* xd = data(x);
  Real m = xd[0];
  for (Index i = 1; i < n; ++i)
    if (xd[i] < m) m = xd[i];
  return m;
}

}  // namespace

void use_compiled_serial_ops(N_Vector v) noexcept {
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = linear_sum;
  ops->nvconst = constant;
  ops->nvprod = prod;
  ops->nvdiv = div;
  ops->nvscale = scale;
  ops->nvabs = abs;
  ops->nvinv = inv;
  ops->nvaddconst = add_const;
  ops->nvdotprod = dot_prod;
  ops->nvdotprodlocal = dot_prod;
  ops->nvmaxnorm = max_norm;
  ops->nvmaxnormlocal = max_norm;
  ops->nvwrmsnorm = wrms_norm;
  ops->nvwsqrsumlocal = wsqr_sum;
  ops->nvmin = min;
  ops->nvminlocal = min;
}

}  // namespace bioquad::sim
