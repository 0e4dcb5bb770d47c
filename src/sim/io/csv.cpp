#include <bioquad/sim/csv.hpp>

#include <bioquad/sim/escape.hpp>
#include <bioquad/sim/external_controller.hpp>

#include <bioquad/sim/schema_tables.hpp>

#include <array>
#include <string>

namespace bioquad::sim {
namespace {

// ---------------------------------------------------------------------------------------------------
// Columns: names and values from one table, so the header and the rows cannot disagree.
// ---------------------------------------------------------------------------------------------------
struct ColumnGroup {
  std::array<const char*, 4> names;  ///< unused trailing entries are nullptr
  void (*values)(const Sample&, double* out);
};

template <typename Derived> void copy(const Eigen::MatrixBase<Derived>& v, double* out) {
  for (Eigen::Index i = 0; i < v.size(); ++i) out[i] = v[i];
}

const ColumnGroup columns[] = {
    {{"t"}, [](const Sample& s, double* o) { o[0] = s.t_s; }},
    {{"x_d", "y_d", "z_d"}, [](const Sample& s, double* o) { copy(s.reference.p_W, o); }},
    {{"x", "y", "z"}, [](const Sample& s, double* o) { copy(s.state.p_W, o); }},
    {{"vx", "vy", "vz"}, [](const Sample& s, double* o) { copy(s.state.v_W, o); }},
    {{"phi", "theta", "psi"}, [](const Sample& s, double* o) { copy(s.state.euler, o); }},
    {{"p", "q", "r"}, [](const Sample& s, double* o) { copy(s.state.w_B, o); }},
    {{"vx_c", "vy_c", "vz_c"}, [](const Sample& s, double* o) { copy(s.control.position.v_c_W, o); }},
    {{"ax_c", "ay_c", "az_c"}, [](const Sample& s, double* o) { copy(s.control.position.a_c_W, o); }},
    {{"phi_c", "theta_c", "psi_c"}, [](const Sample& s, double* o) { copy(s.control.position.target.euler_c, o); }},
    {{"p_c", "q_c", "r_c"}, [](const Sample& s, double* o) { copy(s.control.rate.w_c_B, o); }},
    {{"thrust"}, [](const Sample& s, double* o) { o[0] = s.control.command.thrust_N; }},
    {{"tau_x", "tau_y", "tau_z"}, [](const Sample& s, double* o) { copy(s.control.command.tau_B, o); }},
    {{"w1_c", "w2_c", "w3_c", "w4_c"}, [](const Sample& s, double* o) { copy(s.control.mixer.rotor_speed_radps, o); }},
    {{"dv_x", "dv_y", "dv_z"}, [](const Sample& s, double* o) { copy(s.dv_W, o); }},
    {{"E_px", "E_py", "E_pz"}, [](const Sample& s, double* o) { copy(s.control.position.E_P, o); }},
    {{"E_vx", "E_vy", "E_vz"}, [](const Sample& s, double* o) { copy(s.control.position.E_V, o); }},
    {{"E_sx", "E_sy", "E_sz"}, [](const Sample& s, double* o) { copy(s.control.rate.E_S, o); }},
    {{"S_x", "S_y", "S_z"}, [](const Sample& s, double* o) { copy(s.control.rate.S, o); }},
    {{"dtau_x", "dtau_y", "dtau_z"}, [](const Sample& s, double* o) { copy(s.dtau_B, o); }},
    {{"w1", "w2", "w3", "w4"}, [](const Sample& s, double* o) { copy(s.rotor_speed_radps, o); }},
    {{"wind_x", "wind_y", "wind_z"}, [](const Sample& s, double* o) { copy(s.wind_W, o); }},
    {{"x_e", "y_e", "z_e"}, [](const Sample& s, double* o) { copy(s.measured.p_W, o); }},
    {{"vx_e", "vy_e", "vz_e"}, [](const Sample& s, double* o) { copy(s.measured.v_W, o); }},
    {{"phi_e", "theta_e", "psi_e"}, [](const Sample& s, double* o) { copy(s.measured.euler, o); }},
    {{"p_e", "q_e", "r_e"}, [](const Sample& s, double* o) { copy(s.measured.w_B, o); }},
};

std::vector<std::string> column_names() {
  std::vector<std::string> names;
  for (const ColumnGroup& group : columns)
    for (const char* name : group.names)
      if (name != nullptr) names.emplace_back(name);
  return names;
}

void write_header(BufferedWriter& out) {
  const char* separator = "";
  for (const ColumnGroup& group : columns) {
    for (const char* name : group.names) {
      if (name == nullptr) break;
      out.put(separator).put(name);
      separator = ",";
    }
  }
  out.put('\n');
}

void write_row(BufferedWriter& out, const Sample& s) {
  const char* separator = "";
  for (const ColumnGroup& group : columns) {
    double values[4];
    group.values(s, values);
    for (std::size_t i = 0; i < group.names.size() && group.names[i] != nullptr; ++i) {
      out.put(separator).put(values[i]);
      separator = ",";
    }
  }
  out.put('\n');
}

// ---------------------------------------------------------------------------------------------------
// Metadata: every parameter from the schema's tables (schema_tables.hpp), under its key path.
// ---------------------------------------------------------------------------------------------------
class Metadata {
 public:
  explicit Metadata(BufferedWriter& out) : out_(out) {}

  template <typename Value> void operator()(std::string_view prefix, std::string_view key, const Value& v) {
    out_.put("# ").put(prefix).put(key).put('=');
    value(v);
    out_.put('\n');
  }

 private:
  void value(double x) { out_.put(x); }
  void value(std::uint64_t n) { out_.put(std::string_view(std::to_string(n))); }
  void value(bool b) { out_.put(b ? "true" : "false"); }
  // Every text value goes through metadata_value: a name holding a newline cannot start a row.
  void value(std::string_view s) { out_.put(std::string_view(metadata_value(s))); }
  void value(const char* s) { value(std::string_view(s)); }
  void value(const std::string& s) { value(std::string_view(s)); }
  template <typename Derived> void value(const Eigen::MatrixBase<Derived>& v) {
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      if (i > 0) out_.put(' ');
      out_.put(double(v[i]));
    }
  }
  BufferedWriter& out_;
};

/// Writes one schema table: `# prefix.key=value` per key (Key::output_name()), sub-tables and rows under
/// their paths. With a pair given, only the tables of [controller] that the pair reads (Key::read_by).
class MetadataFields {
 public:
  MetadataFields(Metadata& m, std::string prefix, std::optional<ControllerKind> pair = std::nullopt)
      : m_(m), prefix_(std::move(prefix)), pair_(pair) {}
  void number(const schema::Key& k, double x) { m_(prefix_, k.output_name(), x); }
  template <int N> void vector(const schema::Key& k, const Eigen::Matrix<double, N, 1>& v) {
    m_(prefix_, k.output_name(), v);
  }
  void flag(const schema::Key& k, bool b) { m_(prefix_, k.output_name(), b); }
  void seed(const schema::Key& k, std::uint64_t n) { m_(prefix_, k.output_name(), n); }
  void count(const schema::Key& k, int n) { m_(prefix_, k.output_name(), std::uint64_t(n)); }
  template <typename Choice, std::size_t N>
  void choice(const schema::Key& k, Choice x, const schema::Named<Choice> (&names)[N]) {
    for (const auto& n : names)
      if (n.value == x) m_(prefix_, k.output_name(), n.name);
  }
  void optional_number(const schema::Key& k, const std::optional<double>& x) {
    if (x) m_(prefix_, k.output_name(), *x);
    else m_(prefix_, k.output_name(), "none");
  }
  template <typename T> void table(const schema::Key& k, const T& sub) {
    if (pair_ && !k.read_by_pair(*pair_)) return;
    MetadataFields child(m_, prefix_ + k.name + ".");
    schema::Schema<T>::fields(child, sub);
  }
  template <typename T> void rows(const schema::Key& k, const std::vector<T>& list) {
    for (std::size_t i = 0; i < list.size(); ++i) {
      MetadataFields child(m_, prefix_ + k.name + "[" + std::to_string(i) + "].");
      schema::Schema<T>::fields(child, list[i]);
    }
  }

 private:
  Metadata& m_;
  std::string prefix_;
  std::optional<ControllerKind> pair_;
};

template <typename T> void write_table(Metadata& m, const std::string& prefix, const T& x) {
  MetadataFields f(m, prefix);
  schema::Schema<T>::fields(f, x);
}

/// Writes the sections (schema::scenario_sections) of one metadata rank (Section::metadata_rank): the
/// metadata keeps the order its files have always had, which is not the order of a scenario file.
class MetadataSections {
 public:
  MetadataSections(Metadata& m, int rank, const Scenario& s) : m_(m), rank_(rank), s_(s) {}
  bool later = false;  ///< a section of a higher rank exists

  // Keys of Scenario itself are written at the metadata's top level, the integrator's too (by their
  // output names: `integrator` is the method), substeps for rk4 only (the one method that reads it).
  template <typename Fields> void section(const schema::Section& sec, schema::ScenarioKeys<Fields, const Scenario> k) {
    if (!mine(sec)) return;
    MetadataFields top(m_, "");
    if constexpr (std::is_same_v<Fields, schema::IntegratorKeys>) Fields::fields(top, k.s, k.s.method == Method::rk4);
    else Fields::fields(top, k.s);
  }
  void section(const schema::Section& sec, schema::ControllerSection<const Scenario> c) {
    if (!mine(sec)) return;
    if (c.s.loop_rates.position_rate_hz || c.s.loop_rates.attitude_rate_hz)  // absent: CSVs as before the keys existed
      write_table(m_, sec.prefix(), c.s.loop_rates);
    MetadataFields controller(m_, sec.prefix(), c.s.kind);  // the tables the pair reads only
    schema::Schema<ControllerParams<double>>::fields(controller, c.s.controller);
  }
  void section(const schema::Section& sec, const ReferenceVariant& r) {
    if (!mine(sec)) return;
    schema::with_reference(r, [&](const char* kind, const auto& table) {
      m_(sec.key, "", kind);
      write_table(m_, sec.prefix(), table);
    });
  }
  /// Each disturbance term as one line (Disturbance::describe()).
  void section(const schema::Section& sec, const Disturbances& d) {
    if (!mine(sec)) return;
    Describe terms{m_, sec.prefix()};
    schema::Schema<Disturbances>::fields(terms, d);
  }
  template <typename T> void section(const schema::Section& sec, schema::OptionalSection<const T> o) {
    if (!mine(sec)) return;
    if (o.member) write_table(m_, sec.prefix(), *o.member);
    else m_(sec.key, "", "none");
  }
  template <typename T> void section(const schema::Section& sec, const T& x) {
    if (!mine(sec)) return;
    if (schema::section_off(x)) m_(sec.key, "", "none");
    else write_table(m_, sec.prefix(), x);
  }

 private:
  struct Describe {
    Metadata& m;
    std::string prefix;
    void table(const schema::Key& k, const Disturbance& d) { m("", prefix + k.name, d.describe()); }
  };
  bool mine(const schema::Section& sec) {
    later = later || sec.metadata_rank > rank_;
    return sec.metadata_rank == rank_ &&
           (sec.read_by == schema::ReadBy::every_run || s_.estimator != EstimatorKind::truth);
  }
  Metadata& m_;
  int rank_;
  const Scenario& s_;
};

}  // namespace

const std::vector<std::string>& csv_columns() {
  static const std::vector<std::string> names = column_names();
  return names;
}

void csv_values(const Sample& sample, double* out) {
  for (const ColumnGroup& group : columns) {
    double values[4];
    group.values(sample, values);
    for (std::size_t i = 0; i < group.names.size() && group.names[i] != nullptr; ++i) *out++ = values[i];
  }
}

void write_metadata(BufferedWriter& out, const Scenario& s) {
  Metadata m(out);
  m("", "bioquad_version", BIOQUAD_VERSION_STRING);
  m("", "scenario", s.name);
  m("", "controller", scenario_controller_name(s));
  for (int rank = 0;; ++rank) {
    MetadataSections sections(m, rank, s);
    schema::scenario_sections(sections, s);
    if (!sections.later) break;
  }
}

CsvWriter::CsvWriter(BufferedWriter& out, const Scenario& s) : out_(out), decimation_(log_decimation(s)) {
  write_metadata(out_, s);
  write_header(out_);
}

bool CsvWriter::on_sample(const Sample& sample) {
  if (sample.k % decimation_ == 0) write_row(out_, sample);
  return out_.ok();
}

bool CsvWriter::finish(const RunResult& result) {
  out_.put("# end=").put(status_name(result.status)).put(" t=").put(result.t_end_s);
  if (result.status == RunStatus::fault)
    out_.put(" cause=")
        .put(fault_name(result.cause))
        .put(" reason=")
        .put(std::string_view(metadata_value(result.fault)));
  out_.put('\n');
  return out_.flush();
}

}  // namespace bioquad::sim
