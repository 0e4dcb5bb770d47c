#pragma once
/// @file summary.hpp
/// The run summary: a short human table (stderr) and a JSON document (--summary).

#include <bioquad/sim/metrics.hpp>
#include <bioquad/sim/output.hpp>

#include <optional>
#include <string>
#include <variant>

namespace bioquad::sim {

/// One summary metric: one table drives the text, the JSON and the campaign rows.
struct MetricField {
  const char* key;    ///< JSON key (docs/simulator.md, "Summary metrics")
  const char* label;  ///< text label
  const char* unit;
  std::variant<double Metrics::*, std::optional<double> Metrics::*> member;

  std::optional<double> of(const Metrics& m) const {
    return std::visit([&m](auto p) -> std::optional<double> { return m.*p; }, member);
  }
};
struct MetricFields {
  const MetricField* first;
  const MetricField* last;
  const MetricField* begin() const noexcept { return first; }
  const MetricField* end() const noexcept { return last; }
};
/// Every summary metric, in JSON order.
const MetricFields& summary_metrics() noexcept;

struct RunSummary {
  const Scenario& scenario;
  const RunResult& result;
  const Metrics& metrics;
};

/// A few aligned lines for a terminal, each ending in '\n'.
std::string format_summary(const RunSummary& s);
/// One JSON object; absent optional metrics are null.
void write_summary_json(BufferedWriter& out, const RunSummary& s);

}  // namespace bioquad::sim
