#pragma once
// Array-like arguments of the extension. A vector argument is any array-like of N numbers (a list, a tuple, a numpy
// array of any float or int dtype), typed numpy.typing.ArrayLike in the stubs. The caster takes any object; the
// function converts it with vector_of(), so a wrong length or a non-number gets a message naming the argument
// ("rotor_speed_radps: expected 4 rotor speeds, got 3"), not nanobind's "incompatible function arguments".
#include <nanobind/nanobind.h>

#include <Eigen/Core>

#include <cstddef>
#include <string>

namespace bioquad::python {
template <int N> struct ArrayLike { nanobind::object obj; };
}  // namespace bioquad::python

namespace nanobind::detail {
template <int N> struct type_caster<bioquad::python::ArrayLike<N>> {
  NB_TYPE_CASTER(bioquad::python::ArrayLike<N>, const_name("numpy.typing.ArrayLike"))
  bool from_python(handle src, uint8_t, cleanup_list*) noexcept {
    value.obj = borrow(src);
    return true;
  }
  static handle from_cpp(const bioquad::python::ArrayLike<N>& v, rv_policy, cleanup_list*) noexcept {
    return v.obj.inc_ref();
  }
};
}  // namespace nanobind::detail

namespace bioquad::python {

/// The N numbers of an array-like argument `name` (`what`: what they are, plural, for the message). A wrong
/// length or a non-number raises TypeError (as nanobind's own conversion did) naming the argument.
template <int N> Eigen::Matrix<double, N, 1> vector_of(const ArrayLike<N>& a, const char* name, const char* what) {
  namespace nb = nanobind;
  const nb::handle h = a.obj;
  if (!PySequence_Check(h.ptr()) || nb::isinstance<nb::str>(h) || nb::isinstance<nb::bytes>(h))
    throw nb::type_error((std::string(name) + ": expected " + std::to_string(N) + " " + what + ", got " +
                          nb::type_name(h.type()).c_str())
                             .c_str());
  const std::size_t n = nb::len(h);
  if (n != std::size_t(N))
    throw nb::type_error(
        (std::string(name) + ": expected " + std::to_string(N) + " " + what + ", got " + std::to_string(n)).c_str());
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) {
    const nb::object item = h[nb::int_(i)];
    if (nb::isinstance<nb::str>(item) || !nb::try_cast<double>(item, out[i]))
      throw nb::type_error((std::string(name) + "[" + std::to_string(i) + "]: expected a number, got " +
                            nb::type_name(item.type()).c_str())
                               .c_str());
  }
  return out;
}

}  // namespace bioquad::python
