#include <bioquad/sim/sensors.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

namespace bioquad::sim {

namespace {
// Sample and delivery times are compared with a relative tolerance: k / rate and the simulator's own sum of
// steps differ in the last bits.
void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}
bool nonnegative(double x) { return std::isfinite(x) && x >= 0; }
}  // namespace

ImuModel::ImuModel(const ImuModelParams& prm)
    : prm_(prm), normal_(prm.seed), gyro_bias_(prm.gyro_bias_radps), accel_bias_(prm.accel_bias_mps2) {
  require(std::isfinite(prm.rate_hz) && prm.rate_hz > 0, "imu: rate must be > 0 Hz");
  require(nonnegative(prm.latency_s), "imu: latency must be finite and >= 0 s");
  require(nonnegative(prm.gyro_noise_density) && nonnegative(prm.accel_noise_density),
          "imu: noise densities must be finite and >= 0");
  require(nonnegative(prm.gyro_bias_walk) && nonnegative(prm.accel_bias_walk),
          "imu: bias random walks must be finite and >= 0");
  require(prm.gyro_bias_radps.allFinite() && prm.accel_bias_mps2.allFinite(), "imu: biases must be finite");
  queue_.reserve_for(prm.rate_hz, prm.latency_s);
}

void ImuModel::observe(double t_s, const SensedTruth& truth) {
  const double period = 1 / prm_.rate_hz;
  const double white_g = prm_.gyro_noise_density * std::sqrt(prm_.rate_hz);
  const double white_a = prm_.accel_noise_density * std::sqrt(prm_.rate_hz);
  const double walk_g = prm_.gyro_bias_walk * std::sqrt(period);
  const double walk_a = prm_.accel_bias_walk * std::sqrt(period);
  // IEEE Std 952-1997 noise model: white noise N sqrt(f), bias random walk K sqrt(1 / f)
  while (double(next_index_) * period <= t_s + 1e-9 * (period + std::abs(t_s))) {
    const double taken = double(next_index_) * period;
    ImuSample<double> s;
    s.gyro_B = truth.w_B + gyro_bias_ + normal_.next(Vec3<double>::Constant(white_g));
    s.accel_B = truth.specific_force_B + accel_bias_ + normal_.next(Vec3<double>::Constant(white_a));
    gyro_bias_ += normal_.next(Vec3<double>::Constant(walk_g));
    accel_bias_ += normal_.next(Vec3<double>::Constant(walk_a));
    queue_.push_back({taken, taken + prm_.latency_s, s});
    ++next_index_;
  }
}

bool ImuModel::poll(double t_s, Delivered<ImuSample<double>>& out) {
  if (queue_.empty() || queue_.front().delivered_s > t_s + 1e-9 * (1 + std::abs(t_s))) return false;
  out = queue_.front();
  queue_.pop_front();
  return true;
}

PositionSensorModel::PositionSensorModel(const PositionSensorParams& prm) : prm_(prm), normal_(prm.seed) {
  require(std::isfinite(prm.rate_hz) && prm.rate_hz > 0, "position_sensor: rate must be > 0 Hz");
  require(nonnegative(prm.delay_s), "position_sensor: delay must be finite and >= 0 s");
  require(
      nonnegative(prm.position_noise_m) && nonnegative(prm.velocity_noise_mps) && nonnegative(prm.heading_noise_rad),
      "position_sensor: noise standard deviations must be finite and >= 0");
  queue_.reserve_for(prm.rate_hz, prm.delay_s);
}

void PositionSensorModel::observe(double t_s, const SensedTruth& truth) {
  const double period = 1 / prm_.rate_hz;
  while (double(next_index_) * period <= t_s + 1e-9 * (period + std::abs(t_s))) {
    const double taken = double(next_index_) * period;
    PositionSample<double> s;
    s.p_W = truth.p_W + normal_.next(Vec3<double>::Constant(prm_.position_noise_m));
    s.has_velocity = prm_.velocity;
    if (prm_.velocity) s.v_W = truth.v_W + normal_.next(Vec3<double>::Constant(prm_.velocity_noise_mps));
    s.has_heading = prm_.heading;
    if (prm_.heading) s.psi = wrap_pi(truth.psi + prm_.heading_noise_rad * normal_.next());
    s.age_s = prm_.delay_s;
    queue_.push_back({taken, taken + prm_.delay_s, s});
    ++next_index_;
  }
}

bool PositionSensorModel::poll(double t_s, Delivered<PositionSample<double>>& out) {
  if (queue_.empty() || queue_.front().delivered_s > t_s + 1e-9 * (1 + std::abs(t_s))) return false;
  out = queue_.front();
  queue_.pop_front();
  return true;
}

}  // namespace bioquad::sim
