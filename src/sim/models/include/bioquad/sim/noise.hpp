#pragma once
/// @file noise.hpp
/// Seeded standard normal numbers, the same on every platform: the engine is MT19937-64, whose output the
/// C++ standard fixes (std::mt19937_64; Mt19937_64 below gives the same numbers, faster), and the Gaussian
/// is made here by Box-Muller (std::normal_distribution's algorithm is left to each standard library, so
/// its numbers differ between them).

#include <bioquad/types.hpp>

#include <cmath>
#include <cstdint>
#include <type_traits>

namespace bioquad::sim {

/// The 64-bit Mersenne Twister of [rand.predef] (std::mt19937_64: w = 64, n = 312, m = 156, r = 31, its
/// seeding by one integer and its tempering): the numbers std::mt19937_64 gives for the same seed, in the
/// same order (test_sensors checks them against the standard library's). It differs in cost only: the state
/// is regenerated two words at a time and uniforms() tempers a block of outputs at once (SSE2 on x86-64).
class Mt19937_64 {
 public:
  static constexpr int n = 312, m = 156;
  explicit Mt19937_64(std::uint64_t seed) noexcept;
  /// The next output.
  std::uint64_t operator()() noexcept {
    if (next_ >= n) regenerate();
    return temper(x_[next_++]);
  }
  /// The next `count` outputs as uniforms on [0, 1), each double(output >> 11) * 2^-53 (the top 53 bits).
  void uniforms(double* out, int count) noexcept;

  /// The n words of the state (the seeded words until the first output).
  const std::uint64_t* state() const noexcept { return x_; }
  static constexpr std::uint64_t temper(std::uint64_t z) noexcept {
    z ^= (z >> 29) & 0x5555555555555555ULL;
    z ^= (z << 17) & 0x71d67fffeda60000ULL;
    z ^= (z << 37) & 0xfff7eee000000000ULL;
    return z ^ (z >> 43);
  }

 private:
  void regenerate() noexcept;

  std::uint64_t x_[n];
  int next_ = n;  ///< index of the next word of x_ to temper; n: regenerate first
};

/// Box-Muller on two uniforms u, v of [0, 1): sqrt(-2 log(1 - u)) times cos(2 pi v) into first and
/// sin(2 pi v) into second. For float and double with the C library's functions; for lanes (lane.hpp:
/// the batched engine, many drones' numbers at once) with the lanes' log and one sincos, the same numbers
/// to their rounding.
template <typename S> void box_muller(S u, S v, S& first, S& second) noexcept {
  using std::log;
  using std::sqrt;
  const S u1 = S(1) - u;  // (0, 1]: log(u1) is finite
  const S radius = sqrt(S(-2) * log(u1));
  const S angle = S(2 * pi<double>()) * v;
  if constexpr (std::is_floating_point_v<S>) {
    first = radius * std::cos(angle);
    second = radius * std::sin(angle);
  } else {
    const auto trig = sincos(angle);
    first = radius * trig.cos;
    second = radius * trig.sin;
  }
}

class NormalSource {
 public:
  explicit NormalSource(std::uint64_t seed) noexcept : engine_(seed) {}

  /// The next N(0, 1) number. Box-Muller gives two from two uniforms; the second is kept for the next call.
  double next() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double first = 0;
    pair(first, spare_);
    has_spare_ = true;
    return first;
  }
  /// sigma (element-wise) times three fresh N(0, 1) numbers.
  Vec3<double> next(const Vec3<double>& sigma) noexcept {
    double n[3];
    fill(n, 3);
    return {sigma[0] * n[0], sigma[1] * n[1], sigma[2] * n[2]};
  }
  /// The next `count` numbers into out: the numbers `count` calls of next() give, in their order.
  void fill(double* out, int count) noexcept;

 private:
  /// Uniform on [0, 1): the top 53 bits of one engine output.
  double uniform() noexcept { return double(engine_() >> 11) * 0x1p-53; }
  /// One Box-Muller pair from two fresh uniforms: the cosine branch, then the sine branch.
  void pair(double& first, double& second) noexcept;

  Mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace bioquad::sim
