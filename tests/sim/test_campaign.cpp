// The campaign library: counter-based sampling (depends on (seed, flight) only), each distribution's
// support and moments, relative and factor forms, the per-flight seeds of every random stream, invalid
// flights, pass criteria, shards that partition the flights, rows that do not depend on the thread count,
// and the loader's errors.
#include <gtest/gtest.h>

#include <bioquad/sim/campaign.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <set>

#include <unistd.h>

namespace {

using namespace bioquad::sim;

const char* base_text = R"(schema_version = 1
name = "t"
scenario = "disturbed"
flights = 20
seed = 7
duration_s = 0.5
control_rate_hz = 500
controllers = ["bb-fbsmc", "cb-fbsmc"]
[[vary]]
key = "vehicle.mass_kg"
distribution = "uniform"
min = -0.2
max = 0.2
apply = "relative"
[[vary]]
key = "vehicle.inertia_kgm2"
distribution = "truncated_normal"
mean = 1
sd = 0.1
min = 0.8
max = 1.2
apply = "factor"
[[vary]]
key = "noise.position_m"
distribution = "log_uniform"
min = 1e-4
max = 1e-2
[[vary]]
key = "initial_state.p_W[2]"
distribution = "choice"
values = [-8, -7.5]
[pass]
max_position_error_m = { max = 9 }
)";

Campaign parse(const std::string& text) {
  std::string error;
  std::optional<Campaign> c = parse_campaign(text, "t.toml", "", error);
  EXPECT_TRUE(c) << error;
  return c ? *c : Campaign{};
}

std::string error_of(const std::string& text) {
  std::string error;
  EXPECT_FALSE(parse_campaign(text, "t.toml", "", error));
  return error;
}

TEST(Campaign, SamplesDependOnlyOnSeedAndFlight) {
  const Campaign c = parse(base_text);
  ASSERT_EQ(c.vary.size(), 4u);
  const FlightSample a = sample_flight(c, 13), b = sample_flight(c, 13);
  EXPECT_EQ(a.values, b.values);
  EXPECT_EQ(a.noise_seed, b.noise_seed);
  EXPECT_NE(sample_flight(c, 12).values, a.values);
  Campaign other = c;
  other.seed = 8;
  EXPECT_NE(sample_flight(other, 13).values, a.values);
  EXPECT_EQ(a.values.size(), 1u + 3u + 3u + 1u);  // vectors draw one number per element
}

TEST(Campaign, NoiseSeedsFitAScenarioFile) {
  // The top 63 bits of a 64-bit draw: every seed is a TOML integer (the range of the seed keys), and the
  // top one of those bits is set about half the time (the ones a 64-bit seed would have put >= 2^63).
  const Campaign c = parse(base_text);
  int high = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const std::uint64_t s = sample_flight(c, i).noise_seed;
    EXPECT_LE(s, max_seed);
    high += s >> 62 == 1;
  }
  EXPECT_GT(high, n * 45 / 100);
  EXPECT_LT(high, n * 55 / 100);
}

TEST(Campaign, DistributionsStayInTheirSupportWithTheirMoments) {
  const Campaign c = parse(base_text);
  const double m0 = c.vary[0].base[0];
  double sum_mass = 0, sum_factor = 0, n = 4000;
  std::set<double> choices;
  for (long long i = 0; i < n; ++i) {
    const FlightSample f = sample_flight(c, i);
    EXPECT_GE(f.values[0], m0 * 0.8);
    EXPECT_LE(f.values[0], m0 * 1.2);
    for (int e = 0; e < 3; ++e) {
      const double factor = f.values[1 + e] / c.vary[1].base[e];
      EXPECT_GE(factor, 0.8 - 1e-12);
      EXPECT_LE(factor, 1.2 + 1e-12);
      sum_factor += factor;
      EXPECT_GE(f.values[4 + e], 1e-4);
      EXPECT_LE(f.values[4 + e], 1e-2);
    }
    choices.insert(f.values[7]);
    sum_mass += f.values[0];
  }
  EXPECT_NEAR(sum_mass / n / m0, 1.0, 0.01);      // uniform on [-0.2, 0.2] relative: mean 1
  EXPECT_NEAR(sum_factor / (3 * n), 1.0, 0.005);  // symmetric truncation: mean 1
  EXPECT_EQ(choices, (std::set<double>{-8, -7.5}));
}

TEST(Campaign, NormalSamplesHaveTheirMeanAndSd) {
  std::string text = base_text;
  text += "";
  const Campaign c = parse(std::string(R"(schema_version = 1
scenario = "disturbed"
flights = 1
seed = 1
controllers = ["bb-fbsmc"]
control_rate_hz = 1000
[[vary]]
key = "initial_state.p_W[0]"
distribution = "normal"
mean = 0.5
sd = 2
)"));
  double s1 = 0, s2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double x = sample_flight(c, i).values[0];
    s1 += x;
    s2 += x * x;
  }
  const double mean = s1 / n, sd = std::sqrt(s2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.5, 0.05);
  EXPECT_NEAR(sd, 2, 0.05);
}

TEST(Campaign, ShardsPartitionTheFlights) {
  for (long long flights : {1LL, 7LL, 1000LL, 1001LL})
    for (long long m : {1LL, 2LL, 3LL, 8LL, 13LL}) {
      long long expected_first = 0, covered = 0;
      for (long long k = 1; k <= m; ++k) {
        long long first = 0, last = 0;
        ASSERT_TRUE(shard_range(flights, k, m, first, last));
        EXPECT_EQ(first, expected_first);
        EXPECT_LE(last - first, flights / m + 1);
        covered += last - first;
        expected_first = last;
      }
      EXPECT_EQ(covered, flights);
    }
  // More shards than flights, up to --shard's largest M (2^63 - 1): each shard holds floor(N k / M) -
  // floor(N (k - 1) / M) flights, exactly (the 64-bit products overflowed and lost the last flights).
  const long long max_m = 9223372036854775807LL;
  for (long long flights : {12LL, 1LL << 40})
    for (long long m : {1LL << 24, 1LL << 62, max_m}) {
      long long first = -1, last = -1;
      ASSERT_TRUE(shard_range(flights, m, m, first, last));
      EXPECT_EQ(first, flights - (flights / m + (flights % m != 0))) << flights << " " << m;  // N - ceil(N / M)
      EXPECT_EQ(last, flights);
      ASSERT_TRUE(shard_range(flights, 1, m, first, last));
      EXPECT_EQ(first, 0);
      EXPECT_EQ(last, flights >= m ? flights / m : 0);
    }
  long long first = -1, last = -1;
  ASSERT_TRUE(shard_range(12, 1LL << 61, 1LL << 62, first, last));  // 12 (2^61 - 1) / 2^62 = 6 - 2^-58
  EXPECT_EQ(first, 5);
  EXPECT_EQ(last, 6);
  long long a = 0, b = 0;
  EXPECT_FALSE(shard_range(10, 0, 3, a, b));
  EXPECT_FALSE(shard_range(10, 4, 3, a, b));
}

std::vector<std::string> rows_of(const Campaign& c, int threads, long long first, long long last) {
  std::vector<std::string> rows;
  CampaignRun run;
  run.first = first;
  run.last = last;
  run.threads = threads;
  run.on_row = [&rows](const FlightRow& r) { rows.push_back(r.csv); };
  EXPECT_EQ(run_campaign(c, run), (last - first) * (long long)c.controllers.size());
  std::sort(rows.begin(), rows.end());
  return rows;
}

TEST(Campaign, RowsDoNotDependOnThreadsOrSplits) {
  const Campaign c = parse(base_text);
  const std::vector<std::string> one = rows_of(c, 1, 0, 8);
  EXPECT_EQ(rows_of(c, 3, 0, 8), one);
  std::vector<std::string> split = rows_of(c, 2, 0, 3), rest = rows_of(c, 1, 3, 8);
  split.insert(split.end(), rest.begin(), rest.end());
  std::sort(split.begin(), split.end());
  EXPECT_EQ(split, one);
}

TEST(Campaign, AnOutOfRangeSampleMakesTheFlightInvalidNotTheCampaign) {
  // A normal mass around 0.18 kg with sd 0.2 kg draws negative masses: those flights are invalid rows.
  const Campaign c = parse(R"(schema_version = 1
scenario = "disturbed"
flights = 40
seed = 3
duration_s = 0.1
control_rate_hz = 500
controllers = ["bb-fbsmc"]
[[vary]]
key = "vehicle.mass_kg"
distribution = "normal"
mean = 0.18
sd = 0.2
)");
  int invalid = 0, complete = 0;
  CampaignRun run;
  run.last = c.flights;
  run.on_row = [&](const FlightRow& r) {
    if (r.status == "invalid") {
      ++invalid;
      EXPECT_FALSE(r.pass);
      EXPECT_NE(r.reason.find("vehicle.mass_kg = -"), std::string::npos) << r.reason;
      EXPECT_NE(r.csv.find(",invalid,false,"), std::string::npos);
    } else {
      ++complete;
    }
  };
  EXPECT_EQ(run_campaign(c, run), 40);
  EXPECT_GT(invalid, 0);
  EXPECT_GT(complete, 0);
}

TEST(Campaign, PassCriteriaAndFaultsDecideThePass) {
  Campaign c = parse(base_text);
  FlightRow r = fly_flight(c, sample_flight(c, 0), 0);
  EXPECT_EQ(r.status, "complete");
  EXPECT_TRUE(r.pass);
  c.pass = {{"max_position_error_m", 0.01, std::nullopt}};  // the helix starts ~8 m away
  EXPECT_FALSE(fly_flight(c, sample_flight(c, 0), 0).pass);
  c.pass.clear();
  c.scenario.limits.tilt_max_rad = 1e-6;  // any tilt faults
  r = fly_flight(c, sample_flight(c, 0), 0);
  EXPECT_EQ(r.status, "fault");
  EXPECT_EQ(r.cause, Fault::tilt_limit);
  EXPECT_FALSE(r.pass);
  EXPECT_NE(r.csv.find(",fault,false,tilt_limit,"), std::string::npos) << r.csv;
}

TEST(Campaign, TheRerunCommandNamesEverySampledValue) {
  const Campaign c = parse(base_text);
  const std::string cmd = rerun_command(c, sample_flight(c, 4), 1);
  EXPECT_EQ(cmd.rfind("bioquad_sim --scenario disturbed --controller cb-fbsmc --rate 500 --duration 0.5", 0), 0u)
      << cmd;
  EXPECT_NE(cmd.find("--set vehicle.inertia_kgm2[2]="), std::string::npos);
  EXPECT_NE(cmd.find("--integrator rk4 --substeps 1"), std::string::npos);
  EXPECT_NE(cmd.find("--seed " + std::to_string(sample_flight(c, 4).noise_seed)), std::string::npos);
}

TEST(CampaignFile, ErrorsNameFileLineColumnAndKey) {
  auto with = [](const std::string& from, const std::string& to) {
    std::string t = base_text;
    const std::size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  EXPECT_EQ(error_of(with("key = \"vehicle.mass_kg\"", "key = \"vehicle.mass\"")),
            "t.toml:10:7: vary[0].key: \"vehicle.mass\" is not a numeric scenario key (docs/scenarios.md)");
  EXPECT_EQ(error_of(with("min = -0.2\n", "min = -1.5\n")),
            "t.toml:11:16: vary[0].distribution: its values [-0.09, 0.216] leave the valid range of vehicle.mass_kg, "
            "(0, inf)");
  EXPECT_EQ(error_of(with("flights = 20", "flights = 0")), "t.toml:4:11: flights: must be in [1, 2^40] (got 0)");
  EXPECT_EQ(error_of(with("seed = 7", "seed = -1")),
            "t.toml:5:8: seed: must be a whole number in [0, 2^63 - 1] (got -1)");
  EXPECT_EQ(error_of(with("seed = 7", "seed = 9223372036854775808")),
            "t.toml:5:8: seed: must be a whole number in [0, 2^63 - 1] (got 9223372036854775808)");
  EXPECT_EQ(error_of(with("max = 0.2\napply", "max = 99999999999999999999\napply")),
            "t.toml:13:7: vary[0].max: 99999999999999999999 is not a TOML integer (they are signed 64-bit: [-2^63, "
            "2^63 - 1])");
  EXPECT_EQ(
      error_of(with("\"cb-fbsmc\"", "\"cb-pid\"")).rfind("t.toml:8:28: controllers: unknown controller \"cb-pid\"", 0),
      0u);
  EXPECT_EQ(error_of(with("seed = 7", "seed = 7\nfrobnicate = 1"))
                .rfind("t.toml:6:14: frobnicate: unknown key (the top level knows: schema_version, name, scenario, "
                       "flights, seed,",
                       0),
            0u);
  EXPECT_EQ(error_of(with("schema_version = 1", "schema_version = 2")),
            "t.toml:1:18: schema_version: this bioquad_campaign reads schema version 1, not 2");
  EXPECT_EQ(error_of(with("distribution = \"uniform\"", "distribution = \"gamma\""))
                .rfind("t.toml:11:16: vary[0].distribution: must be one of", 0),
            0u);
  EXPECT_EQ(error_of(with("min = 1e-4", "min = -1e-4")),
            "t.toml:26:7: vary[2].min: must be > 0 for a log-uniform distribution (got -0.0001)");
  EXPECT_EQ(error_of(with("{ max = 9 }", "{ max = 9, typo = 1 }")),
            "t.toml:33:42: pass.max_position_error_m.typo: unknown key ([pass.max_position_error_m] knows: max, min)");
  EXPECT_EQ(error_of(with("max_position_error_m", "max_positon_error_m"))
                .rfind("t.toml:33:23: pass.max_positon_error_m: unknown metric", 0),
            0u);
  EXPECT_EQ(error_of(with("scenario = \"disturbed\"", "scenario = \"windy\""))
                .rfind("t.toml:3:12: scenario: unknown scenario \"windy\"", 0),
            0u);
  EXPECT_EQ(error_of(with("control_rate_hz = 500", "control_rate_hz = 250"))
                .rfind("t.toml:8:15: controllers: with bb-fbsmc: log_rate_hz: ", 0),
            0u);
  EXPECT_EQ(error_of("schema_version = 1\nname = \"x\xc3\xa9\"\n"),
            "t.toml:2:10: a non-ASCII character: campaign files are ASCII (docs/campaign.md)");
}

// Each of these was accepted and flew something else than its row says (a column with a value not flown,
// a draw of inf) or could never pass; each is now refused at its value, one line.
TEST(CampaignFile, RefusesWhatWouldNotFlyAsWritten) {
  const auto vary = [](const std::string& table) { return std::string(base_text) + "[[vary]]\n" + table; };
  // an element of a vector distributed whole, or one element under two spellings: one column was not flown
  EXPECT_EQ(error_of(vary("key = \"vehicle.inertia_kgm2[2]\"\ndistribution = \"fixed\"\nvalue = 1e-4\n")),
            "t.toml:35:7: vary[4].key: \"vehicle.inertia_kgm2[2]\" is distributed twice (vary[1] sets "
            "\"vehicle.inertia_kgm2\")");
  EXPECT_EQ(error_of(vary("key = \"initial_state.p_W[02]\"\ndistribution = \"fixed\"\nvalue = -8\n")),
            "t.toml:35:7: vary[4].key: \"initial_state.p_W[02]\" is distributed twice (vary[3] sets "
            "\"initial_state.p_W[2]\")");
  EXPECT_EQ(error_of(vary("key = \"vehicle.mass_kg\"\ndistribution = \"fixed\"\nvalue = 0.2\n")),
            "t.toml:35:7: vary[4].key: \"vehicle.mass_kg\" is distributed twice");
  // the flight's own noise seed replaced the sampled one
  EXPECT_EQ(error_of(vary("key = \"noise.seed\"\ndistribution = \"choice\"\nvalues = [1, 2]\n")),
            "t.toml:35:7: vary[4].key: \"noise.seed\" cannot be distributed: each flight's noise seed is drawn from "
            "the campaign's seed (docs/campaign.md, \"Randomness\")");
  // a whole-number key was set to the truncation of the sampled number
  EXPECT_EQ(error_of(vary("key = \"integrator.substeps\"\ndistribution = \"uniform\"\nmin = 1\nmax = 4\n")),
            "t.toml:36:16: vary[4].distribution: integrator.substeps is a whole number: only \"fixed\" or \"choice\" "
            "of whole numbers (apply \"absolute\") can set it");
  EXPECT_EQ(error_of(vary("key = \"integrator.substeps\"\ndistribution = \"choice\"\nvalues = [1, 2.5]\n")),
            "t.toml:36:16: vary[4].distribution: integrator.substeps is a whole number: only \"fixed\" or \"choice\" "
            "of whole numbers (apply \"absolute\") can set it");
  EXPECT_TRUE(parse_campaign(vary("key = \"integrator.substeps\"\ndistribution = \"choice\"\nvalues = [1, 2]\n"),
                             "t.toml", "", *std::make_unique<std::string>()));
  // min + (max - min) u overflowed to inf
  EXPECT_EQ(error_of(vary("key = \"initial_state.euler\"\ndistribution = \"uniform\"\nmin = -1e308\nmax = 1e308\n")),
            "t.toml:38:7: vary[4].max: max - min must be a finite number (1e+308 - -1e+308)");
  // a relative value of a limit the base scenario does not set was relative to 0
  EXPECT_EQ(
      error_of(vary("key = \"limits.saturation_max_s\"\ndistribution = \"uniform\"\nmin = 0\nmax = 0.1\n"
                    "apply = \"relative\"\n")),
      "t.toml:39:9: vary[4].apply: \"relative\" needs the base scenario's value, and limits.saturation_max_s is not "
      "set there (use \"absolute\")");
  // no flight could pass
  EXPECT_EQ(error_of(std::string(base_text) + "rms_position_error_m = { min = 2, max = 1 }\n"),
            "t.toml:34:32: pass.rms_position_error_m.min: must be <= max (2 > 1): no flight could pass");
}

// A base scenario with every other random stream: Dryden turbulence, and the complementary estimator on an
// IMU and a position sensor (examples/scenarios/turbulence.toml, shortened to the control rate of 500 Hz).
const char* turbulent_base = R"(schema_version = 2
duration_s = 0.3
estimator = "complementary"
[initial_state]
p_W = [0, 8, -8]
v_W = [0.8, 0, 0.2]
[reference]
kind = "helix"
[wind]
mean_W = [3, 0, 0]
severity = "moderate"
seed = 1
[drag]
rotor_drag_xy_Nspm = 0.08
body_drag_kgpm = 0.006
[imu]
rate_hz = 500
gyro_noise_density = 5e-5
accel_noise_density = 7e-4
gyro_bias_walk = 1e-4
seed = 1
[position_sensor]
rate_hz = 100
position_noise_m = 0.002
seed = 2
)";

const char* turbulent_campaign = R"(schema_version = 1
scenario = "turbulent.toml"
flights = 6
seed = 11
control_rate_hz = 500
controllers = ["bb-fbsmc", "cb-fbsmc"]
[[vary]]
key = "vehicle.mass_kg"
distribution = "uniform"
min = -0.1
max = 0.1
apply = "relative"
)";

/// The campaign of `text` on turbulent_base, written to a directory of its own.
Campaign turbulent(const std::string& text) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("bioquad_test_campaign_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "turbulent.toml") << turbulent_base;
  std::string error;
  std::optional<Campaign> c = parse_campaign(text, "t.toml", dir.string(), error);
  std::filesystem::remove_all(dir);
  EXPECT_TRUE(c) << error;
  return c ? *c : Campaign{};
}

// Each flight flies its own turbulence and sensor errors: without its own seeds every flight of a campaign
// on a turbulent base scenario flew the same turbulence field.
TEST(Campaign, EveryRandomStreamOfTheBaseScenarioGetsAFlightSeed) {
  const Campaign c = turbulent(turbulent_campaign);
  const FlightSample a = sample_flight(c, 0), b = sample_flight(c, 1);
  ASSERT_TRUE(a.wind_seed && a.imu_seed && a.position_sensor_seed);
  ASSERT_TRUE(b.wind_seed && b.imu_seed && b.position_sensor_seed);
  EXPECT_NE(*a.wind_seed, *b.wind_seed);
  EXPECT_NE(*a.imu_seed, *b.imu_seed);
  EXPECT_NE(*a.position_sensor_seed, *b.position_sensor_seed);
  // a stream per kind: not one seed shared by all
  EXPECT_NE(*a.wind_seed, *a.imu_seed);
  EXPECT_NE(*a.imu_seed, *a.position_sensor_seed);
  EXPECT_NE(*a.wind_seed, a.noise_seed >> 10);
  // the same (master seed, flight): the same seeds; another master seed: others
  const FlightSample again = sample_flight(c, 0);
  EXPECT_EQ(again.wind_seed, a.wind_seed);
  EXPECT_EQ(again.imu_seed, a.imu_seed);
  EXPECT_EQ(again.position_sensor_seed, a.position_sensor_seed);
  Campaign other = c;
  other.seed = 12;
  EXPECT_NE(sample_flight(other, 0).wind_seed, a.wind_seed);
  // the flight's scenario flies them
  std::string why;
  const std::optional<Scenario> s = flight_scenario(c, a, 1, why);
  ASSERT_TRUE(s) << why;
  EXPECT_EQ(s->wind.seed, *a.wind_seed);
  EXPECT_EQ(s->imu.seed, *a.imu_seed);
  EXPECT_EQ(s->position_sensor.seed, *a.position_sensor_seed);
  // its columns follow noise_seed, and the row holds the flight's values
  const std::vector<std::string> cols = row_columns(c);
  const auto at = std::find(cols.begin(), cols.end(), "noise_seed");
  ASSERT_NE(at, cols.end());
  EXPECT_EQ(std::vector<std::string>(at, at + 5),
            (std::vector<std::string>{"noise_seed", "wind_seed", "imu_seed", "position_sensor_seed", "status"}));
  const FlightRow r = fly_flight(c, a, 1);
  EXPECT_EQ(r.status, "complete") << r.reason;
  EXPECT_NE(r.csv.find("," + std::to_string(a.noise_seed) + "," + std::to_string(*a.wind_seed) + "," +
                       std::to_string(*a.imu_seed) + "," + std::to_string(*a.position_sensor_seed) + ",complete,"),
            std::string::npos)
      << r.csv;
  // the turbulence seed matters: the same flight with the base scenario's seed flies other numbers
  Scenario base_seed = *s;
  base_seed.wind.seed = c.scenario.wind.seed;
  MetricsAccumulator m(metrics_config(base_seed));
  ObserverList observers;
  observers.add(m);
  Simulator(base_seed).run(observers);
  EXPECT_NE(m.result().rms_position_error_m, r.metrics.rms_position_error_m);
  // the re-run command passes each one
  const std::string cmd = rerun_command(c, a, 1);
  EXPECT_NE(cmd.find(" --set wind.seed=" + std::to_string(*a.wind_seed) + " "), std::string::npos) << cmd;
  EXPECT_NE(cmd.find(" --set imu.seed=" + std::to_string(*a.imu_seed) + " "), std::string::npos) << cmd;
  EXPECT_NE(cmd.find(" --set position_sensor.seed=" + std::to_string(*a.position_sensor_seed)), std::string::npos)
      << cmd;
}

TEST(Campaign, FlightSeedsDoNotDependOnThreadsOrShards) {
  const Campaign c = turbulent(turbulent_campaign);
  const std::vector<std::string> one = rows_of(c, 1, 0, 6);
  EXPECT_EQ(rows_of(c, 2, 0, 6), one);
  std::vector<std::string> split = rows_of(c, 2, 0, 2), rest = rows_of(c, 1, 2, 6);
  split.insert(split.end(), rest.begin(), rest.end());
  std::sort(split.begin(), split.end());
  EXPECT_EQ(split, one);
  // and not on the other controllers of the campaign or on the distributions: flight 3 alone, with another
  // controller list and another [[vary]], has the same seeds
  std::string text = turbulent_campaign;
  text.replace(text.find("[\"bb-fbsmc\", \"cb-fbsmc\"]"), 24, "[\"cb-fbsmc\"]");
  const Campaign fewer = turbulent(text +
                                   "[[vary]]\nkey = \"drag.body_drag_kgpm\"\ndistribution = \"uniform\"\n"
                                   "min = 0\nmax = 0.01\n");
  const FlightSample f = sample_flight(c, 3), g = sample_flight(fewer, 3);
  EXPECT_EQ(f.noise_seed, g.noise_seed);
  EXPECT_EQ(f.wind_seed, g.wind_seed);
  EXPECT_EQ(f.imu_seed, g.imu_seed);
  EXPECT_EQ(f.position_sensor_seed, g.position_sensor_seed);
}

TEST(Campaign, FlightSeedsUseTheir53BitsAndFitADouble) {
  const Campaign c = turbulent(turbulent_campaign);
  int high = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const FlightSample f = sample_flight(c, i);
    for (const std::optional<std::uint64_t>& s : {f.wind_seed, f.imu_seed, f.position_sensor_seed}) {
      ASSERT_TRUE(s);
      EXPECT_LT(*s, std::uint64_t(1) << 53);
      EXPECT_EQ(std::uint64_t(double(*s)), *s);  // --set reads a double
    }
    high += *f.wind_seed >> 52 == 1;
  }
  EXPECT_GT(high, n * 45 / 100);
  EXPECT_LT(high, n * 55 / 100);
}

TEST(Campaign, ADistributedSeedIsKeptAndASectionNotThereGetsNoSeed) {
  const Campaign c = turbulent(std::string(turbulent_campaign) +
                               "[[vary]]\nkey = \"wind.seed\"\ndistribution = \"choice\"\nvalues = [3, 4]\n");
  std::set<std::uint64_t> flown;
  for (long long i = 0; i < 6; ++i) {
    const FlightSample f = sample_flight(c, i);
    EXPECT_FALSE(f.wind_seed);
    EXPECT_TRUE(f.imu_seed && f.position_sensor_seed);
    std::string why;
    const std::optional<Scenario> s = flight_scenario(c, f, 0, why);
    ASSERT_TRUE(s) << why;
    EXPECT_EQ(double(s->wind.seed), f.values[1]);
    flown.insert(s->wind.seed);
    EXPECT_EQ(rerun_command(c, f, 0).find("--set wind.seed="), rerun_command(c, f, 0).rfind("--set wind.seed="));
  }
  EXPECT_EQ(flown, (std::set<std::uint64_t>{3, 4}));
  std::vector<std::string> cols = row_columns(c);
  EXPECT_EQ(std::count(cols.begin(), cols.end(), "wind_seed"), 0);
  EXPECT_EQ(std::count(cols.begin(), cols.end(), "wind.seed"), 1);
  EXPECT_EQ(std::count(cols.begin(), cols.end(), "imu_seed"), 1);
  // no turbulence, no estimator (the disturbed helix): no derived seed, no column
  const Campaign plain = parse(base_text);
  const FlightSample f = sample_flight(plain, 0);
  EXPECT_FALSE(f.wind_seed || f.imu_seed || f.position_sensor_seed);
  cols = row_columns(plain);
  const auto at = std::find(cols.begin(), cols.end(), "noise_seed");
  ASSERT_NE(at, cols.end());
  EXPECT_EQ(*(at + 1), "status");
  EXPECT_EQ(rerun_command(plain, f, 0).find("--set wind.seed"), std::string::npos);
}

TEST(Campaign, SetScenarioValueTakesOnlyWholeNumbersForWholeKeys) {
  Scenario s = *builtin_scenario("disturbed");
  std::string why;
  EXPECT_FALSE(set_scenario_value(s, "noise.seed", 33.2, why));
  EXPECT_EQ(why, "noise.seed: 33.2 is not a whole number in [0, 9007199254740992]");
  EXPECT_FALSE(set_scenario_value(s, "wind.seed", 0x1p60, why));
  EXPECT_FALSE(set_scenario_value(s, "wind.seed", -1, why));
  EXPECT_FALSE(set_scenario_value(s, "integrator.substeps", 2.5, why));
  EXPECT_TRUE(set_scenario_value(s, "wind.seed", 0x1p53 - 1, why)) << why;
  EXPECT_EQ(s.wind.seed, (std::uint64_t(1) << 53) - 1);
  EXPECT_TRUE(set_scenario_value(s, "vehicle.mass_kg", 0.25, why)) << why;  // not a whole-number key
}

// A setting of the campaign file that the scenario refuses is reported at that setting.
TEST(CampaignFile, OverridesAreReportedAtTheirValue) {
  std::string t = base_text;
  t.replace(t.find("duration_s = 0.5"), 16, "duration_s = 0.5\nrtol = -1");
  EXPECT_EQ(error_of(t), "t.toml:7:8: rtol: with bb-fbsmc: integrator.rtol: -1 is out of range [1e-14, 0.1]");
  t = base_text;
  t.replace(t.find("duration_s = 0.5"), 16, "duration_s = -1");
  EXPECT_EQ(error_of(t).rfind("t.toml:6:14: duration_s: with bb-fbsmc: duration_s: -1 is out of range", 0), 0u)
      << error_of(t);
}

}  // namespace
