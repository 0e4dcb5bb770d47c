// bioquad's driver of the Crazyflie firmware's stabilizer tick (src/sim/crazyflie/crazyflie_stabilizer.hpp).
// GPL-3.0 target: links the firmware's controllers. Expected values are computed here independently: the
// units and signs of the firmware's stabilizer_types.h, its legacy pitch inversion, the rotation of ZYX
// Euler angles written out as matrices, and the firmware's thrust map from platform_defaults_cf2.h's numbers.
#include "bioquad_oot_controller.hpp"
#include "crazyflie_stabilizer.hpp"

#include <bioquad/sim/crazyflie_scenario.hpp>
#include <bioquad/sim/scenario_file.hpp>
#include <bioquad/sim/simulator.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace bioquad::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// bioquad's pair in the out-of-tree slot flies with the crazyflie preset's gains and loop divisions.
class OotGains : public ::testing::Environment {
 public:
  void SetUp() override { bioquad_oot::set_params(controller_params(crazyflie_default_scenario("oot"))); }
};
const auto* const oot_gains = ::testing::AddGlobalTestEnvironment(new OotGains);
double deg(double rad) { return rad * 180 / kPi; }

Mat3<double> rz(double a) {
  Mat3<double> m;
  m << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return m;
}
Mat3<double> ry(double a) {
  Mat3<double> m;
  m << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return m;
}
Mat3<double> rx(double a) {
  Mat3<double> m;
  m << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return m;
}

PlantState<double> measured_state() {
  PlantState<double> m;
  m.p_W = {0.3, -0.2, 1.1};
  m.v_W = {0.05, 0.1, -0.2};
  m.euler = {0.1, 0.2, 0.3};
  m.w_B = {0.4, -0.5, 0.6};
  return m;
}

TEST(CrazyflieStabilizer, HandsTheFirmwareItsOwnUnitsAndSigns) {
  CrazyflieStabilizer cf(CrazyflieController::pid, crazyflie_vehicle<double>());
  ReferenceSample<double> r;
  r.p_W = {1, 2, 3};
  r.v_W = {0.1, 0.2, 0.3};
  r.a_W = {0.01, 0.02, 0.03};
  r.psi = 0.25;
  const PlantState<double> m = measured_state();
  ASSERT_EQ(cf.update(r, m, 1e-3), StepResult::ok);

  const setpoint_t& sp = cf.setpoint();
  EXPECT_EQ(sp.mode.x, modeAbs);
  EXPECT_EQ(sp.mode.z, modeAbs);
  EXPECT_EQ(sp.mode.yaw, modeAbs);
  EXPECT_EQ(sp.mode.roll, modeDisable);
  EXPECT_FALSE(sp.velocity_body);
  EXPECT_FLOAT_EQ(sp.position.y, 2.0f);
  EXPECT_FLOAT_EQ(sp.velocity.z, 0.3f);
  EXPECT_FLOAT_EQ(sp.acceleration.x, 0.01f);
  EXPECT_FLOAT_EQ(sp.attitude.yaw, float(deg(0.25)));  // deg

  const state_t& st = cf.state();
  EXPECT_FLOAT_EQ(st.attitude.roll, float(deg(0.1)));    // deg
  EXPECT_FLOAT_EQ(st.attitude.pitch, float(-deg(0.2)));  // legacy CF2 frame: pitch inverted
  EXPECT_FLOAT_EQ(st.attitude.yaw, float(deg(0.3)));
  EXPECT_FLOAT_EQ(st.position.z, 1.1f);
  EXPECT_FLOAT_EQ(st.velocity.y, 0.1f);
  // The quaternion rotates body vectors to the world by R_WB = Rz(psi) Ry(theta) Rx(phi).
  const Mat3<double> R = rz(0.3) * ry(0.2) * rx(0.1);
  const auto& q = st.attitudeQuaternion;
  const Eigen::Quaterniond quat(q.w, q.x, q.y, q.z);
  EXPECT_LT((quat.toRotationMatrix() - R).norm(), 1e-6);
  EXPECT_NEAR(std::abs(quat.norm() - 1), 0, 1e-6);

  const sensorData_t& s = cf.sensors();
  EXPECT_FLOAT_EQ(s.gyro.x, float(deg(0.4)));  // deg/s, body frame, no inversion
  EXPECT_FLOAT_EQ(s.gyro.y, float(deg(-0.5)));
  EXPECT_FLOAT_EQ(s.gyro.z, float(deg(0.6)));
  // First tick: no velocity difference yet, so the accelerometer reads gravity alone, R^T e3 in G.
  const Vec3<double> g_B = R.transpose() * Vec3<double>(0, 0, 1);
  EXPECT_NEAR(s.acc.x, g_B.x(), 1e-6);
  EXPECT_NEAR(s.acc.z, g_B.z(), 1e-6);

  // A second tick 1 ms later with the velocity up by 1 mm/s in z: 1 m/s^2 upwards, in G.
  PlantState<double> m2 = m;
  m2.v_W.z() += 1e-3;
  ASSERT_EQ(cf.update(r, m2, 1e-3), StepResult::ok);
  EXPECT_NEAR(cf.state().acc.z, 1 / 9.81, 1e-5);
  EXPECT_NEAR(cf.sensors().acc.z, (R.transpose() * Vec3<double>(0, 0, 1 + 1 / 9.81)).z(), 1e-5);
  EXPECT_EQ(cf.tick(), 3u);
}

TEST(CrazyflieStabilizer, RefusesAnotherTickPeriodAndNonFiniteInputWithoutChangingAnything) {
  CrazyflieStabilizer cf(CrazyflieController::mellinger, crazyflie_vehicle<double>());
  const ReferenceSample<double> r;
  PlantState<double> m = measured_state();
  EXPECT_EQ(cf.update(r, m, 2e-3), StepResult::invalid_dt);
  EXPECT_EQ(cf.update(r, m, 0), StepResult::invalid_dt);
  m.w_B.x() = std::nan("");
  EXPECT_EQ(cf.update(r, m, 1e-3), StepResult::invalid_input);
  EXPECT_EQ(cf.tick(), 1u);
}

// The firmware's thrust map: a motor's command is the thrust (PWM / 65535) THRUST_MAX, delivered through
// the motor voltage of the VMOTOR2THRUST cubic (2.1+ propellers).
TEST(CrazyflieStabilizer, TheThrustMapInvertsTheFirmwaresCubic) {
  const double c0 = -0.02476537915958403, c1 = 0.06523793527519485, c2 = -0.026792504967750107,
               c3 = 0.006776789303971145;
  for (double v = 0.5; v < 4.2; v += 0.37) {
    // the header's coefficients are float literals: agreement to their rounding
    EXPECT_NEAR(crazyflie_motor_thrust_N(v), c0 + c1 * v + c2 * v * v + c3 * v * v * v, 1e-7);
    EXPECT_NEAR(crazyflie_motor_voltage_V(crazyflie_motor_thrust_N(v)), v, 1e-9);
  }
}

// GIVEN the vehicle at rest on its set point WHEN it is rolled, pitched or yawed away from it THEN every
// firmware controller, through the driver, commands the torque that turns it back (a sign flipped in the
// attitude, the rates or the legacy pitch inversion reverses one of these).
TEST(CrazyflieStabilizer, EveryControllerTurnsAnOffsetAttitudeBack) {
  for (const auto& c : crazyflie_controllers) {
    SCOPED_TRACE(c.name);
    for (int axis = 0; axis < 3; ++axis) {
      CrazyflieStabilizer cf(c.controller, crazyflie_vehicle<double>());
      ReferenceSample<double> r;
      r.p_W = {0, 0, 1};
      PlantState<double> m;
      m.p_W = r.p_W;
      m.euler[axis] = 0.1;
      for (int k = 0; k < 20; ++k) ASSERT_EQ(cf.update(r, m, 1e-3), StepResult::ok);
      EXPECT_LT(cf.output().command.tau_B[axis], 0) << "axis " << axis;
      EXPECT_GT(cf.output().command.thrust_N, 0.5 * 0.029 * 9.81);
    }
  }
}

Scenario hover_scenario() {
  std::string error;
  const auto loaded = parse_scenario(
      "schema_version = 2\npreset = \"crazyflie\"\nduration_s = 6\n[initial_state]\np_W = [0.2, -0.2, 0.8]\n"
      "[reference]\nkind = \"hover\"\np_W = [0, 0, 1]\n",
      "test", "hover", error);
  EXPECT_TRUE(loaded) << error;
  return loaded->scenario;
}

/// Flies `s` with the driver, one tick per control period; the positions at every sample.
std::vector<Vec3<double>> fly(const Scenario& s, CrazyflieController controller, RunResult& result) {
  Simulator sim(s);
  CrazyflieStabilizer cf(controller, s.vehicle);
  const SteppedSample* k = &sim.begin();
  CascadeOutput<double> command;
  std::vector<Vec3<double>> p{k->state.p_W};
  while (!k->done) {
    EXPECT_EQ(cf.update(k->reference, k->measured, 1e-3), StepResult::ok);
    command.mixer = cf.output().mixer;
    k = &sim.advance(command);
    p.push_back(k->state.p_W);
  }
  result = k->result;
  return p;
}

// Flown in bioquad's simulator on the crazyflie preset, each firmware controller holds a hover it starts
// 0.2 m off: within 5 cm after 4 s.
TEST(CrazyflieStabilizer, EveryFirmwareControllerHoldsAHover) {
  const Scenario s = hover_scenario();
  for (const auto& c : crazyflie_controllers) {
    if (c.controller == CrazyflieController::oot) continue;
    SCOPED_TRACE(c.name);
    RunResult r;
    const std::vector<Vec3<double>> p = fly(s, c.controller, r);
    EXPECT_EQ(r.status, RunStatus::complete) << r.fault;
    double worst_after_4s = 0;
    for (std::size_t k = 4000; k < p.size(); ++k)
      worst_after_4s = std::max(worst_after_4s, (p[k] - Vec3<double>(0, 0, 1)).norm());
    EXPECT_LT(worst_after_4s, 0.05);
  }
}

/// The plant's position at every sample of a run.
class Positions final : public SampleObserver {
 public:
  bool on_sample(const Sample& s) override {
    p.push_back(s.state.p_W);
    return true;
  }
  std::vector<Vec3<double>> p;
};

// bioquad's bb-fbsmc in the firmware's out-of-tree slot, behind the firmware's structs (in float), its power
// distribution, cap and thrust map, flies as bioquad's own bb-fbsmc does in bioquad's loop: within 1 cm of
// it at every sample of a 0.35 m move to the hover (6.5 mm measured). The loops differ in the motor path
// (the firmware stops a motor below THRUST_MIN and caps in PWM; bioquad's mixer has its own saturation
// policy) and in the firmware's float structs.
TEST(CrazyflieStabilizer, TheOutOfTreePairFliesAsBioquadsOwnDoes) {
  const Scenario s = hover_scenario();
  RunResult r;
  const std::vector<Vec3<double>> oot = fly(s, CrazyflieController::oot, r);
  EXPECT_EQ(r.status, RunStatus::complete) << r.fault;
  Positions native;
  Simulator(s).run(native);
  ASSERT_EQ(native.p.size(), oot.size());
  double worst = 0;
  for (std::size_t k = 0; k < oot.size(); ++k) worst = std::max(worst, (oot[k] - native.p[k]).norm());
  EXPECT_LT(worst, 1e-2);
  EXPECT_GT((oot.back() - oot.front()).norm(), 0.1);  // it did fly towards the set point
}

}  // namespace
}  // namespace bioquad::sim
