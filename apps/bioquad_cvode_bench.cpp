// bioquad_cvode_bench: measures the CVODE method and tolerance choice (docs/simulator.md, "Integrator").
// Runs a scenario with BDF and Adams at several tolerances and prints a Markdown table: wall time, CVODE
// work, and the largest position error at any control sample against a tight reference run.
#include <bioquad/sim/simulator.hpp>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <vector>

namespace {

using namespace bioquad::sim;

/// Records the position at every control sample.
class PositionLog final : public SampleObserver {
 public:
  explicit PositionLog(long long samples) { p_W_.reserve(std::size_t(samples)); }
  bool on_sample(const Sample& s) override {
    p_W_.push_back(s.state.p_W);
    return true;
  }
  const std::vector<bioquad::Vec3<double>>& positions() const { return p_W_; }

 private:
  std::vector<bioquad::Vec3<double>> p_W_;
};

/// Largest |p - p_ref| over the control samples both runs reached [m].
class PositionError final : public SampleObserver {
 public:
  explicit PositionError(const PositionLog& reference) : reference_(reference) {}
  bool on_sample(const Sample& s) override {
    const auto& ref = reference_.positions();
    if (std::size_t(s.k) >= ref.size()) return true;
    const double e = (s.state.p_W - ref[std::size_t(s.k)]).norm();
    if (e > max_m_) {
      max_m_ = e;
      at_s_ = s.t_s;
    }
    return true;
  }
  double max_m() const { return max_m_; }
  double at_s() const { return at_s_; }

 private:
  const PositionLog& reference_;
  double max_m_ = 0, at_s_ = 0;
};

Scenario with(Scenario s, Method method, double rtol) {
  s.method = method;
  s.rtol = rtol;
  s.atol = rtol * 1e-2;
  return s;
}

void print_row(const Scenario& s, const RunResult& r, double error_m, double at_s) {
  const SolverStats& st = r.stats;
  std::printf("| %-5s | %5.0e | %5.0e | %-8s | %8.2f | %10lld | %11lld | %8lld | %7lld | %9.3g | %6.2f |\n",
              method_name(s.method), s.rtol, s.atol, status_name(r.status), r.wall_s, st.steps, st.rhs_evals,
              st.err_test_fails, st.jac_evals, error_m, at_s);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("bioquad_cvode_bench: BDF vs Adams at several tolerances against a tight reference run");
  std::string name = "disturbed";
  double duration_s = 0, reference_rtol = 1e-12;
  std::vector<double> rtols = {1e-6, 1e-8, 1e-10};
  app.add_option("--scenario", name, "Built-in scenario")->capture_default_str();
  auto* duration = app.add_option("--duration", duration_s, "Simulated time [s] (default: the scenario's)");
  app.add_option("--rtol", rtols, "Relative tolerances to measure (atol = rtol / 100)")->capture_default_str();
  app.add_option("--reference-rtol", reference_rtol, "Tolerance of the reference run")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  std::optional<Scenario> base = builtin_scenario(name);
  if (!base) {
    std::fprintf(stderr, "bioquad_cvode_bench: error: unknown scenario '%s'\n", name.c_str());
    return 2;
  }
  if (*duration) base->duration_s = duration_s;
  if (auto problem = validate(*base)) {
    std::fprintf(stderr, "bioquad_cvode_bench: error: %s\n", problem->what().c_str());
    return 2;
  }

  std::printf("%s, %s, %g s at %g Hz; error: max |p - p_ref| over all control samples, reference Adams rtol %g\n\n",
              base->name.c_str(), bioquad::controller_name(base->kind), base->duration_s, base->control_rate_hz,
              reference_rtol);
  std::printf("| method | rtol | atol | status | wall [s] | steps | RHS evals | err-test fails | Jacobians | error [m] "
              "| at t [s] |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  const Scenario reference_scenario = with(*base, Method::adams, reference_rtol);
  PositionLog reference(control_steps(*base) + 1);
  print_row(reference_scenario, Simulator(reference_scenario).run(reference), 0, 0);

  for (Method method : {Method::bdf, Method::adams}) {
    std::vector<double> tolerances = rtols;
    if (method == Method::bdf) tolerances.push_back(reference_rtol);  // how converged the reference is
    for (double rtol : tolerances) {
      const Scenario s = with(*base, method, rtol);
      PositionError error(reference);
      const RunResult r = Simulator(s).run(error);
      print_row(s, r, error.max_m(), error.at_s());
    }
  }
  return 0;
}
