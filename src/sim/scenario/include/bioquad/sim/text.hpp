#pragma once
/// @file text.hpp
/// The simulator's text helpers, written once: printf-style formatting into a string, numbers and vectors
/// as text, joined lists. Messages, the CSV metadata descriptions, scenario files and the command-line
/// tools use these.

#include <Eigen/Core>

#include <string>
#include <string_view>

namespace bioquad::sim::text {

/// printf into a std::string, of any length.
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

/// x with `digits` significant digits ("%.<digits>g"). digits = 0: the shortest text that reads back as x,
/// a whole number below 1e15 as an integer (no exponent, no point).
std::string number(double x, int digits = 6);

/// The elements of v as number(v[i], digits), separated by sep: "1 2 3", "1, 2, 3".
template <typename Derived>
std::string numbers(const Eigen::MatrixBase<Derived>& v, std::string_view sep = " ", int digits = 6) {
  std::string out;
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i == 0 ? "" : std::string(sep)) + number(double(v[i]), digits);
  return out;
}

/// items (anything a std::string is made from) separated by sep: "a, b, c".
template <typename Items> std::string join(const Items& items, std::string_view sep = ", ") {
  std::string out;
  bool first = true;
  for (const auto& item : items) {
    if (!first) out += sep;
    out += std::string(item);
    first = false;
  }
  return out;
}

}  // namespace bioquad::sim::text
