#pragma once
/// @file references.hpp
/// References the simulator offers beside the library's Helix and Hover: a set-point step and a
/// minimum-jerk path through waypoints. They allocate when built (the waypoint list), never when sampled.

#include <bioquad/reference.hpp>

#include <vector>

namespace bioquad::sim {

/// Holds p_before_W until t_s, then p_after_W (a set-point step: v = a = 0 on both sides).
class Step final : public Reference<double> {
 public:
  Vec3<double> p_before_W = Vec3<double>::Zero();
  Vec3<double> p_after_W = Vec3<double>::Zero();
  double t_s = 0;
  double psi_rad = 0;
  ReferenceSample<double> sample(double t_s) const noexcept override;
};

/// A point the path passes at t_s with velocity v_W and acceleration a_W.
struct Waypoint {
  double t_s = 0;
  Vec3<double> p_W = Vec3<double>::Zero();
  Vec3<double> v_W = Vec3<double>::Zero();
  Vec3<double> a_W = Vec3<double>::Zero();
};

/// Through waypoints w_0 .. w_n (t strictly increasing): on each [t_i, t_i+1] the quintic per axis that
/// matches p, v and a at both ends, i.e. the minimum-jerk path between them, so p, v and a are continuous
/// and analytic. Before t_0 it holds w_0's position, after t_n w_n's (with v = a = 0); validate() makes
/// sure that leaves no jump in v or a over the run.
class Waypoints final : public Reference<double> {
 public:
  Waypoints() = default;
  Waypoints(std::vector<Waypoint> waypoints, double psi_rad);
  ReferenceSample<double> sample(double t_s) const noexcept override;
  const std::vector<Waypoint>& waypoints() const noexcept { return waypoints_; }
  double psi_rad() const noexcept { return psi_rad_; }

 private:
  /// p(s) = sum_j c_j s^j per axis, s = t - t_start, for s in [0, t_end - t_start].
  struct Segment {
    double t_start = 0;
    Eigen::Matrix<double, 3, 6> c = Eigen::Matrix<double, 3, 6>::Zero();
  };
  static Segment segment(const Waypoint& from, const Waypoint& to) noexcept;
  ReferenceSample<double> hold(const Waypoint& w) const noexcept;

  std::vector<Waypoint> waypoints_;
  std::vector<Segment> segments_;  ///< segments_[i] joins waypoints_[i] and waypoints_[i + 1]
  double psi_rad_ = 0;
};

}  // namespace bioquad::sim
