#pragma once
/// @file external_controller.hpp
/// Controllers that are not bioquad pairs, flown in bioquad's simulator by name beside them: the
/// Crazyflie firmware's own controllers and bioquad's pairs in the firmware's controller slot
/// (docs/crazyflie.md). The simulator holds only this table; a library that implements such controllers
/// fills it when a program links it and calls its registration (the Crazyflie driver:
/// register_crazyflie_controllers(), src/sim/crazyflie/). bioquad's own libraries hold none of that code,
/// so a program that does not link such a library carries none of its licence (the firmware's GPL-3.0).

#include <bioquad/sim/scenario.hpp>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bioquad::sim {

/// One controller instance of a run, as the simulator drives a pair: reset(), then update() at the
/// control rate; output() has the commanded wrench and the rotor speeds (its other fields are those the
/// controller exposes). update() leaves its output untouched on any result but ok.
class ExternalController {
 public:
  virtual ~ExternalController() = default;
  virtual void reset() noexcept = 0;
  virtual StepResult update(const ReferenceSample<double>& reference, const PlantState<double>& measured,
                            double dt_s) noexcept = 0;
  virtual const CascadeOutput<double>& output() const noexcept = 0;

 protected:
  ExternalController() = default;
  ExternalController(const ExternalController&) = default;
  ExternalController& operator=(const ExternalController&) = default;
};

struct ExternalControllerEntry {
  std::string name;                    ///< e.g. "cf-mellinger", "cf-oot-bbi-fbsmc"
  std::optional<ControllerKind> pair;  ///< the bioquad pair it flies (its gains: the scenario's), if any
  /// Why it cannot fly scenario s (one line, naming the key), or nullopt.
  std::function<std::optional<ScenarioError>(const Scenario& s)> check;
  /// A fresh instance for a run of s (s passed check()).
  std::function<std::unique_ptr<ExternalController>(const Scenario& s)> make;
};

/// Adds (or replaces, by name) a controller of the table. Not thread-safe: call it at start-up.
void register_external_controller(ExternalControllerEntry entry);
/// The entry of that name, or nullptr.
const ExternalControllerEntry* find_external_controller(std::string_view name);
/// Every registered name, in registration order.
std::vector<std::string_view> external_controller_names();
/// What this program links beyond bioquad's own code, one line for --help and --version ("" when nothing):
/// set by the registering library (e.g. "links the Crazyflie firmware's controllers (GPL-3.0)").
void set_external_code_notice(std::string notice);
const std::string& external_code_notice();

/// A controller's name set on s: a pair of bioquad's list (s.kind, s.external_controller cleared) or a
/// registered external controller (s.external_controller, and s.kind its pair if it has one). Otherwise
/// one line saying why: for a Crazyflie name ("cf-...") without the firmware in this build, how to build
/// it in; else the names there are. The message quotes the name with `quote` (files: ", flags: ').
std::optional<std::string> set_controller_by_name(Scenario& s, std::string_view name, char quote = '"');
/// Every name set_controller_by_name() takes: the pairs, then the external controllers.
std::vector<std::string_view> all_controller_names();
/// The name of the controller s flies: its external controller's, or its pair's.
std::string scenario_controller_name(const Scenario& s);

}  // namespace bioquad::sim
