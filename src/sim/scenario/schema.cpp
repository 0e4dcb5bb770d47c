// Numeric key paths, the generated key tables of docs/scenarios.md and the complete scenario file of
// --dump-scenario: three more walks over the schema's tables (schema_tables.hpp).
#include <bioquad/sim/schema.hpp>
#include <bioquad/sim/external_controller.hpp>
#include <bioquad/sim/scenario_file.hpp>
#include <bioquad/sim/text.hpp>

#include <bioquad/sim/schema_tables.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>

namespace bioquad::sim {
namespace {

using schema::Bounds;
using schema::Key;
using schema::Schema;
using schema::WaypointsFile;

// ---------------------------------------------------------------------------------------------------
// Numeric keys
// ---------------------------------------------------------------------------------------------------
struct Entry {
  std::string path;
  Key key;
  double* data = nullptr;  ///< the elements, or nullptr for a limit or the seed
  std::size_t elements = 1;
  std::optional<double>* limit = nullptr;
  std::uint64_t* seed = nullptr;
  int* count = nullptr;  ///< a whole number (integrator.substeps)
};

/// 2^53: the largest seed a double holds exactly.
constexpr double max_exact_seed = 9007199254740992.0;

class Collect {
 public:
  Collect(std::vector<Entry>& out, std::string prefix) : out_(out), prefix_(std::move(prefix)) {}
  void number(const Key& k, double& x) { out_.push_back({prefix_ + k.name, k, &x, 1, nullptr, nullptr}); }
  template <int N> void vector(const Key& k, Eigen::Matrix<double, N, 1>& x) {
    out_.push_back({prefix_ + k.name, k, x.data(), std::size_t(N), nullptr, nullptr});
  }
  void flag(const Key&, bool&) {}
  template <typename Choice, std::size_t N> void choice(const Key&, Choice&, const schema::Named<Choice> (&)[N]) {}
  void optional_number(const Key& k, std::optional<double>& x) {
    out_.push_back({prefix_ + k.name, k, nullptr, 1, &x, nullptr});
  }
  void count(const Key& k, int& x) {
    Entry e{prefix_ + k.name, k, nullptr, 1, nullptr, nullptr};
    e.count = &x;
    out_.push_back(e);
  }
  void seed(const Key& k, std::uint64_t& x) {
    Key key = k;
    key.bounds = {0, max_exact_seed};
    out_.push_back({prefix_ + k.name, key, nullptr, 1, nullptr, &x});
  }
  template <typename T> void table(const Key& k, T& sub) {
    Collect child(out_, prefix_ + k.name + ".");
    Schema<T>::fields(child, sub);
  }
  template <typename T> void rows(const Key& k, std::vector<T>& list) {
    for (std::size_t i = 0; i < list.size(); ++i) {
      Collect child(out_, prefix_ + k.name + "[" + std::to_string(i) + "].");
      Schema<T>::fields(child, list[i]);
    }
  }

 private:
  std::vector<Entry>& out_;
  std::string prefix_;
};

template <typename T> void collect(std::vector<Entry>& out, const std::string& prefix, T& x) {
  Collect c(out, prefix);
  Schema<T>::fields(c, x);
}

/// Every numeric key of s, pointing into s or into the stand-ins (waypoints, absent noise and motor),
/// which write_back() moves into s.
class Index {
 public:
  explicit Index(Scenario& s) : s_(s) { schema::scenario_sections(*this, s); }

  // The sections (schema::scenario_sections): each one's numeric keys under its prefix.
  template <typename Fields> void section(const schema::Section& sec, schema::ScenarioKeys<Fields, Scenario> k) {
    Collect c(entries_, sec.prefix());
    Fields::fields(c, k.s);
  }
  void section(const schema::Section& sec, schema::ControllerSection<Scenario> c) {
    collect(entries_, sec.prefix(), c.s.loop_rates);
    collect(entries_, sec.prefix(), c.s.controller);
  }
  /// The reference's keys point into it, or for waypoints (a class built from its table) into a stand-in
  /// table, which write_back() builds the reference from.
  void section(const schema::Section& sec, ReferenceVariant& r) {
    if (auto* w = std::get_if<Waypoints>(&r)) {
      waypoints_ = schema::table_of(*w);
      collect(entries_, sec.prefix(), *waypoints_);
    } else {
      std::visit(
          [&](auto& table) {
            if constexpr (!std::is_same_v<std::decay_t<decltype(table)>, Waypoints>)
              collect(entries_, sec.prefix(), table);
          },
          r);
    }
  }
  /// An optional section's keys point into a stand-in (its defaults when the scenario lacks it), which
  /// write_back() moves into the scenario.
  void section(const schema::Section& sec, schema::OptionalSection<SensorNoise> o) {
    noise_ = o.member.value_or(o.defaults);
    collect(entries_, sec.prefix(), noise_);
  }
  void section(const schema::Section& sec, schema::OptionalSection<MotorLag> o) {
    motor_ = o.member.value_or(o.defaults);
    collect(entries_, sec.prefix(), motor_);
  }
  template <typename T> void section(const schema::Section& sec, T& x) { collect(entries_, sec.prefix(), x); }

  const std::vector<Entry>& entries() const noexcept { return entries_; }

  /// The entry and element a path addresses: "a.b" (whole; element npos) or "a.b[2]".
  const Entry* find(std::string_view path, std::size_t& element) const {
    element = npos;
    for (const Entry& e : entries_)
      if (e.path == path) return &e;
    if (path.empty() || path.back() != ']') return nullptr;
    const std::size_t open = path.rfind('[');
    if (open == std::string_view::npos || open + 2 > path.size() - 1) return nullptr;
    const std::string digits(path.substr(open + 1, path.size() - open - 2));
    if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 3) return nullptr;
    const std::size_t index = std::size_t(std::stoul(digits));
    for (const Entry& e : entries_)
      if (e.elements > 1 && e.path == path.substr(0, open) && index < e.elements) {
        element = index;
        return &e;
      }
    return nullptr;
  }

  /// The entry of element i of path: i counts within a whole vector ("a.b", i < 3); an indexed path
  /// ("a.b[2]") takes i = 0 only and sets i to its index. nullptr when either does not resolve.
  const Entry* at(std::string_view path, std::size_t& i) const {
    std::size_t element = 0;
    const Entry* e = find(path, element);
    if (e == nullptr) return nullptr;
    if (element != npos) {
      if (i != 0) return nullptr;
      i = element;
    }
    return i < e->elements ? e : nullptr;
  }

  /// After a set through an entry: moves the stand-in it pointed into back into the scenario.
  void write_back(const Entry& e) {
    if (in(e, &noise_, sizeof noise_)) s_.noise = noise_;
    if (in(e, &motor_, sizeof motor_)) s_.motor = motor_;
    if (waypoints_ && e.path.compare(0, 10, "reference.") == 0) s_.reference = schema::reference_of(*waypoints_);
  }
  /// Whether a set through e creates a section the scenario lacks (write_back() adds [noise] or [motor]
  /// with the defaults this index took, the motor's from the plant as it was then).
  bool creates(const Entry& e) const {
    return (in(e, &noise_, sizeof noise_) && !s_.noise) || (in(e, &motor_, sizeof motor_) && !s_.motor);
  }

  static constexpr std::size_t npos = std::size_t(-1);

 private:
  static bool in(const Entry& e, const void* begin, std::size_t size) {
    const char* p = e.data   ? reinterpret_cast<const char*>(e.data)
                    : e.seed ? reinterpret_cast<const char*>(e.seed)
                             : reinterpret_cast<const char*>(e.limit);
    const char* b = static_cast<const char*>(begin);
    return p >= b && p < b + size;
  }
  Scenario& s_;
  std::vector<Entry> entries_;
  std::optional<WaypointsFile> waypoints_;
  SensorNoise noise_;
  MotorLag motor_;
};

KeyInfo info(const Entry& e, std::string_view path, bool element) {
  KeyInfo k;
  k.path = std::string(path);
  k.unit = e.key.unit;
  k.lo = e.key.bounds.lo;
  k.hi = e.key.bounds.hi;
  k.lo_open = e.key.bounds.lo_open;
  k.hi_open = e.key.bounds.hi_open;
  k.whole = e.seed != nullptr || e.count != nullptr;
  k.elements = element ? 1 : e.elements;
  k.description = e.key.description;
  return k;
}

// ---------------------------------------------------------------------------------------------------
// Text of values
// ---------------------------------------------------------------------------------------------------
/// The shortest decimal that reads back as x (a whole number as an integer: TOML reads it as a number).
std::string shortest(double x) { return text::number(x, 0); }

template <int N> std::string array_text(const Eigen::Matrix<double, N, 1>& v) {
  return "[" + text::numbers(v, ", ", 0) + "]";
}

std::string accepted(const Bounds& b, bool vector) {
  const bool lo = std::isfinite(b.lo), hi = std::isfinite(b.hi);
  std::string out;
  if (b.text != nullptr) out = std::string("in ") + b.text;
  else if (lo && hi)
    out = std::string(b.lo_open ? "(" : "[") + shortest(b.lo) + ", " + shortest(b.hi) + (b.hi_open ? ")" : "]");
  else if (lo) out = std::string(b.lo_open ? "> " : ">= ") + shortest(b.lo);
  else if (hi) out = std::string(b.hi_open ? "< " : "<= ") + shortest(b.hi);
  else out = "finite";
  return vector ? out + " each" : out;
}

// ---------------------------------------------------------------------------------------------------
// Key tables (markdown)
// ---------------------------------------------------------------------------------------------------
class Rows {
 public:
  Rows(std::string& out, std::string prefix) : out_(out), prefix_(std::move(prefix)) {}
  void number(const Key& k, double x) { row(k, k.required ? "required" : shortest(x), accepted(k.bounds, false)); }
  template <int N> void vector(const Key& k, const Eigen::Matrix<double, N, 1>& v) {
    row(k, k.required ? "required" : array_text(v), accepted(k.bounds, true));
  }
  void flag(const Key& k, bool b) { row(k, b ? "true" : "false", "true or false"); }
  template <typename Choice, std::size_t N>
  void choice(const Key& k, Choice x, const schema::Named<Choice> (&names)[N]) {
    std::string current, all;
    for (const auto& n : names) {
      if (n.value == x) current = std::string("\"") + n.name + "\"";
      all += (all.empty() ? "" : " or ") + std::string("\"") + n.name + "\"";
    }
    row(k, current, all);
  }
  void optional_number(const Key& k, const std::optional<double>& x) {
    row(k, x ? shortest(*x) : "none", accepted(k.bounds, false));
  }
  void seed(const Key& k, std::uint64_t n) {
    row(k, k.required ? "required" : std::to_string(n), std::string("a whole number in ") + seed_range_text);
  }
  void count(const Key& k, int n) { row(k, std::to_string(n), "a whole number in " + accepted(k.bounds, false)); }
  template <typename T> void table(const Key& k, const T& sub) {
    Rows child(out_, prefix_ + k.name + ".");
    Schema<T>::fields(child, sub);
  }
  template <typename T> void rows(const Key& k, const std::vector<T>&) {
    row(k, k.required ? "required" : "none", "an array of tables");
  }

 private:
  void row(const Key& k, const std::string& value, const std::string& range) {
    out_ += "| `" + prefix_ + k.name + "` | " + k.unit + " | " + value + " | " + range + " | " + k.description + " |\n";
  }
  std::string& out_;
  std::string prefix_;
};

constexpr const char* table_head = "| key | unit | default | accepted | description |\n|---|---|---|---|---|\n";

template <typename T> std::string rows_of(const T& x, const std::string& prefix = "") {
  std::string out = table_head;
  Rows r(out, prefix);
  Schema<T>::fields(r, x);
  return out;
}

/// The key table of one section of docs/scenarios.md (schema::scenario_sections): "top" gathers the
/// sections at the file's top level; the others are named by their key.
class DocTables {
 public:
  explicit DocTables(std::string name) : name_(std::move(name)) {}
  std::optional<std::string> out;

  template <typename Fields> void section(const schema::Section& sec, schema::ScenarioKeys<Fields, const Scenario> k) {
    if (name_ != (*sec.key == '\0' ? "top" : sec.key)) return;
    if (!out) out = std::string(table_head) + (*sec.key == '\0' ? top_rows() : "");
    Rows r(*out, "");
    Fields::fields(r, k.s);
  }
  void section(const schema::Section& sec, schema::ControllerSection<const Scenario> c) {
    if (name_ != sec.key) return;
    out = std::string(table_head) + "| `name` |  | \"" + std::string(controller_name(c.s.kind)) +
          "\" | a name of `bioquad::controller_kinds` (`bioquad_sim --list`) | the controller pair |\n";
    Rows r(*out, "");
    Schema<LoopRates>::fields(r, c.s.loop_rates);
    Schema<ControllerParams<double>>::fields(r, c.s.controller);
  }
  /// [reference] has one table per kind (reference.helix, ...), [disturbance] one for its two terms'
  /// common keys: written by key_table() below.
  void section(const schema::Section&, const ReferenceVariant&) {}
  void section(const schema::Section& sec, const Disturbances&) {
    if (name_ == sec.key) out = rows_of(Disturbance{});
  }
  template <typename T> void section(const schema::Section& sec, schema::OptionalSection<const T> o) {
    if (name_ == sec.key) out = rows_of(o.defaults);
  }
  template <typename T> void section(const schema::Section& sec, const T& x) {
    if (name_ == sec.key) out = rows_of(x);
  }

 private:
  /// The keys of the top level that are no section's: the file's own (schema::file_keys).
  struct FileKeyRows {
    std::string out;
    void version(const char* key, const char* doc) {
      out += "| `" + std::string(key) + "` |  | required | " + std::to_string(scenario_schema_version) + " | " + doc +
             " |\n";
    }
    void text(const char* key, const std::string&, const char* default_text, const char* doc) {
      out += "| `" + std::string(key) + "` |  | " + default_text + " | a string | " + doc + " |\n";
    }
  };
  static std::string top_rows() {
    FileKeyRows rows;
    const Scenario d = default_scenario("NAME");
    schema::file_keys(rows, d);
    return rows.out;
  }
  std::string name_;
};

std::optional<std::string> key_table(const std::string& name) {
  const Scenario d = default_scenario("NAME");
  DocTables tables(name);
  schema::scenario_sections(tables, d);
  if (tables.out) return tables.out;
  // the tables inside a section: each reference kind, a row of the arrays of tables
  schema::reference_kinds([&](const char* kind, const auto& defaults) {
    if (name == std::string("reference.") + kind) tables.out = rows_of(defaults);
  });
  if (tables.out) return tables.out;
  if (name == "reference.waypoints.row") return rows_of(Waypoint{});
  if (name == "disturbance.steps") return rows_of(DisturbanceStep{});
  if (name == "disturbance.sinusoids") return rows_of(DisturbanceSinusoid{});
  if (name == "disturbance.gusts") return rows_of(DisturbanceGust{});
  return std::nullopt;
}

/// The sections (by their doc table's name: "top" for the top level) that doc has no table for.
class Undocumented {
 public:
  explicit Undocumented(const std::string& doc) : doc_(doc) {}
  std::vector<std::string> missing;
  template <typename M> void section(const schema::Section& sec, const M&) {
    const std::string name = *sec.key == '\0' ? "top" : sec.key;
    // a section is documented by its own table or by tables of its parts ("reference.helix")
    if (doc_.find("<!-- schema:" + name + " -->") == std::string::npos &&
        doc_.find("<!-- schema:" + name + ".") == std::string::npos && (missing.empty() || missing.back() != name))
      missing.push_back(name);
  }

 private:
  const std::string& doc_;
};

// ---------------------------------------------------------------------------------------------------
// The complete scenario file
// ---------------------------------------------------------------------------------------------------
std::string quoted(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

/// Writes a table's plain keys at once and its sub-tables after them (TOML puts a [table]'s keys
/// before any sub-table header).
class TomlWriter {
 public:
  TomlWriter(std::string& out, std::string table) : out_(out), table_(std::move(table)) {}
  ~TomlWriter() = default;
  TomlWriter(const TomlWriter&) = delete;
  TomlWriter& operator=(const TomlWriter&) = delete;

  void number(const Key& k, double x) { line(k, shortest(x)); }
  template <int N> void vector(const Key& k, const Eigen::Matrix<double, N, 1>& v) { line(k, array_text(v)); }
  void flag(const Key& k, bool b) { line(k, b ? "true" : "false"); }
  template <typename Choice, std::size_t N>
  void choice(const Key& k, Choice x, const schema::Named<Choice> (&names)[N]) {
    for (const auto& n : names)
      if (n.value == x) line(k, quoted(n.name));
  }
  void optional_number(const Key& k, const std::optional<double>& x) {
    if (x) line(k, shortest(*x));
    else out_ += "# " + std::string(k.name) + ": not set; " + k.description + "\n";
  }
  void seed(const Key& k, std::uint64_t n) { line(k, std::to_string(n)); }
  void count(const Key& k, int n) { line(k, std::to_string(n)); }
  template <typename T> void table(const Key& k, const T& sub) {
    const std::string name = table_.empty() ? std::string(k.name) : table_ + "." + k.name;
    const std::string comment = comment_of(k);
    later_.push_back([this, name, comment, &sub] {
      out_ += "\n[" + name + "]  # " + comment + "\n";
      TomlWriter child(out_, name);
      Schema<T>::fields(child, sub);
      child.flush();
    });
  }
  template <typename T> void rows(const Key& k, const std::vector<T>& list) {
    std::string text = "[";
    for (const T& x : list) {
      std::string fields;
      InlineWriter w(fields);
      Schema<T>::fields(w, x);
      text += "\n  { " + fields + " },";
    }
    line(k, text + (list.empty() ? "]" : "\n]"));
  }
  /// Writes the sub-tables held back.
  void flush() {
    for (auto& f : later_) f();
    later_.clear();
  }

 private:
  /// The keys of one row of an array of tables, as an inline table's `k = v, ...`.
  class InlineWriter {
   public:
    explicit InlineWriter(std::string& out) : out_(out) {}
    void number(const Key& k, double x) { add(k, shortest(x)); }
    template <int N> void vector(const Key& k, const Eigen::Matrix<double, N, 1>& v) { add(k, array_text(v)); }

   private:
    void add(const Key& k, const std::string& v) {
      out_ += (out_.empty() ? "" : ", ") + std::string(k.name) + " = " + v;
    }
    std::string& out_;
  };

  void line(const Key& k, const std::string& value) {
    out_ += std::string(k.name) + " = " + value + "  # " + comment_of(k) + "\n";
  }
  /// A key's comment, of a line or of a [table] header: "[unit] description".
  static std::string comment_of(const Key& k) {
    return (k.unit[0] != '\0' ? std::string("[") + k.unit + "] " : std::string()) + k.description;
  }
  std::string& out_;
  std::string table_;
  std::vector<std::function<void()>> later_;
};

template <typename T> void toml_table(std::string& out, const std::string& name, const char* comment, const T& x) {
  out += "\n[" + name + "]  # " + comment + "\n";
  TomlWriter w(out, name);
  Schema<T>::fields(w, x);
  w.flush();
}

}  // namespace

bool KeyInfo::contains(double x) const noexcept {
  return Bounds{lo, hi, lo_open, hi_open, nullptr, nullptr}.contains(x);
}

std::optional<KeyInfo> numeric_key(const Scenario& s, std::string_view path, ScenarioError* why) {
  Scenario copy = s;
  const Index index(copy);
  std::size_t element = 0;
  if (const Entry* e = index.find(path, element)) return info(*e, path, element != Index::npos);
  if (why != nullptr) *why = ScenarioError{std::string(path), "not a numeric key of this scenario (docs/scenarios.md)"};
  return std::nullopt;
}

bool get_numeric(const Scenario& s, std::string_view path, std::size_t i, double& out) {
  Scenario copy = s;
  const Index index(copy);
  const Entry* e = index.at(path, i);
  if (e == nullptr) return false;
  if (e->limit != nullptr) {
    if (!*e->limit) return false;
    out = **e->limit;
  } else if (e->seed != nullptr) {
    out = double(*e->seed);
  } else if (e->count != nullptr) {
    out = double(*e->count);
  } else {
    out = e->data[i];
  }
  return true;
}

namespace {

void assign(const Entry& e, std::size_t i, double value) {
  if (e.limit != nullptr) *e.limit = value;
  else if (e.seed != nullptr) *e.seed = value >= 0 && value <= max_exact_seed ? std::uint64_t(value) : 0;
  else if (e.count != nullptr) *e.count = value >= -2e9 && value <= 2e9 ? int(value) : 0;
  else e.data[i] = value;
}

}  // namespace

bool set_numeric(Scenario& s, std::string_view path, std::size_t i, double value) {
  Index index(s);
  const Entry* e = index.at(path, i);
  if (e == nullptr) return false;
  assign(*e, i, value);
  index.write_back(*e);
  return true;
}

std::size_t set_numerics(Scenario& s, const std::vector<NumericSetting>& settings) {
  // Every entry points into s or into a stand-in that mirrors it (write_back() copies it in after each
  // set), so one index serves, except where a set creates a section: that one is made as set_numeric()
  // makes it, from the scenario as it is then (a new [motor] takes the plant's hover speed at that
  // point), and the index is taken again after it.
  std::optional<Index> index;
  std::size_t done = 0;
  for (const NumericSetting& k : settings) {
    if (!index) index.emplace(s);
    std::size_t i = k.element;
    const Entry* e = index->at(k.path, i);
    if (e == nullptr) return done;
    if (index->creates(*e)) {
      index.reset();
      if (!set_numeric(s, k.path, k.element, k.value)) return done;
    } else {
      assign(*e, i, k.value);
      index->write_back(*e);
    }
    ++done;
  }
  return done;
}

std::vector<KeyInfo> numeric_keys(const Scenario& s) {
  Scenario copy = s;
  const Index index(copy);
  std::vector<KeyInfo> out;
  for (const Entry& e : index.entries()) out.push_back(info(e, e.path, false));
  return out;
}

std::optional<std::string> regenerate_key_tables(const std::string& doc, std::string* error) {
  static const std::string open = "<!-- schema:", close = "<!-- /schema -->";
  std::string out;
  std::size_t at = 0;
  for (;;) {
    const std::size_t begin = doc.find(open, at);
    if (begin == std::string::npos) break;
    const std::size_t name_end = doc.find(" -->", begin);
    const std::size_t end = doc.find(close, begin);
    if (name_end == std::string::npos || end == std::string::npos || name_end > end) {
      if (error) *error = "unbalanced schema marker at offset " + std::to_string(begin);
      return std::nullopt;
    }
    const std::string name = doc.substr(begin + open.size(), name_end - begin - open.size());
    const std::optional<std::string> table = key_table(name);
    if (!table) {
      if (error) *error = "unknown schema table '" + name + "'";
      return std::nullopt;
    }
    out += doc.substr(at, name_end + 4 - at) + "\n" + *table;
    at = end;
  }
  const Scenario d = default_scenario("NAME");
  Undocumented undocumented(doc);
  schema::scenario_sections(undocumented, d);
  if (!undocumented.missing.empty()) {
    if (error)
      *error = "no schema table for the section '" + undocumented.missing.front() +
               "' (<!-- schema:" + undocumented.missing.front() + " --> ... <!-- /schema -->)";
    return std::nullopt;
  }
  return out + doc.substr(at);
}

namespace {

/// Writes each section (schema::scenario_sections) as TOML: the top-level keys first (TOML puts them
/// before any [table]), then each table under its header.
class TomlSections {
 public:
  TomlSections(std::string& out, bool top) : out_(out), top_(top) {}

  template <typename Fields> void section(const schema::Section& sec, schema::ScenarioKeys<Fields, const Scenario> k) {
    if (top_ != (*sec.key == '\0')) return;
    if (!top_) out_ += "\n[" + std::string(sec.key) + "]  # " + sec.comment + "\n";
    TomlWriter w(out_, sec.key);
    Fields::fields(w, k.s);
  }
  void section(const schema::Section& sec, schema::ControllerSection<const Scenario> c) {
    if (top_) return;
    out_ += "\n[" + std::string(sec.key) + "]  # " + sec.comment + "\n";
    out_ += "name = " + quoted(scenario_controller_name(c.s)) + "\n";
    TomlWriter w(out_, sec.key);
    Schema<LoopRates>::fields(w, c.s.loop_rates);
    Schema<ControllerParams<double>>::fields(w, c.s.controller);
    w.flush();
  }
  void section(const schema::Section& sec, const ReferenceVariant& r) {
    if (top_) return;
    out_ += "\n[" + std::string(sec.key) + "]\n";
    schema::with_reference(r, [&](const char* kind, const auto& table) {
      out_ += "kind = " + quoted(kind) + "\n";
      TomlWriter w(out_, sec.key);
      Schema<std::decay_t<decltype(table)>>::fields(w, table);
    });
  }
  /// [disturbance] has no keys of its own: its two terms' tables only.
  void section(const schema::Section& sec, const Disturbances& d) {
    if (top_) return;
    TomlWriter w(out_, sec.key);
    Schema<Disturbances>::fields(w, d);
    w.flush();
  }
  template <typename T> void section(const schema::Section& sec, schema::OptionalSection<const T> o) {
    if (top_) return;
    if (o.member) table(sec, *o.member);
    else out_ += "\n# no [" + std::string(sec.key) + "]: " + sec.absent + "\n";
  }
  template <typename T> void section(const schema::Section& sec, const T& x) {
    if (!top_) table(sec, x);
  }

 private:
  template <typename T> void table(const schema::Section& sec, const T& x) {
    toml_table(out_, sec.key, sec.comment, x);
  }
  std::string& out_;
  bool top_;
};

}  // namespace

std::string scenario_toml(const Scenario& s) {
  std::string out = "# bioquad_sim scenario (docs/scenarios.md): every key of the schema, with its unit and meaning\n";
  struct FileKeyLines {
    std::string& out;
    void version(const char* key, const char*) {
      out += key + (" = " + std::to_string(scenario_schema_version)) + "\n";
    }
    void text(const char* key, const std::string& member, const char*, const char*) {
      out += key + (" = " + quoted(member)) + "\n";
    }
  } keys{out};
  schema::file_keys(keys, s);
  TomlSections top(out, true), tables(out, false);
  schema::scenario_sections(top, s);
  schema::scenario_sections(tables, s);
  return out;
}

}  // namespace bioquad::sim
