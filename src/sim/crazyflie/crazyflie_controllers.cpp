// The Crazyflie controllers as named controllers of the simulator (crazyflie_controllers.hpp). GPL-3.0 with
// the firmware (cmake/crazyflie.cmake).
#include "crazyflie_controllers.hpp"

#include "bioquad_oot_controller.hpp"
#include "crazyflie_stabilizer.hpp"

#include <bioquad/crazyflie.hpp>
#include <bioquad/sim/external_controller.hpp>
#include <bioquad/sim/text.hpp>

#include <cmath>
#include <limits>
#include <mutex>
#include <string>

namespace bioquad::sim {
namespace {

/// The firmware's PID, INDI and Brescianini keep their state in file-scope statics (INDI runs the PID's own
/// position and attitude controllers: one lock for both), and the out-of-tree slot holds one pair in static
/// storage: a run of one of them holds its lock for its life, from before its first init, so the campaign's
/// threads fly them one at a time (Mellinger and Lee keep theirs in the driver).
std::mutex& lock_of(CrazyflieController c) {
  static std::mutex pid_and_indi, brescianini, oot, none;
  switch (c) {
    case CrazyflieController::pid:
    case CrazyflieController::indi:
      return pid_and_indi;
    case CrazyflieController::brescianini:
      return brescianini;
    case CrazyflieController::oot:
      return oot;
    case CrazyflieController::mellinger:
    case CrazyflieController::lee:
      break;
  }
  return none;
}
bool needs_lock(CrazyflieController c) { return c != CrazyflieController::mellinger && c != CrazyflieController::lee; }

/// One run: the driver on the scenario's controller model, and what the simulator logs of it.
class CrazyflieRun final : public ExternalController {
 public:
  CrazyflieRun(CrazyflieController c, const Scenario& s)
      : lock_(needs_lock(c) ? std::unique_lock<std::mutex>(lock_of(c)) : std::unique_lock<std::mutex>()),
        controller_(c),
        stabilizer_(c, s.controller.model) {  // after lock_: its constructor runs the controller's init
    if (c == CrazyflieController::oot) {
      bioquad_oot::set_kind(s.kind);
      bioquad_oot::set_params(controller_params(s));
    }
    reset();
  }
  void reset() noexcept override {
    stabilizer_.reset();
    out_ = {};
    if (controller_ != CrazyflieController::oot) hide_what_the_firmware_keeps(out_);
  }
  StepResult update(const ReferenceSample<double>& r, const PlantState<double>& m, double dt_s) noexcept override {
    const StepResult result = stabilizer_.update(r, m, dt_s);
    if (result != StepResult::ok) return result;
    // The pair in the slot exposes its own loops' commands; the firmware's controllers keep theirs inside
    // (control_t has the wrench only): their columns are NaN.
    if (controller_ == CrazyflieController::oot) out_ = bioquad_oot::pair().output();
    out_.command = stabilizer_.output().command;
    out_.mixer = stabilizer_.output().mixer;
    return result;
  }
  const CascadeOutput<double>& output() const noexcept override { return out_; }

 private:
  static void hide_what_the_firmware_keeps(CascadeOutput<double>& o) noexcept {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    o.position.v_c_W.setConstant(nan);
    o.position.a_c_W.setConstant(nan);
    o.position.target.euler_c.setConstant(nan);
    o.position.E_P.setConstant(nan);
    o.position.E_V.setConstant(nan);
    o.rate.w_c_B.setConstant(nan);
    o.rate.E_S.setConstant(nan);
    o.rate.S.setConstant(nan);
  }

  std::unique_lock<std::mutex> lock_;
  CrazyflieController controller_;
  CrazyflieStabilizer stabilizer_;
  CascadeOutput<double> out_;
};

/// What the firmware's loop needs of a scenario: the Crazyflie (its thrust map and mixer are the firmware's)
/// at the stabilizer's 1 kHz.
std::optional<ScenarioError> check(const std::string& name, const Scenario& s) {
  if (s.preset != ScenarioPreset::crazyflie)
    return ScenarioError{"controller.name", "'" + name +
                                                "' flies the Crazyflie firmware's loop: it needs a scenario "
                                                "with preset = \"crazyflie\" (e.g. crazyflie_helix)"};
  if (s.control_rate_hz != CrazyflieFacts::stabilizer_rate_hz)
    return ScenarioError{"control_rate_hz", "'" + name + "' runs at the firmware's stabilizer rate, " +
                                                text::format("%g", double(CrazyflieFacts::stabilizer_rate_hz)) + " Hz"};
  return std::nullopt;
}

void add(const std::string& name, CrazyflieController c, std::optional<ControllerKind> pair) {
  ExternalControllerEntry e;
  e.name = name;
  e.pair = pair;
  e.check = [name](const Scenario& s) { return check(name, s); };
  e.make = [c](const Scenario& s) -> std::unique_ptr<ExternalController> {
    return std::make_unique<CrazyflieRun>(c, s);
  };
  register_external_controller(std::move(e));
}

}  // namespace

void register_crazyflie_controllers() {
  for (const auto& c : crazyflie_controllers)
    if (c.controller != CrazyflieController::oot) add(c.name, c.controller, std::nullopt);
  for (const auto& k : controller_kinds) add(std::string("cf-oot-") + k.name, CrazyflieController::oot, k.kind);
  set_external_code_notice(
      "This program links the Crazyflie firmware's controllers (GPL-3.0, docs/crazyflie.md): it is a GPL-3.0 "
      "combined work.");
}

}  // namespace bioquad::sim
