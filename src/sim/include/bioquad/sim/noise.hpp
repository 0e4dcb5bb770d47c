#pragma once
/// @file noise.hpp
/// Seeded standard normal numbers, the same on every platform: std::mt19937_64's output is fixed by the
/// C++ standard, and the Gaussian is made here by Box-Muller (std::normal_distribution's algorithm is
/// left to each standard library, so its numbers differ between them).

#include <bioquad/types.hpp>

#include <cstdint>
#include <random>

namespace bioquad::sim {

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

  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace bioquad::sim
