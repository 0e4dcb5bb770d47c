#include <bioquad/sim/references.hpp>

#include <algorithm>

namespace bioquad::sim {

ReferenceSample<double> Step::sample(double t) const noexcept {
  ReferenceSample<double> s;
  s.p_W = t < t_s ? p_before_W : p_after_W;
  s.psi = psi_rad;
  return s;
}

Waypoints::Waypoints(std::vector<Waypoint> waypoints, double psi_rad)
    : waypoints_(std::move(waypoints)), psi_rad_(psi_rad) {
  for (std::size_t i = 0; i + 1 < waypoints_.size(); ++i)
    segments_.push_back(segment(waypoints_[i], waypoints_[i + 1]));
}

// The quintic with p, v, a given at s = 0 and s = T (the minimum-jerk solution between those states):
//   c0 = p0, c1 = v0, c2 = a0 / 2,
//   c3 = (20 dp - (8 v1 + 12 v0) T - (3 a0 - a1) T^2) / (2 T^3),
//   c4 = (-30 dp + (14 v1 + 16 v0) T + (3 a0 - 2 a1) T^2) / (2 T^4),
//   c5 = (12 dp - 6 (v1 + v0) T - (a0 - a1) T^2) / (2 T^5),  dp = p1 - p0.
Waypoints::Segment Waypoints::segment(const Waypoint& from, const Waypoint& to) noexcept {
  const double T = to.t_s - from.t_s, T2 = T * T, T3 = T2 * T;
  const Vec3<double> dp = to.p_W - from.p_W, v0 = from.v_W, v1 = to.v_W, a0 = from.a_W, a1 = to.a_W;
  Segment s;
  s.t_start = from.t_s;
  s.c.col(0) = from.p_W;
  s.c.col(1) = v0;
  s.c.col(2) = a0 / 2;
  s.c.col(3) = (20 * dp - (8 * v1 + 12 * v0) * T - (3 * a0 - a1) * T2) / (2 * T3);
  s.c.col(4) = (-30 * dp + (14 * v1 + 16 * v0) * T + (3 * a0 - 2 * a1) * T2) / (2 * T3 * T);
  s.c.col(5) = (12 * dp - 6 * (v1 + v0) * T - (a0 - a1) * T2) / (2 * T3 * T2);
  return s;
}

ReferenceSample<double> Waypoints::hold(const Waypoint& w) const noexcept {
  ReferenceSample<double> s;
  s.p_W = w.p_W;
  s.psi = psi_rad_;
  return s;
}

ReferenceSample<double> Waypoints::sample(double t) const noexcept {
  if (waypoints_.empty()) return hold(Waypoint{});
  if (segments_.empty() || t < waypoints_.front().t_s) return hold(waypoints_.front());
  if (t >= waypoints_.back().t_s) return hold(waypoints_.back());
  // The last segment starting at or before t.
  const auto after = std::upper_bound(segments_.begin(), segments_.end(), t,
                                      [](double time, const Segment& seg) { return time < seg.t_start; });
  const Segment& seg = *(after - 1);
  const double s = t - seg.t_start;
  const auto& c = seg.c;
  ReferenceSample<double> out;
  // Horner's scheme for p and its first two derivatives.
  out.p_W = c.col(0) + s * (c.col(1) + s * (c.col(2) + s * (c.col(3) + s * (c.col(4) + s * c.col(5)))));
  out.v_W = c.col(1) + s * (2 * c.col(2) + s * (3 * c.col(3) + s * (4 * c.col(4) + s * 5 * c.col(5))));
  out.a_W = 2 * c.col(2) + s * (6 * c.col(3) + s * (12 * c.col(4) + s * 20 * c.col(5)));
  out.psi = psi_rad_;
  return out;
}

}  // namespace bioquad::sim
