#pragma once
/// @file elementary.hpp
/// Inline elementary functions for the controller step and the plant right-hand side: sin and cos together,
/// atan2, and phi1(z) = (exp(z) - 1) / z (the exponential integrators' phi_1, with phi1(0) = 1); and sqrt,
/// which is exact (correctly rounded, std::sqrt's value) but leaves out the C library's errno path.
///
/// DEVIATION (docs/paper-notes.md, C19): these are bioquad's own, not the C library's. They differ from libm
/// by rounding only (measured bounds below and in tests/test_elementary.cpp), and they cost a fraction of
/// a libm call: the host's libm sincos takes about 100 instructions, atan2 about 145; newlib's float sinf,
/// cosf and atan2f on the Cortex-M4F firmware 34, 40 and 94. Outside the range where each method is exact
/// (and for a non-finite argument) they call std:: instead, so NaN and Inf behave as the C library's.
/// The library's call sites go through elementary::chosen (end of file): bioquad's own in float always, in
/// double only with BIOQUAD_ELEMENTARY_DOUBLE=1, because docs/results.md has figures that move with any
/// change in the last bits (paper-notes C19).
///
/// Sources (public, with their notices):
///  - sin/cos, double: the argument reduction by pi/2 of FreeBSD msun e_rem_pio2.c (the "medium" case,
///    Cody-Waite with pi/2 in three 33-bit parts plus tails) and the minimax kernels of k_sin.c and k_cos.c.
///  - atan2, double: the polynomial of FreeBSD msun s_atan.c on |u| < 7/16.
///  - atan2, float: the polynomial of FreeBSD msun s_atanf.c on |u| < 7/16.
///      Both msun files: "Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved. Developed at
///      SunPro, a Sun Microsystems, Inc. business. Permission to use, copy, modify, and distribute this
///      software is freely granted, provided that this notice is preserved."
///  - sin/cos, float: Cephes sinf.c/cosf.c (Cephes Math Library Release 2.2, Copyright 1985, 1987, 1988,
///    1992 by Stephen L. Moshier; "may be used freely but it comes with no support or guarantee"): pi/2 in
///    three parts (twice Cephes's DP1..DP3 for pi/4) and its polynomials on [-pi/4, pi/4], all in float (no
///    double arithmetic, which is software-emulated on the Cortex-M4F).
///  - atan2 reduction: one division to |u| <= tan(pi/8) about the base angles 0, pi/4, pi/2 (as Cephes
///    atanf.c and the 4.3BSD atan reduce the argument), then the quadrant and the sign from x and y.
///  - phi1: its Taylor series sum_k z^k / (k+1)!, cut where the first term left off is below half an ulp.
///
/// Measured error (tests/test_elementary.cpp, seeded sweeps, against long double for double and against
/// double for float), in ulps of the exact result:
///   sin, cos   double 0.76 ulp on |x| <= 100           float 1.52 ulps on |x| <= 100; up to the reduction
///              limit (2^20 pi/2, 8192) within 0.4 / 0.7 epsilon of the value
///   atan2      double 1.84 ulps                        float 1.91 ulps (0.5 near the base angles k pi/4)
///   phi1       double 0.63 ulp on |z| <= 1/4           float 0.64 ulp on |z| <= 1/4
/// Frames and units do not apply: arguments in radians, results dimensionless.

#include <cmath>
#include <limits>
#include <type_traits>

/// 1: the library's double call sites use bioquad's own functions too (faster; results differ from the
/// C library's in the last bits, and docs/results.md's rounding-sensitive figures move: docs/paper-notes.md
/// C19). 0, the default: double keeps the C library's functions and its expressions, bit for bit. float,
/// the firmware's type, always uses bioquad's own. Set it for a whole build (it changes inline code).
#ifndef BIOQUAD_ELEMENTARY_DOUBLE
#define BIOQUAD_ELEMENTARY_DOUBLE 0
#endif

namespace bioquad {

/// sin(x) and cos(x) of one argument.
template <typename Scalar> struct SinCos {
  Scalar sin;
  Scalar cos;
};

namespace elementary {

namespace detail {

/// |x| by std::fabs (one instruction, where a comparison and a select would be five; GCC and Clang also fold
/// it in constant expressions).
template <typename Scalar> constexpr Scalar fabs(Scalar x) noexcept { return std::fabs(x); }

template <typename Scalar> constexpr bool is_ieee_float_or_double() noexcept {
  return std::is_same_v<Scalar, float> || std::is_same_v<Scalar, double>;
}

/// Quadrant n mod 4 of the reduced argument: sin(x) = sin(r + n pi/2), cos likewise.
template <typename Scalar> constexpr SinCos<Scalar> by_quadrant(int n, Scalar s, Scalar c) noexcept {
  const bool swap = (n & 1) != 0;
  const Scalar a = swap ? c : s, b = swap ? s : c;
  return {(n & 2) != 0 ? -a : a, ((n + 1) & 2) != 0 ? -b : b};
}

// ---- double: FreeBSD msun ---------------------------------------------------------------------------------

// k_sin.c: |sin(x)/x - (1 + S1 x^2 + ... + S6 x^12)| <= 2^-58 on [-pi/4, pi/4].
constexpr double S1 = -1.66666666666666324348e-01;  // 0xBFC55555, 0x55555549
constexpr double S2 = 8.33333333332248946124e-03;   // 0x3F811111, 0x1110F8A6
constexpr double S3 = -1.98412698298579493134e-04;  // 0xBF2A01A0, 0x19C161D5
constexpr double S4 = 2.75573137070700676789e-06;   // 0x3EC71DE3, 0x57B1FE7D
constexpr double S5 = -2.50507602534068634195e-08;  // 0xBE5AE5E6, 0x8A2B9CEB
constexpr double S6 = 1.58969099521155010221e-10;   // 0x3DE5D93A, 0x5ACFD57C
// k_cos.c: |cos(x) - (1 - x^2/2 + C1 x^4 + ... + C6 x^14)| <= 2^-58.3 on [-pi/4, pi/4].
constexpr double C1 = 4.16666666666666019037e-02;   // 0x3FA55555, 0x5555554C
constexpr double C2 = -1.38888888888741095749e-03;  // 0xBF56C16C, 0x16C15177
constexpr double C3 = 2.48015872894767294178e-05;   // 0x3EFA01A0, 0x19CB1590
constexpr double C4 = -2.75573143513906633035e-07;  // 0xBE927E4F, 0x809C52AD
constexpr double C5 = 2.08757232129817482790e-09;   // 0x3E21EE9E, 0xBDB4B1C4
constexpr double C6 = -1.13596475577881948265e-11;  // 0xBDA8FAE9, 0xBE8838D4

/// k_sin.c __kernel_sin(x, y, iy): sin(x + y) for |x + y| <= ~pi/4, y the tail of the reduced argument.
template <bool with_tail> constexpr double kernel_sin(double x, double y) noexcept {
  const double z = x * x, w = z * z;
  const double r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
  const double v = z * x;
  if constexpr (with_tail) {
    return x - ((z * (0.5 * y - v * r) - y) - v * S1);
  } else {
    (void)y;
    return x + v * (S1 + z * r);
  }
}

/// k_cos.c __kernel_cos(x, y): cos(x + y) for |x + y| <= ~pi/4.
constexpr double kernel_cos(double x, double y) noexcept {
  const double z = x * x, w = z * z;
  const double r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
  const double hz = 0.5 * z, v = 1.0 - hz;
  return v + (((1.0 - v) - hz) + (z * r - x * y));
}

// e_rem_pio2.c: pi/2 = pio2_1 + pio2_2 + pio2_3 + pio2_3t, each of the first three with 33 significant bits,
// so n * pio2_k is exact for |n| < 2^20; pio2_kt = pi/2 - (pio2_1 + ... + pio2_k).
constexpr double invpio2 = 6.36619772367581382433e-01;  // 0x3FE45F30, 0x6DC9C883
constexpr double pio2_1 = 1.57079632673412561417e+00;   // 0x3FF921FB, 0x54400000
constexpr double pio2_1t = 6.07710050650619224932e-11;  // 0x3DD0B461, 0x1A626331
constexpr double pio2_2 = 6.07710050630396597660e-11;   // 0x3DD0B461, 0x1A600000
constexpr double pio2_2t = 2.02226624879595063154e-21;  // 0x3BA3198A, 0x2E037073
constexpr double pio2_3 = 2.02226624871116645580e-21;   // 0x3BA3198A, 0x2E000000
constexpr double pio2_3t = 8.47842766036889956997e-32;  // 0x397B839A, 0x252049C1
/// Largest |x| reduced here (e_rem_pio2.c's medium case, |x| < 2^20 pi/2); std:: beyond.
constexpr double medium_limit = 0x1.921fb4p+20;
constexpr double pio4 = 0x1.921fb54442d18p-1;

struct Reduced {
  double y0, y1;  ///< x - n pi/2 = y0 + y1, |y0| <= ~pi/4
  int n;
};

/// e_rem_pio2.c, medium case: n = rint(x 2/pi), then x - n pi/2 as the double-double y0 + y1, in rounds of
/// 33 more bits of pi/2 while cancellation leaves too few significant bits. fdlibm compares exponents (a
/// second round when y0's exponent is more than 16 below x's, a third past 49); |y0| < 2^-16 |x| holds
/// whenever that does, so this takes the extra rounds at least as often.
constexpr Reduced rem_pio2(double x) noexcept {
  const double fn = (x * invpio2 + 0x1.8p52) - 0x1.8p52;  // rint for |x 2/pi| < 2^51, no libm call
  double r = x - fn * pio2_1;
  double w = fn * pio2_1t;  // 1st round, good to 85 bits
  double y0 = r - w;
  const double ax = fabs(x);
  if (fabs(y0) < ax * 0x1p-16) {  // 2nd round, good to 118 bits
    double t = r;
    w = fn * pio2_2;
    r = t - w;
    w = fn * pio2_2t - ((t - r) - w);
    y0 = r - w;
    if (fabs(y0) < ax * 0x1p-49) {  // 3rd round, good to 151 bits: covers every double in range
      t = r;
      w = fn * pio2_3;
      r = t - w;
      w = fn * pio2_3t - ((t - r) - w);
      y0 = r - w;
    }
  }
  return {y0, (r - y0) - w, static_cast<int>(fn)};
}

inline SinCos<double> sincos(double x) noexcept {
  const double ax = fabs(x);
  if (ax <= pio4) {
    // sin x = x and cos x = 1 to the last bit below 2^-27 (and sin(-0) = -0, which the kernel would lose)
    if (ax < 0x1p-27) return {x, 1.0};
    return {kernel_sin<false>(x, 0.0), kernel_cos(x, 0.0)};
  }
  if (!(ax < medium_limit)) return {std::sin(x), std::cos(x)};  // large, Inf or NaN
  const Reduced q = rem_pio2(x);
  return by_quadrant(q.n, kernel_sin<true>(q.y0, q.y1), kernel_cos(q.y0, q.y1));
}

// ---- float: Cephes sinf.c / cosf.c -----------------------------------------------------------------------

// pi/2 = P1 + P2 + P3 + P4. P1 and P2 are sinf.c's DP1 and DP2 doubled (8 and 11 significant bits); sinf.c's
// DP3 is a full float, here it is split in P3 (11 bits) and P4 (the rest, rounded), so n P1, n P2 and n P3 are
// exact for |n| < 2^13, that is for |x| <= 8192 (sinf.c's lossth), and the zeros of sin and cos keep their
// relative precision (14 ulps near k pi/2 with sinf.c's three parts, 1 with four).
constexpr float fP1 = 1.5703125f;
constexpr float fP2 = 4.837512969970703125e-4f;
constexpr float fP3 = 0x1.444p-24f;
constexpr float fP4 = 0x1.68c234p-39f;
constexpr float finvpio2 = 6.36619772367581382433e-01f;
constexpr float fmedium_limit = 8192.0f;
constexpr float fpio4 = 0.7853981633974483096f;
// sinf.c: sin x = x + x^3 (s0 x^4 + s1 x^2 + s2) on [-pi/4, pi/4], "theoretical relative error 3.8e-9".
constexpr float fs0 = -1.9515295891E-4f, fs1 = 8.3321608736E-3f, fs2 = -1.6666654611E-1f;
// cosf.c: cos x = 1 - x^2/2 + x^4 (c0 x^4 + c1 x^2 + c2), "measured relative error 7.8e-8".
constexpr float fc0 = 2.443315711809948E-005f, fc1 = -1.388731625493765E-003f, fc2 = 4.166664568298827E-002f;

constexpr float kernel_sinf(float x) noexcept {
  const float z = x * x;
  return ((fs0 * z + fs1) * z + fs2) * z * x + x;
}
constexpr float kernel_cosf(float x) noexcept {
  const float z = x * x;
  return (((fc0 * z + fc1) * z + fc2) * z * z - 0.5f * z) + 1.0f;
}

inline SinCos<float> sincos(float x) noexcept {
  const float ax = fabs(x);
  if (ax <= fpio4) {
    if (ax < 0x1p-12f) return {x, 1.0f};  // exact to the last bit; keeps sin(-0) = -0
    return {kernel_sinf(x), kernel_cosf(x)};
  }
  if (!(ax <= fmedium_limit)) return {std::sin(x), std::cos(x)};  // large, Inf or NaN
  const float fn = (x * finvpio2 + 0x1.8p23f) - 0x1.8p23f;        // rint for |x 2/pi| < 2^22
  const float r = (((x - fn * fP1) - fn * fP2) - fn * fP3) - fn * fP4;
  return by_quadrant(static_cast<int>(fn), kernel_sinf(r), kernel_cosf(r));
}

// ---- atan2 ----------------------------------------------------------------------------------------------

// s_atan.c: atan(u) = u - u (aT0 u^2 + aT1 u^4 + ... + aT10 u^22) on |u| < 7/16, split in odd and even parts.
constexpr double aT[11] = {
    3.33333333333329318027e-01,   // 0x3FD55555, 0x5555550D
    -1.99999999998764832476e-01,  // 0xBFC99999, 0x9998EBC4
    1.42857142725034663711e-01,   // 0x3FC24924, 0x920083FF
    -1.11111104054623557880e-01,  // 0xBFBC71C6, 0xFE231671
    9.09088713343650656196e-02,   // 0x3FB745CD, 0xC54C206E
    -7.69187620504482999495e-02,  // 0xBFB3B0F2, 0xAF749A6D
    6.66107313738753120669e-02,   // 0x3FB10D66, 0xA0D03D51
    -5.83357013379057348645e-02,  // 0xBFADDE2D, 0x52DEFD9A
    4.97687799461593236017e-02,   // 0x3FA97B4B, 0x24760DEB
    -3.65315727442169155270e-02,  // 0xBFA2B444, 0x2C6A6C2F
    1.62858201153657823623e-02,   // 0x3F90AD3A, 0xE322DA11
};
// s_atanf.c: the same form with five terms.
constexpr float faT[5] = {3.3333328366e-01f, -1.9999158382e-01f, 1.4253635705e-01f, -1.0648017377e-01f,
                          6.1687607318e-02f};

/// u (s1 + s2) of s_atan.c, so that atan(u) = u - atan_tail(u).
constexpr double atan_tail(double u) noexcept {
  const double z = u * u, w = z * z;
  const double s1 = z * (aT[0] + w * (aT[2] + w * (aT[4] + w * (aT[6] + w * (aT[8] + w * aT[10])))));
  const double s2 = w * (aT[1] + w * (aT[3] + w * (aT[5] + w * (aT[7] + w * aT[9]))));
  return u * (s1 + s2);
}
constexpr float atan_tail(float u) noexcept {
  const float z = u * u, w = z * z;
  const float s1 = z * (faT[0] + w * (faT[2] + w * faT[4]));
  const float s2 = w * (faT[1] + w * faT[3]);
  return u * (s1 + s2);
}

/// hi + lo of the base angles k pi/4, k = 0..4 (hi the nearest Scalar, lo the rest rounded).
template <typename Scalar> struct Angles;
template <> struct Angles<double> {
  static constexpr double hi[5] = {0.0, 0x1.921fb54442d18p-1, 0x1.921fb54442d18p+0, 0x1.2d97c7f3321d2p+1,
                                   0x1.921fb54442d18p+1};
  static constexpr double lo[5] = {0.0, 0x1.1a62633145c07p-55, 0x1.1a62633145c07p-54, 0x1.a79394c9e8a0ap-54,
                                   0x1.1a62633145c07p-53};
  static constexpr double tan_pi_8 = 0x1.a827999fcef32p-2;
  static constexpr double scale_above = 0x1p1020;  // y + x may overflow above this
};
template <> struct Angles<float> {
  static constexpr float hi[5] = {0.0f, 0x1.921fb6p-1f, 0x1.921fb6p+0f, 0x1.2d97c8p+1f, 0x1.921fb6p+1f};
  static constexpr float lo[5] = {0.0f, -0x1.777a5cp-26f, -0x1.777a5cp-25f, -0x1.99bc5cp-28f, -0x1.777a5cp-24f};
  static constexpr float tan_pi_8 = 0x1.a8279ap-2f;
  static constexpr float scale_above = 0x1p124f;
};

template <typename Scalar> Scalar atan2(Scalar y, Scalar x) noexcept {
  using A = Angles<Scalar>;
  Scalar ax = fabs(x), ay = fabs(y);
  const bool reflect = std::signbit(x);  // x < 0 or x = -0: the angle is pi minus the one of (|x|, |y|)
  constexpr Scalar inf = std::numeric_limits<Scalar>::infinity();
  // The angle of (ax, ay) in [0, pi/2] is base + atan(u) with |u| <= tan(pi/8): base 0 with u = ay/ax
  // below pi/8, pi/2 with u = -ax/ay above 3pi/8, and pi/4 with u = (ay - ax)/(ay + ax) between. Reflected,
  // it is (pi - base) - atan(u). k indexes base in steps of pi/4.
  int k;
  Scalar u;
  if (ay <= A::tan_pi_8 * ax) {
    if (ax == Scalar(0) || ay == inf) {
      // atan2(+-0, +-0) and atan2(+-Inf, +-Inf): 0, pi, pi/4 or 3pi/4 with y's sign, as C99 Annex F
      const int j = ax == Scalar(0) ? (reflect ? 4 : 0) : (reflect ? 3 : 1);
      return std::copysign(A::hi[j], y);
    }
    k = 0;
    u = ay / ax;
  } else if (ax <= A::tan_pi_8 * ay) {
    k = 2;
    u = -ax / ay;
  } else {                      // also NaN in x or y, which propagates through u
    if (ax > A::scale_above) {  // ax and ay are within a factor 2.5 here: scaling both keeps u exact
      ax *= Scalar(0.25);
      ay *= Scalar(0.25);
    }
    k = 1;
    u = (ay - ax) / (ay + ax);
  }
  if (reflect) {
    k = 4 - k;
    u = -u;
  }
  // s_atan.c: atanhi[id] - ((u (s1 + s2) - atanlo[id]) - u), base + atan(u) with one final rounding
  const Scalar angle = A::hi[k] - ((atan_tail(u) - A::lo[k]) - u);
  return std::copysign(angle, y);
}

// ---- phi1 -----------------------------------------------------------------------------------------------

/// Largest |z| for which phi1 uses its series.
template <typename Scalar> constexpr Scalar phi1_series_limit() noexcept { return Scalar(0.25); }

/// Taylor series of phi1(z) = (exp(z) - 1) / z = sum_k z^k / (k+1)!, |z| <= phi1_series_limit(), cut where
/// the first term left off is below half an ulp of the result: double 5 terms for |z| <= 2^-10, 7 up to
/// 1/64, 12 up to 1/4; float 3, 4 and 7 terms (the next terms: double <= 1.3e-18, 5.7e-18, 9.6e-18; float
/// <= 3.9e-11, 5.0e-10, 1.5e-9).
template <typename Scalar> constexpr Scalar phi1_series(Scalar z) noexcept {
  constexpr Scalar c1 = Scalar(1) / Scalar(2), c2 = Scalar(1) / Scalar(6), c3 = Scalar(1) / Scalar(24),
                   c4 = Scalar(1) / Scalar(120), c5 = Scalar(1) / Scalar(720), c6 = Scalar(1) / Scalar(5040),
                   c7 = Scalar(1) / Scalar(40320), c8 = Scalar(1) / Scalar(362880), c9 = Scalar(1) / Scalar(3628800),
                   c10 = Scalar(1) / Scalar(39916800), c11 = Scalar(1) / Scalar(479001600);
  const Scalar az = fabs(z);
  if constexpr (sizeof(Scalar) <= 4) {
    if (az <= Scalar(1) / Scalar(1024)) return Scalar(1) + z * (c1 + z * c2);
    if (az <= Scalar(1) / Scalar(64)) return Scalar(1) + z * (c1 + z * (c2 + z * c3));
    return Scalar(1) + z * (c1 + z * (c2 + z * (c3 + z * (c4 + z * (c5 + z * c6)))));
  } else {
    if (az <= Scalar(1) / Scalar(1024)) return Scalar(1) + z * (c1 + z * (c2 + z * (c3 + z * c4)));
    if (az <= Scalar(1) / Scalar(64)) return Scalar(1) + z * (c1 + z * (c2 + z * (c3 + z * (c4 + z * (c5 + z * c6)))));
    return Scalar(1) +
           z * (c1 +
                z * (c2 +
                     z * (c3 + z * (c4 + z * (c5 + z * (c6 + z * (c7 + z * (c8 + z * (c9 + z * (c10 + z * c11))))))))));
  }
}

/// The C library's (or, for other scalar types, argument-dependent lookup's) sin/cos and atan2: the one
/// fallback of the functions below and of chosen:: when bioquad's own are not used.
template <typename Scalar> SinCos<Scalar> libm_sincos(Scalar x) noexcept {
  using std::cos;
  using std::sin;
  return {sin(x), cos(x)};
}
template <typename Scalar> Scalar libm_atan2(Scalar y, Scalar x) noexcept {
  using std::atan2;
  return atan2(y, x);
}

}  // namespace detail

/// sin(x) and cos(x) together (FreeBSD msun for double, Cephes for float; see the file comment).
template <typename Scalar> SinCos<Scalar> sincos(Scalar x) noexcept {
  if constexpr (detail::is_ieee_float_or_double<Scalar>()) {
    return detail::sincos(x);
  } else {
    return detail::libm_sincos(x);
  }
}

/// atan2(y, x) in [-pi, pi], with C99 Annex F's signed zeros, infinities and NaN (see the file comment).
template <typename Scalar> Scalar atan2(Scalar y, Scalar x) noexcept {
  if constexpr (detail::is_ieee_float_or_double<Scalar>()) {
    return detail::atan2(y, x);
  } else {
    return detail::libm_atan2(y, x);
  }
}

/// phi1(z) = (exp(z) - 1) / z, phi1(0) = 1: the series for |z| <= 1/4, std::expm1(z) / z beyond.
/// So 1 - exp(-x) = x phi1(-x) and exp(-x) = 1 - x phi1(-x), without cancellation for small x.
template <typename Scalar> Scalar phi1(Scalar z) noexcept {
  if (detail::fabs(z) <= detail::phi1_series_limit<Scalar>()) return detail::phi1_series(z);
  using std::expm1;
  return expm1(z) / z;  // NaN stays NaN; phi1(-Inf) = 0, phi1(+Inf) = Inf
}

/// 1 - exp(-x) = -expm1(-x): x phi1(-x) by the series for |x| <= 1/4, std::expm1 beyond.
template <typename Scalar> Scalar one_minus_exp_neg(Scalar x) noexcept {
  if (detail::fabs(x) <= detail::phi1_series_limit<Scalar>()) return x * detail::phi1_series(-x);
  using std::expm1;
  return -expm1(-x);
}

/// exp(-x): 1 - x phi1(-x) by the series for |x| <= 1/4 (the result is >= 0.77 there, so the subtraction
/// loses nothing), std::exp beyond.
template <typename Scalar> Scalar exp_neg(Scalar x) noexcept {
  if (detail::fabs(x) <= detail::phi1_series_limit<Scalar>()) return Scalar(1) - x * detail::phi1_series(-x);
  using std::exp;
  return exp(-x);
}

/// sqrt(x) without the C library's errno path. IEEE 754 requires every square root to be correctly rounded
/// (the C library's, an FPU's instruction), so this is std::sqrt's value for every x; only errno is not set
/// for x < 0 (the result is NaN either way). The library's call sites take square roots of sums of squares
/// and of squared rotor speeds clamped to >= 0, and reject a NaN result; none reads errno. For float on a
/// 32-bit Arm FPU (the Cortex-M4F firmware) it is one VSQRT.F32: there GCC called newlib's sqrtf wrapper
/// (12 instructions with its errno test, plus the call) at every sqrt of the flattened cascade step
/// (docs/firmware.md). Elsewhere std::sqrt, whose errno path the host compilers keep out of the common case.
template <typename Scalar> Scalar sqrt(Scalar x) noexcept {
#if defined(__GNUC__) && defined(__arm__) && defined(__ARM_FP) && (__ARM_FP & 4)
  if constexpr (std::is_same_v<Scalar, float>) {
    float r;
    __asm__("vsqrt.f32 %0, %1" : "=t"(r) : "t"(x));
    return r;
  } else {
    using std::sqrt;
    return sqrt(x);
  }
#else
  using std::sqrt;
  return sqrt(x);
#endif
}

/// What the library's call sites use (rotation.hpp, reference.hpp, position_control.hpp, thrust_vector.hpp,
/// so3.hpp, px4_control.hpp, geometric_control.hpp, shunting.hpp): bioquad's own functions above where
/// use_own<Scalar>, the C library's otherwise. Call sites whose formula changes with the choice (tan theta as
/// sin/cos, the helix's one sincos, the tilt map's cos theta_c, the shunting factor's series) test it too.
template <typename Scalar>
inline constexpr bool use_own = std::is_same_v<Scalar, float> ||
                                (std::is_same_v<Scalar, double> && BIOQUAD_ELEMENTARY_DOUBLE);

namespace chosen {
template <typename Scalar> SinCos<Scalar> sincos(Scalar x) noexcept {
  if constexpr (use_own<Scalar>) {
    return elementary::sincos(x);
  } else {
    return detail::libm_sincos(x);
  }
}
template <typename Scalar> Scalar atan2(Scalar y, Scalar x) noexcept {
  if constexpr (use_own<Scalar>) {
    return elementary::atan2(y, x);
  } else {
    return detail::libm_atan2(y, x);
  }
}
template <typename Scalar> Scalar one_minus_exp_neg(Scalar x) noexcept {
  if constexpr (use_own<Scalar>) {
    return elementary::one_minus_exp_neg(x);
  } else {
    using std::expm1;
    return -expm1(-x);
  }
}
template <typename Scalar> Scalar exp_neg(Scalar x) noexcept {
  if constexpr (use_own<Scalar>) {
    return elementary::exp_neg(x);
  } else {
    using std::exp;
    return exp(-x);
  }
}
}  // namespace chosen

}  // namespace elementary
}  // namespace bioquad
