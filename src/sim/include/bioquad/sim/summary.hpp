#pragma once
/// @file summary.hpp
/// The run summary: a short human table (stderr) and a JSON document (--summary).

#include <bioquad/sim/metrics.hpp>
#include <bioquad/sim/output.hpp>

#include <string>

namespace bioquad::sim {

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
