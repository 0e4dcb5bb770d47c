#include <bioquad/sim/noise.hpp>

#include <cmath>

namespace bioquad::sim {

double NormalSource::next() noexcept {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = 1 - uniform();  // (0, 1]: log(u1) is finite
  const double u2 = uniform();
  const double radius = std::sqrt(-2 * std::log(u1));
  const double angle = 2 * pi<double>() * u2;
  spare_ = radius * std::sin(angle);
  has_spare_ = true;
  return radius * std::cos(angle);
}

}  // namespace bioquad::sim
