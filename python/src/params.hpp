#pragma once
// Parameter structs as Python classes whose attributes are the scenario schema's keys: the properties are
// made by walking src/sim/scenario/include/bioquad/sim/schema_tables.hpp (the table the loader, validate() and the CSV
// metadata walk), so a gain added to a table is a Python attribute with no line here. Each property's docstring is the
// key's unit and description; a nested table (e.g. ControllerParams.position) is a live reference into
// its parent.
#include "array_like.hpp"
#include <bioquad/sim/schema_tables.hpp>

#include <nanobind/nanobind.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <array>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace bioquad::python {

namespace nb = nanobind;

/// The docstring of a key: "[unit] description" (kept alive for the module's life: nanobind keeps the pointer).
inline const char* key_doc(const sim::schema::Key& k) {
  static std::vector<std::unique_ptr<std::string>> docs;
  std::string doc = k.description ? k.description : "";
  if (k.unit != nullptr && *k.unit != '\0') doc = "[" + std::string(k.unit) + "] " + doc;
  docs.push_back(std::make_unique<std::string>(std::move(doc)));
  return docs.back()->c_str();
}

/// Adds one property per key of Schema<T> to a nanobind class, addressing each member by its offset in T
/// (measured on a probe object as the table visits it), and records the keys' names for keys()/to_dict().
template <typename T> class SchemaBinder {
 public:
  explicit SchemaBinder(nb::class_<T>& cls) : cls_(cls) {}
  std::vector<std::string> bind() {
    sim::schema::Schema<T>::fields(*this, probe_);
    return names_;
  }

  void number(const sim::schema::Key& k, double& x) {
    const std::size_t o = offset(&x);
    cls_.def_prop_rw(
        k.name, [o](const T& t) { return at<double>(t, o); }, [o](T& t, double v) { at<double>(t, o) = v; },
        key_doc(k));
    names_.emplace_back(k.name);
  }
  template <int N> void vector(const sim::schema::Key& k, Eigen::Matrix<double, N, 1>& x) {
    using Vec = Eigen::Matrix<double, N, 1>;
    const std::size_t o = offset(&x);
    cls_.def_prop_rw(
        k.name, [o](const T& t) { return Vec(at<Vec>(t, o)); },
        [o, name = k.name](T& t, const ArrayLike<N>& v) { at<Vec>(t, o) = vector_of(v, name, "numbers"); }, key_doc(k));
    names_.emplace_back(k.name);
  }
  void flag(const sim::schema::Key& k, bool& x) {
    const std::size_t o = offset(&x);
    cls_.def_prop_rw(
        k.name, [o](const T& t) { return at<bool>(t, o); }, [o](T& t, bool v) { at<bool>(t, o) = v; }, key_doc(k));
    names_.emplace_back(k.name);
  }
  template <typename Choice, std::size_t N>
  void choice(const sim::schema::Key& k, Choice& x, const sim::schema::Named<Choice> (&names)[N]) {
    const std::size_t o = offset(&x);
    const sim::schema::Named<Choice>* table = names;
    cls_.def_prop_rw(
        k.name,
        [o, table](const T& t) {
          for (std::size_t i = 0; i < N; ++i)
            if (table[i].value == at<Choice>(t, o)) return std::string(table[i].name);
          return std::string("unknown");
        },
        [o, table, key = std::string(k.name)](T& t, const std::string& name) {
          std::string known;
          for (std::size_t i = 0; i < N; ++i) {
            if (name == table[i].name) {
              at<Choice>(t, o) = table[i].value;
              return;
            }
            known += (i ? ", " : "") + std::string(table[i].name);
          }
          throw std::invalid_argument(key + ": unknown value '" + name + "' (one of: " + known + ")");
        },
        key_doc(k));
    names_.emplace_back(k.name);
  }
  template <typename Sub> void table(const sim::schema::Key& k, Sub& sub) {
    const std::size_t o = offset(&sub);
    cls_.def_prop_rw(
        k.name, [o](T& t) -> Sub& { return at<Sub>(t, o); }, [o](T& t, const Sub& v) { at<Sub>(t, o) = v; },
        nb::for_getter(nb::rv_policy::reference_internal), key_doc(k));
    names_.emplace_back(k.name);
  }

 private:
  std::size_t offset(const void* member) const {
    return std::size_t(static_cast<const char*>(member) - reinterpret_cast<const char*>(&probe_));
  }
  template <typename M> static M& at(T& t, std::size_t o) {
    return *reinterpret_cast<M*>(reinterpret_cast<char*>(&t) + o);
  }
  template <typename M> static const M& at(const T& t, std::size_t o) {
    return *reinterpret_cast<const M*>(reinterpret_cast<const char*>(&t) + o);
  }

  nb::class_<T>& cls_;
  T probe_{};
  std::vector<std::string> names_;
};

/// The scenario's sections as Scenario.sections() lists them, walked from the schema's one list of them
/// (schema::scenario_sections): (name, what it is), the keys at the file's top level under "top" (as
/// docs/scenarios.md names their table), each once.
struct SectionNames {
  std::vector<std::pair<std::string, std::string>> out;
  template <typename Member> void section(const sim::schema::Section& sec, Member&&) {
    const std::string name = *sec.key == '\0' ? "top" : sec.key;
    for (const auto& known : out)
      if (known.first == name) return;
    out.emplace_back(name, *sec.key == '\0' ? "the keys at the file's top level" : sec.comment);
  }
};
inline std::vector<std::pair<std::string, std::string>> scenario_sections() {
  SectionNames names;
  const sim::Scenario s;
  sim::schema::scenario_sections(names, s);
  return names.out;
}

/// A parameter struct as a Python class: a default constructor, one property per schema key, keys(),
/// to_dict() (nested tables as dicts, vectors as lists), copy() and a repr.
template <typename T> nb::class_<T> bind_params(nb::module_& m, const char* name, const char* doc) {
  nb::class_<T> cls(m, name, doc);
  cls.def(nb::init<>()).def(nb::init<const T&>(), nb::arg("other"));
  const std::vector<std::string> keys = SchemaBinder<T>(cls).bind();
  cls.def_static(
         "keys", [keys] { return keys; }, "The schema's keys of this struct, in schema order")
      .def(
          "to_dict",
          [keys](nb::handle self) {
            nb::dict out;
            for (const std::string& k : keys) {
              nb::object v = self.attr(k.c_str());
              out[k.c_str()] = nb::hasattr(v, "to_dict")  ? v.attr("to_dict")()
                               : nb::hasattr(v, "tolist") ? v.attr("tolist")()
                                                          : v;
            }
            return out;
          },
          "Every key's value (nested tables as dicts)")
      .def("copy", [](const T& t) { return T(t); })
      .def("__copy__", [](const T& t) { return T(t); })
      .def(
          "__deepcopy__", [](const T& t, nb::handle) { return T(t); }, nb::arg("memo"))
      .def("__repr__", [name = std::string(name)](nb::handle self) {
        return "bioquad." + name + "(" + nb::cast<std::string>(nb::repr(self.attr("to_dict")())) + ")";
      });
  return cls;
}

}  // namespace bioquad::python
