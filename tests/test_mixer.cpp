// [P] Eq. (4): rotor speeds <-> thrust and body torques, and the saturation policy documented in mixer.hpp
// (roll/pitch kept longest, then thrust, then yaw).
#include <gtest/gtest.h>

#include "scalars.hpp"

#include <bioquad/mixer.hpp>
#include <random>

namespace {

using bioquad::Mat4;
using bioquad::MixerOutput;
using bioquad::RotorAllocation;
using bioquad::Vec3;
using bioquad::Vec4;
using bioquad::VehicleParams;
using bioquad::Wrench;

template <typename Scalar> constexpr bool is_float = std::is_same_v<Scalar, float>;

/// Wrench of the four rotors from the layout in types.hpp, rotor by rotor: thrust b w^2 along +z_B at
/// r_i = (+-l, +-l, 0), drag reaction +k w^2 e3 for the clockwise rotors 1 and 3, -k w^2 e3 for 2 and 4.
template <typename Scalar> Wrench<Scalar> geometric_wrench(const VehicleParams<Scalar>& v, const Vec4<Scalar>& w) {
  const Scalar l = v.arm_m;
  const Vec3<Scalar> r[4] = {{-l, l, 0}, {-l, -l, 0}, {l, -l, 0}, {l, l, 0}};
  const Scalar spin_reaction[4] = {1, -1, 1, -1};
  Wrench<Scalar> out;
  for (int i = 0; i < 4; ++i) {
    const Scalar T = v.thrust_coeff * w[i] * w[i];
    out.thrust_N += T;
    out.tau_B += r[i].cross(Vec3<Scalar>(0, 0, T));
    out.tau_B.z() += spin_reaction[i] * v.drag_coeff * w[i] * w[i];
  }
  return out;
}

template <typename Scalar> class MixerTest : public ::testing::Test {
 protected:
  VehicleParams<Scalar> veh;
  RotorAllocation<Scalar> mixer = RotorAllocation<Scalar>::make(veh);
  std::mt19937 rng{19700101};

  Scalar uniform(double lo, double hi) { return Scalar(std::uniform_real_distribution<double>(lo, hi)(rng)); }
  void set_vehicle(const VehicleParams<Scalar>& v) {
    veh = v;
    mixer = RotorAllocation<Scalar>::make(veh);
  }
  Scalar w_min() const { return veh.rotor_speed_min_radps; }
  Scalar w_max() const { return veh.rotor_speed_max_radps; }
  /// Largest thrust, roll/pitch and yaw torques the rotors can produce (for scaling tolerances).
  Scalar thrust_scale() const { return Scalar(4) * veh.thrust_coeff * w_max() * w_max(); }
  Scalar torque_scale() const { return Scalar(2) * veh.arm_m * veh.thrust_coeff * w_max() * w_max(); }
  Scalar yaw_scale() const { return Scalar(2) * veh.drag_coeff * w_max() * w_max(); }
  Scalar rel_tol() const { return is_float<Scalar> ? Scalar(2e-5) : Scalar(1e-11); }
  Scalar speed_tol() const { return is_float<Scalar> ? Scalar(2e-3) : Scalar(1e-8); }  // [rad/s]

  /// Speeds whose squares are uniform in [lo, hi] (a uniform sample of the achievable set in w^2).
  Vec4<Scalar> random_speeds_sq_uniform(Scalar lo, Scalar hi) {
    Vec4<Scalar> w;
    for (int i = 0; i < 4; ++i) w[i] = std::sqrt(uniform(double(lo), double(hi)));
    return w;
  }
  void expect_wrench_near(const Wrench<Scalar>& a, const Wrench<Scalar>& b, const char* what) const {
    EXPECT_NEAR(a.thrust_N, b.thrust_N, rel_tol() * thrust_scale()) << what;
    EXPECT_NEAR(a.tau_B.x(), b.tau_B.x(), rel_tol() * torque_scale()) << what;
    EXPECT_NEAR(a.tau_B.y(), b.tau_B.y(), rel_tol() * torque_scale()) << what;
    EXPECT_NEAR(a.tau_B.z(), b.tau_B.z(), rel_tol() * yaw_scale()) << what;
  }
  void expect_inside_limits(const MixerOutput<Scalar>& out) const {
    for (int i = 0; i < 4; ++i) {
      ASSERT_TRUE(std::isfinite(out.rotor_speed_radps[i]));
      ASSERT_GE(out.rotor_speed_radps[i], w_min()) << "rotor " << i + 1;
      ASSERT_LE(out.rotor_speed_radps[i], w_max()) << "rotor " << i + 1;
    }
  }
  /// Compared in w^2 [rad^2/s^2]: near w = 0 the square root magnifies the rounding of w^2.
  Scalar speed_sq_tol() const { return rel_tol() * mixer.speed_sq_max; }
  bool at_max(Scalar w) const { return std::abs(w * w - mixer.speed_sq_max) < speed_sq_tol(); }
  bool at_min(Scalar w) const { return std::abs(w * w - mixer.speed_sq_min) < speed_sq_tol(); }
  bool some_rotor_at_a_limit(const Vec4<Scalar>& w) const {
    for (int i = 0; i < 4; ++i) {
      if (at_max(w[i]) || at_min(w[i])) return true;
    }
    return false;
  }
};
using Scalars = bioquad::test::Scalars;
TYPED_TEST_SUITE(MixerTest, Scalars);

// ---------------------------------------------------------------------------------------------------------
// [P] Eq. (4), forward and inverse
// ---------------------------------------------------------------------------------------------------------

TYPED_TEST(MixerTest, AllocationTimesInverseIsIdentity) {
  using S = TypeParam;
  const S tol = is_float<S> ? S(1e-6) : S(1e-14);
  EXPECT_LT((this->mixer.allocation * this->mixer.allocation_inverse - Mat4<S>::Identity()).cwiseAbs().maxCoeff(), tol);
  EXPECT_LT((this->mixer.allocation_inverse * this->mixer.allocation - Mat4<S>::Identity()).cwiseAbs().maxCoeff(), tol);
  // Also for a different airframe: the inverse is derived, not hard-coded.
  VehicleParams<S> v;
  v.arm_m = S(0.11);
  v.thrust_coeff = S(1.1e-5);
  v.drag_coeff = S(3e-7);
  const RotorAllocation<S> m = RotorAllocation<S>::make(v);
  EXPECT_LT((m.allocation * m.allocation_inverse - Mat4<S>::Identity()).cwiseAbs().maxCoeff(), tol);
  EXPECT_EQ(m.speed_sq_max, v.rotor_speed_max_radps * v.rotor_speed_max_radps);
}

TYPED_TEST(MixerTest, ForwardWrenchMatchesRotorGeometry) {
  using S = TypeParam;
  // GIVEN random rotor speeds THEN wrench() equals the rotor-by-rotor sum of forces, moments and drag.
  for (int k = 0; k < 500; ++k) {
    const Vec4<S> w = this->random_speeds_sq_uniform(S(0), this->mixer.speed_sq_max);
    this->expect_wrench_near(this->mixer.wrench(w), geometric_wrench(this->veh, w), "forward");
  }
  // The rotor numbering of types.hpp: rotor 1 alone (rear-left, clockwise) rolls +x, pitches +y, yaws +z.
  const Wrench<S> one = this->mixer.wrench(Vec4<S>(400, 0, 0, 0));
  EXPECT_GT(one.tau_B.x(), S(0));
  EXPECT_GT(one.tau_B.y(), S(0));
  EXPECT_GT(one.tau_B.z(), S(0));
  const Wrench<S> three = this->mixer.wrench(Vec4<S>(0, 0, 400, 0));  // front-right, clockwise
  EXPECT_LT(three.tau_B.x(), S(0));
  EXPECT_LT(three.tau_B.y(), S(0));
  EXPECT_GT(three.tau_B.z(), S(0));
}

TYPED_TEST(MixerTest, HoverThrustGivesHoverSpeedOnEveryRotor) {
  using S = TypeParam;
  Wrench<S> hover;
  hover.thrust_N = this->veh.mass_kg * this->veh.gravity_mps2;
  const MixerOutput<S> out = bioquad::mix(this->mixer, hover);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(out.rotor_speed_radps[i], this->veh.hover_rotor_speed(), this->speed_tol());
  EXPECT_NEAR(out.rotor_speed_radps[0], S(390.16), S(0.05));
  EXPECT_FALSE(out.saturation.any());
  this->expect_wrench_near(out.achieved, hover, "hover");
  this->expect_wrench_near(geometric_wrench(this->veh, out.rotor_speed_radps), hover, "hover (rotor geometry)");
}

// ---------------------------------------------------------------------------------------------------------
// Round trip inside the achievable set
// ---------------------------------------------------------------------------------------------------------

TYPED_TEST(MixerTest, RoundTripWhenEveryRotorIsInTheMiddleHalf) {
  using S = TypeParam;
  // GIVEN speeds with w^2 in the middle half of [w_min^2, w_max^2] (there, the yaw part of w^2 is at most a
  // quarter span, so thrust + roll/pitch alone are feasible: the policy's sequential steps cannot clip)
  // WHEN their wrench is mixed THEN the same speeds and wrench come back, no flag.
  for (S idle : {S(0), S(120)}) {
    VehicleParams<S> v;
    v.rotor_speed_min_radps = idle;
    this->set_vehicle(v);
    const S lo = this->mixer.speed_sq_min, span = this->mixer.speed_sq_max - lo;
    for (int k = 0; k < 2000; ++k) {
      const Vec4<S> w = this->random_speeds_sq_uniform(lo + S(0.2501) * span, lo + S(0.7499) * span);
      const Wrench<S> cmd = this->mixer.wrench(w);
      const MixerOutput<S> out = bioquad::mix(this->mixer, cmd);
      ASSERT_FALSE(out.saturation.any()) << "idle " << idle << " sample " << k << ": " << w.transpose();
      ASSERT_LT((out.rotor_speed_radps - w).cwiseAbs().maxCoeff(), this->speed_tol()) << "sample " << k;
      this->expect_wrench_near(out.achieved, cmd, "middle half");
      this->expect_wrench_near(geometric_wrench(this->veh, out.rotor_speed_radps), cmd, "middle half (rotor geometry)");
    }
  }
}

TYPED_TEST(MixerTest, RoundTripWithoutYawOverTheWholeRange) {
  using S = TypeParam;
  // GIVEN speeds anywhere in [w_min, w_max] with zero yaw torque (w1^2 + w3^2 = w2^2 + w4^2), so the
  // extremes of thrust and roll/pitch are reached WHEN their wrench is mixed THEN the same speeds come back.
  const S hi = this->mixer.speed_sq_max;
  int tried = 0;
  for (int k = 0; k < 4000; ++k) {
    const Vec4<S> w3 = this->random_speeds_sq_uniform(S(0), hi);
    const S w4_sq = w3[0] * w3[0] + w3[2] * w3[2] - w3[1] * w3[1];
    if (w4_sq < S(0.01) * hi || w4_sq > S(0.99) * hi) continue;
    ++tried;
    const Vec4<S> w(w3[0], w3[1], w3[2], std::sqrt(w4_sq));
    const Wrench<S> cmd = this->mixer.wrench(w);
    ASSERT_NEAR(cmd.tau_B.z(), S(0), this->rel_tol() * this->yaw_scale());
    const MixerOutput<S> out = bioquad::mix(this->mixer, cmd);
    ASSERT_FALSE(out.saturation.any()) << "sample " << k << ": " << w.transpose();
    ASSERT_LT((out.rotor_speed_radps.cwiseAbs2() - w.cwiseAbs2()).cwiseAbs().maxCoeff(), this->speed_sq_tol())
        << "sample " << k;  // in w^2: some rotors are near 0 rad/s here
    this->expect_wrench_near(out.achieved, cmd, "no yaw");
    this->expect_wrench_near(geometric_wrench(this->veh, out.rotor_speed_radps), cmd, "no yaw (rotor geometry)");
  }
  EXPECT_GT(tried, 1000);
}

// Every achievable wrench round-trips, including those whose own yaw part is what keeps the rotors in
// range (mixer.hpp before the fix clamped thrust against roll/pitch alone and cut such commands).
TYPED_TEST(MixerTest, RoundTripInsideTheWholeAchievableSet) {
  using S = TypeParam;
  // GIVEN any speeds in [w_min, w_max] WHEN their wrench is mixed THEN the same speeds and wrench, no flag.
  const S hi = this->mixer.speed_sq_max;
  int failures = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vec4<S> w = this->random_speeds_sq_uniform(S(1e-3) * hi, S(0.999) * hi);
    const Wrench<S> cmd = this->mixer.wrench(w);
    const MixerOutput<S> out = bioquad::mix(this->mixer, cmd);
    const bool same = !out.saturation.any() && (out.rotor_speed_radps - w).cwiseAbs().maxCoeff() < this->speed_tol();
    if (!same && ++failures <= 3) {
      ADD_FAILURE() << "speeds " << w.transpose() << " came back as " << out.rotor_speed_radps.transpose()
                    << " (thrust " << cmd.thrust_N << " -> " << out.achieved.thrust_N << ", yaw " << cmd.tau_B.z()
                    << " -> " << out.achieved.tau_B.z() << ")";
    }
  }
  EXPECT_EQ(failures, 0) << "of 2000 feasible commands";
}

TYPED_TEST(MixerTest, RoundTripOfAFeasibleCommandNeedingYaw) {
  using S = TypeParam;
  // GIVEN speeds (0.98, 0.98, 0.1, 0.98) w_max: in units of w_max^2, collective 0.7228, roll/pitch part
  // (0.4752, 0, -0.4752, 0) and yaw part (-0.2376, 0.2376, -0.2376, 0.2376). Rotor 1 fits only with its yaw
  // part (0.7228 + 0.4752 = 1.198 without it). The committed mix() clamps the collective to 0.5248 and then
  // keeps 21 % of the yaw: thrust 4.108 N -> 2.983 N, yaw -0.0828 -> -0.0173 N m, flags thrust and yaw.
  const S wm = this->w_max();
  const Vec4<S> w = Vec4<S>(S(0.98), S(0.98), S(0.1), S(0.98)) * wm;
  const Wrench<S> cmd = this->mixer.wrench(w);
  const MixerOutput<S> out = bioquad::mix(this->mixer, cmd);
  EXPECT_FALSE(out.saturation.any());
  EXPECT_LT((out.rotor_speed_radps - w).cwiseAbs().maxCoeff(), this->speed_tol()) << out.rotor_speed_radps.transpose();
  this->expect_wrench_near(out.achieved, cmd, "feasible with yaw");
  this->expect_wrench_near(geometric_wrench(this->veh, out.rotor_speed_radps), cmd,
                           "feasible with yaw (rotor geometry)");
}

// ---------------------------------------------------------------------------------------------------------
// Saturation policy
// ---------------------------------------------------------------------------------------------------------

TYPED_TEST(MixerTest, TooMuchYawIsReducedFirst) {
  using S = TypeParam;
  // (a) GIVEN hover thrust, feasible roll/pitch and a yaw torque several times what the rotors can give
  // THEN thrust, roll and pitch are achieved exactly, yaw keeps its sign but shrinks to the largest feasible
  // value (some rotor at a limit), and only the yaw flag is set.
  for (int k = 0; k < 200; ++k) {
    Wrench<S> cmd;
    cmd.thrust_N = this->veh.mass_kg * this->veh.gravity_mps2 * this->uniform(0.6, 1.6);
    cmd.tau_B.x() = this->uniform(-0.15, 0.15) * this->torque_scale();
    cmd.tau_B.y() = this->uniform(-0.15, 0.15) * this->torque_scale();
    cmd.tau_B.z() = (k % 2 ? S(1) : S(-1)) * this->uniform(1.5, 10) * this->yaw_scale();
    const MixerOutput<S> out = bioquad::mix(this->mixer, cmd);
    this->expect_inside_limits(out);
    EXPECT_TRUE(out.saturation.yaw) << "sample " << k;
    EXPECT_FALSE(out.saturation.thrust) << "sample " << k;
    EXPECT_FALSE(out.saturation.roll_pitch) << "sample " << k;
    EXPECT_NEAR(out.achieved.thrust_N, cmd.thrust_N, this->rel_tol() * this->thrust_scale());
    EXPECT_NEAR(out.achieved.tau_B.x(), cmd.tau_B.x(), this->rel_tol() * this->torque_scale());
    EXPECT_NEAR(out.achieved.tau_B.y(), cmd.tau_B.y(), this->rel_tol() * this->torque_scale());
    EXPECT_GT(out.achieved.tau_B.z() * cmd.tau_B.z(), S(0)) << "same sign, sample " << k;
    EXPECT_LT(std::abs(out.achieved.tau_B.z()), std::abs(cmd.tau_B.z()));
    EXPECT_GT(std::abs(out.achieved.tau_B.z()), S(0.05) * this->yaw_scale()) << "not dropped altogether";
    EXPECT_TRUE(this->some_rotor_at_a_limit(out.rotor_speed_radps)) << "largest feasible yaw, sample " << k;
  }
}

TYPED_TEST(MixerTest, TooMuchThrustIsClippedKeepingRollAndPitch) {
  using S = TypeParam;
  // (b) GIVEN thrust above 4 b w_max^2 (or below zero), feasible roll/pitch and no yaw
  // THEN roll and pitch are achieved exactly, thrust is the closest feasible value (a rotor at the limit),
  // and only the thrust flag is set.
  for (int k = 0; k < 200; ++k) {
    const bool high = k % 2 == 0;
    Wrench<S> cmd;
    cmd.thrust_N =
        high ? this->uniform(1.01, 3.0) * this->thrust_scale() : this->uniform(-3.0, -0.01) * this->thrust_scale();
    cmd.tau_B.x() = this->uniform(-0.3, 0.3) * this->torque_scale();
    cmd.tau_B.y() = this->uniform(-0.3, 0.3) * this->torque_scale();
    const MixerOutput<S> out = bioquad::mix(this->mixer, cmd);
    this->expect_inside_limits(out);
    EXPECT_TRUE(out.saturation.thrust) << "sample " << k;
    EXPECT_FALSE(out.saturation.yaw) << "sample " << k;
    EXPECT_FALSE(out.saturation.roll_pitch) << "sample " << k;
    EXPECT_NEAR(out.achieved.tau_B.x(), cmd.tau_B.x(), this->rel_tol() * this->torque_scale());
    EXPECT_NEAR(out.achieved.tau_B.y(), cmd.tau_B.y(), this->rel_tol() * this->torque_scale());
    EXPECT_NEAR(out.achieved.tau_B.z(), S(0), this->rel_tol() * this->yaw_scale());
    if (high) {
      EXPECT_LT(out.achieved.thrust_N, this->thrust_scale());
      EXPECT_TRUE(this->at_max(out.rotor_speed_radps.maxCoeff())) << "as much thrust as fits, sample " << k;
    } else {
      EXPECT_GE(out.achieved.thrust_N, S(0));
      EXPECT_TRUE(this->at_min(out.rotor_speed_radps.minCoeff())) << "as little thrust as fits, sample " << k;
    }
  }
}

TYPED_TEST(MixerTest, TooMuchRollPitchIsScaledKeepingItsDirection) {
  using S = TypeParam;
  // (c) GIVEN roll/pitch torques whose spread of w^2 exceeds the span of the limits
  // THEN both are scaled by the same factor (direction and signs kept, magnitude reduced), the rotors span
  // the whole range, and the roll_pitch flag is set.
  for (int k = 0; k < 200; ++k) {
    Wrench<S> cmd;
    cmd.thrust_N = this->veh.mass_kg * this->veh.gravity_mps2;
    const S angle = this->uniform(-3.14159, 3.14159), mag = this->uniform(1.2, 20) * this->torque_scale();
    cmd.tau_B.x() = mag * std::cos(angle);
    cmd.tau_B.y() = mag * std::sin(angle);
    const MixerOutput<S> out = bioquad::mix(this->mixer, cmd);
    this->expect_inside_limits(out);
    EXPECT_TRUE(out.saturation.roll_pitch) << "sample " << k;
    const Vec3<S>& got = out.achieved.tau_B;
    const S cross = got.x() * cmd.tau_B.y() - got.y() * cmd.tau_B.x();  // zero when parallel
    EXPECT_NEAR(cross / (mag * got.template head<2>().norm()), S(0), S(10) * this->rel_tol()) << "direction";
    EXPECT_GT(got.x() * cmd.tau_B.x() + got.y() * cmd.tau_B.y(), S(0)) << "same sense";
    EXPECT_LT(got.template head<2>().norm(), mag);
    EXPECT_GT(got.template head<2>().norm(), S(0.4) * this->torque_scale()) << "scaled to the span, not zeroed";
    EXPECT_TRUE(this->at_max(out.rotor_speed_radps.maxCoeff())) << "sample " << k;
    EXPECT_TRUE(this->at_min(out.rotor_speed_radps.minCoeff())) << "sample " << k;
  }
}

TYPED_TEST(MixerTest, WildCommandsStayInsideTheLimits) {
  using S = TypeParam;
  // (d) GIVEN commands far outside the achievable set (negative thrust, torques up to 1e3 N m, every sign)
  // THEN every rotor speed is finite and inside [w_min, w_max], achieved equals the wrench of those speeds
  // (checked by rotor geometry), and each component that was not achieved carries its flag.
  std::uniform_real_distribution<double> log_mag(-6, 3);
  std::bernoulli_distribution neg(0.5);
  const auto wild = [&](S scale) { return S((neg(this->rng) ? -1 : 1) * std::pow(10.0, log_mag(this->rng))) * scale; };
  for (S idle : {S(0), S(150)}) {
    VehicleParams<S> v;
    v.rotor_speed_min_radps = idle;
    this->set_vehicle(v);
    int flagged = 0;
    for (int k = 0; k < 5000; ++k) {
      Wrench<S> cmd;
      cmd.thrust_N = k % 4 == 0 ? wild(S(1)) : this->uniform(-5, 15);
      cmd.tau_B = Vec3<S>(wild(this->torque_scale()), wild(this->torque_scale()), wild(this->yaw_scale()));
      const MixerOutput<S> out = bioquad::mix(this->mixer, cmd);
      this->expect_inside_limits(out);
      const Wrench<S> geo = geometric_wrench(v, out.rotor_speed_radps);
      this->expect_wrench_near(out.achieved, geo, "achieved");
      const S big = S(1e3) * this->rel_tol();
      const Vec3<S> miss = (out.achieved.tau_B - cmd.tau_B).cwiseAbs();
      EXPECT_TRUE(out.saturation.yaw || miss.z() <= big * this->yaw_scale()) << "sample " << k;
      EXPECT_TRUE(out.saturation.roll_pitch || miss.template head<2>().maxCoeff() <= big * this->torque_scale())
          << "sample " << k;
      EXPECT_TRUE(out.saturation.thrust || std::abs(out.achieved.thrust_N - cmd.thrust_N) <= big * this->thrust_scale())
          << "sample " << k;
      if (!out.saturation.any()) {
        this->expect_wrench_near(out.achieved, cmd, "unflagged");
      }
      flagged += out.saturation.any();
    }
    EXPECT_GT(flagged, 2500) << "the sweep must actually saturate";
  }
}

}  // namespace
