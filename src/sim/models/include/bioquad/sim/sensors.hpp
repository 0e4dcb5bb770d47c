#pragma once
/// @file sensors.hpp
/// Seeded sensor models for the estimator (bioquad/estimator.hpp): an IMU (gyro and accelerometer white
/// noise, constant bias, bias random walk, sample rate, latency) and a position/velocity sensor (motion
/// capture or GNSS-like) at its own rate and delay. The noise model is the usual one of inertial sensor
/// data sheets and of IEEE Std 952-1997 (angle/velocity random walk N as a noise density, rate random walk
/// K as the bias walk): a sample at rate f has white noise N sqrt(f), the bias moves by K sqrt(1 / f) n.
///
/// Both sensors take a sample at t_k = k / rate from the truth of the first observation at or after t_k
/// (the simulator observes at its control rate and requires the sensor's rate to divide it, so that is
/// the truth at t_k) and deliver it at t_k + latency.

#include <bioquad/estimator.hpp>
#include <bioquad/sim/noise.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace bioquad::sim {

struct ImuModelParams {
  double rate_hz = 1000;                                ///< sample rate [Hz]
  double latency_s = 0;                                 ///< delivery delay [s]
  double gyro_noise_density = 0;                        ///< N_g [rad/s/sqrt(Hz)]
  double accel_noise_density = 0;                       ///< N_a [m/s^2/sqrt(Hz)]
  Vec3<double> gyro_bias_radps = Vec3<double>::Zero();  ///< initial gyro bias [rad/s]
  Vec3<double> accel_bias_mps2 = Vec3<double>::Zero();  ///< initial accelerometer bias [m/s^2]
  double gyro_bias_walk = 0;                            ///< K_g [rad/s^2/sqrt(Hz)] = [rad/s/sqrt(s)]
  double accel_bias_walk = 0;                           ///< K_a [m/s^3/sqrt(Hz)]
  std::uint64_t seed = 1;
};

struct PositionSensorParams {
  double rate_hz = 50;            ///< sample rate [Hz]
  double delay_s = 0;             ///< delivery delay [s]
  double position_noise_m = 0;    ///< standard deviation per axis [m]
  double velocity_noise_mps = 0;  ///< standard deviation per axis [m/s]
  double heading_noise_rad = 0;   ///< standard deviation [rad]
  bool velocity = false;          ///< also measures velocity (GNSS-like)
  bool heading = true;            ///< also measures heading (motion capture)
  std::uint64_t seed = 2;
};

/// What the simulator knows at time t.
struct SensedTruth {
  Vec3<double> p_W = Vec3<double>::Zero();
  Vec3<double> v_W = Vec3<double>::Zero();
  double psi = 0;
  Vec3<double> w_B = Vec3<double>::Zero();
  Vec3<double> specific_force_B = Vec3<double>::Zero();  ///< R_WB^T (a_W + g e3) [m/s^2]
};

template <typename Sample> struct Delivered {
  double taken_s;      ///< when the sample was taken [s]
  double delivered_s;  ///< when it reaches the flight computer [s]
  Sample sample;
};

/// A first-in first-out queue of the samples in flight (taken, not yet delivered) on a ring buffer: sized
/// once for the sensor's delay, so a flight does not allocate per sample (a std::deque allocates a block
/// every few samples); it grows (doubling) only if more are ever in flight than the delay allows.
template <typename T> class DelayQueue {
 public:
  /// Room for the samples taken at `rate_hz` during `delay_s`, plus the one being taken and one spare.
  void reserve_for(double rate_hz, double delay_s) {
    const double in_flight = std::ceil(rate_hz * delay_s);
    slots_.resize(std::size_t(in_flight < 1e6 ? in_flight : 1e6) + 2);
    head_ = size_ = 0;
  }
  bool empty() const noexcept { return size_ == 0; }
  std::size_t size() const noexcept { return size_; }
  std::size_t capacity() const noexcept { return slots_.size(); }
  const T& front() const noexcept { return slots_[head_]; }
  void push_back(const T& item) {
    if (size_ == slots_.size()) grow();
    slots_[(head_ + size_) % slots_.size()] = item;
    ++size_;
  }
  void pop_front() noexcept {
    head_ = (head_ + 1) % slots_.size();
    --size_;
  }

 private:
  void grow() {
    std::vector<T> bigger(slots_.empty() ? 2 : 2 * slots_.size());
    for (std::size_t i = 0; i < size_; ++i) bigger[i] = slots_[(head_ + i) % slots_.size()];
    slots_ = std::move(bigger);
    head_ = 0;
  }
  std::vector<T> slots_;
  std::size_t head_ = 0, size_ = 0;
};

class ImuModel {
 public:
  /// Throws std::invalid_argument naming a bad parameter.
  explicit ImuModel(const ImuModelParams& prm);
  /// Feed the truth at time t_s (non-decreasing); samples due up to t_s are taken.
  void observe(double t_s, const SensedTruth& truth);
  /// Pops the next sample delivered by t_s; false when none is.
  bool poll(double t_s, Delivered<ImuSample<double>>& out);
  const Vec3<double>& gyro_bias() const noexcept { return gyro_bias_; }
  const Vec3<double>& accel_bias() const noexcept { return accel_bias_; }
  const ImuModelParams& params() const noexcept { return prm_; }

 private:
  ImuModelParams prm_;
  NormalSource normal_;
  Vec3<double> gyro_bias_, accel_bias_;
  long next_index_ = 0;
  DelayQueue<Delivered<ImuSample<double>>> queue_;
};

class PositionSensorModel {
 public:
  explicit PositionSensorModel(const PositionSensorParams& prm);
  void observe(double t_s, const SensedTruth& truth);
  /// Pops the next sample delivered by t_s; its age_s is the delay.
  bool poll(double t_s, Delivered<PositionSample<double>>& out);
  const PositionSensorParams& params() const noexcept { return prm_; }

 private:
  PositionSensorParams prm_;
  NormalSource normal_;
  long next_index_ = 0;
  DelayQueue<Delivered<PositionSample<double>>> queue_;
};

}  // namespace bioquad::sim
