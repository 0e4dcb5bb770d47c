#pragma once
/// @file mixer.hpp
/// [P] Eq. (4): rotor speeds <-> collective thrust and body torques, with a saturation policy.

#include <algorithm>

#include <bioquad/elementary.hpp>
#include <bioquad/vehicle.hpp>

namespace bioquad {

/// Wrench produced by the rotors: collective thrust along +z_B and torque in B.
template <typename Scalar> struct Wrench {
  Scalar thrust_N = Scalar(0);
  Vec3<Scalar> tau_B = Vec3<Scalar>::Zero();
};

/// What mix() needs of a vehicle, derived once from VehicleParams (TinyMPC-style cache): the allocation
/// matrix of Eq. (4), its inverse and the squared speed limits. mix() does the mixing.
template <typename Scalar> struct RotorAllocation {
  Mat4<Scalar> allocation;  ///< [T, tau_x, tau_y, tau_z] = allocation * [w1^2 .. w4^2]
  Mat4<Scalar> allocation_inverse;
  Scalar speed_sq_min = Scalar(0);  ///< [rad^2/s^2]
  Scalar speed_sq_max = Scalar(0);

  /// DEVIATION from [P] Eq. (4): [P] writes l_b b (T_1 - ...) with T_i = b w_i^2 (b twice); we read
  /// tau_x = l_b b (w1^2 - w2^2 - w3^2 + w4^2), tau_y = l_b b (w1^2 + w2^2 - w3^2 - w4^2),
  /// tau_z = k_tau (w1^2 - w2^2 + w3^2 - w4^2), T = b sum w_i^2 (docs/paper-notes.md, E6).
  static RotorAllocation make(const VehicleParams<Scalar>& v) noexcept {
    RotorAllocation m;
    const Scalar b = v.thrust_coeff, lb = v.arm_m * v.thrust_coeff, k = v.drag_coeff;
    // [P] Eq. (4)
    m.allocation << b, b, b, b,  //
        lb, -lb, -lb, lb,        //
        lb, lb, -lb, -lb,        //
        k, -k, k, -k;
    // The rows are orthogonal: the inverse is the transpose scaled row by row (no general inversion).
    const Vec4<Scalar> row_sq(Scalar(4) * b * b, Scalar(4) * lb * lb, Scalar(4) * lb * lb, Scalar(4) * k * k);
    m.allocation_inverse = m.allocation.transpose() * row_sq.cwiseInverse().asDiagonal();
    m.speed_sq_min = v.rotor_speed_min_radps * v.rotor_speed_min_radps;
    m.speed_sq_max = v.rotor_speed_max_radps * v.rotor_speed_max_radps;
    return m;
  }

  /// [P] Eq. (4): the wrench the rotors produce at the given speeds [rad/s].
  Wrench<Scalar> wrench(const Vec4<Scalar>& rotor_speed_radps) const noexcept {
    const Vec4<Scalar> u = allocation * rotor_speed_radps.cwiseAbs2();
    return {u[0], u.template tail<3>()};
  }
};

/// Which parts of a command the saturation policy had to give up.
/// Flag: bool, or per drone a mask of lanes (lane.hpp).
template <typename Flag> struct MixerSaturationOf {
  Flag yaw = false;         ///< yaw torque reduced
  Flag thrust = false;      ///< collective thrust moved
  Flag roll_pitch = false;  ///< roll and pitch torques scaled down together
  Flag any() const noexcept { return yaw || thrust || roll_pitch; }
};
using MixerSaturation = MixerSaturationOf<bool>;

template <typename Scalar> struct MixerOutput {
  Vec4<Scalar> rotor_speed_radps = Vec4<Scalar>::Zero();
  Wrench<Scalar> achieved;  ///< what the rotors produce at rotor_speed_radps (Eq. (4) forward)
  MixerSaturationOf<Mask<Scalar>> saturation;
};

namespace detail {

/// Largest yaw fraction k in [0, 1] that keeps every rotor's w^2 = c + rp_i + k yaw_i inside [lo, hi]
/// for the collective c; -1 when no k in [0, 1] fits.
template <typename Scalar>
Scalar max_yaw_fraction(const Vec4<Scalar>& rp, const Vec4<Scalar>& yaw, Scalar c, Scalar lo, Scalar hi) noexcept {
  // The common case first, without a division: every rotor inside the limits with and without the whole yaw
  // command, by a margin (4096 rounding units of hi, far above the rounding of the loop) that makes every
  // bound below >= 1 (upper) and <= 1 (lower) in floating point too, so the loop would return exactly 1.
  const Scalar margin = hi * std::numeric_limits<Scalar>::epsilon() * Scalar(4096), in_lo = lo + margin,
               in_hi = hi - margin;
  bool whole_yaw_fits = true;
  for (int i = 0; i < 4; ++i) {
    const Scalar base = c + rp[i], w = base + yaw[i];
    whole_yaw_fits &= base >= in_lo && base <= in_hi && w >= in_lo && w <= in_hi;
  }
  if (whole_yaw_fits) return Scalar(1);
  Scalar k_lo = Scalar(0), k_hi = Scalar(1);
  for (int i = 0; i < 4; ++i) {
    const Scalar base = c + rp[i];
    if (yaw[i] == Scalar(0)) {
      if (base < lo || base > hi) return Scalar(-1);
      continue;
    }
    Scalar a = (lo - base) / yaw[i], b = (hi - base) / yaw[i];
    if (a > b) std::swap(a, b);
    k_lo = std::max(k_lo, a);
    k_hi = std::min(k_hi, b);
  }
  return k_lo <= k_hi ? k_hi : Scalar(-1);
}

}  // namespace detail

/// Inverse of [P] Eq. (4) with rotor limits. DEVIATION: [P] has no rotor limits. Policy, in order of
/// priority (what is kept longest): roll and pitch torque, then collective thrust, then yaw torque.
///  1. Roll/pitch: if their spread of w^2 exceeds the limits' span, scale tau_x, tau_y down together
///     (direction kept).
///  2. Thrust and yaw: keep the commanded collective if some fraction k in [0, 1] of the yaw command fits
///     with it, and take the largest such k. Otherwise move the collective to the nearest value for which
///     some yaw fraction fits, then take the largest k there.
/// So yaw gives way first, then thrust, then roll/pitch: tilt control keeps the vehicle flyable. Every
/// command the rotors can produce is produced exactly. A non-finite command gives non-finite speeds,
/// which cascade_step() rejects.
template <typename Scalar>
MixerOutput<Scalar> mix(const RotorAllocation<Scalar>& m, const Wrench<Scalar>& cmd) noexcept {
  MixerOutput<Scalar> out;
  const Scalar lo = m.speed_sq_min, hi = m.speed_sq_max, span = hi - lo;
  Vec4<Scalar> rp = m.allocation_inverse.col(1) * cmd.tau_B.x() + m.allocation_inverse.col(2) * cmd.tau_B.y();
  const Vec4<Scalar> yaw = m.allocation_inverse.col(3) * cmd.tau_B.z();
  const Scalar commanded = m.allocation_inverse(0, 0) * cmd.thrust_N;  // collective w^2 (all entries 1/(4b))

  const Scalar spread = rp.maxCoeff() - rp.minCoeff();
  if (spread > span) {
    rp *= span / spread;
    out.saturation.roll_pitch = true;
  }

  Scalar collective = commanded;
  Scalar k = detail::max_yaw_fraction(rp, yaw, collective, lo, hi);
  if (!(k >= Scalar(0))) {
    // The feasible collectives at yaw fraction j are [lo - min(rp + j yaw), hi - max(rp + j yaw)]; the
    // distance from the command to that interval is convex and piecewise linear in j, so its minimum lies
    // at j = 0, j = 1 or where two rotors' lines cross. j = 0 always fits after step 1.
    Scalar candidates[2 + 6];
    int n = 0;
    candidates[n++] = Scalar(0);
    candidates[n++] = Scalar(1);
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j)
        if (yaw[i] != yaw[j]) {
          const Scalar x = (rp[j] - rp[i]) / (yaw[i] - yaw[j]);
          if (x > Scalar(0) && x < Scalar(1)) candidates[n++] = x;
        }
    Scalar best_distance = std::numeric_limits<Scalar>::infinity(), best_fraction = Scalar(0);
    for (int c = 0; c < n; ++c) {
      const Vec4<Scalar> w = rp + candidates[c] * yaw;
      Scalar c_lo = lo - w.minCoeff(), c_hi = hi - w.maxCoeff();
      if (c_lo > c_hi) {
        if (c > 0) continue;
        c_lo = c_hi = (c_lo + c_hi) / Scalar(2);  // j = 0 after step 1's scaling: empty only by rounding
      }
      const Scalar nearest = commanded < c_lo ? c_lo : (commanded > c_hi ? c_hi : commanded);
      const Scalar distance = std::abs(nearest - commanded);
      if (distance < best_distance) {
        best_distance = distance;
        best_fraction = candidates[c];
        collective = nearest;
      }
    }
    // best_fraction fits at this collective; a larger one may too (rounding can hide it: keep the known one)
    k = std::max(best_fraction, detail::max_yaw_fraction(rp, yaw, collective, lo, hi));
  }
  out.saturation.thrust = collective != commanded;
  out.saturation.yaw = k < Scalar(1);
  const Vec4<Scalar> speed_sq =
      ((rp + k * yaw).array() + collective).matrix().cwiseMax(lo).cwiseMin(hi);          // clamp: rounding
  for (int i = 0; i < 4; ++i) out.rotor_speed_radps[i] = elementary::sqrt(speed_sq[i]);  // inline, no errno path
  out.achieved = m.wrench(out.rotor_speed_radps);
  return out;
}

}  // namespace bioquad
