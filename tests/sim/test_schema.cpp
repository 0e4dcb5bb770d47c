// The scenario schema (src/sim/scenario/include/bioquad/sim/schema_tables.hpp, schema.hpp): every member of every
// parameter struct has a row in its table, the numeric key paths resolve as the contract says, and a complete scenario
// file reads back as the scenario it was written from.
#include <gtest/gtest.h>

#include <bioquad/sim/scenario_file.hpp>
#include <bioquad/sim/schema.hpp>
#include <bioquad/sim/csv.hpp>
#include <bioquad/sim/external_controller.hpp>
#include <bioquad/sim/output.hpp>

#include "../../src/sim/scenario/include/bioquad/sim/schema_tables.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <type_traits>
#include <utility>

namespace {

using namespace bioquad;
using namespace bioquad::sim;

// ---------------------------------------------------------------------------------------------------
// Completeness: the number of members of an aggregate, counted at compile time (T{m1, .., mN} compiles
// and T{m1, .., mN+1} does not), against the rows of its table. A bool added in the padding after a Vec3
// changes no size, but it is one more member.
// ---------------------------------------------------------------------------------------------------
template <typename T> struct is_optional : std::false_type {};
template <typename T> struct is_optional<std::optional<T>> : std::true_type {};

struct AnyMember {
  // std::optional's converting constructor would make its conversion ambiguous: it takes that one instead.
  template <typename T, std::enable_if_t<!is_optional<T>::value, int> = 0> operator T() const;
};
template <typename T, std::size_t... I>
constexpr auto initializable(std::index_sequence<I...>) -> decltype(T{(void(I), AnyMember{})...}, true) {
  return true;
}
template <typename T> constexpr bool initializable(...) { return false; }
template <typename T, std::size_t N = 0> constexpr std::size_t member_count() {
  if constexpr (!initializable<T>(std::make_index_sequence<N + 1>{})) return N;
  else return member_count<T, N + 1>();
}
static_assert(member_count<AngleParams<double>>() == 2);
static_assert(member_count<ShuntingParams<double>>() == 3);

/// Counts a table's rows and the distinct members they name.
class RowCount {
 public:
  template <typename V> void number(const schema::Key&, V& x) { add(&x); }
  template <typename V> void vector(const schema::Key&, V& x) { add(&x); }
  void flag(const schema::Key&, bool& x) { add(&x); }
  template <typename C, std::size_t N> void choice(const schema::Key&, C& x, const schema::Named<C> (&)[N]) { add(&x); }
  void optional_number(const schema::Key&, std::optional<double>& x) { add(&x); }
  void seed(const schema::Key&, std::uint64_t& x) { add(&x); }
  void count(const schema::Key&, int& x) { add(&x); }
  template <typename T> void table(const schema::Key&, T& x) { add(&x); }
  template <typename T> void rows(const schema::Key&, std::vector<T>& x) { add(&x); }
  std::size_t visited = 0;
  std::set<const void*> members;

 private:
  void add(const void* p) {
    ++visited;
    members.insert(p);
  }
};

/// A table may declare members that have no key of their own (Schema<T>::derived_members, with the reason).
template <typename T, typename = void> struct derived_members : std::integral_constant<std::size_t, 0> {};
template <typename T>
struct derived_members<T, std::void_t<decltype(schema::Schema<T>::derived_members)>>
    : std::integral_constant<std::size_t, schema::Schema<T>::derived_members> {};

template <typename T> void expect_complete(const char* name) {
  T x{};
  RowCount count;
  schema::Schema<T>::fields(count, x);
  EXPECT_EQ(count.visited + derived_members<T>::value, member_count<T>())
      << name << ": a member has no row in its schema table (or one too many)";
  EXPECT_EQ(count.members.size(), count.visited) << name << ": two rows name the same member";
}

TEST(Schema, EveryMemberOfEveryParameterStructHasARow) {
  expect_complete<VehicleParams<double>>("VehicleParams");
  expect_complete<ShuntingParams<double>>("ShuntingParams");
  expect_complete<PositionParams<double>>("PositionParams");
  expect_complete<AngleParams<double>>("AngleParams");
  expect_complete<SlidingSurfaceParams<double>>("SlidingSurfaceParams");
  expect_complete<SmcGains<double>>("SmcGains");
  expect_complete<SatGains<double>>("SatGains");
  expect_complete<BsmcGains<double>>("BsmcGains");
  expect_complete<FbsmcGains<double>>("FbsmcGains");
  expect_complete<RateParams<double>>("RateParams");
  expect_complete<BioIntegralParams<double>>("BioIntegralParams");
  expect_complete<ThrustVectorLimits<double>>("ThrustVectorLimits");
  expect_complete<GeometricPositionParams<double>>("GeometricPositionParams");
  expect_complete<GeometricAttitudeParams<double>>("GeometricAttitudeParams");
  expect_complete<Px4PositionParams<double>>("Px4PositionParams");
  expect_complete<Px4AttitudeParams<double>>("Px4AttitudeParams");
  expect_complete<Px4RateParams<double>>("Px4RateParams");
  expect_complete<ControllerParams<double>>("ControllerParams");
  expect_complete<LoopRates>("LoopRates");
  expect_complete<PlantState<double>>("PlantState");
  expect_complete<SensorNoise>("SensorNoise");
  expect_complete<MotorLag>("MotorLag");
  expect_complete<SafetyLimits>("SafetyLimits");
  expect_complete<DisturbanceStep>("DisturbanceStep");
  expect_complete<DisturbanceSinusoid>("DisturbanceSinusoid");
  expect_complete<DisturbanceGust>("DisturbanceGust");
  expect_complete<Disturbance>("Disturbance");
  expect_complete<Disturbances>("Disturbances");
  expect_complete<Waypoint>("Waypoint");
  expect_complete<schema::WaypointsFile>("WaypointsFile");
  expect_complete<WindParams>("WindParams");
  expect_complete<AeroParams<double>>("AeroParams");
  expect_complete<ImuModelParams>("ImuModelParams");
  expect_complete<PositionSensorParams>("PositionSensorParams");
  expect_complete<AttitudeFilterParams<double>>("AttitudeFilterParams");
  expect_complete<TranslationFilterParams<double>>("TranslationFilterParams");
  expect_complete<EstimatorParams<double>>("EstimatorParams");
}

/// The references are classes with a virtual base (not aggregates): every member is a double or a Vec3,
/// which leave no padding, so the rows' sizes must add up to the object's beyond its base.
template <typename T> void expect_rows_fill(const char* name) {
  struct Size {
    std::size_t bytes = 0;
    void number(const schema::Key&, const double&) { bytes += sizeof(double); }
    void vector(const schema::Key&, const Vec3<double>&) { bytes += sizeof(Vec3<double>); }
  } size;
  const T x{};
  schema::Schema<T>::fields(size, x);
  EXPECT_EQ(size.bytes + sizeof(Reference<double>), sizeof(T)) << name;
}

TEST(Schema, EveryMemberOfEveryReferenceHasARow) {
  expect_rows_fill<Helix<double>>("Helix");
  expect_rows_fill<Hover<double>>("Hover");
  expect_rows_fill<Step>("Step");
}

TEST(Schema, TheCountCatchesABoolInPadding) {
  // GIVEN a struct whose bool sits in the padding after a Vec3 and a double (the size does not change)
  struct Before {
    Vec3<double> v;
    double x;
    bool flag;
  };
  struct After {
    Vec3<double> v;
    double x;
    bool flag;
    bool more;  // the field a table could miss
  };
  static_assert(sizeof(Before) == sizeof(After));
  // THEN the member count still sees it
  EXPECT_EQ(member_count<Before>(), 3u);
  EXPECT_EQ(member_count<After>(), 4u);
}

// ---------------------------------------------------------------------------------------------------
// Numeric keys (the contract other tools build on)
// ---------------------------------------------------------------------------------------------------
TEST(Schema, NumericKeysResolveWholeByElementAndInArrays) {
  Scenario s = *builtin_scenario("disturbed");
  const auto mass = numeric_key(s, "vehicle.mass_kg");
  ASSERT_TRUE(mass);
  EXPECT_EQ(mass->unit, "kg");
  EXPECT_EQ(mass->elements, 1u);
  EXPECT_EQ(mass->lo, 0);
  EXPECT_TRUE(mass->lo_open);
  const auto inertia = numeric_key(s, "vehicle.inertia_kgm2");
  ASSERT_TRUE(inertia);
  EXPECT_EQ(inertia->elements, 3u);
  EXPECT_EQ(numeric_key(s, "vehicle.inertia_kgm2[2]")->elements, 1u);
  EXPECT_FALSE(numeric_key(s, "vehicle.inertia_kgm2[3]"));
  double x = 0;
  ASSERT_TRUE(get_numeric(s, "vehicle.inertia_kgm2[2]", 0, x));
  EXPECT_EQ(x, 3.738e-4);
  ASSERT_TRUE(get_numeric(s, "vehicle.inertia_kgm2", 2, x));
  EXPECT_EQ(x, 3.738e-4);
  ASSERT_TRUE(get_numeric(s, "disturbance.force_W.steps[3].value[2]", 0, x));
  EXPECT_EQ(x, 0.6);
  EXPECT_FALSE(numeric_key(s, "disturbance.force_W.steps[4].t_s"));  // only 4 steps
  ASSERT_TRUE(set_numeric(s, "controller.rate.smc.k_s[1]", 0, 0.02));
  EXPECT_EQ(s.controller.rate.smc.k_s, Vec3<double>(0.01, 0.02, 0.01));
  ASSERT_TRUE(set_numeric(s, "controller.position.k_P", 2, 2.5));
  EXPECT_EQ(s.controller.position.k_P.z(), 2.5);
  ASSERT_TRUE(set_numeric(s, "duration_s", 0, 2));
  EXPECT_EQ(s.duration_s, 2);
  // non-numeric or unknown paths
  ScenarioError why;
  EXPECT_FALSE(numeric_key(s, "controller.position.mapping", &why));
  EXPECT_EQ(why.key, "controller.position.mapping");
  EXPECT_FALSE(numeric_key(s, "vehicle.mass"));
  EXPECT_FALSE(set_numeric(s, "vehicle.mass", 0, 1));
}

TEST(Schema, AbsentOptionalSectionsResolveAndSetCreatesThem) {
  Scenario s = *builtin_scenario("undisturbed");
  ASSERT_FALSE(s.noise);
  ASSERT_FALSE(s.motor);
  EXPECT_TRUE(numeric_key(s, "noise.position_m"));
  EXPECT_TRUE(numeric_key(s, "motor.time_constant_s"));
  ASSERT_TRUE(set_numeric(s, "noise.rate_radps[0]", 0, 0.01));
  ASSERT_TRUE(s.noise);
  EXPECT_EQ(s.noise->rate_radps, Vec3<double>(0.01, 0, 0));
  ASSERT_TRUE(set_numeric(s, "motor.time_constant_s", 0, 0.02));
  ASSERT_TRUE(s.motor);
  EXPECT_EQ(s.motor->initial_speed_radps, Vec4<double>::Constant(s.vehicle.hover_rotor_speed()));
  double x = 0;
  EXPECT_FALSE(get_numeric(s, "limits.saturation_max_s", 0, x));  // not set
  ASSERT_TRUE(set_numeric(s, "limits.saturation_max_s", 0, 1.2));
  EXPECT_EQ(s.limits.saturation_max_s, 1.2);
  EXPECT_FALSE(validate(s));
}

TEST(Schema, SetNumericsIsSetNumericOneByOne) {
  // GIVEN settings that create [noise] and [motor] after the plant's mass changed (a new [motor] starts
  // its rotors at the hover speed of the plant as it is then), a limit, a vector element and a gust
  // WHEN set at once and one by one THEN the scenarios are the same file.
  Scenario a = *builtin_scenario("disturbed");
  a.disturbance.force_W.gusts.push_back({});
  Scenario b = a;
  const std::vector<NumericSetting> settings = {{"vehicle.mass_kg", 0, 0.25},
                                                {"noise.position_m", 1, 0.002},
                                                {"noise.rate_radps[2]", 0, 0.01},
                                                {"motor.time_constant_s", 0, 0.03},
                                                {"vehicle.inertia_kgm2", 2, 4e-4},
                                                {"limits.tilt_max_rad", 0, 1.2},
                                                {"disturbance.force_W.gusts[0].peak", 1, 0.5},
                                                {"motor.time_constant_s", 0, 0.02}};
  EXPECT_EQ(set_numerics(a, settings), settings.size());
  for (const NumericSetting& k : settings) ASSERT_TRUE(set_numeric(b, k.path, k.element, k.value)) << k.path;
  ASSERT_TRUE(a.motor);
  EXPECT_EQ(a.motor->initial_speed_radps, Vec4<double>::Constant(a.vehicle.hover_rotor_speed()));
  EXPECT_EQ(scenario_toml(a), scenario_toml(b));
  EXPECT_EQ(a.disturbance.force_W.gusts[0].peak.y(), 0.5);
  // an unknown key stops it there
  EXPECT_EQ(set_numerics(a, {{"vehicle.mass_kg", 0, 0.3}, {"vehicle.mass", 0, 1}, {"duration_s", 0, 3}}), 1u);
  EXPECT_EQ(a.vehicle.mass_kg, 0.3);
  EXPECT_NE(a.duration_s, 3);
}

TEST(Schema, WaypointsAreRebuiltWhenSet) {
  std::string error;
  const auto loaded = parse_scenario(
      "schema_version = 2\nduration_s = 4\n[reference]\nkind = \"waypoints\"\n"
      "waypoints = [ { t_s = 0, p_W = [0, 0, 0] }, { t_s = 2, p_W = [1, 0, 0] } ]\n",
      "w.toml", "w", error);
  ASSERT_TRUE(loaded) << error;
  Scenario s = loaded->scenario;
  ASSERT_TRUE(set_numeric(s, "reference.waypoints[1].p_W[0]", 0, 3));
  EXPECT_EQ(as_reference(s.reference).sample(3).p_W, Vec3<double>(3, 0, 0));
}

TEST(Schema, RangesAreTheOnesValidateEnforces) {
  // GIVEN every numeric key of a scenario WHEN one element is set just outside its range THEN validate()
  // names that key.
  const Scenario base = *builtin_scenario("disturbed");
  // The sensors and the estimator's gains are read (and validated) only with an estimator.
  Scenario estimated = base;
  estimated.estimator = EstimatorKind::complementary;
  const auto starts = [](const std::string& path, const char* prefix) { return path.rfind(prefix, 0) == 0; };
  for (const KeyInfo& k : numeric_keys(base)) {
    if (k.path.compare(0, 6, "noise.") == 0 || k.path.compare(0, 6, "motor.") == 0) continue;  // absent here
    if (k.path.compare(0, 7, "limits.") == 0 || k.path == "noise.seed") continue;              // unset
    // a seed takes every value set_numeric can give it
    if (k.path.size() > 5 && k.path.compare(k.path.size() - 5, 5, ".seed") == 0) continue;
    const bool sensors =
        starts(k.path, "imu.") || starts(k.path, "position_sensor.") || starts(k.path, "estimator_gains.");
    for (const double bad :
         {std::isfinite(k.lo) ? k.lo - (k.lo_open ? 0 : 1e-3 * (1 + std::abs(k.lo))) : -1e300 * 1e10,
          std::isfinite(k.hi) ? k.hi + (k.hi_open ? 0 : 1e-3 * (1 + std::abs(k.hi))) : 1e300 * 1e10}) {
      Scenario s = sensors ? estimated : base;
      ASSERT_TRUE(set_numeric(s, k.path, 0, bad)) << k.path;
      const auto problem = validate(s);
      ASSERT_TRUE(problem) << k.path << " = " << bad;
      EXPECT_EQ(problem->key, k.path) << problem->what();
    }
  }
}

TEST(Schema, NumericKeysListsEveryKeyOnce) {
  const auto keys = numeric_keys(*builtin_scenario("disturbed"));
  std::set<std::string> paths;
  for (const auto& k : keys) EXPECT_TRUE(paths.insert(k.path).second) << k.path;
  for (const char* p : {"duration_s", "integrator.rtol", "controller.model.mass_kg", "controller.rate.fbsmc.filter.B",
                        "controller.rate.surface.k_e", "reference.z0_m", "noise.position_m", "limits.tilt_max_rad"})
    EXPECT_EQ(paths.count(p), 1u) << p;
}

// ---------------------------------------------------------------------------------------------------
// The complete scenario file
// ---------------------------------------------------------------------------------------------------
TEST(Schema, ADumpReadsBackAsTheScenarioItWasWrittenFrom) {
  for (const auto name : scenario_names()) {
    const Scenario s = *builtin_scenario(name);
    std::string error;
    const auto back = parse_scenario(*builtin_scenario_text(name), "dump.toml", "other", error);
    ASSERT_TRUE(back) << error;
    const Scenario& t = back->scenario;
    EXPECT_EQ(t.name, s.name);
    for (const KeyInfo& k : numeric_keys(s))
      for (std::size_t i = 0; i < k.elements; ++i) {
        double a = 0, b = 0;
        const bool has_a = get_numeric(s, k.path, i, a), has_b = get_numeric(t, k.path, i, b);
        ASSERT_EQ(has_a, has_b) << k.path;
        EXPECT_EQ(a, b) << k.path << "[" << i << "]";
      }
    EXPECT_EQ(controller_name(t.kind), controller_name(s.kind));
    EXPECT_EQ(t.method, s.method);
    EXPECT_EQ(t.controller.position.mapping, s.controller.position.mapping);
    EXPECT_EQ(t.controller.angle.command_rate_feedforward, s.controller.angle.command_rate_feedforward);
    EXPECT_EQ(t.disturbance.force_W.steps.size(), s.disturbance.force_W.steps.size());
  }
}

// ---------------------------------------------------------------------------------------------------
// The laws beside [P]'s and the loops at their own rates
// ---------------------------------------------------------------------------------------------------
std::optional<LoadedScenario> parse(const std::string& body, std::string& error) {
  return parse_scenario("schema_version = 2\nduration_s = 1\n[reference]\nkind = \"hover\"\np_W = [0, 0, 0]\n" + body,
                        "t.toml", "t", error);
}

TEST(Schema, TheGainsOfEveryLawAreKeys) {
  std::string error;
  const auto loaded = parse(
      "[controller]\nname = \"px4\"\n[controller.px4_rate]\nk_p = [0.1, 0.2, 0.3]\n"
      "[controller.px4_position.limits]\nmax_tilt_rad = 0.5\n"
      "[controller.geometric_attitude]\ncommand_accel_feedforward = false\n"
      "[controller.bio_integral]\nobserver_rate_radps = [20, 20, 10]\n",
      error);
  ASSERT_TRUE(loaded) << error;
  const ControllerParams<double>& c = loaded->scenario.controller;
  EXPECT_EQ(c.px4_rate.k_p, Vec3<double>(0.1, 0.2, 0.3));
  EXPECT_EQ(c.px4_position.limits.max_tilt_rad, 0.5);
  EXPECT_FALSE(c.geometric_attitude.command_accel_feedforward);
  EXPECT_EQ(c.bio_integral.observer_rate_radps, Vec3<double>(20, 20, 10));
  EXPECT_EQ(numeric_key(loaded->scenario, "controller.px4_attitude.yaw_weight")->hi, 1);
  // a bound of the table is validate()'s
  ASSERT_FALSE(parse("[controller.px4_attitude]\nyaw_weight = 1.5\n", error));
  EXPECT_NE(error.find("controller.px4_attitude.yaw_weight"), std::string::npos) << error;
  ASSERT_FALSE(parse("[controller.geometric_position]\nk_y = [1, 1, 1]\n", error));
  EXPECT_NE(error.find("unknown key"), std::string::npos) << error;
}

TEST(Schema, LoopRatesAreRatesThatDivideTheControlRate) {
  std::string error;
  // GIVEN the position loop at 1 kHz and the attitude loop at 2 kHz of a 10 kHz control rate
  const auto loaded = parse("[controller]\nposition_rate_hz = 1000\nattitude_rate_hz = 2000\n", error);
  ASSERT_TRUE(loaded) << error;
  Scenario s = loaded->scenario;
  ASSERT_EQ(s.control_rate_hz, 10000);
  EXPECT_EQ(controller_params(s).loops.position, 10u);
  EXPECT_EQ(controller_params(s).loops.attitude, 5u);
  // WHEN the control rate changes (as --rate does) THEN each loop keeps its rate
  s.control_rate_hz = 4000;
  EXPECT_FALSE(validate(s));
  EXPECT_EQ(controller_params(s).loops.position, 4u);
  EXPECT_EQ(controller_params(s).loops.attitude, 2u);
  // a rate that does not divide the control rate, or exceeds it, is refused by its key
  s.control_rate_hz = 3000;
  ASSERT_TRUE(validate(s));
  EXPECT_EQ(validate(s)->key, "controller.attitude_rate_hz");
  s.control_rate_hz = 1000;  // position 1000 Hz: every step; attitude 2000 Hz: faster than the control rate
  EXPECT_EQ(validate(s)->key, "controller.attitude_rate_hz");
  EXPECT_NE(validate(s)->message.find("exceeds the control rate"), std::string::npos);
  // absent: every loop at the control rate
  const auto plain = parse("", error);
  ASSERT_TRUE(plain) << error;
  EXPECT_EQ(controller_params(plain->scenario).loops.position, 1u);
  EXPECT_EQ(controller_params(plain->scenario).loops.attitude, 1u);
  // and a numeric key a campaign may set
  Scenario t = plain->scenario;
  ASSERT_TRUE(set_numeric(t, "controller.position_rate_hz", 0, 500));
  EXPECT_EQ(controller_params(t).loops.position, 20u);
  const auto dumped = parse_scenario(scenario_toml(t), "dump.toml", "t", error);
  ASSERT_TRUE(dumped) << error;
  EXPECT_EQ(dumped->scenario.loop_rates.position_rate_hz, 500);
  EXPECT_FALSE(dumped->scenario.loop_rates.attitude_rate_hz);
}

// ---------------------------------------------------------------------------------------------------
// The scenario's sections (schema::scenario_sections): every consumer walks the one list
// ---------------------------------------------------------------------------------------------------
namespace sections {

/// The sections in the order of the table, and the members of Scenario they cover.
struct Collect {
  std::vector<schema::Section> list;
  std::set<const void*> members;
  template <typename F> void section(const schema::Section& s, schema::ScenarioKeys<F, Scenario> k) {
    list.push_back(s);
    RowCount count;
    F::fields(count, k.s);
    members.insert(count.members.begin(), count.members.end());
  }
  void section(const schema::Section& s, schema::ControllerSection<Scenario> c) {
    list.push_back(s);
    // [controller]: the pair's name (kind, or an external controller's), the loops' rates and the tables
    for (const void* p : {(const void*)&c.s.kind, (const void*)&c.s.external_controller, (const void*)&c.s.loop_rates,
                          (const void*)&c.s.controller})
      members.insert(p);
  }
  template <typename T> void section(const schema::Section& s, schema::OptionalSection<T> o) {
    list.push_back(s);
    members.insert(&o.member);
  }
  template <typename T> void section(const schema::Section& s, T& x) {
    list.push_back(s);
    members.insert(&x);
  }
};

std::vector<schema::Section> of(Scenario& s) {
  Collect c;
  schema::scenario_sections(c, s);
  return c.list;
}

/// The top-level keys and tables of the table, in its order (the sections at the top level by their keys).
struct Names {
  std::vector<std::string> out;
  void add(const schema::Key& k) { out.emplace_back(k.name); }
  void number(const schema::Key& k, double&) { add(k); }
  void count(const schema::Key& k, int&) { add(k); }
  template <typename C, std::size_t N> void choice(const schema::Key& k, C&, const schema::Named<C> (&)[N]) { add(k); }
  template <typename F> void section(const schema::Section& sec, schema::ScenarioKeys<F, Scenario> k) {
    if (*sec.key == '\0') F::fields(*this, k.s);
    else out.emplace_back(sec.key);
  }
  template <typename M> void section(const schema::Section& sec, M&&) { out.emplace_back(sec.key); }
};
std::vector<std::string> top_level_names(Scenario& s) {
  Names names;
  schema::scenario_sections(names, s);
  return names.out;
}

}  // namespace sections

TEST(Sections, EveryMemberOfScenarioIsInOneSection) {
  Scenario s = default_scenario("s");
  sections::Collect c;
  schema::scenario_sections(c, s);
  const std::size_t file_keys = 2;  // name and description: the file's own, no section's
  EXPECT_EQ(c.members.size() + file_keys, member_count<Scenario>())
      << "a member of Scenario is in no section of schema::scenario_sections (or in two)";
  std::set<std::string> keys;
  for (const schema::Section& sec : c.list)
    if (*sec.key != '\0') {
      EXPECT_TRUE(keys.insert(sec.key).second) << sec.key << " is two sections";
    }
}

TEST(Sections, TheLoaderKnowsExactlyTheTablesSections) {
  // GIVEN a file with a key no section has WHEN it is read THEN the message lists the top level's keys:
  // the file's own, then every section's (a table by its name, the top-level sections by their keys).
  Scenario d = default_scenario("d");
  std::string expected = "schema_version, name, description";
  for (const std::string& n : sections::top_level_names(d)) expected += ", " + n;
  std::string error;
  EXPECT_FALSE(parse("[sensors]\nx = 1\n", error));
  EXPECT_NE(error.find("unknown key (the top level knows: " + expected + ")"), std::string::npos) << error;
}

TEST(Sections, ValidationNamesEachSectionsKey) {
  // GIVEN a valid scenario WHEN the first numeric key of one section is NaN THEN validate() refuses it by
  // a key of that section (so no section is left out of validation).
  Scenario base = default_scenario("v");
  base.duration_s = 1;
  for (const schema::Section& sec : sections::of(base)) {
    Scenario s = base;
    if (sec.read_by == schema::ReadBy::estimator) s.estimator = EstimatorKind::complementary;
    ASSERT_FALSE(validate(s)) << sec.key;
    const std::string prefix = sec.prefix();
    std::optional<KeyInfo> target;
    for (const KeyInfo& k : numeric_keys(s))
      if (!target && !k.whole && k.path.rfind(prefix, 0) == 0 &&
          (prefix.empty() ? k.path.find('.') == std::string::npos : true))
        target = k;
    if (!target) continue;  // a section without a real-valued key (preset, estimator)
    ASSERT_TRUE(set_numeric(s, target->path, 0, std::nan(""))) << target->path;
    const std::optional<ScenarioError> e = validate(s);
    ASSERT_TRUE(e) << target->path << " = NaN was accepted";
    EXPECT_EQ(e->key.rfind(prefix.empty() ? std::string(target->path) : prefix, 0), 0u)
        << "NaN in " << target->path << " reported as " << e->key << ": " << e->message;
  }
}

/// The CSV metadata of s, its lines without "# ".
std::vector<std::string> metadata_lines(const Scenario& s) {
  std::FILE* f = std::tmpfile();
  {
    BufferedWriter out(fileno(f));
    write_metadata(out, s);
    out.flush();
  }
  std::rewind(f);
  std::vector<std::string> lines;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, f) != nullptr) {
    std::string line(buffer);
    if (!line.empty() && line.back() == '\n') line.pop_back();
    lines.push_back(line.substr(2));
  }
  std::fclose(f);
  return lines;
}

TEST(Sections, TheCsvMetadataHoldsEverySectionTheRunReads) {
  // GIVEN a file setting a key of every section, once on the truth with noise and once on the estimator
  // WHEN its metadata is written THEN each section the run reads is there, and each numeric key of a
  // table written under its own path holds the value the loader read.
  for (const bool estimator : {false, true}) {
    std::string error;
    const auto loaded = parse_scenario(std::string("schema_version = 2\nduration_s = 1\n") +
                                           (estimator ? "estimator = \"complementary\"\n" : "") +
                                           "[reference]\nkind = \"hover\"\np_W = [0, 0, 0]\n[vehicle]\nmass_kg = "
                                           "0.3\n[initial_state]\np_W = [0, 0, 0.5]\n"
                                           "[limits]\naltitude_max_m = 100\n[motor]\ntime_constant_s = 0.02\n"
                                           "[wind]\nmean_W = [1, 0, 0]\n[drag]\nbody_drag_kgpm = 0.01\n" +
                                           (estimator ? "[imu]\nlatency_s = 0.001\n" : "[noise]\nseed = 3\n"),
                                       "t.toml", "t", error);
    ASSERT_TRUE(loaded) << error;
    const Scenario& s = loaded->scenario;
    const std::vector<std::string> lines = metadata_lines(s);
    const auto line_of = [&](const std::string& path) -> const std::string* {
      for (const std::string& l : lines)
        if (l.rfind(path + "=", 0) == 0) return &l;
      return nullptr;
    };
    Scenario copy = s;
    for (const schema::Section& sec : sections::of(copy)) {
      if (sec.metadata_rank < 0 || (sec.read_by == schema::ReadBy::estimator && !estimator) || *sec.key == '\0')
        continue;
      bool found = false;
      for (const std::string& l : lines)
        found = found || l.rfind(sec.prefix(), 0) == 0 || l.rfind(std::string(sec.key) + "=", 0) == 0;
      EXPECT_TRUE(found) << "[" << sec.key << "] is not in the CSV metadata";
    }
    for (const KeyInfo& k : numeric_keys(s)) {
      const std::string section = k.path.substr(0, k.path.find('.'));
      if (section == k.path || section == "integrator" || section == "controller" || section == "reference" ||
          section == "disturbance" || (section == "noise" && !s.noise) ||
          (estimator == false && (section == "imu" || section == "position_sensor" || section == "estimator_gains")))
        continue;
      const std::string* line = line_of(k.path);
      ASSERT_NE(line, nullptr) << k.path << " is not in the CSV metadata";
      const char* p = line->c_str() + k.path.size() + 1;
      for (std::size_t i = 0; i < k.elements; ++i) {
        double expected = 0;
        if (!get_numeric(s, k.path, i, expected)) {
          EXPECT_EQ(std::string(p), "none") << k.path;
          break;
        }
        char* end = nullptr;
        EXPECT_EQ(std::strtod(p, &end), expected) << k.path << "[" << i << "]";
        p = end;
      }
    }
  }
}

TEST(Sections, TheCsvMetadataHoldsTheTablesOfThePairItFliesOnly) {
  // GIVEN a pair WHEN its run's metadata is written THEN the tables of [controller] beyond [P]'s are those
  // of its two laws (listed here by hand from docs/controllers.md, not from the schema).
  const std::vector<std::pair<const char*, std::set<std::string>>> expected = {
      {"bb-bsmc", {}},
      {"bbi-sat", {"bio_integral"}},
      {"lee", {"geometric_position", "geometric_attitude"}},
      {"bb-lee", {"geometric_attitude"}},
      {"px4", {"px4_position", "px4_attitude", "px4_rate"}},
      {"px4-indi", {"px4_position", "indi"}},
      {"lee-indi", {"geometric_position", "indi"}},
  };
  const std::set<std::string> beyond = {
      "bio_integral", "geometric_position", "geometric_attitude", "px4_position", "px4_attitude", "px4_rate", "indi"};
  for (const auto& [pair, tables] : expected) {
    Scenario s = default_scenario("p");
    s.duration_s = 1;
    ASSERT_FALSE(set_controller_by_name(s, pair)) << pair;
    std::set<std::string> written;
    for (const std::string& line : metadata_lines(s))
      for (const std::string& t : beyond)
        if (line.rfind("controller." + t + ".", 0) == 0) written.insert(t);
    EXPECT_EQ(written, tables) << pair;
  }
}

TEST(Sections, TheDocsNeedATableOfEverySection) {
  // GIVEN docs with every section's table WHEN one section's marker is gone THEN the regeneration names it.
  std::string doc;
  Scenario d = default_scenario("d");
  for (const schema::Section& sec : sections::of(d)) {
    const std::string name = *sec.key == '\0'                      ? "top"
                             : std::string(sec.key) == "reference" ? "reference.helix"
                                                                   : sec.key;
    if (doc.find("<!-- schema:" + name + " -->") == std::string::npos)
      doc += "<!-- schema:" + name + " -->\n<!-- /schema -->\n";
  }
  std::string error;
  ASSERT_TRUE(regenerate_key_tables(doc, &error)) << error;
  const std::string cut = "<!-- schema:imu -->\n<!-- /schema -->\n";
  const std::string without = doc.substr(0, doc.find(cut)) + doc.substr(doc.find(cut) + cut.size());
  EXPECT_FALSE(regenerate_key_tables(without, &error));
  EXPECT_NE(error.find("'imu'"), std::string::npos) << error;
}

TEST(Sections, TheMotorStartsAtTheHoverSpeedOfThePlantItFlies) {
  // GIVEN [motor] without initial speeds on a heavier plant THEN the loader, the numeric keys and a
  // [motor] created by a set all start the rotors at that plant's hover speed, sqrt(m g / 4 b).
  std::string error;
  const auto loaded = parse("[vehicle]\nmass_kg = 0.3\n[motor]\ntime_constant_s = 0.02\n", error);
  ASSERT_TRUE(loaded) << error;
  const VehicleParams<double>& v = loaded->scenario.vehicle;
  const double hover = std::sqrt(v.mass_kg * v.gravity_mps2 / (4 * v.thrust_coeff));
  EXPECT_NEAR(loaded->scenario.motor->initial_speed_radps[2], hover, 1e-12 * hover);
  Scenario s = loaded->scenario;
  s.motor.reset();
  double speed = 0;
  ASSERT_TRUE(get_numeric(s, "motor.initial_speed_radps", 1, speed));
  EXPECT_NEAR(speed, hover, 1e-12 * hover);
  ASSERT_TRUE(set_numeric(s, "motor.time_constant_s", 0, 0.05));
  EXPECT_NEAR(s.motor->initial_speed_radps[0], hover, 1e-12 * hover);
}

}  // namespace
