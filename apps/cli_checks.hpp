#pragma once
// bioquad_sim's checks of its options' values, as CLI11 validators: each names the value and the range or
// the names it must be in (docs/simulator.md, "Options").
#include <bioquad/sim/external_controller.hpp>
#include <bioquad/sim/scenario.hpp>
#include <bioquad/sim/text.hpp>

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bioquad::sim::cli {

using text::join;

/// A value in the range, checked on the text (CLI11's own conversion accepts nan and inf): a finite number
/// for T = double, a decimal whole number for an integer T.
template <typename T> CLI::Validator in_range(Range r) {
  constexpr bool whole = std::is_integral_v<T>;
  const std::string range = text::format("[%g, %g]", r.lo, r.hi);
  const std::string description = std::string(whole ? "INTEGER" : "NUMBER") + " in " + range;
  return CLI::Validator(
      [r, range, description](std::string& input) -> std::string {
        T x{};
        const auto [end, ec] = std::from_chars(input.data(), input.data() + input.size(), x);
        const bool read = ec == std::errc() && end == input.data() + input.size() && std::isfinite(double(x));
        if (whole) return read && r.contains(double(x)) ? "" : "'" + input + "' is not a whole number in " + range;
        if (!read) return "'" + input + "' is not a finite number";
        if (!r.contains(double(x))) return "'" + input + "' is out of range, expected " + description;
        return {};
      },
      description);
}

/// A controller's name (external_controller.hpp): a pair, or an external controller this program links.
CLI::Validator controller_name_check() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        Scenario named;
        return set_controller_by_name(named, text, '\'').value_or("");
      },
      join(all_controller_names()));
}

/// A seed: a decimal whole number in [0, max_seed], the range of the scenario's seed keys (scenario.hpp);
/// nullopt for anything else ("-1", "1e3", "0x10"). Leading zeros are decimal: "010" is 10 (the option is
/// kept as text so CLI11 never reads it as octal).
std::optional<std::uint64_t> parse_seed(const std::string& text) {
  std::uint64_t n = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n, 10);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || n > max_seed) return std::nullopt;
  return n;
}

CLI::Validator seed_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (!parse_seed(text)) return "'" + text + "' is not a whole number in " + seed_range_text;
        return {};
      },
      std::string("INTEGER in ") + seed_range_text);
}

/// One of `names` (static strings: the tables of the library and the schema).
CLI::Validator one_of(const char* what, const std::vector<std::string_view>& names) {
  return CLI::Validator(
      [what, names](std::string& text) -> std::string {
        for (const auto& n : names)
          if (n == text) return {};
        return "unknown " + std::string(what) + " '" + text + "' (one of: " + join(names) + ")";
      },
      join(names));
}

}  // namespace bioquad::sim::cli
