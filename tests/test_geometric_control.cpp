// Geometric tracking control on SE(3) (Lee, Leok and McClamroch 2010, [L]): each step against values
// computed independently in the test, at non-trivial states; [L]'s own z-down equations as the oracle of
// the frame adaptation; the feed-forward differences; the hat and vee maps of so3.hpp; input rejection.
#include <gtest/gtest.h>

#include "scalars.hpp"

#include <bioquad/bioquad.hpp>

namespace {

using namespace bioquad;

template <typename Scalar> class GeometricTest : public ::testing::Test {
 protected:
  VehicleParams<Scalar> model;
  static Scalar tol() { return std::is_same_v<Scalar, float> ? Scalar(2e-5) : Scalar(1e-12); }
};
using Scalars = bioquad::test::Scalars;
TYPED_TEST_SUITE(GeometricTest, Scalars);

template <typename S> Mat3<S> rot(S angle, const NoDeduce<Vec3<S>>& axis) {
  return Eigen::AngleAxis<S>(angle, axis.normalized()).toRotationMatrix();
}

TYPED_TEST(GeometricTest, ThrustMatchesLeesZDownEquationAtANonTrivialState) {
  using S = TypeParam;
  // GIVEN a state off the reference in every axis, and a tilted body
  GeometricPositionParams<S> prm;
  prm.limits.max_tilt_rad = S(1.5);  // not active here
  const Vec3<S> p(S(1), S(-2), S(0.5)), p_d(S(0.5), S(-1.5), S(1)), v(S(0.2), S(0.1), S(-0.3)),
      v_d(S(0), S(0.4), S(0.1)), a_d(S(0.1), S(-0.2), S(0.3));
  GeometricPositionOutput<S> out;
  ASSERT_EQ(geometric_position_step(prm, this->model, p_d, v_d, a_d, p, v, out), StepResult::ok);
  const Mat3<S> R = rot(S(0.3), Vec3<S>(S(1), S(-2), S(0.5)));
  GeometricAttitudeParams<S> aprm;
  GeometricAttitudeState<S> st;
  GeometricAttitudeOutput<S> att;
  const Mat3<S> R_c = attitude_from_thrust_vector(out.thrust.f_W, S(0.2));
  ASSERT_EQ(geometric_attitude_step(aprm, this->model, st, R_c, out.thrust.f_W, R, Vec3<S>::Zero(), true, S(1e-3), att),
            StepResult::ok);
  // THEN f equals [L] Eq. (15) evaluated in [L]'s own frame (z down: x_L = F x with F = diag(1, -1, -1), and
  // its body axes b_L = F b F, so R_L = F R F), f = -(-k_x e_x - k_v e_v - m g e3 + m x''_d) . R_L e3
  const Mat3<S> F = Vec3<S>(S(1), S(-1), S(-1)).asDiagonal();
  const S m = this->model.mass_kg, g = this->model.gravity_mps2;
  const Vec3<S> e3(S(0), S(0), S(1));
  const Vec3<S> e_x = F * (p - p_d), e_v = F * (v - v_d), xdd_d = F * a_d;
  const Mat3<S> R_L = F * R * F;
  const Vec3<S> force_L = -prm.k_x.cwiseProduct(e_x) - prm.k_v.cwiseProduct(e_v) - m * g * e3 + m * xdd_d;
  const S f_lee = -force_L.dot(R_L * e3);
  EXPECT_NEAR(att.thrust_N, f_lee, this->tol() * 10);
  // and [L]'s b3c = -force_L / |force_L| is the third axis of R_c,L = F R_c F, i.e. F R_c e3 = force_L / |force_L|
  EXPECT_LT((F * R_c.col(2) - force_L.normalized()).norm(), this->tol() * 10);
  // and e_x, e_v carry [L]'s sign (x - x_d), opposite to [P]'s e_P
  EXPECT_LT((out.e_x_W - (p - p_d)).norm(), this->tol());
  // a hand-computed element: a_c,x = (-k_x 0.5 - k_v 0.2) / m + 0.1
  EXPECT_NEAR(out.a_c_W.x(), (-prm.k_x.x() * S(0.5) - prm.k_v.x() * S(0.2)) / m + S(0.1), this->tol() * 10);
}

TYPED_TEST(GeometricTest, AttitudeErrorAndMomentMatchAnAxisAngleFormula) {
  using S = TypeParam;
  // GIVEN a commanded thrust direction and heading, a measured attitude away from it and a body rate
  GeometricAttitudeParams<S> prm;
  GeometricAttitudeState<S> st;
  const Vec3<S> f_W(S(1), S(-0.5), S(9.81));
  const S psi = S(0.2);
  const Mat3<S> R = rotation_W_B(Euler<S>{S(0.1), S(-0.2), S(0.3)});
  const Vec3<S> w(S(0.3), S(-0.2), S(0.1));
  GeometricAttitudeOutput<S> o;
  const Mat3<S> R_c = attitude_from_thrust_vector(f_W, psi);
  ASSERT_EQ(geometric_attitude_step(prm, this->model, st, R_c, f_W, R, w, true, S(1e-3), o), StepResult::ok);
  // THEN R_c is a rotation with b3 along f and b1 in the vertical plane of the heading
  EXPECT_LT((R_c.transpose() * R_c - Mat3<S>::Identity()).norm(), this->tol() * 10);
  EXPECT_NEAR(R_c.determinant(), S(1), this->tol() * 10);
  EXPECT_LT((R_c.col(2) - f_W.normalized()).norm(), this->tol() * 10);
  const Vec3<S> b1d(std::cos(psi), std::sin(psi), S(0));
  EXPECT_NEAR(R_c.col(0).dot(f_W.normalized().cross(b1d)), S(0), this->tol() * 10);  // b1c in span(b1d, b3c)
  EXPECT_GT(R_c.col(0).dot(b1d), S(0));
  // e_R = 1/2 vee(R_c^T R - R^T R_c) = sin(angle) axis of R_c^T R ([L] Eq. (10))
  const Eigen::AngleAxis<S> aa(Mat3<S>(R_c.transpose() * R));
  EXPECT_LT((o.e_R - std::sin(aa.angle()) * aa.axis()).norm(), this->tol() * 10);
  // first step: no command history, so Omega_c = 0 and M = -k_R e_R - k_Omega Omega + Omega x J Omega
  const Vec3<S> J = this->model.inertia_kgm2;
  const Vec3<S> M = -prm.k_R.cwiseProduct(o.e_R) - prm.k_Omega.cwiseProduct(w) + w.cross(J.cwiseProduct(w));
  EXPECT_LT((o.tau_B - M).norm(), this->tol() * S(0.01));
  // the restoring moment opposes the error: e_R . M < 0 with the rate term removed
  GeometricAttitudeState<S> st2;
  ASSERT_EQ(geometric_attitude_step(prm, this->model, st2, R_c, f_W, R, Vec3<S>::Zero(), true, S(1e-3), o),
            StepResult::ok);
  EXPECT_LT(o.e_R.dot(o.tau_B), S(0));
}

TYPED_TEST(GeometricTest, CommandRateAndAccelerationFeedForwardFollowARotatingCommand) {
  using S = TypeParam;
  // GIVEN a thrust vector tilted 0.3 rad and a heading that turn together about the world z axis at 0.5 rad/s
  // (so R_c(t) = Rz(0.5 t) R_c(0))
  GeometricAttitudeParams<S> prm;
  GeometricAttitudeState<S> st;
  const S h = S(1e-3), rate = S(0.5), tilt = S(0.3);
  GeometricAttitudeOutput<S> o;
  Mat3<S> R_c = Mat3<S>::Identity();
  const Vec3<S> w = Vec3<S>::Zero();
  for (int k = 0; k < 4; ++k) {
    const S a = rate * h * S(k);
    const Vec3<S> f(std::sin(tilt) * std::cos(a), std::sin(tilt) * std::sin(a), std::cos(tilt));
    R_c = attitude_from_thrust_vector(f, a);
    ASSERT_EQ(geometric_attitude_step(prm, this->model, st, R_c, f, Mat3<S>::Identity(), w, true, h, o),
              StepResult::ok);
    if (k == 0) {
      EXPECT_EQ(o.w_c_B.norm(), S(0));  // primed: no spike at start
    }
    if (k <= 1) {
      EXPECT_EQ(o.dw_c_B.norm(), S(0));
    }
  }
  // THEN Omega_c, in the commanded body frame, is the world rate R_c^T (0, 0, rate) of the command (to O(h))
  const Vec3<S> expected = R_c.transpose() * Vec3<S>(S(0), S(0), rate);
  const S rate_tol = std::is_same_v<S, float> ? S(2e-2) : S(1e-3);
  EXPECT_LT((o.w_c_B - expected).norm(), rate_tol);
  if (std::is_same_v<S, double>) {
    EXPECT_LT(o.dw_c_B.norm(), S(1e-3));  // constant rate: no acceleration
  }
  EXPECT_GT(o.w_c_B.norm(), S(0.4));
  // and with both feed-forwards off the moment is the feedback only
  GeometricAttitudeParams<S> off = prm;
  off.command_rate_feedforward = off.command_accel_feedforward = false;
  GeometricAttitudeState<S> st_off;
  ASSERT_EQ(geometric_attitude_step(off, this->model, st_off, R_c, R_c.col(2), Mat3<S>::Identity(), w, true, h, o),
            StepResult::ok);
  EXPECT_EQ(o.w_c_B.norm(), S(0));
  EXPECT_LT((o.tau_B + off.k_R.cwiseProduct(o.e_R)).norm(), this->tol());
}

TYPED_TEST(GeometricTest, RateErrorIsTheRateOfTheAttitudeErrorWhenCommandAndBodyBothTurn) {
  using S = TypeParam;
  // GIVEN a command turning about the world z axis at 0.5 rad/s, R_c(t) = Rz(0.5 t) Ry(0.3) (built here, not
  // by attitude_from_thrust_vector), and a body far from it, R(t) = R0 exp(hat(w) (t - t3)), turning at w
  GeometricAttitudeParams<S> prm;
  GeometricAttitudeState<S> st;
  GeometricAttitudeOutput<S> o;
  const double h = 1e-3, rate = 0.5, tilt = 0.3;
  const auto R_c_at = [&](double t) -> Mat3<double> {
    return (Eigen::AngleAxis<double>(rate * t, Vec3<double>::UnitZ()) *
            Eigen::AngleAxis<double>(tilt, Vec3<double>::UnitY()))
        .toRotationMatrix();
  };
  const Mat3<double> R0 = rot(0.6, Vec3<double>(1, 2, -1));
  const Vec3<double> w(0.4, -0.3, 0.2);
  const double t3 = 3 * h;
  const auto R_at = [&](double t) -> Mat3<double> {
    return R0 * Eigen::AngleAxis<double>(w.norm() * (t - t3), w.normalized()).toRotationMatrix();
  };
  for (int k = 0; k < 4; ++k) {
    ASSERT_EQ(geometric_attitude_step(prm, this->model, st, Mat3<S>(R_c_at(h * k).template cast<S>()),
                                      Vec3<S>(S(0), S(0), S(9.81)), Mat3<S>(R0.template cast<S>()),
                                      Vec3<S>(w.template cast<S>()), true, S(h), o),
              StepResult::ok);
  }
  // THEN e_Omega is the body-frame rate of the attitude error E = R_c^T R, dE/dt = E hat(e_Omega) ([L] Eq. (11)
  // is its closed form), here from a central difference of E(t) itself: E(t3 - d)^T E(t3 + d) = exp(2 d hat(e))
  const double d = 1e-4;
  const auto E_at = [&](double t) -> Mat3<double> { return R_c_at(t).transpose() * R_at(t); };
  const Eigen::AngleAxis<double> step(Mat3<double>(E_at(t3 - d).transpose() * E_at(t3 + d)));
  const Vec3<double> e_w = step.angle() * step.axis() / (2 * d);
  const S rate_tol = std::is_same_v<S, float> ? S(2e-2) : S(1e-6);
  EXPECT_LT((o.e_w - e_w.template cast<S>()).norm(), rate_tol);
  // (the command's own rate, R_c^T R_c', is not the answer: the body is far from the command)
  EXPECT_GT((w - o.w_c_B.template cast<double>() - e_w).norm(), 0.1);
  // and the moment is [L] Eq. (16) with that rate error, R^T R_c Omega_c = w - e_Omega:
  // M = -k_R e_R - k_Omega e_Omega + w x J w - J (w x (w - e_Omega) - R^T R_c dOmega_c)
  const Vec3<double> J = this->model.inertia_kgm2.template cast<double>();
  const Vec3<double> M =
      -prm.k_R.template cast<double>().cwiseProduct(o.e_R.template cast<double>()) -
      prm.k_Omega.template cast<double>().cwiseProduct(e_w) + w.cross(J.cwiseProduct(w)) -
      J.cwiseProduct(w.cross(w - e_w) - R0.transpose() * R_c_at(t3) * o.dw_c_B.template cast<double>());
  EXPECT_LT((o.tau_B.template cast<double>() - M).norm(),
            double(rate_tol) * prm.k_Omega.template cast<double>().norm());
}

TYPED_TEST(GeometricTest, HatIsTheCrossProductAndVeeItsInverse) {
  using S = TypeParam;
  // GIVEN two vectors with every component non-zero (so every entry of hat(a) reaches the product)
  const Vec3<S> a(S(0.3), S(-1.2), S(2.5)), b(S(-0.7), S(0.4), S(1.1));
  const Mat3<S> A = hat(a);
  // THEN hat(a) b = a x b, written out by hand:
  // (a_y b_z - a_z b_y, a_z b_x - a_x b_z, a_x b_y - a_y b_x) = (-1.32 - 1.0, -1.75 - 0.33, 0.12 - 0.84)
  const Vec3<S> axb(S(-2.32), S(-2.08), S(-0.72));
  EXPECT_LT((A * b - axb).norm(), this->tol() * 10);
  // and hat(a) is skew-symmetric with a in its kernel (a x a = 0)
  EXPECT_LT((A + A.transpose()).norm(), this->tol());
  EXPECT_LT((A * a).norm(), this->tol() * 10);
  // and vee undoes hat, also with a symmetric part added (vee reads the skew-symmetric part only)
  EXPECT_LT((vee(A) - a).norm(), this->tol());
  Mat3<S> sym;
  sym << S(1), S(2), S(-3),  //
      S(2), S(0.5), S(4),    //
      S(-3), S(4), S(-2);
  EXPECT_LT((vee(Mat3<S>(A + sym)) - a).norm(), this->tol() * 10);
}

TYPED_TEST(GeometricTest, CommandFilterKeepsSensorJitterOutOfTheFeedForward) {
  using S = TypeParam;
  // GIVEN a command that jitters +-1 mrad about x_B from one 1 kHz sample to the next, as a command built
  // from a noisy measured velocity does (paper-notes C18), and a hovering, level vehicle
  const S h = S(1e-3), eps = S(1e-3);
  const Mat3<S> I = Mat3<S>::Identity();
  const Vec3<S> zero = Vec3<S>::Zero();
  auto fly = [&](const GeometricAttitudeParams<S>& prm, S& peak_dw, S& peak_w, S& peak_tau) {
    GeometricAttitudeState<S> st;
    GeometricAttitudeOutput<S> o;
    peak_dw = peak_w = peak_tau = S(0);
    for (int k = 0; k < 300; ++k) {
      const Mat3<S> R_c = rot(k % 2 == 0 ? eps : -eps, Vec3<S>(S(1), S(0), S(0)));
      ASSERT_EQ(geometric_attitude_step(prm, this->model, st, R_c, R_c.col(2), I, zero, true, h, o), StepResult::ok);
      if (k < 150) continue;  // the filter starts at the first difference, 2 rad/s here: let it settle
      peak_dw = std::max(peak_dw, o.dw_c_B.norm());
      peak_w = std::max(peak_w, o.w_c_B.norm());
      peak_tau = std::max(peak_tau, o.tau_B.norm());
    }
  };
  S dw_raw, w_raw, tau_raw, dw, w, tau;
  GeometricAttitudeParams<S> raw;
  raw.command_filter_radps = S(0);
  fly(raw, dw_raw, w_raw, tau_raw);
  fly(GeometricAttitudeParams<S>{}, dw, w, tau);
  // THEN the raw differences turn the jitter into Omega_c = 2 eps / h = 2 rad/s and dOmega_c = 4 eps / h^2 =
  // 4000 rad/s^2, a moment of J 4000 = 1 N m (more than the full differential of 0.40 N m about x)
  EXPECT_NEAR(w_raw, S(2) * eps / h, S(1e-3) * eps / h);
  EXPECT_NEAR(dw_raw, S(4) * eps / (h * h), S(1e-2) * eps / (h * h));
  EXPECT_GT(tau_raw, S(0.9));
  // and the default command filter (w_f = 50 rad/s) keeps dOmega_c near w_f^2 eps = 2.5 rad/s^2, Omega_c
  // (with its lag term 2 dOmega_c / w_f) near 0.1 rad/s, and the moment below 5 mN m
  EXPECT_LT(dw, S(5));
  EXPECT_LT(w, S(0.25));
  EXPECT_LT(tau, S(0.005));
}

TYPED_TEST(GeometricTest, CommandFilterStepIsTheExactSolutionForAHeldInput) {
  using S = TypeParam;
  // GIVEN a command turning about x_B at 0.5 rad/s for three periods, then at 2 rad/s for two, with T = 20 ms (w_f T =
  // 1: large, so a first-order step would be far off): the filter starts at the first difference, sees it
  // again, then the faster turn
  GeometricAttitudeParams<S> prm;
  const S wf = prm.command_filter_radps, T = S(0.02);
  GeometricAttitudeState<S> st;
  GeometricAttitudeOutput<S> o;
  const Mat3<S> I = Mat3<S>::Identity();
  const Vec3<S> x(S(1), S(0), S(0)), zero = Vec3<S>::Zero();
  S angle = S(0);
  for (S rate : {S(0.5), S(0.5), S(0.5), S(2), S(2)}) {
    angle += rate * T;
    const Mat3<S> R_c = rot(angle, x);
    ASSERT_EQ(geometric_attitude_step(prm, this->model, st, R_c, R_c.col(2), I, zero, true, T, o), StepResult::ok);
  }
  // THEN (x, dOmega_c) about x equal the ODE Omega' = dOmega, dOmega' = w_f^2 (u - Omega) - 2 w_f dOmega,
  // integrated here by RK4 in 1000 steps per period, from the first difference (u_1, 0), with u_2 then u_3
  // held over T and u_3 again, where u = vee(R_prev^T R_c) / T = sin(rate T) / T; Omega_c = x + 2 dOmega_c / w_f
  double y0 = std::sin(0.5 * double(T)) / double(T), y1 = 0.0, u = 0.0;
  const double w = double(wf), dt = double(T) / 1000;
  auto f = [&](double a, double b, double& da, double& db) {
    da = b;
    db = w * w * (u - a) - 2 * w * b;
  };
  for (int i = 0; i < 3000; ++i) {
    u = std::sin((i < 1000 ? 0.5 : 2.0) * double(T)) / double(T);
    double k1a, k1b, k2a, k2b, k3a, k3b, k4a, k4b;
    f(y0, y1, k1a, k1b);
    f(y0 + dt / 2 * k1a, y1 + dt / 2 * k1b, k2a, k2b);
    f(y0 + dt / 2 * k2a, y1 + dt / 2 * k2b, k3a, k3b);
    f(y0 + dt * k3a, y1 + dt * k3b, k4a, k4b);
    y0 += dt / 6 * (k1a + 2 * k2a + 2 * k3a + k4a);
    y1 += dt / 6 * (k1b + 2 * k2b + 2 * k3b + k4b);
  }
  const S tol = std::is_same_v<S, float> ? S(2e-3) : S(1e-8);
  EXPECT_NEAR(o.dw_c_B.x(), S(y1), tol * S(100));
  EXPECT_NEAR(o.w_c_B.x(), S(y0 + 2 * y1 / w), tol * S(10));
  EXPECT_GT(o.dw_c_B.x(), S(10));  // the filter is accelerating towards 2 rad/s, not at rest
}

TYPED_TEST(GeometricTest, CommandFilterFollowsAConstantAngularAccelerationWithoutLag) {
  using S = TypeParam;
  // GIVEN a command about x_B spun up at alpha = 2 rad/s^2 from rest, sampled at 1 kHz for 0.6 s (30 filter
  // time constants)
  GeometricAttitudeParams<S> prm;
  const S h = S(1e-3), alpha = S(2);
  GeometricAttitudeState<S> st;
  GeometricAttitudeOutput<S> o;
  const Mat3<S> I = Mat3<S>::Identity();
  const Vec3<S> zero = Vec3<S>::Zero();
  const int n = 600;
  for (int k = 0; k <= n; ++k) {
    const S t = h * S(k);
    const Mat3<S> R_c = rot(alpha * t * t / S(2), Vec3<S>(S(1), S(0), S(0)));
    ASSERT_EQ(geometric_attitude_step(prm, this->model, st, R_c, R_c.col(2), I, zero, true, h, o), StepResult::ok);
  }
  // THEN dOmega_c is alpha, and Omega_c the rate of the command half a period back (the backward difference's
  // own centre), alpha (t - h/2): no lag of the filter's 2 alpha / w_f = 0.08 rad/s
  const S t = h * S(n);
  EXPECT_NEAR(o.dw_c_B.x(), alpha, S(5e-3));  // within the ripple of the held input, ~w_f^2 alpha h^2 / 2
  EXPECT_NEAR(o.w_c_B.x(), alpha * (t - h / S(2)), S(2e-3));
}

TYPED_TEST(GeometricTest, RejectsNonFiniteInputAndBadDtLeavingStateUnchanged) {
  using S = TypeParam;
  GeometricAttitudeParams<S> prm;
  GeometricAttitudeState<S> st;
  GeometricAttitudeOutput<S> o;
  const Vec3<S> f(S(0.5), S(0), S(9.81));
  const Mat3<S> R_c = attitude_from_thrust_vector(f, S(0)), I = Mat3<S>::Identity();
  const Vec3<S> zero = Vec3<S>::Zero();
  ASSERT_EQ(geometric_attitude_step(prm, this->model, st, R_c, f, I, zero, true, S(1e-3), o), StepResult::ok);
  const auto before = st;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(geometric_attitude_step(prm, this->model, st, R_c, Vec3<S>(nan, S(0), S(1)), I, zero, true, S(1e-3), o),
            StepResult::invalid_input);
  Mat3<S> R_bad = I;
  R_bad(1, 2) = nan;
  EXPECT_EQ(geometric_attitude_step(prm, this->model, st, R_bad, f, I, zero, true, S(1e-3), o),
            StepResult::invalid_input);
  EXPECT_EQ(geometric_attitude_step(prm, this->model, st, R_c, f, I, zero, true, S(0), o), StepResult::invalid_dt);
  EXPECT_EQ(st.primed, before.primed);
  EXPECT_EQ(st.R_c_prev, before.R_c_prev);
  GeometricPositionOutput<S> po;
  EXPECT_EQ(geometric_position_step(GeometricPositionParams<S>{}, this->model, Vec3<S>(nan, S(0), S(0)),
                                    Vec3<S>::Zero(), Vec3<S>::Zero(), Vec3<S>::Zero(), Vec3<S>::Zero(), po),
            StepResult::invalid_input);
}

}  // namespace
