// The table of external controllers (external_controller.hpp).
#include <bioquad/sim/external_controller.hpp>
#include <bioquad/sim/text.hpp>

#include <utility>

namespace bioquad::sim {
namespace {

std::vector<ExternalControllerEntry>& table() {
  static std::vector<ExternalControllerEntry> entries;
  return entries;
}
std::string& notice() {
  static std::string text;
  return text;
}

/// The prefix of the Crazyflie driver's names, and how to build it in (cmake/crazyflie.cmake).
constexpr std::string_view crazyflie_prefix = "cf-";
constexpr const char* crazyflie_how =
    "the Crazyflie firmware's controllers are not in this build: configure with "
    "-DFETCHCONTENT_SOURCE_DIR_CRAZYFLIE_FIRMWARE=<crazyflie-firmware> or -DBIOQUAD_CRAZYFLIE=ON "
    "(docs/crazyflie.md)";

}  // namespace

void register_external_controller(ExternalControllerEntry entry) {
  for (ExternalControllerEntry& e : table())
    if (e.name == entry.name) {
      e = std::move(entry);
      return;
    }
  table().push_back(std::move(entry));
}

const ExternalControllerEntry* find_external_controller(std::string_view name) {
  for (const ExternalControllerEntry& e : table())
    if (e.name == name) return &e;
  return nullptr;
}

std::vector<std::string_view> external_controller_names() {
  std::vector<std::string_view> names;
  for (const ExternalControllerEntry& e : table()) names.emplace_back(e.name);
  return names;
}

void set_external_code_notice(std::string text) { notice() = std::move(text); }
const std::string& external_code_notice() { return notice(); }

std::vector<std::string_view> all_controller_names() {
  std::vector<std::string_view> names = controller_names();
  for (std::string_view n : external_controller_names()) names.push_back(n);
  return names;
}

std::optional<std::string> set_controller_by_name(Scenario& s, std::string_view name, char quote) {
  const std::string text(name);
  ControllerKind kind{};
  if (parse_controller_kind(text.c_str(), kind)) {
    s.kind = kind;
    s.external_controller.clear();
    return std::nullopt;
  }
  if (const ExternalControllerEntry* e = find_external_controller(name)) {
    s.external_controller = e->name;
    if (e->pair) s.kind = *e->pair;
    return std::nullopt;
  }
  auto crazyflie = [](std::string_view n) { return n.substr(0, crazyflie_prefix.size()) == crazyflie_prefix; };
  bool linked = false;
  for (std::string_view n : external_controller_names()) linked = linked || crazyflie(n);
  if (crazyflie(name) && !linked) return "controller " + (quote + text + quote) + ": " + crazyflie_how;
  return "unknown controller " + (quote + text + quote) + " (one of: " + text::join(all_controller_names()) + ")";
}

std::string scenario_controller_name(const Scenario& s) {
  return s.external_controller.empty() ? std::string(controller_name(s.kind)) : s.external_controller;
}

}  // namespace bioquad::sim
