// Dryden turbulence (src/sim/models/turbulence.cpp): MIL-F-8785C intensities and scale lengths, the measured
// spectrum and variance against the model within statistical bounds, determinism with a seed.
#include <gtest/gtest.h>

#include <bioquad/sim/turbulence.hpp>

#include <cmath>
#include <complex>
#include <stdexcept>
#include <vector>

namespace {

using bioquad::Vec3;
using bioquad::sim::DrydenParams;
using bioquad::sim::TurbulenceSeverity;
using bioquad::sim::WindField;
using bioquad::sim::WindParams;

TEST(Dryden, LowAltitudeIntensitiesAndScaleLengths) {
  // GIVEN h = 100 ft, moderate (W20 = 30 kt): d = 0.177 + 0.0823 = 0.2593, L_u = 100 / d^1.2 ft = 153.98 m,
  // L_w = 30.48 m, sigma_w = 3 kt = 1.5433 m/s, sigma_u = sigma_w / d^0.4 = 2.6481 m/s.
  const DrydenParams p = bioquad::sim::dryden_low_altitude(30.48, TurbulenceSeverity::moderate);
  EXPECT_NEAR(p.scale_m.x(), 153.9756, 1e-3);
  EXPECT_NEAR(p.scale_m.y(), 153.9756, 1e-3);
  EXPECT_NEAR(p.scale_m.z(), 30.48, 1e-9);
  EXPECT_NEAR(p.sigma_mps.z(), 1.543333, 1e-5);
  EXPECT_NEAR(p.sigma_mps.x(), 2.648127, 1e-5);
  EXPECT_NEAR(p.sigma_mps.y(), 2.648127, 1e-5);
  // light and severe scale sigma by 15/30 and 45/30; below 10 ft the 10 ft values (L_u = 23.05 m)
  EXPECT_NEAR(bioquad::sim::dryden_low_altitude(30.48, TurbulenceSeverity::light).sigma_mps.z(), 0.771667, 1e-5);
  EXPECT_NEAR(bioquad::sim::dryden_low_altitude(30.48, TurbulenceSeverity::severe).sigma_mps.z(), 2.315, 1e-5);
  const DrydenParams low = bioquad::sim::dryden_low_altitude(0.5, TurbulenceSeverity::light);
  EXPECT_NEAR(low.scale_m.x(), 23.0548, 1e-3);
  EXPECT_NEAR(low.scale_m.z(), 3.048, 1e-9);
  EXPECT_NEAR(low.sigma_mps.x(), 1.514765, 1e-5);
  EXPECT_EQ(bioquad::sim::dryden_low_altitude(30.48, TurbulenceSeverity::none).sigma_mps.norm(), 0.0);
}

TEST(Dryden, SpectraIntegrateToTheVariance) {
  // trapezoid on a log grid from 1e-6 to 1e6 rad/s: int Phi d omega = sigma^2
  for (auto psd : {&bioquad::sim::dryden_psd_longitudinal, &bioquad::sim::dryden_psd_transverse}) {
    double sum = 0, prev_w = 1e-6, prev = psd(1.5, 40, 8, prev_w);
    for (int k = 1; k <= 120000; ++k) {
      const double w = std::pow(10.0, -6 + 12.0 * k / 120000), f = psd(1.5, 40, 8, w);
      sum += 0.5 * (f + prev) * (w - prev_w);
      prev = f;
      prev_w = w;
    }
    EXPECT_NEAR(sum, 2.25, 2.25 * 1e-4);
  }
}

void fft(std::vector<std::complex<double>>& a) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::complex<double> w_len = std::polar(1.0, -2 * M_PI / double(len));
    for (std::size_t i = 0; i < n; i += len) {
      std::complex<double> w = 1;
      for (std::size_t k = 0; k < len / 2; ++k) {
        const auto u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
        w *= w_len;
      }
    }
  }
}

TEST(Dryden, MeasuredSpectrumAndVarianceMatchTheModel) {
  // GIVEN moderate turbulence at 10 m, V = 20 m/s, sampled at 10 Hz for 20000 s WHEN the sample variance
  // and the Hann-windowed averaged periodogram (97 segments of 2048) are measured THEN the variance is within
  // 5 standard errors of sigma^2 (standard error sqrt(2 T_c / T_total), T_c = 2 L / V) and the spectrum, in
  // 12 log-spaced bands, within 5 standard errors of the Dryden spectrum (aliasing included) plus 3 %.
  WindParams prm;
  prm.severity = TurbulenceSeverity::moderate;
  prm.altitude_m = 10;
  prm.airspeed_mps = 20;
  prm.sample_rate_hz = 10;
  const double duration = 20000;
  const WindField wind(prm, duration);
  const auto& x = wind.turbulence_samples();
  const DrydenParams& d = wind.dryden();
  const double V = prm.airspeed_mps, T = 1 / prm.sample_rate_hz, ws = 2 * M_PI / T;
  for (int c = 0; c < 3; ++c) {
    const double sigma = d.sigma_mps[c], L = d.scale_m[c];
    double mean = 0, var = 0;
    for (const auto& s : x) mean += s[c];
    mean /= double(x.size());
    for (const auto& s : x) var += (s[c] - mean) * (s[c] - mean);
    var /= double(x.size() - 1);
    const double se = sigma * sigma * std::sqrt(2 * (2 * L / V) / duration);
    EXPECT_NEAR(var, sigma * sigma, 5 * se) << "component " << c;

    const std::size_t N = 2048, M = x.size() / N;
    std::vector<double> psd(N / 2 + 1, 0.0);
    double U = 0;
    std::vector<double> w(N);
    for (std::size_t n = 0; n < N; ++n) {
      w[n] = 0.5 - 0.5 * std::cos(2 * M_PI * double(n) / double(N));
      U += w[n] * w[n];
    }
    U /= double(N);
    for (std::size_t m = 0; m < M; ++m) {
      std::vector<std::complex<double>> a(N);
      for (std::size_t n = 0; n < N; ++n) a[n] = w[n] * (x[m * N + n][c] - mean);
      fft(a);
      // one-sided PSD per rad/s: 2 T / (N U) |X|^2 / (2 pi)
      for (std::size_t k = 1; k <= N / 2; ++k)
        psd[k] += 2 * T / (double(N) * U) * std::norm(a[k]) / (2 * M_PI) / double(M);
    }
    const auto model = [&](double omega) {
      double sum = 0;
      for (int m = -400; m <= 400; ++m) {
        const double o = std::abs(omega + m * ws);
        sum += c == 0 ? bioquad::sim::dryden_psd_longitudinal(sigma, L, V, o)
                      : bioquad::sim::dryden_psd_transverse(sigma, L, V, o);
      }
      return sum;
    };
    const double k_lo = 4, k_hi = 0.8 * double(N / 2);
    const int bands = 12;
    for (int b = 0; b < bands; ++b) {
      const std::size_t k0 = std::size_t(k_lo * std::pow(k_hi / k_lo, double(b) / bands));
      const std::size_t k1 = std::max(k0 + 1, std::size_t(k_lo * std::pow(k_hi / k_lo, double(b + 1) / bands)));
      double measured = 0, expected = 0;
      for (std::size_t k = k0; k < k1; ++k) {
        measured += psd[k];
        expected += model(2 * M_PI * double(k) / (double(N) * T));
      }
      const double ratio = measured / expected;
      // Hann: about 1.5 bins per independent estimate
      const double se_ratio = 1 / std::sqrt(double(M) * double(k1 - k0) / 1.5);
      EXPECT_NEAR(ratio, 1.0, 5 * se_ratio + 0.03) << "component " << c << " bins " << k0 << "-" << k1;
    }
  }
}

TEST(Dryden, DeterministicWithASeedAndInterpolated) {
  WindParams prm;
  prm.mean_W = Vec3<double>(0, 3, 0);  // along +y: u maps to W y
  prm.severity = TurbulenceSeverity::light;
  prm.seed = 42;
  const WindField a(prm, 20), b(prm, 20);
  prm.seed = 43;
  const WindField c(prm, 20);
  bool differs = false;
  for (int k = 0; k < 2000; ++k) {
    const double t = 0.01 * k + 0.0013;
    ASSERT_TRUE((a.at(t).array() == b.at(t).array()).all()) << "t " << t;
    differs = differs || (a.at(t) - c.at(t)).norm() > 1e-6;
  }
  EXPECT_TRUE(differs);
  const auto& s = a.turbulence_samples();
  const double T = a.sample_period_s();
  EXPECT_NEAR(a.at(5 * T).y(), 3 + s[5].x(), 1e-12);  // u along the mean wind (+y)
  EXPECT_NEAR(a.at(5 * T).x(), -s[5].y(), 1e-12);     // v lateral: +90 deg from u, i.e. -x
  EXPECT_NEAR(a.at(5 * T).z(), s[5].z(), 1e-12);
  EXPECT_NEAR(a.at(5.5 * T).z(), 0.5 * (s[5].z() + s[6].z()), 1e-12);
  EXPECT_EQ(a.airspeed_mps(), 3.0);
}

TEST(Dryden, StillAirAndBadParameters) {
  const WindField still(WindParams{}, 10);
  EXPECT_TRUE(still.still());
  EXPECT_EQ(still.at(3.0).norm(), 0.0);
  WindParams mean_only;
  mean_only.mean_W = Vec3<double>(1, 2, 0);
  const WindField m(mean_only, 10);
  EXPECT_FALSE(m.still());
  EXPECT_EQ(m.at(7.3), Vec3<double>(1, 2, 0));
  WindParams bad;
  bad.severity = TurbulenceSeverity::severe;  // no mean wind and no airspeed
  EXPECT_THROW(WindField(bad, 10), std::invalid_argument);
  bad.airspeed_mps = 5;
  bad.sample_rate_hz = 0;
  EXPECT_THROW(WindField(bad, 10), std::invalid_argument);
  bad.sample_rate_hz = 100;
  EXPECT_THROW(WindField(bad, std::nan("")), std::invalid_argument);
  bad.mean_W.x() = INFINITY;
  EXPECT_THROW(WindField(bad, 10), std::invalid_argument);
}

}  // namespace
