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
  double next() noexcept;
  /// sigma (element-wise) times three fresh N(0, 1) numbers.
  Vec3<double> next(const Vec3<double>& sigma) noexcept {
    Vec3<double> n;
    for (int i = 0; i < 3; ++i) n[i] = sigma[i] * next();
    return n;
  }

 private:
  /// Uniform on [0, 1): the top 53 bits of one engine output.
  double uniform() noexcept { return double(engine_() >> 11) * 0x1p-53; }

  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace bioquad::sim
