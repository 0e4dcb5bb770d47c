#pragma once
/// @file csv.hpp
/// The trajectory CSV (schema: docs/simulator.md, "CSV"): `# key=value` metadata lines, one header row,
/// one row per log sample, and a final `# end=...` line.

#include <bioquad/sim/output.hpp>
#include <bioquad/sim/simulator.hpp>

#include <string>
#include <vector>

namespace bioquad::sim {

/// The trajectory columns in CSV order: the header row's names.
const std::vector<std::string>& csv_columns();
/// One row's values for a sample, csv_columns().size() of them, exactly as the CSV writes them (the Python
/// package's simulate() returns these, so its columns and the CSV's are the same numbers).
void csv_values(const Sample& sample, double* out);

/// Writes `# key=value` lines naming the version, scenario, controller and every parameter of `s`.
void write_metadata(BufferedWriter& out, const Scenario& s);

/// Logs every log_decimation(s)-th control sample; stops the run on a write error.
class CsvWriter final : public SampleObserver {
 public:
  /// Writes the metadata and the header row.
  CsvWriter(BufferedWriter& out, const Scenario& s);
  bool on_sample(const Sample& sample) override;
  /// Writes `# end=<status> t=<t_end_s>[ reason=<fault>]` and flushes; false on a write error.
  bool finish(const RunResult& result);

 private:
  BufferedWriter& out_;
  long long decimation_;
};

}  // namespace bioquad::sim
