// The built-in scenarios as scenario files (docs/scenarios.md), read by the same loader as any other.
// `--dump-scenario NAME` prints them; every value is written out, so a dump is a complete file to start from.
#include <bioquad/sim/crazyflie_scenario.hpp>
#include <bioquad/sim/scenario_file.hpp>
#include <bioquad/sim/schema.hpp>

#include <stdexcept>

namespace bioquad::sim {
namespace {

/// [P] Sec. 4.1: what it sets beyond the defaults every file starts from (default_scenario(): the `paper`
/// preset, i.e. [P] Table 1 and 2 with the errata of docs/paper-notes.md, bb-bsmc at 10 kHz, the measured
/// integrator defaults, and Helix's defaults, which are [P] Sec. 4.1's). The values are written once, in
/// the library's structs; --dump-scenario prints every one of them.
constexpr std::string_view paper_helix = R"toml(
duration_s = 100  # [P] Sec. 4

[initial_state]  # [P] Sec. 4.1: P = [0 0 -8], V = Theta = Omega = 0
p_W = [0, 0, -8]

[reference]  # [P] Sec. 4.1: x_d = 8 sin(0.1 t), y_d = 8 sin(0.1 t + pi/2), z_d = -8 + 0.2 t, psi_d = 0
kind = "helix"

[limits]  # not in [P]: a flight that leaves these has diverged, and ends as a fault (docs/scenarios.md)
altitude_min_m = -40        # the helix spans z = -8 .. 12 m
altitude_max_m = 40
tracking_error_max_m = 20   # the start is 8 m from the reference
tilt_max_rad = 1.5          # 86 degrees; the position loops command at most 60 (paper-notes C4)
)toml";

/// DEVIATION: [P] Fig. 7 gives no numbers. Without integral action a static force above m k_V B_V
/// (1.08 N in x, y; 0.864 N in z with Table 2) cannot be rejected (paper-notes N1); this staircase
/// climbs every 20 s to 74 % (x, y) and 69 % (z) of that (docs/simulator.md).
constexpr std::string_view staircase = R"toml(
[disturbance.force_W]  # [P] Sec. 4.2, Fig. 7: dv steps up by (0.2 0.2 0.15) N every 20 s (a DEVIATION)
steps = [
  { t_s = 20, value = [0.2, 0.2, 0.15] },
  { t_s = 40, value = [0.4, 0.4, 0.3] },
  { t_s = 60, value = [0.6, 0.6, 0.45] },
  { t_s = 80, value = [0.8, 0.8, 0.6] },
]
)toml";

struct Builtin {
  std::string_view name;
  std::string_view description;
  std::string_view extra;  ///< tables after the common part
};

constexpr Builtin builtins[] = {
    {"undisturbed", "[P] Sec. 4.1: helix from [0 0 -8] at rest, 100 s", ""},
    {"disturbed", "[P] Sec. 4.2: undisturbed plus a dv staircase, +(0.2 0.2 0.15) N every 20 s", staircase},
};

std::string text_of(const Builtin& b) {
  return "# bioquad_sim scenario (docs/scenarios.md): the built-in '" + std::string(b.name) +
         "'\nschema_version = " + std::to_string(scenario_schema_version) + "\nname = \"" + std::string(b.name) +
         "\"\ndescription = \"" + std::string(b.description) + "\"\n" + std::string(paper_helix) + std::string(b.extra);
}

}  // namespace

std::vector<std::string_view> scenario_names() {
  std::vector<std::string_view> names;
  for (const Builtin& b : builtins) names.push_back(b.name);
  for (const CrazyflieBuiltin& b : crazyflie_builtins()) names.push_back(b.name);
  return names;
}

std::optional<Scenario> builtin_scenario(std::string_view name) {
  for (const Builtin& b : builtins) {
    if (b.name != name) continue;
    std::string error;
    std::optional<LoadedScenario> loaded =
        parse_scenario(text_of(b), "builtin:" + std::string(name), std::string(name), error);
    if (!loaded) throw std::logic_error("built-in scenario does not load: " + error);  // a test proves it never does
    return std::move(loaded->scenario);
  }
  for (const CrazyflieBuiltin& b : crazyflie_builtins()) {  // after [P]'s: they are scaled from them
    if (b.name != name) continue;
    std::string error;
    std::optional<LoadedScenario> loaded = parse_scenario(b.text, "builtin:" + b.name, b.name, error);
    if (!loaded) throw std::logic_error("built-in scenario does not load: " + error);
    return std::move(loaded->scenario);
  }
  return std::nullopt;
}

std::optional<std::string> builtin_scenario_text(std::string_view name) {
  const std::optional<Scenario> s = builtin_scenario(name);
  if (!s) return std::nullopt;
  std::string text = scenario_toml(*s);  // its first line is a comment: name the built-in there
  return "# bioquad_sim scenario (docs/scenarios.md): the built-in '" + std::string(name) +
         "', every key of the schema with its value" + text.substr(text.find('\n'));
}

}  // namespace bioquad::sim
