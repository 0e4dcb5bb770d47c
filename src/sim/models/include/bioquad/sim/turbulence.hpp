#pragma once
/// @file turbulence.hpp
/// A wind field: constant mean wind plus Dryden turbulence, MIL-F-8785C ("Military Specification: Flying
/// Qualities of Piloted Airplanes", 1980, Sec. 3.7.2) as restated in MIL-HDBK-1797 (1997), low-altitude model.
///
/// The three components (u along the mean wind's horizontal direction, v lateral, w vertical up) are the
/// Dryden processes of the specification's spectra, sampled *exactly* on a fixed grid (each shaping filter's
/// exact discretisation, started from its stationary distribution) and linearly interpolated between grid
/// points: wind_W(t) is one deterministic function of time, so every integrator (CVODE, the fixed-step ones)
/// sees the same wind at the same t, whatever its step. Taylor's frozen-turbulence hypothesis turns the
/// spatial spectra into temporal ones with the airspeed V (a parameter: a hovering vehicle's airspeed is the
/// mean wind's speed). Seeded: the same seed gives the same wind bit for bit.

#include <bioquad/types.hpp>

#include <cstdint>
#include <vector>

namespace bioquad::sim {

enum class TurbulenceSeverity { none, light, moderate, severe };

/// Dryden intensities [m/s] and scale lengths [m] of the three components.
struct DrydenParams {
  Vec3<double> sigma_mps = Vec3<double>::Zero();  ///< sigma_u, sigma_v, sigma_w
  Vec3<double> scale_m = Vec3<double>::Ones();    ///< L_u, L_v, L_w
};

/// MIL-F-8785C low-altitude model (h < 1000 ft), in feet: L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2,
/// sigma_w = 0.1 W20, sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4, W20 (wind speed at 20 ft) =
/// 15, 30, 45 kt for light, moderate, severe. The relations hold from 10 ft to 1000 ft: the altitude is
/// clamped to [3.048 m, 304.8 m] (below 10 ft the scale lengths would go to zero; MIL-HDBK-1797 gives no
/// lower-altitude form). Altitude in metres, results in SI.
DrydenParams dryden_low_altitude(double altitude_m, TurbulenceSeverity severity) noexcept;

/// One-sided Dryden power spectral densities [(m/s)^2 / (rad/s)], temporal frequency omega [rad/s],
/// integrating to sigma^2 over [0, inf) (MIL-F-8785C, Sec. 3.7.2, with Omega = omega / V):
///   longitudinal  Phi_u = sigma^2 2 L / (pi V) / (1 + (L omega / V)^2)
///   lateral, vertical  Phi = sigma^2 L / (pi V) (1 + 3 (L omega / V)^2) / (1 + (L omega / V)^2)^2
double dryden_psd_longitudinal(double sigma_mps, double scale_m, double airspeed_mps, double omega_radps) noexcept;
double dryden_psd_transverse(double sigma_mps, double scale_m, double airspeed_mps, double omega_radps) noexcept;

struct WindParams {
  Vec3<double> mean_W = Vec3<double>::Zero();  ///< mean wind (velocity of the air) in W [m/s]
  TurbulenceSeverity severity = TurbulenceSeverity::none;
  double altitude_m = 10;       ///< altitude for the scale lengths and intensities [m]
  double airspeed_mps = 0;      ///< V of the frozen-turbulence hypothesis [m/s]; 0 = |mean wind|
  double sample_rate_hz = 200;  ///< grid of the precomputed signal [Hz]
  std::uint64_t seed = 1;
};

class WindField {
 public:
  WindField() = default;  ///< still air
  /// Precomputes the turbulence over [0, duration_s]. Throws std::invalid_argument naming a bad parameter
  /// (non-finite, a non-positive rate or duration, or turbulence with V = 0).
  WindField(const WindParams& params, double duration_s);

  /// Wind in W at time t_s [m/s]: linear interpolation of the grid; held constant outside [0, duration].
  Vec3<double> at(double t_s) const noexcept;
  /// True when the wind is zero at every time (no mean wind, no turbulence).
  bool still() const noexcept { return still_; }
  /// The first grid point strictly after t_s where the interpolated turbulence changes slope, or +infinity
  /// (no turbulence, or past the grid).
  double next_knot_after(double t_s) const noexcept;

  const DrydenParams& dryden() const noexcept { return dryden_; }
  double airspeed_mps() const noexcept { return airspeed_mps_; }
  double sample_period_s() const noexcept { return period_s_; }
  /// The grid samples of (u, v, w) in the turbulence axes [m/s] (for the spectrum tests and the CSV).
  const std::vector<Vec3<double>>& turbulence_samples() const noexcept { return samples_; }

 private:
  Vec3<double> mean_W_ = Vec3<double>::Zero();
  Mat3<double> R_WT_ = Mat3<double>::Identity();  ///< turbulence axes (u, v, w) to W
  DrydenParams dryden_;
  double airspeed_mps_ = 0;
  double period_s_ = 0.005;
  std::vector<Vec3<double>> samples_;
  bool still_ = true;
};

}  // namespace bioquad::sim
