#include <bioquad/sim/noise.hpp>
#include <bioquad/sim/turbulence.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace bioquad::sim {

namespace {

constexpr double foot_m = 0.3048;
constexpr double knot_mps = 1852.0 / 3600.0;

/// int_0^T s^m exp(-beta s) ds for m = 0, 1, 2, beta >= 0: the power series where the closed form cancels.
double moment_integral(int m, double beta, double T) noexcept {
  const double x = beta * T;
  if (x < 0.5) {
    double sum = 0, term = 1;  // term = (-x)^n / n!
    for (int n = 0; n < 30; ++n) {
      sum += term / double(n + m + 1);
      term *= -x / double(n + 1);
    }
    return std::pow(T, m + 1) * sum;
  }
  const double e = std::exp(-x);
  if (m == 0) return -std::expm1(-x) / beta;
  if (m == 1) return (1 - e * (1 + x)) / (beta * beta);
  return (2 - e * (x * x + 2 * x + 2)) / (beta * beta * beta);
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

DrydenParams dryden_low_altitude(double altitude_m, TurbulenceSeverity severity) noexcept {
  // MIL-F-8785C low altitude, in feet; valid for 10 ft <= h <= 1000 ft
  const double h_ft = std::clamp(altitude_m / foot_m, 10.0, 1000.0);
  const double d = 0.177 + 0.000823 * h_ft;
  DrydenParams p;
  const double L_uv_ft = h_ft / std::pow(d, 1.2);
  p.scale_m = Vec3<double>(L_uv_ft, L_uv_ft, h_ft) * foot_m;
  double w20_kt = 0;
  switch (severity) {
    case TurbulenceSeverity::none:
      w20_kt = 0;
      break;
    case TurbulenceSeverity::light:
      w20_kt = 15;
      break;
    case TurbulenceSeverity::moderate:
      w20_kt = 30;
      break;
    case TurbulenceSeverity::severe:
      w20_kt = 45;
      break;
  }
  const double sigma_w = 0.1 * w20_kt * knot_mps;
  const double sigma_uv = sigma_w / std::pow(d, 0.4);
  p.sigma_mps = Vec3<double>(sigma_uv, sigma_uv, sigma_w);
  return p;
}

double dryden_psd_longitudinal(double sigma, double L, double V, double omega) noexcept {
  const double x = L * omega / V;
  return sigma * sigma * 2 * L / (pi<double>() * V) / (1 + x * x);
}

double dryden_psd_transverse(double sigma, double L, double V, double omega) noexcept {
  const double x2 = (L * omega / V) * (L * omega / V);
  return sigma * sigma * L / (pi<double>() * V) * (1 + 3 * x2) / ((1 + x2) * (1 + x2));
}

WindField::WindField(const WindParams& prm, double duration_s) {
  require(prm.mean_W.allFinite(), "wind: mean wind must be finite");
  require(std::isfinite(prm.altitude_m) && prm.altitude_m >= 0, "wind: altitude must be finite and >= 0 m");
  require(std::isfinite(prm.airspeed_mps) && prm.airspeed_mps >= 0, "wind: airspeed must be finite and >= 0 m/s");
  require(std::isfinite(prm.sample_rate_hz) && prm.sample_rate_hz > 0, "wind: sample rate must be > 0 Hz");
  require(std::isfinite(duration_s) && duration_s >= 0, "wind: duration must be finite and >= 0 s");
  mean_W_ = prm.mean_W;
  period_s_ = 1 / prm.sample_rate_hz;
  dryden_ = dryden_low_altitude(prm.altitude_m, prm.severity);
  airspeed_mps_ = prm.airspeed_mps > 0 ? prm.airspeed_mps : prm.mean_W.norm();
  const bool turbulent = prm.severity != TurbulenceSeverity::none;
  still_ = !turbulent && mean_W_.isZero(0);
  if (!turbulent) return;
  require(airspeed_mps_ > 0, "wind: turbulence needs an airspeed > 0 m/s (a mean wind or wind.airspeed)");
  const double horizontal = std::hypot(mean_W_.x(), mean_W_.y());
  const double heading = horizontal > 0 ? std::atan2(mean_W_.y(), mean_W_.x()) : 0.0;
  R_WT_ << std::cos(heading), -std::sin(heading), 0, std::sin(heading), std::cos(heading), 0, 0, 0, 1;

  const double T = period_s_;
  const std::size_t n = std::size_t(std::ceil(duration_s / T)) + 2;
  samples_.assign(n, Vec3<double>::Zero());
  NormalSource normal(prm.seed);

  // Longitudinal: Dryden H_u(s) = sigma sqrt(2 L / (pi V)) / (1 + (L / V) s) is a first-order Gauss-Markov
  // process; sampled exactly it is x+ = a x + sigma sqrt(1 - a^2) n, a = exp(-V T / L), stationary from x0.
  const double a_u = std::exp(-airspeed_mps_ * T / dryden_.scale_m.x());
  const double s_u = dryden_.sigma_mps.x();
  double u = s_u * normal.next();
  // Lateral and vertical: H(s) = sigma sqrt(L / (pi V)) (1 + sqrt(3) (L / V) s) / (1 + (L / V) s)^2, realised
  // with lambda = V / L as x2' = -lambda x2 + n, x1' = -lambda x1 + x2 (n unit white noise), output
  // y = sigma / sqrt(lambda) [(1 - sqrt 3) lambda^2 x1 + sqrt 3 lambda x2]: its spectrum is the Dryden one and
  // its variance sigma^2 (stationary covariance P = [[1/(4 lambda^3), 1/(4 lambda^2)], [., 1/(2 lambda)]]).
  // Exact discretisation: Phi = exp(-lambda T) [[1, T], [0, 1]], Q = int_0^T exp(-2 lambda s) [[s^2, s], [s, 1]] ds.
  struct Transverse {
    Eigen::Matrix2d Phi, Q_chol;
    Eigen::Vector2d c, x;
  } tr[2];
  for (int k = 0; k < 2; ++k) {
    const double sigma = dryden_.sigma_mps[k + 1];
    const double lambda = airspeed_mps_ / dryden_.scale_m[k + 1];
    Transverse& f = tr[k];
    f.Phi << 1, T, 0, 1;
    f.Phi *= std::exp(-lambda * T);
    const double beta = 2 * lambda;
    Eigen::Matrix2d Q;
    Q << moment_integral(2, beta, T), moment_integral(1, beta, T), moment_integral(1, beta, T),
        moment_integral(0, beta, T);
    Eigen::Matrix2d P;
    P << 1 / (4 * lambda * lambda * lambda), 1 / (4 * lambda * lambda), 1 / (4 * lambda * lambda), 1 / (2 * lambda);
    const auto chol = [](const Eigen::Matrix2d& M) {
      Eigen::Matrix2d L = Eigen::Matrix2d::Zero();
      L(0, 0) = std::sqrt(M(0, 0));
      L(1, 0) = M(1, 0) / L(0, 0);
      L(1, 1) = std::sqrt(std::max(M(1, 1) - L(1, 0) * L(1, 0), 0.0));
      return L;
    };
    f.Q_chol = chol(Q);
    f.c << sigma / std::sqrt(lambda) * (1 - std::sqrt(3.0)) * lambda * lambda,
        sigma / std::sqrt(lambda) * std::sqrt(3.0) * lambda;
    const Eigen::Matrix2d P_chol = chol(P);
    const double n1 = normal.next(), n2 = normal.next();
    f.x = P_chol * Eigen::Vector2d(n1, n2);
  }
  for (std::size_t i = 0; i < n; ++i) {
    samples_[i] = Vec3<double>(u, tr[0].c.dot(tr[0].x), tr[1].c.dot(tr[1].x));
    u = a_u * u + s_u * std::sqrt(1 - a_u * a_u) * normal.next();
    for (auto& f : tr) {
      const double n1 = normal.next(), n2 = normal.next();
      f.x = f.Phi * f.x + f.Q_chol * Eigen::Vector2d(n1, n2);
    }
  }
}

double WindField::next_knot_after(double t_s) const noexcept {
  constexpr double none = std::numeric_limits<double>::infinity();
  if (samples_.size() < 2 || !std::isfinite(t_s)) return none;
  const double i = std::max(0.0, std::floor(t_s / period_s_) + 1);
  if (i > double(samples_.size() - 1)) return none;
  const double knot = i * period_s_;
  return knot > t_s ? knot : (i + 1 > double(samples_.size() - 1) ? none : (i + 1) * period_s_);
}

Vec3<double> WindField::at(double t_s) const noexcept {
  if (still_) return Vec3<double>::Zero();
  if (samples_.empty() || !std::isfinite(t_s)) return mean_W_;
  const double pos = std::clamp(t_s / period_s_, 0.0, double(samples_.size() - 1));
  const std::size_t i = std::min(std::size_t(pos), samples_.size() - 2);
  const double frac = pos - double(i);
  const Vec3<double> turb = samples_[i] + frac * (samples_[i + 1] - samples_[i]);
  return mean_W_ + R_WT_ * turb;
}

}  // namespace bioquad::sim
