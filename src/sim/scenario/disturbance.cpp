// Disturbance: the sum of a constant, steps, sinusoids and 1-cos gusts, evaluated for the integrator
// (held part at breakpoints, smooth part inside the right-hand side), and described for the CSV metadata.
#include <bioquad/sim/scenario.hpp>
#include <bioquad/sim/text.hpp>

#include <cmath>
#include <limits>

namespace bioquad::sim {

Vec3<double> Disturbance::held_at(double t_s) const noexcept {
  Vec3<double> level = Vec3<double>::Zero();
  for (const DisturbanceStep& step : steps) {
    if (step.t_s > t_s) break;
    level = step.value;
  }
  return constant + level;
}

Vec3<double> Disturbance::smooth_at(double t_s) const noexcept {
  Vec3<double> d = Vec3<double>::Zero();
  for (const DisturbanceSinusoid& s : sinusoids)
    d += s.amplitude * std::sin(2 * pi<double>() * s.frequency_hz * t_s + s.phase_rad);
  for (const DisturbanceGust& g : gusts) {
    const double phase = (t_s - g.t_s) / g.duration_s;
    if (phase >= 0 && phase <= 1) d += g.peak * (0.5 * (1 - std::cos(2 * pi<double>() * phase)));
  }
  return d;
}

double Disturbance::next_breakpoint_after(double t_s) const noexcept {
  for (const DisturbanceStep& step : steps)
    if (step.t_s > t_s) return step.t_s;
  return std::numeric_limits<double>::infinity();
}

bool Disturbance::none() const noexcept {
  return constant.isZero(0) && steps.empty() && sinusoids.empty() && gusts.empty();
}

std::string Disturbance::describe() const {
  if (none()) return "none";
  std::string out;
  const auto part = [&out](const std::string& text) { out += (out.empty() ? "" : "; ") + text; };
  if (!constant.isZero(0)) part("constant (" + text::numbers(constant) + ")");
  if (!steps.empty()) {
    std::string text = "steps from t [s]:";
    for (std::size_t i = 0; i < steps.size(); ++i)
      text += (i == 0 ? " " : ", ") + text::number(steps[i].t_s) + " (" + text::numbers(steps[i].value) + ")";
    part(text);
  }
  for (const DisturbanceSinusoid& s : sinusoids)
    part("sinusoid (" + text::numbers(s.amplitude) + ") at " + text::number(s.frequency_hz) + " Hz, phase " +
         text::number(s.phase_rad) + " rad");
  for (const DisturbanceGust& g : gusts)
    part("1-cos gust (" + text::numbers(g.peak) + ") from " + text::number(g.t_s) + " s for " +
         text::number(g.duration_s) + " s");
  return out;
}

}  // namespace bioquad::sim
