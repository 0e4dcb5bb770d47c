// End-to-end: the bioquad_sim executable on both built-in scenarios, shortened. CSV schema and metadata,
// rows on the log grid, and the zero-order hold re-integrated from the CSV alone with bioquad::rk4_step.
#include <gtest/gtest.h>

#include "csv_file.hpp"

#include <bioquad/bioquad.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using bioquad::sim::test::CsvFile;
using bioquad::sim::test::parse_double;
using bioquad::sim::test::read_csv;
using bioquad::sim::test::split;

const std::vector<std::string> required_columns = split(
    "t,x_d,y_d,z_d,x,y,z,vx,vy,vz,phi,theta,psi,p,q,r,vx_c,vy_c,vz_c,ax_c,ay_c,az_c,phi_c,theta_c,psi_c,"
    "p_c,q_c,r_c,thrust,tau_x,tau_y,tau_z,w1_c,w2_c,w3_c,w4_c,dv_x,dv_y,dv_z,E_px,E_py,E_pz,E_vx,E_vy,E_vz,"
    "E_sx,E_sy,E_sz,S_x,S_y,S_z,dtau_x,dtau_y,dtau_z,w1,w2,w3,w4,wind_x,wind_y,wind_z,"
    "x_e,y_e,z_e,vx_e,vy_e,vz_e,phi_e,theta_e,psi_e,p_e,q_e,r_e",
    ',');

class SimEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir = fs::temp_directory_path() / ("bioquad_e2e_" + std::to_string(::getpid()));
    fs::create_directories(dir);
  }
  static void TearDownTestSuite() { fs::remove_all(dir); }

  /// Runs bioquad_sim with `args`; returns its exit status and (if asked) its standard output.
  static int sim(const std::string& args, std::string* out = nullptr) {
    const std::string cmd = std::string(BIOQUAD_SIM_EXE) + " --quiet " + args;
    FILE* p = ::popen(cmd.c_str(), "r");
    if (p == nullptr) return -1;
    std::string text;
    char buf[65536];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) text.append(buf, n);
    const int status = ::pclose(p);
    if (out != nullptr) *out = std::move(text);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  static std::string path(const std::string& name) { return (dir / name).string(); }
  static fs::path dir;
};
fs::path SimEndToEnd::dir;

void expect_schema(const CsvFile& f, const std::string& scenario, double duration_s, double log_rate_hz) {
  EXPECT_EQ(f.header, required_columns);
  for (const char* key : {"bioquad_version",
                          "scenario",
                          "controller",
                          "control_rate_hz",
                          "log_rate_hz",
                          "rtol",
                          "atol",
                          "duration_s",
                          "integrator",
                          "disturbance.force_W",
                          "disturbance.torque_B",
                          "reference",
                          "initial_state.p_W",
                          "vehicle.mass_kg",
                          "vehicle.inertia_kgm2",
                          "vehicle.rotor_speed_max_radps",
                          "controller.model.mass_kg",
                          "controller.position.k_P",
                          "controller.position.velocity_filter.B",
                          "controller.angle.k_Theta",
                          "controller.rate.bsmc.filter.A",
                          "controller.rate.fbsmc.filter.A"})
    EXPECT_EQ(f.meta.count(key), 1u) << key;
  EXPECT_EQ(f.meta.at("bioquad_version"), BIOQUAD_VERSION_STRING);
  EXPECT_EQ(f.meta.at("scenario"), scenario);
  EXPECT_EQ(f.meta.at("controller"), "bb-bsmc");
  EXPECT_EQ(f.meta.at("control_rate_hz"), "10000");
  EXPECT_EQ(f.meta.at("initial_state.p_W"), "0 0 -8");
  EXPECT_EQ(f.meta.at("vehicle.mass_kg"), "0.18");
  // One row per log period, t_j = j / log_rate exactly, every row complete.
  const std::size_t rows = std::size_t(duration_s * log_rate_hz + 0.5) + 1;
  ASSERT_EQ(f.rows.size(), rows);
  for (std::size_t j = 0; j < rows; ++j) {
    ASSERT_EQ(f.rows[j].size(), required_columns.size()) << "row " << j;
    EXPECT_EQ(f.rows[j][0], double(j) / log_rate_hz) << "row " << j;
  }
  ASSERT_EQ(f.trailer.size(), 1u);
  std::ostringstream end;
  end << "end=complete t=" << duration_s;
  EXPECT_EQ(f.trailer[0], end.str());
}

TEST_F(SimEndToEnd, UndisturbedTwoSeconds) {
  ASSERT_EQ(sim("--scenario undisturbed --duration 2 --out " + path("u.csv")), 0);
  const CsvFile f = read_csv(path("u.csv"));
  expect_schema(f, "undisturbed", 2, 100);
  EXPECT_EQ(f.meta.at("disturbance.force_W"), "none");
  // [P] Sec. 4.1: starts at [0 0 -8] at rest, reference at [0 8 -8]; it moves toward the reference.
  EXPECT_EQ(f.at(0, "x"), 0);
  EXPECT_EQ(f.at(0, "y_d"), 8);
  EXPECT_GT(f.at(f.rows.size() - 1, "y"), 0.1);
}

TEST_F(SimEndToEnd, DisturbedTwoSecondsWithDefaultLogRate) {
  ASSERT_EQ(sim("--scenario disturbed --duration 2 --out " + path("d.csv")), 0);
  const CsvFile f = read_csv(path("d.csv"));
  expect_schema(f, "disturbed", 2, 100);
  EXPECT_EQ(f.meta.at("log_rate_hz"), "100");
}

TEST_F(SimEndToEnd, DisturbedStaircaseStartsAtTwentySeconds) {
  // GIVEN 20.01 s logged at 100 Hz THEN dv is zero up to 19.99 s and (0.2 0.2 0.15) N from 20 s.
  ASSERT_EQ(sim("--scenario disturbed --duration 20.01 --out " + path("d20.csv")), 0);
  const CsvFile f = read_csv(path("d20.csv"));
  ASSERT_EQ(f.rows.size(), 2002u);
  EXPECT_EQ(f.at(1999, "t"), 19.99);
  EXPECT_EQ(f.at(1999, "dv_x"), 0);
  EXPECT_EQ(f.at(2000, "t"), 20);
  EXPECT_EQ(f.at(2000, "dv_x"), 0.2);
  EXPECT_EQ(f.at(2000, "dv_y"), 0.2);
  EXPECT_EQ(f.at(2000, "dv_z"), 0.15);
}

TEST_F(SimEndToEnd, StandardOutputMatchesTheFile) {
  std::string stdout_csv;
  ASSERT_EQ(sim("--scenario disturbed --duration 0.1 --out -", &stdout_csv), 0);
  ASSERT_EQ(sim("--scenario disturbed --duration 0.1 --out " + path("s.csv")), 0);
  std::ifstream in(path("s.csv"));
  std::stringstream file;
  file << in.rdbuf();
  EXPECT_EQ(stdout_csv, file.str());
}

bioquad::VehicleParams<double> vehicle_from(const CsvFile& f) {
  const auto num = [&](const std::string& key) { return parse_double(f.meta.at("vehicle." + key)); };
  bioquad::VehicleParams<double> v;
  v.mass_kg = num("mass_kg");
  v.gravity_mps2 = num("gravity_mps2");
  v.arm_m = num("arm_m");
  v.thrust_coeff = num("thrust_coeff");
  v.drag_coeff = num("drag_coeff");
  const auto inertia = split(f.meta.at("vehicle.inertia_kgm2"), ' ');
  v.inertia_kgm2 = {parse_double(inertia.at(0)), parse_double(inertia.at(1)), parse_double(inertia.at(2))};
  v.rotor_inertia_kgm2 = num("rotor_inertia_kgm2");
  v.rotor_speed_min_radps = num("rotor_speed_min_radps");
  v.rotor_speed_max_radps = num("rotor_speed_max_radps");
  return v;
}

bioquad::PlantState<double> state_at(const CsvFile& f, std::size_t row) {
  bioquad::PlantState<double>::Packed x;
  const char* names[] = {"x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r"};
  for (int i = 0; i < 12; ++i) x[i] = f.at(row, names[i]);
  return bioquad::PlantState<double>::unpack(x);
}

TEST_F(SimEndToEnd, ZeroOrderHoldReintegratesFromTheCsv) {
  // GIVEN every control sample of the first 0.2 s logged (10 kHz)
  ASSERT_EQ(sim("--scenario disturbed --duration 0.2 --log-rate 10000 --out " + path("zoh.csv")), 0);
  const CsvFile f = read_csv(path("zoh.csv"));
  ASSERT_EQ(f.rows.size(), 2001u);
  // WHEN each period is re-integrated by RK4 (10 substeps) from the logged state, with the logged rotor
  // speeds and dv held and the plant parameters read from the metadata
  const auto vehicle = vehicle_from(f);
  const auto mixer = bioquad::RotorAllocation<double>::make(vehicle);
  double worst = 0;  // largest error as a fraction of the tolerance
  for (std::size_t k = 0; k + 1 < f.rows.size(); ++k) {
    bioquad::PlantInput<double> u;
    u.rotor_speed_radps = {f.at(k, "w1"), f.at(k, "w2"), f.at(k, "w3"), f.at(k, "w4")};
    u.dv_W = {f.at(k, "dv_x"), f.at(k, "dv_y"), f.at(k, "dv_z")};
    const double h = (f.at(k + 1, "t") - f.at(k, "t")) / 10;
    bioquad::PlantState<double> x = state_at(f, k);
    for (int i = 0; i < 10; ++i) x = bioquad::rk4_step(vehicle, mixer, x, u, h);
    // THEN the next logged state is reproduced to 1e-6 relative, 1e-8 absolute (100 times CVODE's tolerance)
    const auto logged = state_at(f, k + 1).pack(), mine = x.pack();
    for (int i = 0; i < 12; ++i) {
      const double fraction = std::abs(mine[i] - logged[i]) / (1e-8 + 1e-6 * std::abs(logged[i]));
      ASSERT_LE(fraction, 1.0) << "state " << i << ", row " << k;
      worst = std::max(worst, fraction);
    }
  }
  RecordProperty("worst_fraction_of_tolerance", std::to_string(worst));
}

}  // namespace
