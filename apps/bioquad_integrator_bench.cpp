// bioquad_integrator_bench: measures the integrators against CVODE at a tight tolerance (docs/simulator.md,
// "Integrators"; scripts/integrators.sh writes that table). For each control rate it runs a reference
// (Adams, rtol 1e-12, atol 1e-14), then CVODE Adams at the default tolerances, RK4 with several substep
// counts and Dormand-Prince 5(4) at several tolerances, and writes one JSON row per run: the largest
// position deviation from the reference over every control sample, RHS evaluations per sample, wall time
// (the fastest of --repeat runs: the machine is shared, and the slowest runs measure the others' load).
#include "position_error.hpp"

#include <bioquad/sim/scenario_file.hpp>
#include <bioquad/sim/schema_tables.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using namespace bioquad::sim;

struct Row {
  Scenario scenario;
  RunResult result;
  double error_m = 0, at_s = 0;
};

void print_json(std::FILE* f, const Row& r, bool reference, bool last) {
  const Scenario& s = r.scenario;
  const SolverStats& st = r.result.stats;
  std::fprintf(f,
               "    {\"rate_hz\": %.17g, \"method\": \"%s\", \"substeps\": %d, \"rtol\": %.17g, \"atol\": %.17g, "
               "\"reference\": %s, \"status\": \"%s\", \"wall_s\": %.6g, \"samples\": %lld, \"steps\": %lld, "
               "\"rhs_evals\": %lld, \"rejected\": %lld, \"max_position_error_m\": %.6g, \"at_t_s\": %.6g}%s\n",
               s.control_rate_hz, method_name(s.method), s.substeps, s.rtol, s.atol, reference ? "true" : "false",
               status_name(r.result.status), r.result.wall_s, control_steps(s), st.steps, st.rhs_evals,
               st.err_test_fails, r.error_m, r.at_s, last ? "" : ",");
  std::fflush(f);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("bioquad_integrator_bench: RK4 and Dormand-Prince 5(4) against CVODE at rtol 1e-12");
  std::string name = "disturbed", controller = "bb-fbsmc", json_path = "-";
  double duration_s = 100, motor_lag_s = 0, reference_rtol = 1e-12;
  int repeat = 3;
  std::vector<double> rates = {250, 500, 1000, 10000}, dopri5_rtols = {1e-4, 1e-6, 1e-8};
  std::vector<int> substeps = {1, 2, 4};
  app.add_option("--scenario", name, "Built-in scenario")->capture_default_str();
  app.add_option("--controller", controller, "Controller pair")->capture_default_str();
  app.add_option("--duration", duration_s, "Simulated time [s]")->capture_default_str();
  app.add_option("--rates", rates, "Control rates [Hz]")->capture_default_str();
  app.add_option("--substeps", substeps, "RK4 substep counts")->capture_default_str();
  app.add_option("--dopri5-rtol", dopri5_rtols, "Dormand-Prince tolerances (atol = rtol / 100)")->capture_default_str();
  app.add_option("--motor-lag", motor_lag_s, "Motor time constant [s] (0: none)")->capture_default_str();
  app.add_option("--reference-rtol", reference_rtol, "Tolerance of the Adams reference")->capture_default_str();
  app.add_option("--repeat", repeat, "Runs of each configuration; the fastest wall time is reported")
      ->capture_default_str();
  app.add_option("--json", json_path, "Output ('-': standard output)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  std::optional<Scenario> base = builtin_scenario(name);
  if (!base || !bioquad::parse_controller_kind(controller.c_str(), base->kind)) {
    std::fprintf(stderr, "bioquad_integrator_bench: error: unknown scenario '%s' or controller '%s'\n", name.c_str(),
                 controller.c_str());
    return 2;
  }
  base->duration_s = duration_s;
  if (motor_lag_s > 0) {
    MotorLag lag = schema::motor_defaults(base->vehicle);  // a [motor] table's defaults: the rotors at hover
    lag.time_constant_s = motor_lag_s;
    base->motor = lag;
  }
  std::FILE* f = json_path == "-" ? stdout : std::fopen(json_path.c_str(), "w");
  if (f == nullptr) {
    std::fprintf(stderr, "bioquad_integrator_bench: error: cannot write '%s'\n", json_path.c_str());
    return 2;
  }
  std::fprintf(f, "{\n  \"scenario\": \"%s\",\n  \"controller\": \"%s\",\n  \"duration_s\": %.17g,\n", name.c_str(),
               controller.c_str(), duration_s);
  std::fprintf(f, "  \"motor_lag_s\": %.17g,\n  \"reference_rtol\": %.17g,\n  \"rows\": [\n", motor_lag_s,
               reference_rtol);
  for (std::size_t ri = 0; ri < rates.size(); ++ri) {
    Scenario s = *base;
    s.control_rate_hz = rates[ri];
    s.log_rate_hz = std::min(s.log_rate_hz, 50.0);  // divides every rate measured (no CSV is written)
    if (auto problem = validate(s)) {
      std::fprintf(stderr, "bioquad_integrator_bench: error: %s\n", problem->what().c_str());
      return 2;
    }
    std::vector<Scenario> runs;
    Scenario adams = s;
    adams.method = Method::adams;
    runs.push_back(adams);
    for (int n : substeps) {
      Scenario r = s;
      r.method = Method::rk4;
      r.substeps = n;
      runs.push_back(r);
    }
    for (double tol : dopri5_rtols) {
      Scenario r = s;
      r.method = Method::dopri5;
      r.rtol = tol;
      r.atol = tol * 1e-2;
      runs.push_back(r);
    }
    Scenario ref = s;
    ref.method = Method::adams;
    ref.rtol = reference_rtol;
    ref.atol = reference_rtol * 1e-2;
    PositionLog log(control_steps(ref) + 1);
    const Row reference{ref, Simulator(ref).run(log), 0, 0};
    print_json(f, reference, true, false);
    for (std::size_t i = 0; i < runs.size(); ++i) {
      PositionError error(log);
      RunResult r = Simulator(runs[i]).run(error);
      for (int rep = 1; rep < repeat; ++rep) {  // the same run again: only the wall time differs
        PositionError again(log);
        r.wall_s = std::min(r.wall_s, Simulator(runs[i]).run(again).wall_s);
      }
      print_json(f, {runs[i], r, error.max_m(), error.at_s()}, false, ri + 1 == rates.size() && i + 1 == runs.size());
    }
  }
  std::fprintf(f, "  ]\n}\n");
  return f == stdout || std::fclose(f) == 0 ? 0 : 2;
}
