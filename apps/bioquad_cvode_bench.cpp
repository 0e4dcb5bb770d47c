// bioquad_cvode_bench: measures the CVODE configuration (docs/simulator.md, "Integrator"; docs/benchmarks.md,
// "CVODE"). Runs a scenario with BDF and Adams at several tolerances and restart strategies and prints a
// Markdown table (and optionally JSON): wall time, CVODE work, and the largest position error at any control
// sample against a tight reference run.
#include "position_error.hpp"

#include <bioquad/sim/simulator.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using namespace bioquad::sim;

Scenario with(Scenario s, Method method, double rtol) {
  s.method = method;
  s.rtol = rtol;
  s.atol = rtol * 1e-2;
  return s;
}

struct Row {
  Scenario scenario;
  Restart restart;
  RunResult result;
  double error_m = 0, at_s = 0;
  bool reference = false;
};

void print_row(const Row& row) {
  const Scenario& s = row.scenario;
  const RunResult& r = row.result;
  const SolverStats& st = r.stats;
  const double per_sample = double(st.rhs_evals) / double(std::max<long long>(1, control_steps(s)));
  std::printf(
      "| %-5s | %-16s | %5.0e | %5.0e | %-8s | %8.3f | %10lld | %11lld | %6.2f | %8lld | %7lld | %9.3g | %6.2f |\n",
      method_name(s.method), restart_name(row.restart), s.rtol, s.atol, status_name(r.status), r.wall_s, st.steps,
      st.rhs_evals, per_sample, st.err_test_fails, st.jac_evals, row.error_m, row.at_s);
  std::fflush(stdout);
}

void write_json(std::FILE* f, const Scenario& base, double reference_rtol, const std::vector<Row>& rows) {
  std::fprintf(f, "{\n  \"scenario\": \"%s\",\n  \"controller\": \"%s\",\n  \"control_rate_hz\": %.17g,\n",
               base.name.c_str(), bioquad::controller_name(base.kind), base.control_rate_hz);
  std::fprintf(f, "  \"duration_s\": %.17g,\n  \"reference_rtol\": %.17g,\n  \"rows\": [\n", base.duration_s,
               reference_rtol);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& row = rows[i];
    const SolverStats& st = row.result.stats;
    std::fprintf(f,
                 "    {\"method\": \"%s\", \"restart\": \"%s\", \"rtol\": %.17g, \"atol\": %.17g, \"reference\": %s, "
                 "\"status\": \"%s\", \"wall_s\": %.6g, \"segments\": %lld, \"steps\": %lld, \"rhs_evals\": %lld, "
                 "\"err_test_fails\": %lld, \"nonlin_conv_fails\": %lld, \"jac_evals\": %lld, "
                 "\"max_position_error_m\": %.6g, \"at_t_s\": %.6g}%s\n",
                 method_name(row.scenario.method), restart_name(row.restart), row.scenario.rtol, row.scenario.atol,
                 row.reference ? "true" : "false", status_name(row.result.status), row.result.wall_s, st.segments,
                 st.steps, st.rhs_evals, st.err_test_fails, st.nonlin_conv_fails, st.jac_evals, row.error_m, row.at_s,
                 i + 1 < rows.size() ? "," : "");
  }
  std::fprintf(f, "  ]\n}\n");
}

bool parse_restart(const std::string& name, Restart& out) {
  for (Restart r : {Restart::reinit, Restart::reinit_last_step, Restart::keep_history})
    if (name == restart_name(r)) {
      out = r;
      return true;
    }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("bioquad_cvode_bench: CVODE method, tolerance and restart strategy against a tight reference run");
  std::string name = "disturbed", controller, json_path;
  double duration_s = 0, rate_hz = 0, reference_rtol = 1e-12;
  std::vector<double> rtols = {1e-6, 1e-8, 1e-10}, bdf_rtols;
  std::vector<std::string> restarts = {"reinit"}, methods = {"bdf", "adams"};
  app.add_option("--scenario", name, "Built-in scenario")->capture_default_str();
  auto* duration = app.add_option("--duration", duration_s, "Simulated time [s] (default: the scenario's)");
  auto* rate = app.add_option("--rate", rate_hz, "Control rate [Hz] (default: the scenario's)");
  app.add_option("--controller", controller, "Controller pair (default: the scenario's)");
  app.add_option("--rtol", rtols, "Relative tolerances to measure (atol = rtol / 100)")->capture_default_str();
  auto* bdf = app.add_option("--bdf-rtol", bdf_rtols,
                             "BDF's tolerances, with the first restart strategy only (default: --rtol and the "
                             "reference's, which shows how converged the reference is)");
  app.add_option("--methods", methods, "adams and/or bdf")->capture_default_str();
  app.add_option("--restarts", restarts, "Restart strategies: reinit, reinit_last_step, keep_history")
      ->capture_default_str();
  app.add_option("--reference-rtol", reference_rtol, "Tolerance of the reference run (Adams, reinit)")
      ->capture_default_str();
  app.add_option("--json", json_path, "Also write every row as JSON to this file");
  CLI11_PARSE(app, argc, argv);

  std::optional<Scenario> base = builtin_scenario(name);
  if (!base) {
    std::fprintf(stderr, "bioquad_cvode_bench: error: unknown scenario '%s'\n", name.c_str());
    return 2;
  }
  if (*duration) base->duration_s = duration_s;
  if (*rate) base->control_rate_hz = rate_hz;
  if (!controller.empty() && !bioquad::parse_controller_kind(controller.c_str(), base->kind)) {
    std::fprintf(stderr, "bioquad_cvode_bench: error: unknown controller '%s'\n", controller.c_str());
    return 2;
  }
  std::vector<Restart> strategies;
  for (const std::string& r : restarts) {
    Restart x;
    if (!parse_restart(r, x)) {
      std::fprintf(stderr, "bioquad_cvode_bench: error: unknown restart strategy '%s'\n", r.c_str());
      return 2;
    }
    strategies.push_back(x);
  }
  if (strategies.empty()) strategies.push_back(Restart::reinit);
  if (auto problem = validate(*base)) {
    std::fprintf(stderr, "bioquad_cvode_bench: error: %s\n", problem->what().c_str());
    return 2;
  }
  if (!*bdf) {
    bdf_rtols = rtols;
    bdf_rtols.push_back(reference_rtol);  // how converged the reference is
  }

  std::printf("%s, %s, %g s at %g Hz; error: max |p - p_ref| over all control samples, reference Adams rtol %g\n\n",
              base->name.c_str(), bioquad::controller_name(base->kind), base->duration_s, base->control_rate_hz,
              reference_rtol);
  std::printf(
      "| method | restart | rtol | atol | status | wall [s] | steps | RHS evals | RHS / sample | err-test fails "
      "| Jacobians | error [m] | at t [s] |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<Row> rows;
  const Scenario reference_scenario = with(*base, Method::adams, reference_rtol);
  PositionLog reference(control_steps(*base) + 1);
  rows.push_back(
      {reference_scenario, Restart::reinit, Simulator(reference_scenario, Restart::reinit).run(reference), 0, 0, true});
  print_row(rows.back());

  for (const std::string& m : methods) {
    const Method method = m == "bdf" ? Method::bdf : Method::adams;
    const std::vector<double>& tolerances = method == Method::bdf ? bdf_rtols : rtols;
    for (Restart restart : strategies) {
      if (method == Method::bdf && restart != strategies.front()) continue;
      for (double rtol : tolerances) {
        const Scenario s = with(*base, method, rtol);
        PositionError error(reference);
        const RunResult r = Simulator(s, restart).run(error);
        rows.push_back({s, restart, r, error.max_m(), error.at_s(), false});
        print_row(rows.back());
      }
    }
  }
  if (!json_path.empty()) {
    std::FILE* f = std::fopen(json_path.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "bioquad_cvode_bench: error: cannot write '%s'\n", json_path.c_str());
      return 2;
    }
    write_json(f, *base, reference_rtol, rows);
    if (std::fclose(f) != 0) return 2;
  }
  return 0;
}
