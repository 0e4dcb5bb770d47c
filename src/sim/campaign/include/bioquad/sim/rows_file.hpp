#pragma once
/// @file rows_file.hpp
/// A campaign's rows file (docs/campaign.md, "Running"): metadata lines "# key=value", the line of
/// column names, one row per (flight, controller). The reader, the one validator that --resume and merge
/// share, and the writer of a run (created new, or reopened after its complete rows), with the file
/// descriptor owned (UniqueFd).

#include <bioquad/sim/campaign.hpp>
#include <bioquad/sim/output.hpp>
#include <bioquad/sim/read_file.hpp>

#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace bioquad::sim {

/// The text of a rows file split into its parts.
struct RowsFile {
  std::vector<std::string> meta;   ///< the metadata lines, without "# "
  std::string header;              ///< the line of column names
  std::vector<std::string> rows;   ///< the complete rows (each ended by a newline in the file)
  bool partial = false;            ///< the last line has no newline (cut by a kill)
  std::size_t complete_bytes = 0;  ///< length of the text up to the last newline
  /// The value of metadata key, "" if absent.
  std::string meta_value(const std::string& key) const;
};
RowsFile split_rows(const std::string& text);

/// (flight, index of the controller in the campaign's list): a row's key.
using RowKey = std::pair<long long, std::size_t>;

/// What the rows of a file must be: of these controllers, of flights [first, last), each key once.
struct RowsScope {
  std::vector<std::string> controllers;
  long long first = 0, last = 0;
  std::string flights_text;  ///< how messages name the range, e.g. "shard 2/8, flights [12, 24)"
};
/// Checks every row of f (the same checks for --resume and merge): a whole row of the header's columns,
/// a controller of the scope, a flight in its range, no key twice (also against the keys already in
/// `keys`, which it adds to). nullopt, or the first problem as "'PATH': line N ...".
std::optional<std::string> check_rows(const RowsFile& f, const std::string& path, const RowsScope& scope,
                                      std::set<RowKey>& keys);

/// The rows file of a campaign run, open for appending whole rows (one write(2) each).
class RowsWriter {
 public:
  /// Creates `path` (it must not exist) and writes `header`; or with `resume`, reopens it, checks its
  /// metadata against `header` and its rows against `scope`, returns their keys in `done`, drops a row cut
  /// by a kill and appends after the complete ones. The file is locked (flock) for the life of the
  /// writer: a second process on it is refused. On failure: nullopt, `error` (one line) and `io` set when
  /// the problem was writing (exit 3), not the input (exit 2).
  static std::optional<RowsWriter> open(const std::string& path, const std::string& header, bool resume,
                                        const RowsScope& scope, std::set<RowKey>& done, std::string& error, bool& io);
  /// Appends one row (text ending in '\n'); false with the errno kept (the first failure sticks).
  bool append(const std::string& row);
  /// Closes the file: false (with error()) if a write or the close failed.
  bool close();
  int error() const noexcept { return error_; }

 private:
  explicit RowsWriter(UniqueFd fd) noexcept : fd_(std::move(fd)) {}
  UniqueFd fd_;
  int error_ = 0;
};

}  // namespace bioquad::sim

namespace bioquad::sim {

/// The rows files of a campaign's shards merged into one rows file's text: the first file's metadata
/// with "shard=merged", its column line, and every row once, sorted by flight and controller (the
/// controllers' order). `files` holds (path, text) pairs. nullopt with `error` (one line) for a file that
/// is not a rows file or ends in a partial row, files of different campaigns, a row that check_rows()
/// refuses, or a missing row.
std::optional<std::string> merge_rows(const std::vector<std::pair<std::string, std::string>>& files,
                                      std::string& error);

/// The rows files `paths` of a campaign's shards (each added to `files` as an input, which no output may name),
/// read and merged by merge_rows(); nullopt and `error` for a file that cannot be read or a set it refuses.
std::optional<std::string> merge_rows_files(OutputSet& files, const std::vector<std::string>& paths,
                                            std::string& error);

/// The inputs of a campaign run no output may name: the campaign file and a base scenario file.
bool add_campaign_inputs(OutputSet& files, const std::string& campaign_file, const Campaign& c, std::string& error);

/// Checks every output of a campaign run, the rows file `rows_path` and each trajectory file the run may
/// write (trajectory_paths()), against the inputs and each other by identity, before anything is flown;
/// makes the trajectory directory first when the run writes trajectories (`made`: it was new, for the
/// caller to remove if the run is refused). The first problem (one line), or nullopt.
std::optional<std::string> check_campaign_outputs(const std::string& campaign_file, const Campaign& c,
                                                  const CampaignRun& run, const std::string& rows_path, bool& made);

/// The rows file of shard `shard` ("K/M") of a campaign run, for bioquad_campaign: every output checked
/// (check_campaign_outputs()), then the writer opened (RowsWriter::open(), with --resume's rows in `done`)
/// under the run's header and scope. nullopt with `error` (`io`: an I/O failure, not bad input) when either
/// fails; a trajectory directory made for the run is then removed.
std::optional<RowsWriter> open_campaign_rows(const std::string& campaign_file, const Campaign& c,
                                             const CampaignRun& run, const std::string& rows_path,
                                             const std::string& shard, bool resume, std::set<RowKey>& done,
                                             std::string& error, bool& io);

}  // namespace bioquad::sim
