#include <bioquad/sim/noise.hpp>

#include <algorithm>
#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace bioquad::sim {
namespace {

constexpr std::uint64_t upper_mask = ~std::uint64_t(0) << 31;  // the top w - r = 33 bits
constexpr std::uint64_t lower_mask = ~upper_mask;
constexpr std::uint64_t matrix_a = 0xb5026f5aa96619e9ULL;

/// x[k] of the next state from the word m ahead (x_km), x[k] and x[k+1] ([rand.eng.mers]/4).
constexpr std::uint64_t twist(std::uint64_t x_km, std::uint64_t x_k, std::uint64_t x_k1) noexcept {
  const std::uint64_t y = (x_k & upper_mask) | (x_k1 & lower_mask);
  return x_km ^ (y >> 1) ^ ((y & 1) ? matrix_a : 0);
}

#if defined(__SSE2__)
/// twist() on two neighbouring words at once: x[k], x[k+1] from x_km[0..1], x_k[0..2].
inline void twist2(std::uint64_t* dst, const std::uint64_t* x_km, const std::uint64_t* x_k) noexcept {
  const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(x_k));
  const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(x_k + 1));
  const __m128i y = _mm_or_si128(_mm_and_si128(a, _mm_set1_epi64x(std::int64_t(upper_mask))),
                                 _mm_and_si128(b, _mm_set1_epi64x(std::int64_t(lower_mask))));
  // (y & 1) ? a : 0 as (0 - (y & 1)) & a
  const __m128i odd = _mm_sub_epi64(_mm_setzero_si128(), _mm_and_si128(y, _mm_set1_epi64x(1)));
  const __m128i mag = _mm_and_si128(odd, _mm_set1_epi64x(std::int64_t(matrix_a)));
  const __m128i km = _mm_loadu_si128(reinterpret_cast<const __m128i*>(x_km));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(dst), _mm_xor_si128(_mm_xor_si128(km, _mm_srli_epi64(y, 1)), mag));
}
#endif

}  // namespace

Mt19937_64::Mt19937_64(std::uint64_t seed) noexcept {
  x_[0] = seed;
  for (int i = 1; i < n; ++i) x_[i] = 6364136223846793005ULL * (x_[i - 1] ^ (x_[i - 1] >> 62)) + std::uint64_t(i);
}

void Mt19937_64::regenerate() noexcept {
  // In place, in increasing k: x[k] is replaced after x[k + 1] was read (the next word is still the old
  // one) and x[k + m - n] before k (for k >= n - m those are already the new ones), as [rand.eng.mers]
  // orders the recurrence. Two words at a time keep that order: each pair reads only words it has not
  // yet replaced or that were replaced before it.
  int k = 0;
#if defined(__SSE2__)
  for (; k + 1 < n - m; k += 2) twist2(x_ + k, x_ + k + m, x_ + k);
#endif
  for (; k < n - m; ++k) x_[k] = twist(x_[k + m], x_[k], x_[k + 1]);
#if defined(__SSE2__)
  for (; k + 1 < n - 1; k += 2) twist2(x_ + k, x_ + k + m - n, x_ + k);
#endif
  for (; k < n - 1; ++k) x_[k] = twist(x_[k + m - n], x_[k], x_[k + 1]);
  x_[n - 1] = twist(x_[m - 1], x_[n - 1], x_[0]);
  next_ = 0;
}

void Mt19937_64::uniforms(double* out, int count) noexcept {
  int i = 0;
#if defined(__SSE2__)
  // Whole blocks of two words within the current state: tempered, shifted and converted two at a time.
  // The conversion of v < 2^53 is exact (v = hi 2^32 + lo, each part exact in a double, the sum too), so
  // it is the value double(v) of the scalar path.
  const int block = std::min(count, n - next_) & ~1;
  const __m128i lo_mask = _mm_set1_epi64x(0xffffffffLL);
  const __m128i lo_bias = _mm_set1_epi64x(0x4330000000000000LL);  // 2^52
  const __m128i hi_bias = _mm_set1_epi64x(0x4530000000000000LL);  // 2^84
  const __m128d bias = _mm_set1_pd(0x1p84 + 0x1p52);
  const std::uint64_t* words = x_ + next_;
  for (; i < block; i += 2) {
    __m128i z = _mm_loadu_si128(reinterpret_cast<const __m128i*>(words + i));
    z = _mm_xor_si128(z, _mm_and_si128(_mm_srli_epi64(z, 29), _mm_set1_epi64x(0x5555555555555555LL)));
    z = _mm_xor_si128(z, _mm_and_si128(_mm_slli_epi64(z, 17), _mm_set1_epi64x(0x71d67fffeda60000LL)));
    z = _mm_xor_si128(z, _mm_and_si128(_mm_slli_epi64(z, 37), _mm_set1_epi64x(std::int64_t(0xfff7eee000000000ULL))));
    z = _mm_xor_si128(z, _mm_srli_epi64(z, 43));
    const __m128i v = _mm_srli_epi64(z, 11);
    const __m128d lo = _mm_castsi128_pd(_mm_or_si128(_mm_and_si128(v, lo_mask), lo_bias));
    const __m128d hi = _mm_castsi128_pd(_mm_or_si128(_mm_srli_epi64(v, 32), hi_bias));
    // (hi - (2^84 + 2^52)) + lo: hi - bias = hi_part - 2^52 exactly, and adding lo (2^52 + lo_part) exactly
    const __m128d d = _mm_add_pd(_mm_sub_pd(hi, bias), lo);
    _mm_storeu_pd(out + i, _mm_mul_pd(d, _mm_set1_pd(0x1p-53)));
  }
  next_ += block;
#endif
  for (; i < count; ++i) out[i] = double((*this)() >> 11) * 0x1p-53;
}

void NormalSource::pair(double& first, double& second) noexcept {
  const double u = uniform();
  const double v = uniform();
  box_muller(u, v, first, second);
}

void NormalSource::fill(double* out, int count) noexcept {
  int i = 0;
  if (count > 0 && has_spare_) {
    out[i++] = spare_;
    has_spare_ = false;
  }
  // Whole pairs from blocks of uniforms drawn at once: the uniforms pair() would draw, in its order.
  constexpr int block = 16;
  while (i + 1 < count) {
    const int pairs = std::min((count - i) / 2, block / 2);
    double u[block];
    engine_.uniforms(u, 2 * pairs);
    for (int j = 0; j < pairs; ++j) box_muller(u[2 * j], u[2 * j + 1], out[i + 2 * j], out[i + 2 * j + 1]);
    i += 2 * pairs;
  }
  if (i < count) {
    pair(out[i], spare_);
    has_spare_ = true;
  }
}

}  // namespace bioquad::sim
