#pragma once
/// @file lane.hpp
/// Lane<T, N>: N values of T side by side, one per drone, as one scalar type (docs/batch.md). The laws, the
/// plant and the references are templates on Scalar; instantiated with Scalar = Lane<double, 4> they step
/// four drones of one controller kind at once, in one AVX2 register (Lane<float, 8> likewise). Every
/// operation is lane-wise: lane i of a result depends on lane i of the arguments only, so drone i flies
/// the same whatever drones share its lane group.
///
/// Why a type of our own: no SIMD library is packaged for this project's toolchain, and the laws need
/// only what GCC and Clang's vector extensions give directly (arithmetic, comparisons to masks, a
/// lane-wise select) plus a handful of elementary functions, which are written here branch-free on top.
/// It is a value type with Eigen's NumTraits, so Vec3<Lane<double, 4>> is an Eigen vector of lanes and
/// the laws' Eigen expressions compile unchanged.
///
/// Comparisons give a LaneMask (Mask<Scalar> in types.hpp: bool for float and double). Where a law
/// branches on a value, it uses select() / assign_if() (types.hpp), which are the plain ternary and if
/// for float and double (the same code and bits as before) and a lane-wise blend here.
///
/// Elementary functions (sin, cos, atan2, sqrt, and the phi1 series of the shunting step) are evaluated in
/// every lane without a branch in the range where their method holds (|x| < 2^20 pi/2 for sin and cos,
/// finite and not both zero for atan2); a lane outside it takes the C library's function, lane by lane,
/// so NaN and Inf behave as in the scalar code and no lane's result depends on another's. Their accuracy
/// is that of bioquad's own functions (elementary.hpp: the same msun and Cephes kernels), within a few
/// ulps of the C library's; tests/test_lane.cpp measures them.
///
/// Not for firmware: the M4F build never instantiates a lane.

#include <bioquad/elementary.hpp>
#include <bioquad/types.hpp>

#include <cmath>
#include <cstdint>
#include <type_traits>

#if !defined(__GNUC__)
#error "bioquad/lane.hpp needs GCC or Clang vector extensions"
#endif

namespace bioquad {

template <typename T, int N> struct Lane;

/// N booleans, one per lane: all bits set (true) or clear, as the vector comparisons give them.
template <typename T, int N> struct LaneMask {
  typedef T Values __attribute__((vector_size(N * sizeof(T))));
  using Int = std::conditional_t<sizeof(T) == 8, std::int64_t, std::int32_t>;
  typedef Int Bits __attribute__((vector_size(N * sizeof(T))));  // what a vector comparison gives
  Bits bits;

  LaneMask() noexcept : bits(Bits{}) {}
  constexpr explicit LaneMask(Bits b) noexcept : bits(b) {}
  // NOLINTNEXTLINE(google-explicit-constructor): a law's `Mask<Scalar> primed = false`
  LaneMask(bool b) noexcept : bits(Bits{} + Int(b ? -1 : 0)) {}

  bool operator[](int i) const noexcept { return bits[i] != 0; }
  void set(int i, bool b) noexcept { bits[i] = b ? Int(-1) : Int(0); }

  friend LaneMask operator&&(LaneMask a, LaneMask b) noexcept { return LaneMask(a.bits & b.bits); }
  friend LaneMask operator||(LaneMask a, LaneMask b) noexcept { return LaneMask(a.bits | b.bits); }
  friend LaneMask operator!(LaneMask a) noexcept { return LaneMask(~a.bits); }
  friend LaneMask operator&&(bool a, LaneMask b) noexcept { return LaneMask(a) && b; }
  friend LaneMask operator||(LaneMask a, bool b) noexcept { return a || LaneMask(b); }
};

/// Whether any lane is set: one vptest on AVX, the lanes' bits or-ed without a branch elsewhere.
template <typename T, int N> bool any(LaneMask<T, N> m) noexcept {
#if defined(__AVX__)
  if constexpr (sizeof(m.bits) == 32) {
    typedef long long Quad __attribute__((vector_size(32)));
    return !__builtin_ia32_ptestz256(Quad(m.bits), Quad(m.bits));
  }
#endif
  typename LaneMask<T, N>::Int acc = 0;
  for (int i = 0; i < N; ++i) acc |= m.bits[i];
  return acc != 0;
}
template <typename T, int N> bool all(LaneMask<T, N> m) noexcept { return !any(!m); }

template <typename T, int N> struct Lane {
  static_assert(std::is_same_v<T, float> || std::is_same_v<T, double>, "a lane of float or double");
  static_assert(N >= 1 && (N & (N - 1)) == 0, "a power of two lanes");
  typedef T Values __attribute__((vector_size(N * sizeof(T))));
  using Mask = LaneMask<T, N>;
  using value_type = T;
  static constexpr int size = N;
  Values v;

  Lane() noexcept = default;  // uninitialised, as a double
  constexpr explicit Lane(Values x) noexcept : v(x) {}
  /// Every lane x: Scalar(0), Scalar(1.48) and the laws' mixed expressions.
  template <typename U, std::enable_if_t<std::is_arithmetic_v<U>, int> = 0>
  // NOLINTNEXTLINE(google-explicit-constructor)
  constexpr Lane(U x) noexcept : v(Values{} + T(x)) {}

  T operator[](int i) const noexcept { return v[i]; }
  void set(int i, T x) noexcept { v[i] = x; }

  Lane& operator+=(Lane b) noexcept { return v += b.v, *this; }
  Lane& operator-=(Lane b) noexcept { return v -= b.v, *this; }
  Lane& operator*=(Lane b) noexcept { return v *= b.v, *this; }
  Lane& operator/=(Lane b) noexcept { return v /= b.v, *this; }
  friend Lane operator+(Lane a, Lane b) noexcept { return Lane(a.v + b.v); }
  friend Lane operator-(Lane a, Lane b) noexcept { return Lane(a.v - b.v); }
  friend Lane operator*(Lane a, Lane b) noexcept { return Lane(a.v * b.v); }
  friend Lane operator/(Lane a, Lane b) noexcept { return Lane(a.v / b.v); }
  friend Lane operator-(Lane a) noexcept { return Lane(-a.v); }
  friend Lane operator+(Lane a) noexcept { return a; }
  friend Mask operator<(Lane a, Lane b) noexcept { return Mask(a.v < b.v); }
  friend Mask operator<=(Lane a, Lane b) noexcept { return Mask(a.v <= b.v); }
  friend Mask operator>(Lane a, Lane b) noexcept { return Mask(a.v > b.v); }
  friend Mask operator>=(Lane a, Lane b) noexcept { return Mask(a.v >= b.v); }
  friend Mask operator==(Lane a, Lane b) noexcept { return Mask(a.v == b.v); }
  friend Mask operator!=(Lane a, Lane b) noexcept { return Mask(a.v != b.v); }
};

template <typename S> struct IsLane : std::false_type {};
template <typename T, int N> struct IsLane<Lane<T, N>> : std::true_type {};
template <typename S> inline constexpr bool is_lane = IsLane<S>::value;

template <typename T, int N> struct MaskOf<Lane<T, N>> { using type = LaneMask<T, N>; };

template <typename T, int N> struct Constants<Lane<T, N>> {
  static Lane<T, N> epsilon() noexcept { return Constants<T>::epsilon(); }
  static Lane<T, N> singularity_cos() noexcept { return Constants<T>::singularity_cos(); }
};

/// Lanes take the call sites' own-function formulas (tan theta as sin / cos, the helix's one sincos, the
/// tilt map's cos theta_c without a cos): the ones that vectorise (elementary.hpp, paper-notes C19).
namespace elementary {
template <typename T, int N> inline constexpr bool use_own<Lane<T, N>> = true;
}  // namespace elementary

// ---- selection --------------------------------------------------------------------------------------------

template <typename T, int N> Lane<T, N> select(LaneMask<T, N> m, Lane<T, N> a, Lane<T, N> b) noexcept {
  return Lane<T, N>(m.bits ? a.v : b.v);
}
template <typename T, int N> LaneMask<T, N> select(LaneMask<T, N> m, LaneMask<T, N> a, LaneMask<T, N> b) noexcept {
  return LaneMask<T, N>((m.bits & a.bits) | (~m.bits & b.bits));
}
template <typename T, int N, int R, int C>
Eigen::Matrix<Lane<T, N>, R, C> select(LaneMask<T, N> m, const Eigen::Matrix<Lane<T, N>, R, C>& a,
                                       const Eigen::Matrix<Lane<T, N>, R, C>& b) noexcept {
  Eigen::Matrix<Lane<T, N>, R, C> r;
  for (int j = 0; j < C; ++j)
    for (int i = 0; i < R; ++i) r(i, j) = select(m, a(i, j), b(i, j));
  return r;
}
template <typename T, int N, typename Dst, typename Src>
void assign_if(LaneMask<T, N> m, Dst& dst, const Src& value) noexcept {
  dst = select(m, Dst(value), dst);
}

/// std::min and std::max's lane-wise values (b < a ? b : a; a < b ? b : a), as Eigen's cwiseMin/Max use them.
template <typename T, int N> Lane<T, N> min(const Lane<T, N>& a, const Lane<T, N>& b) noexcept {
  return select(b < a, b, a);
}
template <typename T, int N> Lane<T, N> max(const Lane<T, N>& a, const Lane<T, N>& b) noexcept {
  return select(a < b, b, a);
}
template <typename T, int N> Lane<T, N> clamp(Lane<T, N> x, Lane<T, N> lo, Lane<T, N> hi) noexcept {
  return select(x > hi, hi, select(x < lo, lo, x));
}

// ---- arithmetic functions ---------------------------------------------------------------------------------

template <typename T, int N> Lane<T, N> abs(Lane<T, N> x) noexcept {
  using Bits = typename LaneMask<T, N>::Bits;
  using Int = typename LaneMask<T, N>::Int;
  const Bits magnitude = Bits{} + Int(~(Int(1) << (8 * sizeof(Int) - 1)));
  return Lane<T, N>(typename Lane<T, N>::Values(Bits(x.v) & magnitude));
}
template <typename T, int N> Lane<T, N> fabs(Lane<T, N> x) noexcept { return abs(x); }
/// 0 where x is finite, NaN otherwise (types.hpp's finite_residue, lane-wise).
template <typename T, int N> Lane<T, N> finite_residue(Lane<T, N> x) noexcept { return x - x; }
template <typename T, int N> LaneMask<T, N> isfinite(Lane<T, N> x) noexcept { return x - x == Lane<T, N>(0); }

namespace detail {
/// f applied lane by lane, where `where` is set (the rare path of a lane-wise function), x elsewhere.
template <typename T, int N, class F> Lane<T, N> each_where(LaneMask<T, N> where, Lane<T, N> r, F&& f) noexcept {
  for (int i = 0; i < N; ++i)
    if (where[i]) r.set(i, f(i));
  return r;
}
// The rare paths of the hot functions below, out of line so that the common path keeps its values in
// registers (no spill, no stack frame): the C library's function in the lanes of `where`.
template <typename T, int N>
[[gnu::cold, gnu::noinline]] void libm_sincos_where(LaneMask<T, N> where, Lane<T, N> x,
                                                    SinCos<Lane<T, N>>& r) noexcept {
  r.sin = each_where(where, r.sin, [&](int i) { return std::sin(x[i]); });
  r.cos = each_where(where, r.cos, [&](int i) { return std::cos(x[i]); });
}
template <typename T, int N>
[[gnu::cold, gnu::noinline]] Lane<T, N> libm_atan2_where(LaneMask<T, N> where, Lane<T, N> y, Lane<T, N> x,
                                                         Lane<T, N> r) noexcept {
  return each_where(where, r, [&](int i) { return std::atan2(y[i], x[i]); });
}
template <typename T, int N>
[[gnu::cold, gnu::noinline]] Lane<T, N> fmod_where(LaneMask<T, N> where, Lane<T, N> x, Lane<T, N> y,
                                                   Lane<T, N> r) noexcept {
  return each_where(where, r, [&](int i) { return std::fmod(x[i], y[i]); });
}
}  // namespace detail

/// Correctly rounded, as std::sqrt (one vsqrtpd / vsqrtps: the vector extension's loop is vectorised).
template <typename T, int N> Lane<T, N> sqrt(Lane<T, N> x) noexcept {
  Lane<T, N> r;
  for (int i = 0; i < N; ++i) r.v[i] = __builtin_sqrt(x.v[i]);
  return r;
}

/// The cold functions (parameters only, or a rare lane): the C library's, lane by lane.
template <typename T, int N> Lane<T, N> tan(Lane<T, N> x) noexcept {
  return detail::each_where(LaneMask<T, N>(true), x, [&](int i) { return std::tan(x[i]); });
}
template <typename T, int N> Lane<T, N> expm1(Lane<T, N> x) noexcept {
  return detail::each_where(LaneMask<T, N>(true), x, [&](int i) { return std::expm1(x[i]); });
}
template <typename T, int N> Lane<T, N> fmod(Lane<T, N> x, Lane<T, N> y) noexcept {
  return detail::each_where(LaneMask<T, N>(true), x, [&](int i) { return std::fmod(x[i], y[i]); });
}
template <typename T, int N> Lane<T, N> asin(Lane<T, N> x) noexcept {
  return detail::each_where(LaneMask<T, N>(true), x, [&](int i) { return std::asin(x[i]); });
}

/// sin and cos together: elementary.hpp's kernels (FreeBSD msun k_sin.c / k_cos.c for double, Cephes
/// sinf.c / cosf.c for float) after one Cody-Waite reduction by pi/2 (e_rem_pio2.c's first round in double,
/// Cephes's four parts in float); the quadrant by selects. Lanes beyond the reduction's range, Inf and NaN:
/// std::sin / std::cos.
template <typename T, int N> SinCos<Lane<T, N>> sincos(Lane<T, N> x) noexcept {
  using L = Lane<T, N>;
  using M = LaneMask<T, N>;
  using Bits = typename M::Bits;
  namespace d = elementary::detail;
  L s, c;
  const L ax = abs(x);
  M in_range;
  if constexpr (std::is_same_v<T, double>) {
    in_range = ax < L(d::medium_limit);
    // fn = round(x 2/pi) by the 1.5 2^52 shift; n, its low bits, read from the shifted value's own bits
    // (its last mantissa bits are n mod 2^51: exact) instead of a conversion, which AVX2 has not for 64 bits
    const L shifted = x * L(d::invpio2) + L(0x1.8p52);
    const L fn = shifted - L(0x1.8p52);
    // e_rem_pio2.c, first round (85 bits): y0 + y1 = x - fn pi/2
    const L r = x - fn * L(d::pio2_1);
    const L w = fn * L(d::pio2_1t);
    const L y0 = r - w, y1 = (r - y0) - w;
    const Bits n = Bits(shifted.v);
    // k_sin.c / k_cos.c with the tail y1
    const L z = y0 * y0, ww = z * z;
    const L rs = L(d::S2) + z * (L(d::S3) + z * L(d::S4)) + z * ww * (L(d::S5) + z * L(d::S6));
    const L v = z * y0;
    const L ks = y0 - ((z * (L(0.5) * y1 - v * rs) - y1) - v * L(d::S1));
    const L rc = z * (L(d::C1) + z * (L(d::C2) + z * L(d::C3))) + ww * ww * (L(d::C4) + z * (L(d::C5) + z * L(d::C6)));
    const L hz = L(0.5) * z, vc = L(1) - hz;
    const L kc = vc + (((L(1) - vc) - hz) + (z * rc - y0 * y1));
    const M swap((n & 1) != 0), neg_s((n & 2) != 0), neg_c(((n + 1) & 2) != 0);
    const L a = select(swap, kc, ks), b = select(swap, ks, kc);
    s = select(neg_s, -a, a);
    c = select(neg_c, -b, b);
    // sin x = x below 2^-27 (keeps -0)
    s = select(ax < L(0x1p-27), x, s);
    c = select(ax < L(0x1p-27), L(1), c);
  } else {
    in_range = ax <= L(d::fmedium_limit);
    const L fn = (x * L(d::finvpio2) + L(0x1.8p23f)) - L(0x1.8p23f);
    const L r = (((x - fn * L(d::fP1)) - fn * L(d::fP2)) - fn * L(d::fP3)) - fn * L(d::fP4);
    const Bits n = __builtin_convertvector(fn.v, Bits);
    const L z = r * r;
    const L ks = ((L(d::fs0) * z + L(d::fs1)) * z + L(d::fs2)) * z * r + r;
    const L kc = (((L(d::fc0) * z + L(d::fc1)) * z + L(d::fc2)) * z * z - L(0.5f) * z) + L(1);
    const M swap((n & 1) != 0), neg_s((n & 2) != 0), neg_c(((n + 1) & 2) != 0);
    const L a = select(swap, kc, ks), b = select(swap, ks, kc);
    s = select(neg_s, -a, a);
    c = select(neg_c, -b, b);
    s = select(ax < L(0x1p-12f), x, s);
    c = select(ax < L(0x1p-12f), L(1), c);
  }
  SinCos<L> r{s, c};
  if (!all(in_range)) detail::libm_sincos_where(!in_range, x, r);
  return r;
}
/// The library's call sites take sin and cos together through elementary::sincos, whose fallback for a type
/// that is not float or double is detail::libm_sincos (two calls): for the lanes of one register, one.
namespace elementary::detail {
template <> inline SinCos<Lane<double, 4>> libm_sincos<Lane<double, 4>>(Lane<double, 4> x) noexcept {
  return bioquad::sincos(x);
}
template <> inline SinCos<Lane<float, 8>> libm_sincos<Lane<float, 8>>(Lane<float, 8> x) noexcept {
  return bioquad::sincos(x);
}
}  // namespace elementary::detail
/// 1 - exp(-x) and exp(-x) of filter coefficients (parameters and the period only: cold), lane by lane with
/// the scalar call sites' own choice (elementary::chosen), so that a lane's coefficient is its drone's.
namespace elementary {
template <typename L> L lane_by_lane_one_minus_exp_neg(L x) noexcept {
  return bioquad::detail::each_where(typename L::Mask(true), x, [&](int i) { return chosen::one_minus_exp_neg(x[i]); });
}
template <typename L> L lane_by_lane_exp_neg(L x) noexcept {
  return bioquad::detail::each_where(typename L::Mask(true), x, [&](int i) { return chosen::exp_neg(x[i]); });
}
template <> inline Lane<double, 4> one_minus_exp_neg<Lane<double, 4>>(Lane<double, 4> x) noexcept {
  return lane_by_lane_one_minus_exp_neg(x);
}
template <> inline Lane<float, 8> one_minus_exp_neg<Lane<float, 8>>(Lane<float, 8> x) noexcept {
  return lane_by_lane_one_minus_exp_neg(x);
}
template <> inline Lane<double, 4> exp_neg<Lane<double, 4>>(Lane<double, 4> x) noexcept {
  return lane_by_lane_exp_neg(x);
}
template <> inline Lane<float, 8> exp_neg<Lane<float, 8>>(Lane<float, 8> x) noexcept { return lane_by_lane_exp_neg(x); }
}  // namespace elementary

template <typename T, int N> Lane<T, N> sin(Lane<T, N> x) noexcept { return sincos(x).sin; }
template <typename T, int N> Lane<T, N> cos(Lane<T, N> x) noexcept { return sincos(x).cos; }

namespace detail {
template <typename T, int N>
[[gnu::cold, gnu::noinline]] Lane<T, N> libm_log_where(LaneMask<T, N> where, Lane<T, N> x, Lane<T, N> r) noexcept {
  return each_where(where, r, [&](int i) { return std::log(x[i]); });
}
}  // namespace detail

/// The natural logarithm: FreeBSD msun e_log.c's method in every lane of a positive normal x (x = 2^k (1 + f)
/// with sqrt(2)/2 <= 1 + f < sqrt(2), s = f / (2 + f), its Lg1-Lg7 polynomial, and of its two final forms
/// the one e_log.c takes for that f), without e_log.c's shortcut for |f| < 2^-20. Other lanes (zero,
/// negative, subnormal, Inf, NaN) and lanes of float: std::log. Within 1 ulp of the C library's
/// (tests/test_lane.cpp).
template <typename T, int N> Lane<T, N> log(Lane<T, N> x) noexcept {
  using L = Lane<T, N>;
  using M = LaneMask<T, N>;
  if constexpr (!std::is_same_v<T, double>) {
    return detail::libm_log_where(M(true), x, x);
  } else {
    using Bits = typename M::Bits;
    const Bits bits = Bits(x.v);
    const M regular = x >= L(0x1p-1022) && x <= L(std::numeric_limits<double>::max());
    const Bits mantissa = bits & (Bits{} + std::int64_t(0x000fffffffffffff));
    // 1 + f in [sqrt(2)/2, sqrt(2)): the exponent of 1 or of 1/2 by the mantissa's high bits (e_log.c)
    const Bits half =
        (mantissa + (Bits{} + std::int64_t(0x95f6400000000))) & (Bits{} + std::int64_t(0x0010000000000000));
    const L reduced(typename L::Values(mantissa | (half ^ (Bits{} + std::int64_t(0x3ff0000000000000)))));
    const Bits k = ((bits >> 52) & (Bits{} + std::int64_t(0x7ff))) - (Bits{} + std::int64_t(1023)) + (half >> 52);
    // k as a double, exactly, by the 1.5 2^52 shift (AVX2 has no 64-bit integer conversion)
    const L dk = L(typename L::Values((k + (Bits{} + std::int64_t(0x4338000000000000))))) - L(0x1.8p52);
    const L f = reduced - L(1);
    const L s = f / (L(2) + f), z = s * s, w = z * z;
    const L t1 =
        w * (L(3.999999999940941908e-01) + w * (L(2.222219843214978396e-01) + w * L(1.531383769920937332e-01)));
    const L t2 =
        z * (L(6.666666666666735130e-01) +
             w * (L(2.857142874366239149e-01) + w * (L(1.818357216161805012e-01) + w * L(1.479819860511658591e-01))));
    const L R = t2 + t1;
    const L ln2_hi(6.93147180369123816490e-01), ln2_lo(1.90821492927058770002e-10);
    const Bits hx = mantissa >> 32;
    const M large((((hx - (Bits{} + std::int64_t(0x6147a))) | ((Bits{} + std::int64_t(0x6b851)) - hx)) > 0));
    const L hfsq = L(0.5) * f * f;
    const L with_hfsq = dk * ln2_hi - ((hfsq - (s * (hfsq + R) + dk * ln2_lo)) - f);
    const L without = dk * ln2_hi - ((s * (f - R) - dk * ln2_lo) - f);
    L r = select(large, with_hfsq, without);
    if (!all(regular)) r = detail::libm_log_where(!regular, x, r);
    return r;
  }
}

/// sin and cos of x near an angle a whose sin and cos are known (`at_a`): with d = x - a, the angle-sum
/// formulas sin a + (sin a (cos d - 1) + cos a sin d) and likewise for cos, sin d and cos d - 1 by their
/// Taylor series to d^7 and d^8 (the first term left out is below 1e-19 for |d| <= 2^-5). Within a few
/// ulps of 1 of sincos(x) (absolute; tests/test_lane.cpp); the lanes with |d| > 2^-5 take sincos(x) itself.
/// For a Runge-Kutta stage's angles from those of its step's start (the batched engine's RK4).
template <typename T, int N>
SinCos<Lane<T, N>> sincos_near(const SinCos<Lane<T, N>>& at_a, Lane<T, N> a, Lane<T, N> x) noexcept {
  using L = Lane<T, N>;
  const L d = x - a, z = d * d;
  const L sin_d = d + d * z * (L(T(-1) / T(6)) + z * (L(T(1) / T(120)) + z * L(T(-1) / T(5040))));
  const L cos_d_m1 = z * (L(T(-0.5)) + z * (L(T(1) / T(24)) + z * (L(T(-1) / T(720)) + z * L(T(1) / T(40320)))));
  SinCos<L> r{at_a.sin + (at_a.sin * cos_d_m1 + at_a.cos * sin_d), at_a.cos + (at_a.cos * cos_d_m1 - at_a.sin * sin_d)};
  const LaneMask<T, N> far = !(abs(d) <= L(T(0x1p-5)));  // NaN too
  if (any(far)) {
    const SinCos<L> full = sincos(x);
    r.sin = select(far, full.sin, r.sin);
    r.cos = select(far, full.cos, r.cos);
  }
  return r;
}

/// atan2(y, x): |u| = min/max of |x|, |y| <= 1, reduced about pi/4 to |u| <= tan(pi/8), then the
/// polynomial of FreeBSD msun s_atan.c (double) or s_atanf.c (float) on |u| < 7/16, the octant and the
/// signs by selects. Lanes with a non-finite argument or x = y = 0: std::atan2 (C99 Annex F's values).
template <typename T, int N> Lane<T, N> atan2(Lane<T, N> y, Lane<T, N> x) noexcept {
  using L = Lane<T, N>;
  using M = LaneMask<T, N>;
  const L ax = abs(x), ay = abs(y);
  const M swap = ay > ax;
  const L hi = select(swap, ay, ax), lo = select(swap, ax, ay);
  const M regular = isfinite(x) && isfinite(y) && hi > L(0);
  const L u0 = lo / select(regular, hi, L(1));
  const M far = u0 > L(T(0.41421356237309504880));  // tan(pi/8)
  const L u = select(far, (u0 - L(1)) / (u0 + L(1)), u0);
  const L z = u * u, w = z * z;
  L poly;
  L pio4_hi, pio4_lo, pio2_hi, pio2_lo, pi_hi, pi_lo;
  if constexpr (std::is_same_v<T, double>) {
    // s_atan.c: aT[0..10]
    const L s1 = z * (L(3.33333333333329318027e-01) +
                      w * (L(1.42857142725034663711e-01) +
                           w * (L(9.09088713343650656196e-02) +
                                w * (L(6.66107313738753120669e-02) +
                                     w * (L(4.97687799461593236017e-02) + w * L(1.62858201153657823623e-02))))));
    const L s2 = w * (L(-1.99999999998764832476e-01) +
                      w * (L(-1.11111104054623557880e-01) +
                           w * (L(-7.69187620504482999495e-02) +
                                w * (L(-5.83357013379057348645e-02) + w * L(-3.65315727442169155270e-02)))));
    poly = u - u * (s1 + s2);
    pio4_hi = L(7.8539816339744827900e-01);
    pio4_lo = L(3.0616169978683830179e-17);
    pio2_hi = L(1.57079632679489655800e+00);
    pio2_lo = L(6.12323399573676603587e-17);
    pi_hi = L(3.1415926535897931160e+00);
    pi_lo = L(1.2246467991473531772e-16);
  } else {
    // s_atanf.c: aT[0..4]
    const L s1 = z * (L(3.3333328366e-01f) + w * (L(1.4253635705e-01f) + w * L(6.1687607318e-02f)));
    const L s2 = w * (L(-1.9999158382e-01f) + w * L(-1.0648017377e-01f));
    poly = u - u * (s1 + s2);
    pio4_hi = L(7.8539818525e-01f);
    pio4_lo = L(-2.1855694603e-08f);
    pio2_hi = L(1.5707963705e+00f);
    pio2_lo = L(-4.3711388287e-08f);
    pi_hi = L(3.1415927410e+00f);
    pi_lo = L(-8.7422776573e-08f);
  }
  // angle of (hi, lo) in [0, pi/4]
  L a = select(far, pio4_hi + (poly + pio4_lo), poly);
  // octant: swapped -> pi/2 - a; x < 0 -> pi - a; then the sign of y
  a = select(swap, pio2_hi - (a - pio2_lo), a);
  a = select(x < L(0), pi_hi - (a - pi_lo), a);
  a = select(M(typename M::Bits(y.v) < 0), -a, a);  // the sign bit of y: atan2(-0, x > 0) = -0
  if (!all(regular)) a = detail::libm_atan2_where(!regular, y, x, a);
  return a;
}

// ---- the laws' scalar helpers, lane-wise (found by argument-dependent lookup from the laws) ----------------

/// types.hpp's sgn: -1, 0 or 1 per coefficient.
template <typename T, int N> Vec3<Lane<T, N>> sgn(const Vec3<Lane<T, N>>& v) noexcept {
  using L = Lane<T, N>;
  Vec3<L> r;
  for (int i = 0; i < 3; ++i) r[i] = select(L(0) < v[i], L(1), L(0)) - select(v[i] < L(0), L(1), L(0));
  return r;
}

/// types.hpp's wrap_pi, lane by lane the same operations (fmod only in the lanes that need it).
template <typename T, int N> Lane<T, N> wrap_pi(Lane<T, N> a) noexcept {
  using L = Lane<T, N>;
  const L two_pi = L(T(2) * pi<T>());
  const L shifted = a + L(pi<T>());
  const LaneMask<T, N> inside = shifted > L(0) && shifted < two_pi;
  a = shifted;
  if (!all(inside)) a = detail::fmod_where(!inside, shifted, two_pi, a);
  a = select(a <= L(0), a + two_pi, a);
  return a - L(pi<T>());
}

namespace detail {
template <typename T, int N>
[[gnu::cold, gnu::noinline]] Lane<T, N> expm1_relaxation_where(LaneMask<T, N> where, Lane<T, N> x, Lane<T, N> lambda,
                                                               Lane<T, N> dt_s, Lane<T, N> r) noexcept {
  return each_where(where, r, [&](int i) {
    return std::abs(x[i]) > Constants<T>::epsilon() ? -std::expm1(-x[i]) / lambda[i] : dt_s[i];
  });
}
}  // namespace detail

/// shunting.hpp's relaxation_factor, (1 - exp(-x)) / lambda: dt_s phi1(-x) by elementary.hpp's series in
/// its longest form for |x| <= 1/4 (every lane, no branch); -expm1(-x) / lambda beyond (dt_s below epsilon),
/// only in the lanes that need it.
template <typename T, int N> Lane<T, N> relaxation_factor(Lane<T, N> x, Lane<T, N> lambda, Lane<T, N> dt_s) noexcept {
  using L = Lane<T, N>;
  const L z = -x;
  constexpr T c1 = T(1) / T(2), c2 = T(1) / T(6), c3 = T(1) / T(24), c4 = T(1) / T(120), c5 = T(1) / T(720),
              c6 = T(1) / T(5040), c7 = T(1) / T(40320), c8 = T(1) / T(362880), c9 = T(1) / T(3628800),
              c10 = T(1) / T(39916800), c11 = T(1) / T(479001600);
  L series;
  if constexpr (std::is_same_v<T, double>) {
    series =
        L(1) +
        z * (L(c1) +
             z * (L(c2) +
                  z * (L(c3) +
                       z * (L(c4) +
                            z * (L(c5) +
                                 z * (L(c6) + z * (L(c7) + z * (L(c8) + z * (L(c9) + z * (L(c10) + z * L(c11)))))))))));
  } else {
    series = L(1) + z * (L(c1) + z * (L(c2) + z * (L(c3) + z * (L(c4) + z * (L(c5) + z * L(c6))))));
  }
  L r = dt_s * series;
  const LaneMask<T, N> small = abs(x) <= L(elementary::detail::phi1_series_limit<T>());
  if (!all(small)) r = detail::expm1_relaxation_where(!small, x, lambda, dt_s, r);
  return r;
}

// ---- lanes and drones -------------------------------------------------------------------------------------

/// Lane i of a value, and setting it: for lanes, masks, Eigen matrices of lanes; on float, double and bool
/// (a lane of one) the value itself, so batch code is generic too.
template <typename T, int N> T get_lane(const Lane<T, N>& x, int i) noexcept { return x[i]; }
template <typename T, int N> void set_lane(Lane<T, N>& x, int i, T value) noexcept { x.set(i, value); }
template <typename T, int N> bool get_lane(const LaneMask<T, N>& x, int i) noexcept { return x[i]; }
template <typename T, int N> void set_lane(LaneMask<T, N>& x, int i, bool value) noexcept { x.set(i, value); }
template <typename T, int N, int R, int C>
Eigen::Matrix<T, R, C> get_lane(const Eigen::Matrix<Lane<T, N>, R, C>& x, int i) noexcept {
  Eigen::Matrix<T, R, C> r;
  for (int j = 0; j < C; ++j)
    for (int k = 0; k < R; ++k) r(k, j) = x(k, j)[i];
  return r;
}
template <typename T, int N, int R, int C>
void set_lane(Eigen::Matrix<Lane<T, N>, R, C>& x, int i, const Eigen::Matrix<T, R, C>& value) noexcept {
  for (int j = 0; j < C; ++j)
    for (int k = 0; k < R; ++k) x(k, j).set(i, value(k, j));
}

}  // namespace bioquad

namespace Eigen {
template <typename T, int N> struct NumTraits<bioquad::Lane<T, N>> : GenericNumTraits<bioquad::Lane<T, N>> {
  using Real = bioquad::Lane<T, N>;
  using NonInteger = bioquad::Lane<T, N>;
  using Nested = bioquad::Lane<T, N>;
  using Literal = bioquad::Lane<T, N>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 0,
    ReadCost = 1,
    AddCost = 1,
    MulCost = 1,
  };
  static Real epsilon() noexcept { return NumTraits<T>::epsilon(); }
  static Real dummy_precision() noexcept { return NumTraits<T>::dummy_precision(); }
  static Real highest() noexcept { return NumTraits<T>::highest(); }
  static Real lowest() noexcept { return NumTraits<T>::lowest(); }
  static int digits10() noexcept { return NumTraits<T>::digits10(); }
};
}  // namespace Eigen
