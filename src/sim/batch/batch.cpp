// The batched engine (batch.hpp, docs/batch.md): lane groups of four drones, the pairs of lane_pair.hpp and
// the plant in Lane<double, 4> (lane.hpp), classical RK4 at a fixed step, threads over the groups.
#include <bioquad/sim/batch.hpp>

#include <bioquad/sim/flatten.hpp>
#include <bioquad/sim/lane_streams.hpp>
#include <bioquad/sim/safety_limits.hpp>
#include <bioquad/sim/sensor_noise.hpp>
#include <bioquad/sim/smooth_disturbance.hpp>

#include <bioquad/lane_pair.hpp>
#include <bioquad/sim/text.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>
#include <tuple>

namespace bioquad::sim {

namespace {

constexpr int W = 4;  // drones per lane group: one AVX2 register of doubles
using L = Lane<double, W>;
using M = LaneMask<double, W>;

std::string vector_text(const Vec3<double>& v) { return "(" + text::numbers(v, " ", 9) + ")"; }
std::string state_text(const PlantState<double>& x) {
  return "p_W = " + vector_text(x.p_W) + " v_W = " + vector_text(x.v_W) + " euler = " + vector_text(x.euler) +
         " w_B = " + vector_text(x.w_B);
}

/// The merge tolerance of the single-drone simulator at t (simulator.cpp): a step this close to a sample
/// takes effect at that sample.
double merge_tolerance_s(double t, double rate) {
  return std::max(1e-9 / rate, 16 * std::numeric_limits<double>::epsilon() * std::abs(t));
}

/// Steps at control samples only (held over whole control periods, as the single-drone simulator merges
/// them into the sample); the smooth terms are evaluated inside the integrator (LaneSmooth).
bool held_on_samples(const Disturbance& d, double rate) {
  for (const DisturbanceStep& step : d.steps) {
    const double k = std::round(step.t_s * rate);
    if (!(std::abs(step.t_s - k / rate) <= merge_tolerance_s(k / rate, rate))) return false;
  }
  return true;
}

/// A drone's held disturbance at the samples, moved forward sample by sample.
struct HeldSteps {
  const Disturbance* d = nullptr;
  std::size_t next = 0;
  /// The time of the next step (infinity: none left).
  double next_s() const noexcept {
    return next < d->steps.size() ? d->steps[next].t_s : std::numeric_limits<double>::infinity();
  }
  /// The value from sample t on (t increasing); true when it changed.
  bool seek(double t, double rate, Vec3<double>& value) {
    bool changed = false;
    while (next < d->steps.size() && d->steps[next].t_s <= t + merge_tolerance_s(t, rate)) {
      value = d->constant + d->steps[next].value;
      ++next;
      changed = true;
    }
    return changed;
  }
};

/// Drones that can share a lane group: one pair, rate, length, step and code paths.
bool same_group(const Scenario& a, const Scenario& b) {
  return a.kind == b.kind && a.method == b.method && a.control_rate_hz == b.control_rate_hz &&
         a.duration_s == b.duration_s && a.substeps == b.substeps && a.motor.has_value() == b.motor.has_value() &&
         same_paths(a.controller.position, b.controller.position) &&
         same_paths(a.controller.angle, b.controller.angle) &&
         same_paths(a.controller.geometric_attitude, b.controller.geometric_attitude);
}

/// The plant's rotor limits, as the single-drone simulator applies them to a command.
Vec4<L> within_limits(const Vec4<L>& w, const VehicleParams<L>& v) {
  return w.cwiseMax(v.rotor_speed_min_radps).cwiseMin(v.rotor_speed_max_radps);
}

/// x + c k, member by member (PlantState::Packed's coefficients, in its operations).
PlantState<L> stage(const PlantState<L>& x, L c, const PlantState<L>& k) {
  return {x.p_W + c * k.p_W, x.v_W + c * k.v_W, x.euler + c * k.euler, x.w_B + c * k.w_B};
}

/// The stage's EulerTrig from the step's start's (sincos_near: the stage's angles are near the start's).
EulerTrig<L> trig_near(const EulerTrig<L>& t0, const Vec3<L>& euler0, const Vec3<L>& euler) {
  const SinCos<L> f = sincos_near({t0.sf, t0.cf}, euler0.x(), euler.x());
  const SinCos<L> t = sincos_near({t0.st, t0.ct}, euler0.y(), euler.y());
  const SinCos<L> p = sincos_near({t0.sp, t0.cp}, euler0.z(), euler.z());
  return {f.cos, f.sin, t.cos, t.sin, p.cos, p.sin};
}

/// One classical RK4 step of the plant over h with the input held: rk4_step's stages (plant.hpp) in its
/// operations, the rotors' wrench computed once for the four right-hand sides (the input is held), and
/// the sines and cosines of stages 2-4 from those of the step's start (trig_near) instead of anew: the
/// same values to rounding (docs/batch.md).
BIOQUAD_SIM_FLATTEN PlantState<L> rk4_lanes(const VehicleParams<L>& v, const Wrench<L>& w, const PlantState<L>& x,
                                            const PlantInput<L>& u, L h) {
  const L h2 = h / L(2);
  const EulerTrig<L> t0 = EulerTrig<L>::of(x.attitude());
  PlantState<L> k1, k2, k3, k4;
  detail::plant_derivative(v, w, t0, x, u, k1);
  const PlantState<L> x2 = stage(x, h2, k1);
  detail::plant_derivative(v, w, trig_near(t0, x.euler, x2.euler), x2, u, k2);
  const PlantState<L> x3 = stage(x, h2, k2);
  detail::plant_derivative(v, w, trig_near(t0, x.euler, x3.euler), x3, u, k3);
  const PlantState<L> x4 = stage(x, h, k3);
  detail::plant_derivative(v, w, trig_near(t0, x.euler, x4.euler), x4, u, k4);
  const L h6 = h / L(6);
  const auto sum = [&](const Vec3<L>& a, const Vec3<L>& b, const Vec3<L>& c, const Vec3<L>& d) -> Vec3<L> {
    return a + L(2) * b + L(2) * c + d;
  };
  return {x.p_W + h6 * sum(k1.p_W, k2.p_W, k3.p_W, k4.p_W), x.v_W + h6 * sum(k1.v_W, k2.v_W, k3.v_W, k4.v_W),
          x.euler + h6 * sum(k1.euler, k2.euler, k3.euler, k4.euler), x.w_B + h6 * sum(k1.w_B, k2.w_B, k3.w_B, k4.w_B)};
}

/// The group's sensor noise: each drone's standard deviations and its stream (its SensorModel's:
/// Mt19937_64 of its seed, bit for bit), in lanes.
struct LaneNoise {
  LaneMt19937_64<W> streams;
  struct Sigma {
    Vec3<L> position_m = Vec3<L>::Zero(), velocity_mps = Vec3<L>::Zero(), attitude_rad = Vec3<L>::Zero(),
            rate_radps = Vec3<L>::Zero();
  } sigma;
  M noisy = false;

  void set(int i, const SensorNoise& s) {
    streams.seed(i, s.seed);
    set_lane(sigma.position_m, i, s.position_m);
    set_lane(sigma.velocity_mps, i, s.velocity_mps);
    set_lane(sigma.attitude_rad, i, s.attitude_rad);
    set_lane(sigma.rate_radps, i, s.rate_radps);
    noisy.set(i, true);
  }
  /// x plus each live noisy drone's noise into measured (x elsewhere): SensorModel::measure's numbers, its
  /// uniforms bit for bit and its Box-Muller normals to the rounding of the lanes' log and sincos.
  void measure(M live, const PlantState<L>& x, PlantState<L>& measured) {
    L normal[12];
    for (int p = 0; p < 6; ++p) {
      const L u = streams.uniform(), v = streams.uniform();
      box_muller(u, v, normal[2 * p], normal[2 * p + 1]);
    }
    PlantState<L> m;
    add_sensor_noise(x, sigma, normal, m);
    const M use = noisy && live;
    measured = {select(use, m.p_W, x.p_W), select(use, m.v_W, x.v_W), select(use, m.euler, x.euler),
                select(use, m.w_B, x.w_B)};
  }
};

/// The smooth parts of a lane group's disturbances (sinusoids and 1-cos gusts), per drone: continuous in t,
/// evaluated at every stage of the integrator as the single-drone simulator's right-hand side evaluates
/// them (SmoothDisturbance: Disturbance::smooth_at, the same numbers), added to the held parts.
struct LaneSmooth {
  /// empty where that disturbance of the drone has no smooth term
  std::optional<SmoothDisturbance> force[W], torque[W];
  /// [from_s, until_s): where any drone's smooth terms can be non-zero (empty: nowhere)
  double from_s = std::numeric_limits<double>::infinity(), until_s = -from_s;
  void set(int i, const Disturbances& d) {
    const auto take = [&](std::optional<SmoothDisturbance>& into, const Disturbance& di) {
      if (di.sinusoids.empty() && di.gusts.empty()) return;
      into.emplace(di);
      from_s = std::min(from_s, into->from_s());
      until_s = std::max(until_s, into->until_s());
    };
    take(force[i], d.force_W);
    take(torque[i], d.torque_B);
  }
  /// False when no drone's smooth term can act in [t0, t1] (each at() is then zero there).
  bool acts_within(double t0, double t1) const noexcept { return t1 >= from_s && t0 < until_s; }
  /// u's held disturbances plus every drone's smooth terms at t (the single-drone simulator's order).
  void add_at(double t, PlantInput<L>& u) const noexcept {
    for (int i = 0; i < W; ++i) {
      if (force[i]) set_lane(u.dv_W, i, Vec3<double>(get_lane(u.dv_W, i) + force[i]->at(t)));
      if (torque[i]) set_lane(u.M_d_B, i, Vec3<double>(get_lane(u.M_d_B, i) + torque[i]->at(t)));
    }
  }
};

/// A lane group's plant over one control period with what integrate() leaves out, per drone as the
/// single-drone simulator's PlantModel::derivative<Lag> (plant_model.hpp): with motor lag (Lag) the rotor
/// speeds as four more states, dw_i/dt = (w_cmd,i - w_i) / tau, whose wrench drives [P] Eq. (1)-(4); and the
/// smooth disturbance terms at the stage's t (smooth: null when none acts in the period).
template <bool Lag> struct LaneSegment {
  static constexpr int size = 12 + (Lag ? 4 : 0);
  using Vec = Eigen::Matrix<L, size, 1>;
  const VehicleParams<L>& v;
  const RotorAllocation<L>& mixer;
  const PlantInput<L>& held;    ///< the command (what the rotors follow with lag) and the held disturbances
  const Wrench<L> held_wrench;  ///< without lag: the rotors' wrench of the held command, Eq. (4)
  const L& tau;                 ///< with lag: each drone's motor time constant [s]
  const LaneSmooth* smooth;

  /// The right-hand side at t and y; the sines and cosines of y's Euler angles are those of the step's start
  /// (trig0, at euler0) or near them (trig_near).
  Vec f(double t, const Vec& y, const EulerTrig<L>& trig0, const Vec3<L>& euler0, bool start = false) const noexcept {
    PlantInput<L> u = held;
    if (smooth) smooth->add_at(t, u);
    const PlantState<L> x = PlantState<L>::unpack(y.template head<12>());
    const EulerTrig<L> trig = start ? trig0 : trig_near(trig0, euler0, x.euler);
    PlantState<L> dx;
    Vec dy;
    if constexpr (Lag) {
      const Vec4<L> w = y.template tail<4>();
      // the scenario's motor lag (docs/scenarios.md, [motor]): first order towards the held command
      dy.template tail<4>() = (held.rotor_speed_radps - w) / tau;
      u.rotor_speed_radps = w;
      detail::plant_derivative(v, mixer.wrench(w), trig, x, u, dx);
    } else {
      detail::plant_derivative(v, held_wrench, trig, x, u, dx);
    }
    dy.template head<12>() = dx.pack();
    return dy;
  }

  /// Classical RK4 as the single-drone simulator's (runge_kutta.cpp: the same stage times and sums), or
  /// Dormand-Prince 5 at the same fixed step (Dormand and Prince 1980, "A family of embedded Runge-Kutta
  /// formulae", J. Comput. Appl. Math. 6(1): its fifth-order solution without the embedded error estimate),
  /// over [t0, t1] in `steps` steps; the
  /// stages' sines and cosines from those of the step's start, as rk4_lanes takes them.
  BIOQUAD_SIM_FLATTEN Vec integrate(Method method, Vec y, double t0, double t1, int steps) const noexcept {
    const double h = (t1 - t0) / double(steps);
    const auto c = [](double a) { return L(a); };
    for (int i = 0; i < steps; ++i) {
      const double t = i == 0 ? t0 : t0 + double(i) * h;
      const double t_end = i + 1 == steps ? t1 : t + h;
      const Vec3<L> e0 = y.template segment<3>(6);
      const EulerTrig<L> trig0 = EulerTrig<L>::of(Euler<L>::from(e0));
      const auto at = [&](double ts, const Vec& ys) { return f(ts, ys, trig0, e0); };
      const Vec k1 = f(t, y, trig0, e0, true);
      if (method == Method::dopri5) {
        const Vec k2 = at(t + h / 5, y + c(h * (1.0 / 5)) * k1);
        const Vec k3 = at(t + h * (3.0 / 10), y + c(h * (3.0 / 40)) * k1 + c(h * (9.0 / 40)) * k2);
        const Vec k4 =
            at(t + h * (4.0 / 5), y + c(h * (44.0 / 45)) * k1 + c(h * (-56.0 / 15)) * k2 + c(h * (32.0 / 9)) * k3);
        const Vec k5 = at(t + h * (8.0 / 9), y + c(h * (19372.0 / 6561)) * k1 + c(h * (-25360.0 / 2187)) * k2 +
                                                 c(h * (64448.0 / 6561)) * k3 + c(h * (-212.0 / 729)) * k4);
        const Vec k6 =
            at(t_end, y + c(h * (9017.0 / 3168)) * k1 + c(h * (-355.0 / 33)) * k2 + c(h * (46732.0 / 5247)) * k3 +
                          c(h * (49.0 / 176)) * k4 + c(h * (-5103.0 / 18656)) * k5);
        y = y + c(h * (35.0 / 384)) * k1 + c(h * (500.0 / 1113)) * k3 + c(h * (125.0 / 192)) * k4 +
            c(h * (-2187.0 / 6784)) * k5 + c(h * (11.0 / 84)) * k6;
      } else {
        const Vec k2 = at(t + h / 2, y + c(h / 2) * k1);
        const Vec k3 = at(t + h / 2, y + c(h / 2) * k2);
        const Vec k4 = at(t_end, y + c(h) * k3);
        y += c(h / 6) * (k1 + c(2) * k2 + c(2) * k3 + k4);
      }
    }
    return y;
  }
};

/// One control period [t0, t1] of integrate() with motor lag (rotors: the drones' rotor speeds, the states
/// the command in u drives; null without lag) and the smooth disturbance terms (LaneSegment).
void integrate_continuous(Method method, const VehicleParams<L>& v, const RotorAllocation<L>& mixer, PlantState<L>& x,
                          Vec4<L>* rotors, const L& tau, const PlantInput<L>& u, const LaneSmooth& smooth, double t0,
                          double t1, int steps) {
  const LaneSmooth* acting = smooth.acts_within(t0, t1) ? &smooth : nullptr;
  if (rotors) {
    const LaneSegment<true> segment{v, mixer, u, Wrench<L>{}, tau, acting};
    typename LaneSegment<true>::Vec y;
    y << x.pack(), *rotors;
    y = segment.integrate(method, y, t0, t1, steps);
    x = PlantState<L>::unpack(y.head<12>());
    *rotors = y.tail<4>();
  } else {
    const LaneSegment<false> segment{v, mixer, u, mixer.wrench(u.rotor_speed_radps), tau, acting};
    x = PlantState<L>::unpack(segment.integrate(method, x.pack(), t0, t1, steps));
  }
}

/// One control period [t0, t1] in `steps` equal steps, the input held, no motor lag and no smooth
/// disturbance: RK4 as the single-drone simulator's (runge_kutta.cpp) by rk4_lanes, or Dormand-Prince 5 at
/// the same fixed step (LaneSegment's); h = (t1 - t0) / steps.
PlantState<L> integrate(Method method, const VehicleParams<L>& v, const RotorAllocation<L>& mixer,
                        const PlantState<L>& x, const PlantInput<L>& u, double t0, double t1, int steps) {
  const Wrench<L> w = mixer.wrench(u.rotor_speed_radps);
  if (method == Method::dopri5) {
    const L no_lag = 0;
    const LaneSegment<false> segment{v, mixer, u, w, no_lag, nullptr};
    return PlantState<L>::unpack(segment.integrate(method, x.pack(), t0, t1, steps));
  }
  const double h = (t1 - t0) / double(steps);
  PlantState<L> y = x;
  for (int i = 0; i < steps; ++i) y = rk4_lanes(v, w, y, u, L(h));
  return y;
}

/// Every summary metric, accumulated lane-wise as MetricsAccumulator::on_sample does (metrics.cpp, the
/// same operations in the same order: equal to it but for the rounding of the norms' sums), the samples
/// of a drone that stopped left out by `live`. "None" of a time is -1 (a sample's t is never negative).
struct LaneMetrics {
  MetricsConfig config;  ///< the scalars of the configuration (transient, radius, deadband, tolerance)
  L rotor_min = 0, rotor_max = 0, drag_coeff = 0;  ///< per drone: metrics_config()'s
  Vec3<L> bio_limit = Vec3<L>::Zero();             ///< per drone: bio_integral_limit_share B_d (0: no bbi bound)
  L samples = 0, samples_after = 0, t_first = 0, t_last = 0;
  /// The sums of squared errors: lane-wise while every square fits (SumOfSquares' plain sum, bit for bit),
  /// per drone by SumOfSquares from the first that would overflow on.
  L ssq_l = 0, ssq_after_l = 0;
  bool per_drone = false;
  SumOfSquares ssq[W], ssq_after[W];
  void add_square(M live, const L& e, L& sum, SumOfSquares* sums) {
    const L next = sum + e * e;
    if (!per_drone && !all(isfinite(next) || !live)) {
      per_drone = true;
      for (int i = 0; i < W; ++i) ssq[i].ssq = ssq_l[i], ssq_after[i].ssq = ssq_after_l[i];
    }
    if (!per_drone) {
      sum = select(live, next, sum);
      return;
    }
    for (int i = 0; i < W; ++i)
      if (live[i]) sums[i].add(e[i]);
  }
  double rms(const L& sum, const SumOfSquares* sums, int i, long long n) const {
    return per_drone ? sums[i].rms(n) : std::sqrt(sum[i] / double(n));
  }
  L max_e = 0, max_after = 0, first_within = -1, settled_within = -1;
  L peak_v_c = 0, peak_v_c_error = 0, max_v_c_jump = 0, v_c_variation = 0;
  Vec3<L> v_c_prev, tau_prev = Vec3<L>::Zero(), last_sign = Vec3<L>::Zero();
  L min_cos_tilt = 1, torque_variation = 0, torque_reversals = 0;
  L torque_effort = 0, thrust_effort = 0, energy = 0;
  L time_rotor_limits = 0, time_tilt_limit = 0, time_position_integral = 0, time_rate_integral = 0;
  L pending_torque_sq = 0, pending_thrust_sq = 0, pending_power = 0;
  M pending_at_limit, pending_tilt_limited, pending_position_integral, pending_rate_integral;

  void set(int i, const MetricsConfig& c) {
    config = c;
    rotor_min.set(i, c.rotor_speed_min_radps);
    rotor_max.set(i, c.rotor_speed_max_radps);
    drag_coeff.set(i, c.drag_coeff);
    set_lane(v_c_prev, i, c.v_initial_W);
    set_lane(bio_limit, i, Vec3<double>(c.bio_integral_limit_share * c.bio_integral_bound_mps2));
  }

  void add(M live, double t, double dt, const L& e, const ReferenceSample<L>& ref, const PlantState<L>& x,
           const CascadeOutput<L>& u) {
    const M first = live && samples == L(0), later = live && !(samples == L(0));
    t_first = select(first, L(t), t_first);
    t_last = select(live, L(t), t_last);
    samples = select(live, samples + L(1), samples);
    // position error
    add_square(live, e, ssq_l, ssq);
    max_e = select(live, max(max_e, e), max_e);
    if (t >= config.transient_s) {
      add_square(live, e, ssq_after_l, ssq_after);
      samples_after = select(live, samples_after + L(1), samples_after);
      max_after = select(live, max(max_after, e), max_after);
    }
    const M within = e <= L(config.settle_radius_m);
    first_within = select(live && within && first_within < L(0), L(t), first_within);
    settled_within =
        select(live, select(within, select(settled_within < L(0), L(t), settled_within), L(-1)), settled_within);
    // velocity command and attitude
    const Vec3<L>& v_c = u.position.v_c_W;
    peak_v_c = select(live, max(peak_v_c, v_c.norm()), peak_v_c);
    peak_v_c_error = select(live, max(peak_v_c_error, (v_c - ref.v_W).norm()), peak_v_c_error);
    const Vec3<L> jump = v_c - v_c_prev;
    max_v_c_jump = select(live, max(max_v_c_jump, jump.norm()), max_v_c_jump);
    v_c_variation = select(later, v_c_variation + jump.cwiseAbs().sum(), v_c_variation);
    for (int a = 0; a < 3; ++a) v_c_prev[a] = select(live, v_c[a], v_c_prev[a]);
    // tilt: metrics.cpp's tilt_above_minimum() lane-wise, the cosines only in the lanes it leaves
    const L phi2 = x.euler.x() * x.euler.x(), theta2 = x.euler.y() * x.euler.y();
    const M above =
        phi2 <= L(2) && theta2 <= L(2) && (L(1) - phi2 / L(2)) * (L(1) - theta2 / L(2)) - L(1e-12) > min_cos_tilt;
    if (any(live && !above))
      for (int i = 0; i < W; ++i)
        if (live[i] && !above[i]) {
          const double cos_tilt = std::cos(x.euler.x()[i]) * std::cos(x.euler.y()[i]);
          min_cos_tilt.set(i, std::min(min_cos_tilt[i], std::clamp(cos_tilt, -1.0, 1.0)));
        }
    // torque chattering: increments between consecutive samples
    const Vec3<L>& tau = u.command.tau_B;
    const Vec3<L> d = tau - tau_prev;
    torque_variation = select(later, torque_variation + d.cwiseAbs().sum(), torque_variation);
    for (int a = 0; a < 3; ++a) {
      const M counted = later && !(abs(d[a]) <= L(config.torque_deadband_Nm));
      const L sign = select(d[a] > L(0), L(1), L(-1));
      torque_reversals = select(counted && sign == -last_sign[a], torque_reversals + L(1), torque_reversals);
      last_sign[a] = select(counted, sign, last_sign[a]);
      tau_prev[a] = select(live, tau[a], tau_prev[a]);
    }
    // costs of the commands held over the interval just flown
    const L h(dt);
    torque_effort = select(later, torque_effort + pending_torque_sq * h, torque_effort);
    thrust_effort = select(later, thrust_effort + pending_thrust_sq * h, thrust_effort);
    energy = select(later, energy + pending_power * h, energy);
    time_rotor_limits = select(later && pending_at_limit, time_rotor_limits + h, time_rotor_limits);
    time_tilt_limit = select(later && pending_tilt_limited, time_tilt_limit + h, time_tilt_limit);
    time_position_integral =
        select(later && pending_position_integral, time_position_integral + h, time_position_integral);
    time_rate_integral = select(later && pending_rate_integral, time_rate_integral + h, time_rate_integral);
    // this sample's cost rates (MetricsAccumulator::interval_cost)
    const Vec4<L>& w = u.mixer.rotor_speed_radps;
    pending_torque_sq = select(live, tau.squaredNorm(), pending_torque_sq);
    pending_thrust_sq = select(live, u.command.thrust_N * u.command.thrust_N, pending_thrust_sq);
    pending_power = select(live, drag_coeff * w.array().cube().sum(), pending_power);
    const L tol(config.rotor_limit_tolerance_radps);
    M at_limit = u.mixer.saturation.yaw || u.mixer.saturation.thrust || u.mixer.saturation.roll_pitch;
    for (int j = 0; j < 4; ++j) at_limit = at_limit || w[j] <= rotor_min + tol || w[j] >= rotor_max - tol;
    pending_at_limit = select(live, at_limit, pending_at_limit);
    pending_tilt_limited = select(live, u.position.target.tilt_limited, pending_tilt_limited);
    // bbi's estimate at its bound (interval_cost's test per axis; [P]'s pairs have none: a limit of 0)
    M position_integral = u.position.integral_limited;
    for (int a = 0; a < 3; ++a)
      position_integral = position_integral || (bio_limit[a] > L(0) && abs(u.d_hat_W[a]) >= bio_limit[a]);
    pending_position_integral = select(live, position_integral, pending_position_integral);
    pending_rate_integral = select(live, u.rate_integral_limited, pending_rate_integral);
  }

  Metrics result(int i) const {
    Metrics m;
    m.samples = (long long)samples[i];
    m.duration_s = t_last[i] - t_first[i];
    if (m.samples > 0) m.rms_position_error_m = rms(ssq_l, ssq, i, m.samples);
    m.max_position_error_m = max_e[i];
    if (samples_after[i] > 0) {
      m.rms_position_error_after_transient_m = rms(ssq_after_l, ssq_after, i, (long long)samples_after[i]);
      m.max_position_error_after_transient_m = max_after[i];
    }
    if (first_within[i] >= 0) m.first_within_radius_s = first_within[i];
    if (settled_within[i] >= 0) m.settled_within_radius_s = settled_within[i];
    m.peak_velocity_command_mps = peak_v_c[i];
    m.peak_velocity_command_error_mps = peak_v_c_error[i];
    m.max_velocity_command_jump_mps = max_v_c_jump[i];
    m.peak_tilt_rad = std::acos(min_cos_tilt[i]);
    m.torque_effort_N2m2s = torque_effort[i];
    m.thrust_effort_N2s = thrust_effort[i];
    m.time_at_rotor_limits_s = time_rotor_limits[i];
    m.time_at_tilt_limit_s = time_tilt_limit[i];
    m.time_at_position_integral_limit_s = time_position_integral[i];
    m.time_at_rate_integral_limit_s = time_rate_integral[i];
    if (m.duration_s > 0) {
      m.torque_total_variation_Nmps = torque_variation[i] / m.duration_s;
      m.velocity_command_total_variation_mps2 = v_c_variation[i] / m.duration_s;
      m.torque_reversals_per_s = torque_reversals[i] / m.duration_s;
      m.mean_rotor_power_W = energy[i] / m.duration_s;
    }
    return m;
  }
};

/// A lane group's safety limits, for a lane-wise test that every drone is inside them by a margin (an
/// absent limit: +-infinity). Drones outside the margin get the scalar checks, which decide.
struct LaneLimits {
  L z_min = -std::numeric_limits<double>::infinity(), z_max = std::numeric_limits<double>::infinity();
  L tilt_sq = std::numeric_limits<double>::infinity(), e_max = std::numeric_limits<double>::infinity();
  void set(int i, const SafetyLimits& l) {
    if (l.altitude_min_m) z_min.set(i, *l.altitude_min_m);
    if (l.altitude_max_m) z_max.set(i, *l.altitude_max_m);
    // check_state_limits: inside when phi^2 + theta^2 <= (limit - 1e-6)^2 (and the limit above 1e-6)
    if (l.tilt_max_rad)
      tilt_sq.set(i, *l.tilt_max_rad > 1e-6 ? (*l.tilt_max_rad - 1e-6) * (*l.tilt_max_rad - 1e-6) : -1.0);
    if (l.tracking_error_max_m) e_max.set(i, *l.tracking_error_max_m * (1 - 1e-12));
  }
};
M inside_limits(const LaneLimits& l, const PlantState<L>& x, const L& e) {
  const L phi = x.euler.x(), theta = x.euler.y();
  return x.p_W.z() >= l.z_min && x.p_W.z() <= l.z_max && phi * phi + theta * theta <= l.tilt_sq && e <= l.e_max;
}

/// Drone i's output of a lane group's step, whole (what an observer's Sample holds).
CascadeOutput<double> drone_output(const CascadeOutput<L>& u, int i) {
  CascadeOutput<double> o;
  const PositionOutput<L>& p = u.position;
  o.position.e_P = get_lane(p.e_P, i);
  o.position.v_c_W = get_lane(p.v_c_W, i);
  o.position.e_V = get_lane(p.e_V, i);
  o.position.a_c_W = get_lane(p.a_c_W, i);
  o.position.E_P = get_lane(p.E_P, i);
  o.position.E_V = get_lane(p.E_V, i);
  o.position.target.euler_c = get_lane(p.target.euler_c, i);
  o.position.target.thrust_N = p.target.thrust_N[i];
  o.position.target.tilt_limited = p.target.tilt_limited[i];
  o.position.integral_limited = p.integral_limited[i];
  o.attitude_c_R = get_lane(u.attitude_c_R, i);
  o.thrust_vector_W = get_lane(u.thrust_vector_W, i);
  o.d_hat_W = get_lane(u.d_hat_W, i);
  o.w_c_B = get_lane(u.w_c_B, i);
  o.rate.w_c_B = get_lane(u.rate.w_c_B, i);
  o.rate.e_Omega = get_lane(u.rate.e_Omega, i);
  o.rate.S = get_lane(u.rate.S, i);
  o.rate.u_q = get_lane(u.rate.u_q, i);
  o.rate.reaching_term = get_lane(u.rate.reaching_term, i);
  o.rate.E_S = get_lane(u.rate.E_S, i);
  o.rate.tau_B = get_lane(u.rate.tau_B, i);
  o.rate_integral_limited = u.rate_integral_limited[i];
  o.command.thrust_N = u.command.thrust_N[i];
  o.command.tau_B = get_lane(u.command.tau_B, i);
  o.mixer.rotor_speed_radps = get_lane(u.mixer.rotor_speed_radps, i);
  o.mixer.achieved.thrust_N = u.mixer.achieved.thrust_N[i];
  o.mixer.achieved.tau_B = get_lane(u.mixer.achieved.tau_B, i);
  o.mixer.saturation = {u.mixer.saturation.yaw[i], u.mixer.saturation.thrust[i], u.mixer.saturation.roll_pitch[i]};
  o.position_ran = u.position_ran;
  o.attitude_ran = u.attitude_ran;
  return o;
}

/// Pair I of the list (controllers.hpp) as one drone's cascade with every loop at the control rate.
template <std::size_t I, typename S> struct PairAt;
template <std::size_t I, typename S> using CascadeAt = typename PairAt<I, S>::type::template cascade<false>;
template <std::size_t I, typename S> struct PairAt {
  template <class... P> static auto at(PairList<P...>) -> std::tuple_element_t<I, std::tuple<P...>>;
  using type = decltype(at(ControllerPairs<S>{}));
};
/// Whether pair I flies in lanes: both its laws are branch-free (lane_pair.hpp).
template <std::size_t I>
inline constexpr bool in_lanes =
    flies_in_lanes<typename CascadeAt<I, double>::OuterLaw, typename CascadeAt<I, double>::AttitudeLaw>;

/// One lane group's flights of pair I: drones[0..n) (n <= W; the last is repeated in the lanes beyond, not
/// reported), observers[0..n) (null: none).
template <std::size_t I>
void fly_group(const Scenario* const* drones, int n, BatchRun* const* out, SampleObserver* const* observers) {
  using Drone = CascadeAt<I, double>;
  using Pair = LaneCascade<typename CascadeAt<I, L>::OuterLaw, typename CascadeAt<I, L>::AttitudeLaw>;
  const Scenario& first = *drones[0];
  typename Pair::Params prm;
  VehicleParams<L> plant;
  PlantState<L> x, x0;
  Helix<L> helix;
  Vec3<L> dv, dtau;
  LaneNoise noise;
  // motor lag (the same for every drone of a group: same_group): the rotor speeds as states, per drone
  const bool lag = first.motor.has_value();
  Vec4<L> rotors = Vec4<L>::Zero(), rotors0;
  L tau(1);
  LaneSmooth smooth;
  bool any_smooth = false;
  std::optional<SaturationTimer> saturation[W];
  HeldSteps force_steps[W], torque_steps[W];
  bool any_noise = false, any_steps = false;
  for (int i = 0; i < W; ++i) {
    const Scenario& s = *drones[std::min(i, n - 1)];
    const ControllerParams<double> c = controller_params(s);
    set_lane(prm.model, i, c.model);
    set_lane(prm.outer, i, Drone::OuterLaw::params_of(c));
    set_lane(prm.attitude, i, Drone::AttitudeLaw::params_of(c));
    set_lane(plant, i, s.vehicle);
    set_lane(x, i, s.initial_state);
    set_lane(helix, i, std::get<Helix<double>>(s.reference));
    set_lane(dv, i, s.disturbance.force_W.constant);
    set_lane(dtau, i, s.disturbance.torque_B.constant);
    if (lag) {
      set_lane(rotors, i, s.motor->initial_speed_radps);
      tau.set(i, s.motor->time_constant_s);
    }
    smooth.set(i, s.disturbance);
    any_smooth = any_smooth || smooth.force[i] || smooth.torque[i];
    if (i < n && s.noise) {
      noise.set(i, *s.noise);
      any_noise = true;
    }
    if (i < n && s.limits.saturation_max_s) saturation[i].emplace(s);
    force_steps[i].d = &s.disturbance.force_W;
    torque_steps[i].d = &s.disturbance.torque_B;
    any_steps = any_steps || !s.disturbance.force_W.steps.empty() || !s.disturbance.torque_B.steps.empty();
  }
  x0 = x;
  rotors0 = rotors;
  Pair pair;
  pair.set_params(prm);
  const RotorAllocation<L> mixer = RotorAllocation<L>::make(plant);
  LaneMetrics metrics;
  for (int i = 0; i < W; ++i) metrics.set(i, metrics_config(*drones[std::min(i, n - 1)]));
  M live;
  for (int i = 0; i < n; ++i) live.set(i, true);
  bool observed = false;
  for (int i = 0; i < n; ++i) observed = observed || observers[i] != nullptr;
  const auto retire = [&](int i) {
    live.set(i, false);
    // the lane flies on from the start, finite and on the common paths, and is no longer reported
    set_lane(x, i, get_lane(x0, i));
    set_lane(rotors, i, get_lane(rotors0, i));
    set_lane(pair.state().outer, i, typename Drone::OuterLaw::State{});
    set_lane(pair.state().attitude, i, typename Drone::AttitudeLaw::State{});
  };
  const auto stop = [&](int i, Fault cause, double t, const std::string& what, const PlantState<double>& state) {
    RunResult& r = out[i]->result;
    r.status = RunStatus::fault;
    r.cause = cause;
    r.fault_t_s = t;
    r.fault_state = state;
    r.fault = text::format("at t = %.9g s: ", t) + what + "; state " + state_text(state);
    retire(i);
  };

  const double rate = first.control_rate_hz, dt = 1.0 / rate;
  const long long steps = control_steps(first);
  const SafetyLimits* limits[W];
  bool has_limits = false;
  for (int i = 0; i < W; ++i) {
    limits[i] = &drones[std::min(i, n - 1)]->limits;
    const SafetyLimits& l = *limits[i];
    has_limits = has_limits || l.altitude_min_m || l.altitude_max_m || l.tilt_max_rad || l.tracking_error_max_m;
  }
  LaneLimits limits_l;
  for (int i = 0; i < W; ++i) limits_l.set(i, *limits[i]);
  PlantState<L> measured;
  // the group's earliest next disturbance step: no lane's seek() moves before it
  const auto earliest_step = [&] {
    double e = std::numeric_limits<double>::infinity();
    for (int i = 0; i < W; ++i) e = std::min({e, force_steps[i].next_s(), torque_steps[i].next_s()});
    return e;
  };
  double next_step_s = earliest_step();
  for (long long k = 0; k <= steps && any(live); ++k) {
    const double t = double(k) / rate;
    if (any_steps && next_step_s <= t + merge_tolerance_s(t, rate)) {
      for (int i = 0; i < W; ++i) {
        Vec3<double> value;
        if (force_steps[i].seek(t, rate, value)) set_lane(dv, i, value);
        if (torque_steps[i].seek(t, rate, value)) set_lane(dtau, i, value);
      }
      next_step_s = earliest_step();
    }
    const ReferenceSample<L> ref = helix.sample(L(t));
    const PlantState<L>* given = &x;
    if (any_noise) {
      noise.measure(live, x, measured);
      given = &measured;
    }
    const M ok = pair.update(ref, *given, L(dt));
    if (!all(ok || !live))
      for (int i = 0; i < n; ++i)
        if (live[i] && !ok[i])
          stop(i, Fault::controller_rejected, t, "the controller rejected its input", get_lane(x, i));
    const CascadeOutput<L>& u = pair.output();
    const Vec4<L> command = within_limits(u.mixer.rotor_speed_radps, plant);
    for (int i = 0; i < n; ++i)
      if (live[i]) out[i]->result.t_end_s = t;
    const L e = (ref.p_W - x.p_W).norm();
    metrics.add(live, t, dt, e, ref, x, u);
    if (observed)
      for (int i = 0; i < n; ++i) {
        if (!live[i] || observers[i] == nullptr) continue;
        ReferenceSample<double> ri;
        ri.p_W = get_lane(ref.p_W, i);
        ri.v_W = get_lane(ref.v_W, i);
        ri.a_W = get_lane(ref.a_W, i);
        ri.psi = ref.psi[i];
        const PlantState<double> xi = get_lane(x, i), mi = get_lane(*given, i);
        const CascadeOutput<double> ui = drone_output(u, i);
        // the disturbances as the plant is given them at t, and the plant's rotor speeds (motor lag: its states)
        Vec3<double> dvi = get_lane(dv, i), dtaui = get_lane(dtau, i);
        if (smooth.force[i]) dvi += smooth.force[i]->at(t);
        if (smooth.torque[i]) dtaui += smooth.torque[i]->at(t);
        const Vec3<double> wind = Vec3<double>::Zero();
        const Vec4<double> wi = get_lane(lag ? rotors : command, i);
        if (!observers[i]->on_sample({k, t, ri, xi, mi, ui, dvi, dtaui, wi, wind})) {
          out[i]->result.status = RunStatus::stopped;
          retire(i);
        }
      }
    // the safety limits, as the single-drone simulator checks them at every sample: lane-wise where a drone
    // is certainly inside them (check_state_limits' own common case), the scalar checks where it may not be
    if (has_limits && any(live && !inside_limits(limits_l, x, e)))
      for (int i = 0; i < n; ++i) {
        if (!live[i]) continue;
        const PlantState<double> xi = get_lane(x, i);
        std::optional<LimitBreach> b = check_state_limits(*limits[i], xi);
        if (!b && limits[i]->tracking_error_max_m) {
          ReferenceSample<double> ri;
          ri.p_W = get_lane(ref.p_W, i);
          b = check_tracking_limit(*limits[i], xi, ri);
        }
        if (b) stop(i, b->cause, t, b->what, xi);
      }
    for (int i = 0; i < n; ++i)
      if (saturation[i] && live[i]) {
        CascadeOutput<double> ui;
        ui.mixer.rotor_speed_radps = get_lane(u.mixer.rotor_speed_radps, i);
        ui.mixer.saturation = {u.mixer.saturation.yaw[i], u.mixer.saturation.thrust[i],
                               u.mixer.saturation.roll_pitch[i]};
        if (const std::optional<LimitBreach> b = saturation[i]->update(t, ui))
          stop(i, b->cause, t, b->what, get_lane(x, i));
      }
    if (k == steps) break;
    const double t1 = double(k + 1) / rate;
    PlantInput<L> in;
    in.rotor_speed_radps = command;
    in.dv_W = dv;
    in.M_d_B = dtau;
    if (lag || any_smooth)
      integrate_continuous(first.method, plant, mixer, x, lag ? &rotors : nullptr, tau, in, smooth, t, t1,
                           first.substeps);
    else x = integrate(first.method, plant, mixer, x, in, t, t1, first.substeps);
    // the integrator's checks: a finite state (with motor lag, the rotor speeds too), away from the
    // Euler-angle singularity
    const L residue = finite_residue(x.p_W) + finite_residue(x.v_W) + finite_residue(x.euler) + finite_residue(x.w_B) +
                      (lag ? finite_residue(rotors) : L(0));
    const M finite = residue == L(0);
    const M near_singular = !(x.euler.y() * x.euler.y() <= L(1));
    if (!all(finite || !live) || any(near_singular && live))
      for (int i = 0; i < n; ++i) {
        if (!live[i]) continue;
        if (!finite[i]) stop(i, Fault::non_finite_state, t1, "the state is not finite", get_lane(x, i));
        else if (attitude_singular(*limits[i], x.euler.y()[i]))
          stop(i, Fault::euler_singularity, t1, "the pitch angle reached the Euler-angle singularity", get_lane(x, i));
      }
  }
  for (int i = 0; i < n; ++i) {
    out[i]->metrics = metrics.result(i);
    if (out[i]->result.status == RunStatus::complete) out[i]->result.fault_state = PlantState<double>{};
  }
}

using GroupFn = void (*)(const Scenario* const*, int, BatchRun* const*, SampleObserver* const*);

template <std::size_t I> constexpr GroupFn group_fn_at() noexcept {
  if constexpr (in_lanes<I>) return fly_group<I>;
  else return nullptr;
}
template <std::size_t... I> GroupFn group_fn(ControllerKind k, std::index_sequence<I...>) noexcept {
  GroupFn f = nullptr;
  ((f == nullptr && PairAt<I, double>::type::kind == k ? (f = group_fn_at<I>(), 0) : 0), ...);
  return f;
}
/// The lane groups' function for the kind's pair; null where it does not fly in lanes.
GroupFn group_fn(ControllerKind k) noexcept {
  return group_fn(k, std::make_index_sequence<ControllerPairs<double>::size>{});
}
/// The names of the pairs that fly in lanes, for the error that names them.
template <std::size_t... I> std::string lane_pair_names(std::index_sequence<I...>) {
  std::string names;
  ((in_lanes<I> ? (names += (names.empty() ? "" : ", ") + std::string(PairAt<I, double>::type::name.text), 0) : 0),
   ...);
  return names;
}

/// f(i) for i in [0, count) over `threads` workers, each taking the next index.
template <class F> void parallel_for(std::size_t count, unsigned threads, F&& f) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = unsigned(std::min<std::size_t>(threads, count));
  if (threads <= 1) {
    for (std::size_t i = 0; i < count; ++i) f(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> pool;
  for (unsigned w = 0; w < threads; ++w)
    pool.emplace_back([&] {
      for (std::size_t i; (i = next.fetch_add(1)) < count;) f(i);
    });
  for (std::thread& th : pool) th.join();
}

}  // namespace

std::optional<std::string> batch_unsupported(const Scenario& s) {
  if (!s.external_controller.empty())
    return "controller " + s.external_controller + ": the batched engine flies bioquad's own pairs";
  if (group_fn(s.kind) == nullptr)
    return std::string("controller ") + controller_name(s.kind) + ": the batched engine flies the pairs whose laws " +
           "are branch-free (" + lane_pair_names(std::make_index_sequence<ControllerPairs<double>::size>{}) + ")";
  if (s.loop_rates.position_rate_hz || s.loop_rates.attitude_rate_hz) return std::string("loops at their own rates");
  if (!std::holds_alternative<Helix<double>>(s.reference))
    return std::string("reference: the batched engine flies the helix");
  if (s.drag.enabled()) return std::string("drag (and so wind)");
  if (s.estimator != EstimatorKind::truth) return std::string("an on-board estimator");
  if (!held_on_samples(s.disturbance.force_W, s.control_rate_hz) ||
      !held_on_samples(s.disturbance.torque_B, s.control_rate_hz))
    return std::string("disturbance steps between control samples");
  if (s.method != Method::rk4 && s.method != Method::dopri5)
    return std::string("integrator method ") + method_name(s.method) +
           ": the batched engine integrates by rk4 or dopri5";
  return std::nullopt;
}

std::vector<BatchRun> run_batch(const std::vector<Scenario>& flights, const BatchOptions& options) {
  if (!options.observers.empty() && options.observers.size() != flights.size())
    throw std::invalid_argument("run_batch: " + std::to_string(options.observers.size()) + " observers for " +
                                std::to_string(flights.size()) + " flights");
  for (std::size_t i = 0; i < flights.size(); ++i)
    if (const std::optional<std::string> why = batch_unsupported(flights[i]))
      throw std::invalid_argument("flight " + std::to_string(i) + " (" + flights[i].name + "): " + *why);
  std::vector<BatchRun> runs(flights.size());
  // lane groups of consecutive flights that can share lanes
  struct Group {
    std::size_t begin;
    int n;
  };
  std::vector<Group> groups;
  for (std::size_t i = 0; i < flights.size();) {
    int n = 1;
    while (n < W && i + std::size_t(n) < flights.size() && same_group(flights[i], flights[i + std::size_t(n)])) ++n;
    groups.push_back({i, n});
    i += std::size_t(n);
  }
  parallel_for(groups.size(), options.threads, [&](std::size_t g) {
    const Scenario* drones[W];
    BatchRun* out[W];
    SampleObserver* observers[W] = {};
    for (int i = 0; i < groups[g].n; ++i) {
      const std::size_t j = groups[g].begin + std::size_t(i);
      drones[i] = &flights[j];
      out[i] = &runs[j];
      if (!options.observers.empty()) observers[i] = options.observers[j];
    }
    group_fn(drones[0]->kind)(drones, groups[g].n, out, observers);
  });
  return runs;
}

// ---- the environment ----------------------------------------------------------------------------------------

namespace {
/// SplitMix64 (Steele, Lea and Flood 2014): one drone's stream of reset perturbations.
struct SplitMix64 {
  std::uint64_t s = 0;
  std::uint64_t next() noexcept {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double symmetric() noexcept { return double(next() >> 11) * 0x1p-52 - 1; }  // [-1, 1)
};
}  // namespace

struct BatchEnv::Impl {
  struct Group {
    PlantState<L> x;
    RateState<L> rate;
    L t = 0;
  };
  Scenario scenario;
  Options options;
  int n;
  std::vector<Group> groups;
  VehicleParams<L> plant;
  RotorAllocation<L> plant_mixer, mixer;  ///< the plant's rotors; the controller model's mixer
  RateParams<L> rate_params;
  VehicleParams<L> model;
  Helix<L> helix;
  Vec3<L> dv, dtau;
  double dt, episode_s, thrust_max_N;
  std::vector<SplitMix64> rng;
  std::vector<float> obs;
  std::vector<double> reward, time;
  std::vector<std::uint8_t> term, trunc, pending_reset;

  Impl(const Scenario& s, int count, const Options& o) : scenario(s), options(o), n(count) {
    if (count < 1) throw std::invalid_argument("the environment needs at least one drone");
    Scenario flown = s;  // the environment flies its own commands by RK4: the scenario's plant is what counts
    flown.kind = {PositionLaw::bio_backstepping, o.rate_law, AttitudeLaw::euler_angle_loop};
    flown.loop_rates = {};
    flown.method = Method::rk4;
    if (const std::optional<std::string> why = batch_unsupported(flown)) throw std::invalid_argument(*why);
    if (s.motor) throw std::invalid_argument("motor lag: the environment flies the rotor speeds it is given");
    for (const Disturbance* d : {&s.disturbance.force_W, &s.disturbance.torque_B})
      if (!d->steps.empty() || !d->sinusoids.empty() || !d->gusts.empty())
        throw std::invalid_argument(
            "disturbance steps, sinusoids and gusts: the environment applies constant disturbances only");
    const ControllerParams<double> c = controller_params(s);
    for (int i = 0; i < W; ++i) {
      set_lane(plant, i, s.vehicle);
      set_lane(model, i, c.model);
      set_lane(rate_params, i, c.rate);
      set_lane(helix, i, std::get<Helix<double>>(s.reference));
      set_lane(dv, i, s.disturbance.force_W.constant);
      set_lane(dtau, i, s.disturbance.torque_B.constant);
    }
    mixer = RotorAllocation<L>::make(model);
    plant_mixer = RotorAllocation<L>::make(plant);
    dt = 1.0 / s.control_rate_hz;
    episode_s = o.duration_s > 0 ? o.duration_s : s.duration_s;
    thrust_max_N = 4 * s.controller.model.thrust_coeff * s.controller.model.rotor_speed_max_radps *
                   s.controller.model.rotor_speed_max_radps;
    groups.resize(std::size_t((n + W - 1) / W));
    rng.resize(std::size_t(groups.size()) * W);
    obs.assign(std::size_t(n) * observation_size, 0.f);
    reward.assign(std::size_t(n), 0);
    time.assign(std::size_t(n), 0);
    term.assign(std::size_t(n), 0);
    trunc.assign(std::size_t(n), 0);
    pending_reset.assign(std::size_t(n), 0);
  }

  void reset_drone(int d) {
    Group& g = groups[std::size_t(d / W)];
    const int i = d % W;
    SplitMix64& r = rng[std::size_t(d)];
    PlantState<double> x = scenario.initial_state;
    for (int a = 0; a < 3; ++a) x.p_W[a] += options.start_spread_m * r.symmetric();
    set_lane(g.x, i, x);
    set_lane(g.rate, i, RateState<double>{});
    g.t.set(i, 0);
  }

  /// The outputs of the group's drones in `which`: just reset (reward 0, flags clear) or stepped.
  void write(int group, M which, M reset_now, const ReferenceSample<L>& ref, M failed) {
    const Group& g = groups[std::size_t(group)];
    const Vec3<L> e_p = g.x.p_W - ref.p_W, e_v = g.x.v_W - ref.v_W;
    const L r = -e_p.norm() - L(0.1) * g.x.w_B.norm();
    // the scenario's safety limits, lane-wise: altitude, tilt (the plane bound of check_state_limits' common
    // case, then the tilt itself), tracking error; and a state that is not finite
    const SafetyLimits& l = scenario.limits;
    M out = failed;
    if (l.altitude_min_m) out = out || g.x.p_W.z() < L(*l.altitude_min_m);
    if (l.altitude_max_m) out = out || g.x.p_W.z() > L(*l.altitude_max_m);
    if (l.tracking_error_max_m) out = out || e_p.norm() > L(*l.tracking_error_max_m);
    if (l.tilt_max_rad) {
      const L phi = g.x.euler.x(), theta = g.x.euler.y();
      const M maybe = phi * phi + theta * theta > L(*l.tilt_max_rad * *l.tilt_max_rad);
      for (int i = 0; i < W; ++i)
        if (maybe[i] && tilt_rad(get_lane(g.x.euler, i)) > *l.tilt_max_rad) out.set(i, true);
    }
    for (int i = 0; i < W; ++i) {
      const int d = group * W + i;
      if (d >= n) break;
      if (!which[i]) continue;
      float* o = &obs[std::size_t(d) * observation_size];
      for (int a = 0; a < 3; ++a) {
        o[a] = float(e_p[a][i]);
        o[3 + a] = float(e_v[a][i]);
        o[6 + a] = float(g.x.euler[a][i]);
        o[9 + a] = float(g.x.w_B[a][i]);
      }
      time[std::size_t(d)] = g.t[i];
      if (reset_now[i]) {
        reward[std::size_t(d)] = 0;
        term[std::size_t(d)] = trunc[std::size_t(d)] = 0;
      } else {
        reward[std::size_t(d)] = r[i];
        term[std::size_t(d)] = out[i] ? 1 : 0;
        trunc[std::size_t(d)] = !out[i] && g.t[i] >= episode_s - 1e-9 * dt ? 1 : 0;
      }
      pending_reset[std::size_t(d)] = term[std::size_t(d)] || trunc[std::size_t(d)];
    }
  }

  void reset(const std::uint8_t* mask, const std::uint64_t* seeds) {
    for (int d = 0; d < n; ++d) {
      if (mask != nullptr && mask[d] == 0) continue;
      if (seeds != nullptr) rng[std::size_t(d)].s = seeds[d];
      reset_drone(d);
    }
    for (int g = 0; g < int(groups.size()); ++g) {
      M reset_now;
      for (int i = 0; i < W && g * W + i < n; ++i) reset_now.set(i, mask == nullptr || mask[g * W + i] != 0);
      if (!any(reset_now)) continue;
      write(g, reset_now, reset_now, helix.sample(groups[std::size_t(g)].t), M(false));
    }
  }

  void step_group(int group, const float* actions) {
    Group& g = groups[std::size_t(group)];
    M reset_now;
    Vec4<L> a = Vec4<L>::Zero();
    for (int i = 0; i < W; ++i) {
      const int d = std::min(group * W + i, n - 1);
      if (group * W + i < n && pending_reset[std::size_t(d)]) reset_now.set(i, true);
      for (int j = 0; j < 4; ++j) a[j].set(i, actions[std::size_t(d) * action_size + std::size_t(j)]);
    }
    for (int j = 0; j < 4; ++j) a[j] = clamp(a[j], L(-1), L(1));
    Vec4<L> w;
    M failed(false);
    if (options.action == BatchAction::rotor_speeds) {
      for (int j = 0; j < 4; ++j)
        w[j] = plant.rotor_speed_min_radps +
               (a[j] + L(1)) * L(0.5) * (plant.rotor_speed_max_radps - plant.rotor_speed_min_radps);
    } else {
      // collective thrust and body rates: the scenario's rate law tracks the rates (attitude_control.hpp)
      const Vec3<L> w_c(a[1] * L(options.max_rate_radps), a[2] * L(options.max_rate_radps),
                        a[3] * L(options.max_rate_radps));
      RateState<L> next;
      L residue;
      const RateOutput<L> ro =
          detail::rate_update(options.rate_law, rate_params, model, g.rate, next, w_c, g.x.w_B, L(dt), residue);
      g.rate = next;
      const MixerOutput<L> mo = mix(mixer, Wrench<L>{(a[0] + L(1)) * L(0.5 * thrust_max_N), ro.tau_B});
      w = mo.rotor_speed_radps;
      failed = !(residue + finite_residue(w) == L(0));
    }
    PlantInput<L> in;
    in.rotor_speed_radps = within_limits(w, plant);
    in.dv_W = dv;
    in.M_d_B = dtau;
    g.x = integrate(Method::rk4, plant, plant_mixer, g.x, in, 0.0, dt, scenario.substeps);
    g.t = g.t + L(dt);
    failed = failed || !(finite_residue(g.x.p_W) + finite_residue(g.x.v_W) + finite_residue(g.x.euler) +
                             finite_residue(g.x.w_B) ==
                         L(0));
    for (int i = 0; i < W; ++i)
      if (reset_now[i]) reset_drone(group * W + i);
    write(group, M(true), reset_now, helix.sample(g.t), failed && !reset_now);
  }

  void step(const float* actions) {
    for (int g = 0; g < int(groups.size()); ++g) step_group(g, actions);
  }
};

BatchEnv::BatchEnv(const Scenario& s, int n, const Options& options) : impl_(std::make_unique<Impl>(s, n, options)) {
  impl_->reset(nullptr, nullptr);
}
BatchEnv::~BatchEnv() = default;
int BatchEnv::size() const noexcept { return impl_->n; }
void BatchEnv::reset(const std::uint8_t* mask, const std::uint64_t* seeds) { impl_->reset(mask, seeds); }
void BatchEnv::step(const float* actions) { impl_->step(actions); }
const float* BatchEnv::observations() const noexcept { return impl_->obs.data(); }
const double* BatchEnv::rewards() const noexcept { return impl_->reward.data(); }
const std::uint8_t* BatchEnv::terminated() const noexcept { return impl_->term.data(); }
const std::uint8_t* BatchEnv::truncated() const noexcept { return impl_->trunc.data(); }
const double* BatchEnv::times() const noexcept { return impl_->time.data(); }

}  // namespace bioquad::sim
