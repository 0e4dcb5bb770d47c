#pragma once
// The reader of TOML tables (toml++), with the location of every key: each key is asked for once, by name
// and type, and done() rejects the keys nobody asked for. It knows nothing of scenarios beyond where to
// record locations (LoadedScenario::keys, when given one); the schema readers of scenario_file.cpp and
// the campaign reader (campaign_file.cpp) use it.

#include <bioquad/sim/scenario_file.hpp>
#include <bioquad/sim/text.hpp>

#include <toml++/toml.h>

#include <cmath>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace bioquad::sim::detail {

/// A problem found while reading: thrown inside the loader only, turned into the one-line error.
struct LoadFailure {
  std::string key;
  SourceLocation where;
  std::string message;
};

inline SourceLocation location_of(const toml::node& n) { return {n.source().begin.line, n.source().begin.column}; }

inline const char* type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

/// Reads one table: each key is asked for once, by name and type; done() rejects the keys nobody asked for.
class TableReader {
 public:
  /// Records the location of every key it reads in out.keys.
  TableReader(const toml::table& table, std::string path, LoadedScenario& out)
      : table_(table), path_(std::move(path)), out_(&out) {}
  /// Records no locations.
  TableReader(const toml::table& table, std::string path) : table_(table), path_(std::move(path)) {}

  const std::string& path() const noexcept { return path_; }
  const toml::table& toml_table() const noexcept { return table_; }
  /// The key's path: "key" at the top level, else "path.key".
  std::string child(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }
  /// The node of a key (nullptr when absent), marked as asked for.
  const toml::node* take(std::string_view key) {
    if (known_.insert(std::string(key)).second) order_.emplace_back(key);
    const toml::node* n = table_.get(key);
    if (n != nullptr && out_ != nullptr) out_->keys.emplace(child(key), location_of(*n));
    return n;
  }
  /// A node's finite number (an integer or a float), else a failure of key.
  double number_of(const toml::node& n, std::string_view key) const {
    double x = 0;
    if (const auto* i = n.as_integer()) x = double(i->get());
    else if (const auto* f = n.as_floating_point()) x = f->get();
    else fail(key, n, std::string("must be a number (got ") + type_name(n) + ")");
    if (!std::isfinite(x))
      fail(key, n, "must be a finite number (got " + std::string(x > 0 ? "inf" : x < 0 ? "-inf" : "nan") + ")");
    return x;
  }

  // Each reads a key of its type: false or nullopt when absent, a failure when of another type.
  std::optional<double> number(std::string_view key) {
    double x = 0;
    return number(key, x) ? std::optional<double>(x) : std::nullopt;
  }
  std::optional<long long> integer(std::string_view key) {
    long long x = 0;
    return integer(key, x) ? std::optional<long long>(x) : std::nullopt;
  }
  std::optional<std::string> text(std::string_view key) {
    std::string x;
    return text(key, x) ? std::optional<std::string>(std::move(x)) : std::nullopt;
  }

  bool number(std::string_view key, double& value) {
    const toml::node* n = take(key);
    if (n == nullptr) return false;
    value = number_of(*n, key);
    return true;
  }
  template <int N> bool vector(std::string_view key, Eigen::Matrix<double, N, 1>& value) {
    const toml::node* n = take(key);
    if (n == nullptr) return false;
    const toml::array* a = n->as_array();
    if (a == nullptr || a->size() != std::size_t(N))
      fail(key, *n,
           "must be an array of " + std::to_string(N) + " numbers (got " +
               (a == nullptr ? std::string(type_name(*n)) : std::to_string(a->size()) + " elements") + ")");
    for (int i = 0; i < N; ++i) value[i] = number_of((*a)[std::size_t(i)], key);
    return true;
  }
  bool text(std::string_view key, std::string& value) {
    const toml::node* n = take(key);
    if (n == nullptr) return false;
    if (!n->is_string()) fail(key, *n, std::string("must be a string (got ") + type_name(*n) + ")");
    value = n->as_string()->get();
    return true;
  }
  bool flag(std::string_view key, bool& value) {
    const toml::node* n = take(key);
    if (n == nullptr) return false;
    if (!n->is_boolean()) fail(key, *n, std::string("must be true or false (got ") + type_name(*n) + ")");
    value = n->as_boolean()->get();
    return true;
  }
  bool integer(std::string_view key, long long& value) {
    const toml::node* n = take(key);
    if (n == nullptr) return false;
    if (!n->is_integer()) fail(key, *n, std::string("must be an integer (got ") + type_name(*n) + ")");
    value = n->as_integer()->get();
    return true;
  }
  std::optional<TableReader> table(std::string_view key) {
    const toml::node* n = take(key);
    if (n == nullptr) return std::nullopt;
    if (!n->is_table()) fail(key, *n, std::string("must be a table (got ") + type_name(*n) + ")");
    return out_ != nullptr ? TableReader(*n->as_table(), child(key), *out_) : TableReader(*n->as_table(), child(key));
  }
  /// An array of tables, `[[key]]` or `key = [{...}, ...]`.
  std::vector<TableReader> tables(std::string_view key) {
    std::vector<TableReader> out;
    const toml::node* n = take(key);
    if (n == nullptr) return out;
    const toml::array* a = n->as_array();
    if (a == nullptr) fail(key, *n, std::string("must be an array of tables (got ") + type_name(*n) + ")");
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& element = (*a)[i];
      const std::string name = std::string(key) + "[" + std::to_string(i) + "]";
      if (!element.is_table()) fail(name, element, std::string("must be a table (got ") + type_name(element) + ")");
      if (out_ != nullptr) out.emplace_back(*element.as_table(), child(name), *out_);
      else out.emplace_back(*element.as_table(), child(name));
    }
    return out;
  }
  [[noreturn]] void missing(std::string_view key) const {
    throw LoadFailure{child(key), location_of(table_), "is required"};
  }
  /// Rejects every key of the table that was not asked for.
  void done() const {
    for (auto&& [key, node] : table_) {
      if (known_.count(std::string(key.str())) != 0) continue;
      throw LoadFailure{child(key.str()), location_of(node),
                        "unknown key (" + where() + " knows: " + text::join(order_) + ")"};
    }
  }
  /// A value of the right type that is not accepted: located like a validate() error.
  [[noreturn]] void fail_value(std::string_view key, const std::string& message) const {
    throw LoadFailure{child(key), {}, message};
  }
  [[noreturn]] void fail(std::string_view key, const toml::node& n, const std::string& message) const {
    throw LoadFailure{child(key), location_of(n), message};
  }

 private:
  std::string where() const { return path_.empty() ? "the top level" : "[" + path_ + "]"; }

  const toml::table& table_;
  std::string path_;
  LoadedScenario* out_ = nullptr;
  std::set<std::string> known_;
  std::vector<std::string> order_;  ///< known keys in the order asked, for the message
};

}  // namespace bioquad::sim::detail
