#pragma once
/// @file estimator.hpp
/// A state estimator the controller can run on instead of the true state: a complementary filter for the
/// attitude and a Kalman filter for position and velocity that fuses the IMU with a delayed position sensor.
/// Fixed-size, no heap, noexcept; every step function rejects a bad dt or a non-finite input and then leaves
/// the state untouched.
///
/// Sources:
///  - Attitude: R. Mahony, T. Hamel and J.-M. Pflimlin, "Nonlinear Complementary Filters on the Special
///    Orthogonal Group", IEEE Transactions on Automatic Control 53(5), 1203-1218, 2008: the explicit
///    complementary filter with bias correction (gyro integrated on SO(3), corrected by the cross product of
///    the measured and the predicted gravity direction, bias driven by the same error).
///  - Position and velocity: the continuous white-noise acceleration model of Y. Bar-Shalom, X. R. Li and
///    T. Kirubarajan, "Estimation with Applications to Tracking and Navigation", Wiley, 2001, Sec. 6.2,
///    driven by the accelerometer rotated into W (the IMU acceleration is the known input).
///  - Delayed measurements: the innovation is formed against the estimate at the time the sample was taken
///    and the correction is carried forward through the transition matrix, as in T. D. Larsen, N. A.
///    Andersen, O. Ravn and N. K. Poulsen, "Incorporation of Time Delayed Measurements in a Discrete-time
///    Kalman Filter", IEEE CDC 1998 (their method's mean update; DEVIATION, docs/paper-notes.md C17: the
///    covariance is the current one, a simplification that is exact when the gain has reached steady state).

#include <Eigen/Geometry>

#include <bioquad/plant.hpp>
#include <bioquad/so3.hpp>

namespace bioquad {

/// One IMU sample, in B.
template <typename Scalar> struct ImuSample {
  Vec3<Scalar> gyro_B = Vec3<Scalar>::Zero();   ///< measured angular velocity [rad/s]
  Vec3<Scalar> accel_B = Vec3<Scalar>::Zero();  ///< measured specific force f_B = R_WB^T (a_W + g e3) [m/s^2]
};

/// One position-sensor sample (motion capture or GNSS-like), taken age_s before it is fused.
template <typename Scalar> struct PositionSample {
  Vec3<Scalar> p_W = Vec3<Scalar>::Zero();  ///< measured position [m]
  Vec3<Scalar> v_W = Vec3<Scalar>::Zero();  ///< measured velocity [m/s], used when has_velocity
  Scalar psi = Scalar(0);                   ///< measured heading [rad], used when has_heading
  bool has_velocity = false;
  bool has_heading = false;
  Scalar age_s = Scalar(0);  ///< sensor delay: time between the measurement and its fusion [s], >= 0
};

/// ZYX Euler angles of a rotation matrix as an Euler struct (so3.hpp's euler_from_rotation).
template <typename Scalar> Euler<Scalar> euler_angles_from_rotation(const Mat3<Scalar>& R_WB) noexcept {
  return Euler<Scalar>::from(euler_from_rotation<Scalar>(R_WB));
}

// ------------------------------------------------------------------------------------------ attitude

template <typename Scalar> struct AttitudeFilterParams {
  Scalar k_p_per_s = Scalar(1);     ///< k_P: gain on the gravity-direction error [1/s] (Mahony et al. 2008)
  Scalar k_i_per_s2 = Scalar(0.3);  ///< k_I: gyro-bias gain [1/s^2] (Mahony et al. 2008); 0 = no bias estimate
  /// The accelerometer is used only while | |f_B| - g | <= accel_gate g: under strong acceleration it no
  /// longer points along gravity. DEVIATION from Mahony et al. 2008 (docs/paper-notes.md, C17): a guard
  /// against using it as a gravity reference then.
  Scalar accel_gate = Scalar(0.2);
  Scalar heading_gain = Scalar(0.2);  ///< fraction of the heading error removed per heading sample, [0, 1]
  /// Gyro-bias change per radian of heading error per heading sample [rad/s / rad]: the yaw bias is not
  /// observable from gravity alone; 0 = leave it unestimated.
  Scalar heading_bias_gain = Scalar(0.05);
  /// |b| per axis is kept below this [rad/s]. DEVIATION from Mahony et al. 2008 (docs/paper-notes.md, C17):
  /// a bound on the bias estimate, so a long unobservable stretch cannot wind it up.
  Scalar gyro_bias_limit_radps = Scalar(0.2);
  Scalar gravity_mps2 = Scalar(9.81);  ///< g [m/s^2]
};

template <typename Scalar> struct AttitudeFilterState {
  Eigen::Quaternion<Scalar> q_WB = Eigen::Quaternion<Scalar>::Identity();  ///< estimated attitude
  Vec3<Scalar> gyro_bias_B = Vec3<Scalar>::Zero();                         ///< estimated gyro bias b [rad/s]
  Vec3<Scalar> w_B = Vec3<Scalar>::Zero();  ///< bias-corrected body rate of the last step [rad/s]
};

/// Level attitude from a resting accelerometer sample and a heading: f_B = g (-s theta, s phi c theta,
/// c phi c theta) (the third row of R_WB, rotation.hpp), so phi = atan2(f_y, f_z), theta = atan2(-f_x, |f_yz|).
template <typename Scalar>
StepResult attitude_filter_init(AttitudeFilterState<Scalar>& st, const NoDeduce<Vec3<Scalar>>& accel_B,
                                NoDeduce<Scalar> psi) noexcept {
  if (!all_finite(accel_B) || !std::isfinite(psi) || !(accel_B.norm() > Scalar(0))) return StepResult::invalid_input;
  const Euler<Scalar> e{std::atan2(accel_B.y(), accel_B.z()),
                        std::atan2(-accel_B.x(), std::hypot(accel_B.y(), accel_B.z())), psi};
  st = AttitudeFilterState<Scalar>{};
  st.q_WB = Eigen::Quaternion<Scalar>(rotation_W_B(e));
  return StepResult::ok;
}

/// Mahony et al. 2008, explicit complementary filter with bias correction, one step of dt_s:
///   v_hat = R_hat^T e3 (gravity direction predicted in B; z up, so an unaccelerated accelerometer reads +g e3 in W)
///   w_mes = v_a x v_hat,  v_a = f_B / |f_B|
///   dR_hat/dt = R_hat [w_y - b_hat + k_P w_mes]_x,   db_hat/dt = -k_I w_mes
/// The rotation is integrated exactly for the held rate (quaternion exponential); the bias by Euler.
template <typename Scalar>
StepResult attitude_filter_step(const AttitudeFilterParams<Scalar>& prm, AttitudeFilterState<Scalar>& st,
                                const ImuSample<Scalar>& imu, NoDeduce<Scalar> dt_s) noexcept {
  if (!valid_dt(dt_s)) return StepResult::invalid_dt;
  if (!all_finite(imu.gyro_B) || !all_finite(imu.accel_B)) return StepResult::invalid_input;
  const Mat3<Scalar> R_WB = st.q_WB.toRotationMatrix();
  Vec3<Scalar> w_mes = Vec3<Scalar>::Zero();
  const Scalar f_norm = imu.accel_B.norm();
  if (f_norm > Scalar(0) && std::abs(f_norm - prm.gravity_mps2) <= prm.accel_gate * prm.gravity_mps2) {
    const Vec3<Scalar> v_hat = R_WB.transpose().col(2);
    // Mahony et al. 2008: w_mes = sum_i k_i v_i x v_hat_i, one vector (gravity)
    w_mes = (imu.accel_B / f_norm).cross(v_hat);
  }
  const Vec3<Scalar> w_B = imu.gyro_B - st.gyro_bias_B;
  // Mahony et al. 2008: dR/dt = R [w_y - b + k_P w_mes]_x
  const Vec3<Scalar> w = w_B + prm.k_p_per_s * w_mes;
  const Scalar angle = w.norm() * dt_s;
  Eigen::Quaternion<Scalar> dq = Eigen::Quaternion<Scalar>::Identity();
  if (angle > Constants<Scalar>::epsilon())
    dq = Eigen::Quaternion<Scalar>(Eigen::AngleAxis<Scalar>(angle, w.normalized()));
  AttitudeFilterState<Scalar> next = st;
  next.q_WB = (st.q_WB * dq).normalized();
  // Mahony et al. 2008: db/dt = -k_I w_mes
  next.gyro_bias_B = (st.gyro_bias_B - prm.k_i_per_s2 * dt_s * w_mes)
                         .cwiseMin(prm.gyro_bias_limit_radps)
                         .cwiseMax(-prm.gyro_bias_limit_radps);
  next.w_B = w_B;
  if (!all_finite(next.q_WB.coeffs()) || !all_finite(next.gyro_bias_B)) return StepResult::invalid_input;
  st = next;
  return StepResult::ok;
}

/// Heading correction from a heading measurement psi_meas [rad]: the estimate is turned about the world z
/// axis by heading_gain wrap(psi_meas - psi_hat), which leaves roll and pitch unchanged, and the gyro bias
/// moves by -heading_bias_gain err R_hat^T e3 (the bias term of Mahony et al. for this error). DEVIATION from
/// Mahony et al. 2008 (docs/paper-notes.md, C17): they use a second vector measurement; this is a discrete,
/// sample-rate form for a heading sensor.
template <typename Scalar>
StepResult attitude_filter_correct_heading(const AttitudeFilterParams<Scalar>& prm, AttitudeFilterState<Scalar>& st,
                                           NoDeduce<Scalar> psi_meas) noexcept {
  if (!std::isfinite(psi_meas)) return StepResult::invalid_input;
  const Mat3<Scalar> R_WB = st.q_WB.toRotationMatrix();
  const Scalar err = wrap_pi(psi_meas - euler_angles_from_rotation<Scalar>(R_WB).psi);
  const Scalar turn = prm.heading_gain * err;
  st.q_WB = (Eigen::Quaternion<Scalar>(Eigen::AngleAxis<Scalar>(turn, Vec3<Scalar>::UnitZ())) * st.q_WB).normalized();
  // world z seen in B is the third row of R_WB; a positive err means the gyro under-reads the yaw rate
  st.gyro_bias_B = (st.gyro_bias_B - prm.heading_bias_gain * err * R_WB.transpose().col(2))
                       .cwiseMin(prm.gyro_bias_limit_radps)
                       .cwiseMax(-prm.gyro_bias_limit_radps);
  return StepResult::ok;
}

// ------------------------------------------------------------------------------ position and velocity

template <typename Scalar> struct TranslationFilterParams {
  /// sigma_a: spectral density of the white acceleration error (accelerometer noise, attitude error,
  /// unmodelled bias) [m/s^2/sqrt(Hz)]; q = sigma_a^2 in the continuous white-noise acceleration model.
  Scalar accel_noise_density = Scalar(0.5);
  Scalar position_noise_m = Scalar(0.01);    ///< standard deviation of one position sample [m]
  Scalar velocity_noise_mps = Scalar(0.05);  ///< standard deviation of one velocity sample [m/s]
  Scalar initial_position_std_m = Scalar(1);
  Scalar initial_velocity_std_mps = Scalar(1);
  Scalar gravity_mps2 = Scalar(9.81);
};

/// History = how many past estimates are kept for delayed samples; a sample older than the oldest is fused
/// against the oldest (raise History for long delays: the buffer covers History control steps).
template <typename Scalar, int History = 32> struct TranslationFilterState {
  static_assert(History >= 1, "History must hold at least the current estimate");
  Vec3<Scalar> p_W = Vec3<Scalar>::Zero();
  Vec3<Scalar> v_W = Vec3<Scalar>::Zero();
  /// Covariance of (p, v) along one axis; the three axes share it (same model and noise on each axis).
  Eigen::Matrix<Scalar, 2, 2> P = Eigen::Matrix<Scalar, 2, 2>::Identity();
  Scalar t_s = Scalar(0);  ///< filter time: the sum of the prediction steps [s]
  /// Past estimates, column k: (t, p_W, v_W); ring buffer, newest at `head`.
  Eigen::Matrix<Scalar, 7, History> history = Eigen::Matrix<Scalar, 7, History>::Zero();
  int head = 0;
  int count = 0;

  void push() noexcept {
    head = (head + 1) % History;
    history.col(head) << t_s, p_W, v_W;
    if (count < History) ++count;
  }
};

/// Start at a known position and velocity, with the initial uncertainty of prm.
template <typename Scalar, int History>
void translation_filter_init(const TranslationFilterParams<Scalar>& prm, TranslationFilterState<Scalar, History>& st,
                             const NoDeduce<Vec3<Scalar>>& p_W, const NoDeduce<Vec3<Scalar>>& v_W) noexcept {
  st = TranslationFilterState<Scalar, History>{};
  st.p_W = p_W;
  st.v_W = v_W;
  st.P << prm.initial_position_std_m * prm.initial_position_std_m, Scalar(0), Scalar(0),
      prm.initial_velocity_std_mps * prm.initial_velocity_std_mps;
  st.count = 0;
  st.head = History - 1;
  st.push();
}

/// Prediction over dt_s with the accelerometer as input, Bar-Shalom et al. 2001, Sec. 6.2:
///   a_W = R_WB f_B - g e3,  p += v dt + a dt^2 / 2,  v += a dt,
///   P = F P F^T + q [[dt^3/3, dt^2/2], [dt^2/2, dt]],  F = [[1, dt], [0, 1]].
template <typename Scalar, int History>
StepResult translation_filter_predict(const TranslationFilterParams<Scalar>& prm,
                                      TranslationFilterState<Scalar, History>& st, const NoDeduce<Mat3<Scalar>>& R_WB,
                                      const NoDeduce<Vec3<Scalar>>& accel_B, NoDeduce<Scalar> dt_s) noexcept {
  if (!valid_dt(dt_s)) return StepResult::invalid_dt;
  if (!all_finite(accel_B) || !all_finite(R_WB)) return StepResult::invalid_input;
  const Vec3<Scalar> a_W = R_WB * accel_B - Vec3<Scalar>(Scalar(0), Scalar(0), prm.gravity_mps2);
  Eigen::Matrix<Scalar, 2, 2> F;
  F << Scalar(1), dt_s, Scalar(0), Scalar(1);
  const Scalar q = prm.accel_noise_density * prm.accel_noise_density;
  Eigen::Matrix<Scalar, 2, 2> Q;
  Q << dt_s * dt_s * dt_s / Scalar(3), dt_s * dt_s / Scalar(2), dt_s * dt_s / Scalar(2), dt_s;
  st.p_W += st.v_W * dt_s + a_W * (dt_s * dt_s / Scalar(2));
  st.v_W += a_W * dt_s;
  st.P = F * st.P * F.transpose() + q * Q;
  st.t_s += dt_s;
  st.push();
  return StepResult::ok;
}

namespace detail {
/// Column of the newest stored estimate taken at or before t_s (the oldest if none is).
template <typename Scalar, int History>
int history_at(const TranslationFilterState<Scalar, History>& st, Scalar t_s) noexcept {
  int k = st.head;
  for (int n = 0; n < st.count; ++n) {
    // epsilon: tolerance against rounding in the summed filter time
    if (st.history(0, k) <= t_s + Constants<Scalar>::epsilon()) return k;
    if (n + 1 < st.count) k = (k + History - 1) % History;
  }
  return k;
}

/// One scalar measurement on each axis: row `row` (0 position, 1 velocity) of (p, v), variance r.
template <typename Scalar, int History>
void fuse_axiswise(TranslationFilterState<Scalar, History>& st, int row, const Vec3<Scalar>& z, Scalar r,
                   Scalar age_s) noexcept {
  const int k = history_at(st, st.t_s - age_s);
  const Scalar t_k = st.history(0, k);
  const Vec3<Scalar> past = st.history.col(k).template segment<3>(1 + 3 * row);
  const Scalar S = st.P(row, row) + r;
  const Eigen::Matrix<Scalar, 2, 1> K = st.P.col(row) / S;
  const Vec3<Scalar> innovation = z - past;
  const Vec3<Scalar> dp = K[0] * innovation;  // correction of the estimate at t_k
  const Vec3<Scalar> dv = K[1] * innovation;
  // Carried to each later stored estimate and to the current one through F(t - t_k) = [[1, t - t_k], [0, 1]]
  // (Larsen et al. 1998), so that a later delayed sample sees a consistent history.
  int j = k;
  for (;;) {
    const Scalar lag = st.history(0, j) - t_k;
    st.history.col(j).template segment<3>(1) += dp + lag * dv;
    st.history.col(j).template segment<3>(4) += dv;
    if (j == st.head) break;
    j = (j + 1) % History;
  }
  st.p_W += dp + (st.t_s - t_k) * dv;
  st.v_W += dv;
  Eigen::Matrix<Scalar, 2, 2> IKH = Eigen::Matrix<Scalar, 2, 2>::Identity();
  IKH.col(row) -= K;
  st.P = IKH * st.P;
  st.P = Scalar(0.5) * (st.P + st.P.transpose()).eval();
}
}  // namespace detail

/// Kalman update with a (possibly delayed) position sample and, if it has one, its velocity.
template <typename Scalar, int History>
StepResult translation_filter_correct(const TranslationFilterParams<Scalar>& prm,
                                      TranslationFilterState<Scalar, History>& st,
                                      const PositionSample<Scalar>& z) noexcept {
  if (!all_finite(z.p_W) || (z.has_velocity && !all_finite(z.v_W)) || !std::isfinite(z.age_s) || z.age_s < Scalar(0))
    return StepResult::invalid_input;
  TranslationFilterState<Scalar, History> next = st;
  detail::fuse_axiswise(next, 0, z.p_W, prm.position_noise_m * prm.position_noise_m, z.age_s);
  if (z.has_velocity) detail::fuse_axiswise(next, 1, z.v_W, prm.velocity_noise_mps * prm.velocity_noise_mps, z.age_s);
  if (!all_finite(next.p_W) || !all_finite(next.v_W) || !all_finite(next.P)) return StepResult::invalid_input;
  st = next;
  return StepResult::ok;
}

// ------------------------------------------------------------------------------------------ together

template <typename Scalar> struct EstimatorParams {
  AttitudeFilterParams<Scalar> attitude;
  TranslationFilterParams<Scalar> translation;
  /// Position-aided tilt correction [1/s]: at each position sample the attitude is turned by
  /// tilt_gain e3 x dv / g (world frame), dv the velocity correction the sample caused. A quadrotor's
  /// accelerometer reads thrust along z_B whatever the tilt (Martin and Salaun 2010, aero.hpp), so in flight
  /// gravity-direction aiding alone pulls the estimate toward level; a tilt error d instead makes the
  /// predicted acceleration wrong by g d x e3 and shows in the velocity, and e3 x dv / g points along d.
  /// This is the idea of velocity-aided attitude observers (M.-D. Hua, "Attitude estimation for accelerated
  /// vehicles using GPS/INS measurements", Control Engineering Practice 18(7), 723-732, 2010), in a
  /// discrete form driven by the Kalman correction. DEVIATION from Mahony et al. 2008 and Hua 2010
  /// (docs/paper-notes.md, C17): neither has this discrete, Kalman-driven form. 0 = off.
  Scalar tilt_gain_per_s = Scalar(10);
  /// Gyro-bias change per radian of tilt correction [1/s]: b -= tilt_bias_gain R_hat^T turn. 0 = off.
  Scalar tilt_bias_gain_per_s = Scalar(3);
};

/// The two filters behind one object: predict() at the IMU rate, correct() when a position sample arrives,
/// estimate() where the controller wants a PlantState.
template <typename Scalar, int History = 32> class StateEstimator {
 public:
  StateEstimator() noexcept = default;
  explicit StateEstimator(const EstimatorParams<Scalar>& prm) noexcept : params_(prm) {}

  /// Start at a known state (e.g. on the ground before take-off); the gyro bias estimate starts at zero.
  void reset(const PlantState<Scalar>& x) noexcept {
    attitude_ = AttitudeFilterState<Scalar>{};
    attitude_.q_WB = Eigen::Quaternion<Scalar>(rotation_W_B(x.attitude()));
    attitude_.w_B = x.w_B;
    translation_filter_init(params_.translation, translation_, x.p_W, x.v_W);
  }
  StepResult predict(const ImuSample<Scalar>& imu, Scalar dt_s) noexcept {
    AttitudeFilterState<Scalar> a = attitude_;
    StepResult r = attitude_filter_step(params_.attitude, a, imu, dt_s);
    if (r != StepResult::ok) return r;
    r = translation_filter_predict(params_.translation, translation_, a.q_WB.toRotationMatrix(), imu.accel_B, dt_s);
    if (r != StepResult::ok) return r;
    attitude_ = a;
    return StepResult::ok;
  }
  StepResult correct(const PositionSample<Scalar>& z) noexcept {
    if (z.has_heading && !std::isfinite(z.psi)) return StepResult::invalid_input;
    const Vec3<Scalar> v_before = translation_.v_W;
    const StepResult r = translation_filter_correct(params_.translation, translation_, z);
    if (r != StepResult::ok) return r;
    // EstimatorParams::tilt_gain_per_s: turn by k e3 x dv / g, in W
    const Vec3<Scalar> dv = translation_.v_W - v_before;
    const Vec3<Scalar> turn_W =
        params_.tilt_gain_per_s / params_.translation.gravity_mps2 * Vec3<Scalar>::UnitZ().cross(dv);
    const Scalar angle = turn_W.norm();
    if (angle > Constants<Scalar>::epsilon()) {
      attitude_.q_WB =
          (Eigen::Quaternion<Scalar>(Eigen::AngleAxis<Scalar>(angle, turn_W / angle)) * attitude_.q_WB).normalized();
      const Scalar lim = params_.attitude.gyro_bias_limit_radps;
      attitude_.gyro_bias_B = (attitude_.gyro_bias_B -
                               params_.tilt_bias_gain_per_s * (attitude_.q_WB.toRotationMatrix().transpose() * turn_W))
                                  .cwiseMin(lim)
                                  .cwiseMax(-lim);
    }
    if (z.has_heading) return attitude_filter_correct_heading(params_.attitude, attitude_, z.psi);
    return StepResult::ok;
  }
  PlantState<Scalar> estimate() const noexcept {
    PlantState<Scalar> x;
    x.p_W = translation_.p_W;
    x.v_W = translation_.v_W;
    x.euler = euler_angles_from_rotation<Scalar>(attitude_.q_WB.toRotationMatrix()).vec();
    x.w_B = attitude_.w_B;
    return x;
  }
  const AttitudeFilterState<Scalar>& attitude() const noexcept { return attitude_; }
  const TranslationFilterState<Scalar, History>& translation() const noexcept { return translation_; }
  const EstimatorParams<Scalar>& params() const noexcept { return params_; }

 private:
  EstimatorParams<Scalar> params_;
  AttitudeFilterState<Scalar> attitude_;
  TranslationFilterState<Scalar, History> translation_;
};

}  // namespace bioquad
