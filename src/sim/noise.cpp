#include <bioquad/sim/noise.hpp>

#include <cmath>

namespace bioquad::sim {

void NormalSource::pair(double& first, double& second) noexcept {
  const double u1 = 1 - uniform();  // (0, 1]: log(u1) is finite
  const double u2 = uniform();
  const double radius = std::sqrt(-2 * std::log(u1));
  const double angle = 2 * pi<double>() * u2;
  first = radius * std::cos(angle);
  second = radius * std::sin(angle);
}

void NormalSource::fill(double* out, int count) noexcept {
  int i = 0;
  if (count > 0 && has_spare_) {
    out[i++] = spare_;
    has_spare_ = false;
  }
  for (; i + 1 < count; i += 2) pair(out[i], out[i + 1]);
  if (i < count) {
    pair(out[i], spare_);
    has_spare_ = true;
  }
}

}  // namespace bioquad::sim
