#pragma once
/// @file lane_streams.hpp
/// W Mersenne Twisters side by side, one per drone of a lane group: each lane gives the numbers of
/// Mt19937_64 (noise.hpp) for its seed, word for word, with the states interleaved so that the
/// regeneration, the tempering and the conversion to uniforms take one vector operation for all W.
/// Integer arithmetic: the same bits as the scalar engine, not only the same numbers to rounding.

#include <bioquad/lane.hpp>
#include <bioquad/sim/noise.hpp>

#include <cstdint>

namespace bioquad::sim {

template <int W> class LaneMt19937_64 {
  /// W values of T in one GCC vector (T a template parameter: GCC sizes a vector of a dependent type only).
  template <typename T> struct VectorOf { typedef T type __attribute__((vector_size(W * sizeof(T)))); };

 public:
  static constexpr int n = Mt19937_64::n, m = Mt19937_64::m;
  using Words = typename VectorOf<std::uint64_t>::type;
  using Doubles = typename VectorOf<double>::type;

  /// Lane i's stream starts as Mt19937_64(seed) (every lane: Mt19937_64(0) until set).
  void seed(int i, std::uint64_t seed) noexcept {
    const Mt19937_64 scalar(seed);
    for (int k = 0; k < n; ++k) x_[k][i] = scalar.state()[k];
    next_ = n;
  }
  LaneMt19937_64() noexcept {
    for (int i = 0; i < W; ++i) seed(i, 0);
  }

  /// The next uniform on [0, 1) of every lane: Mt19937_64::uniforms' double(output >> 11) 2^-53.
  Lane<double, W> uniform() noexcept {
    if (next_ >= n) regenerate();
    Words z = x_[next_++];
    z ^= (z >> 29) & std::uint64_t(0x5555555555555555ULL);
    z ^= (z << 17) & std::uint64_t(0x71d67fffeda60000ULL);
    z ^= (z << 37) & std::uint64_t(0xfff7eee000000000ULL);
    z ^= z >> 43;
    const Words v = z >> 11;
    // v < 2^53 as hi 2^32 + lo, each part exact in a double by its exponent bias, the sum exact too
    const Doubles lo = Doubles((v & std::uint64_t(0xffffffffULL)) | std::uint64_t(0x4330000000000000ULL));  // 2^52
    const Doubles hi = Doubles((v >> 32) | std::uint64_t(0x4530000000000000ULL));                           // 2^84
    return Lane<double, W>(((hi - (0x1p84 + 0x1p52)) + lo) * 0x1p-53);
  }

 private:
  /// Mt19937_64::regenerate's recurrence ([rand.eng.mers]/4), in place in increasing k, W streams at once.
  void regenerate() noexcept {
    // x[k] = x[k + m] ^ (y >> 1) ^ (y odd ? a : 0), y = the top bit of x[k] and the 31 low ones of x[k + 1]
    const auto twist = [](Words& x_k, const Words& x_km, const Words& x_k1) {
      const Words y = (x_k & ~std::uint64_t(0) << 31) | (x_k1 & ~(~std::uint64_t(0) << 31));
      const Words odd = Words{} - (y & std::uint64_t(1));  // all ones where y is odd
      x_k = x_km ^ (y >> 1) ^ (odd & std::uint64_t(0xb5026f5aa96619e9ULL));
    };
    for (int k = 0; k < n - m; ++k) twist(x_[k], x_[k + m], x_[k + 1]);
    for (int k = n - m; k < n - 1; ++k) twist(x_[k], x_[k + m - n], x_[k + 1]);
    twist(x_[n - 1], x_[m - 1], x_[0]);
    next_ = 0;
  }

  Words x_[n];
  int next_ = n;
};

}  // namespace bioquad::sim
