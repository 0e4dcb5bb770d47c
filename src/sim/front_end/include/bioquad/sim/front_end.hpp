#pragma once
/// @file front_end.hpp
/// What bioquad_sim and bioquad_campaign share around their argument parsing (docs/simulator.md, "Exit
/// status"; docs/campaign.md, "Exit status"): one-line messages on stderr, the check of standard output
/// before an exit, and signal handlers that respect a signal the caller ignored.

#include <bioquad/sim/campaign.hpp>
#include <bioquad/sim/csv.hpp>
#include <bioquad/sim/output.hpp>
#include <bioquad/sim/rows_file.hpp>
#include <bioquad/sim/simulator.hpp>
#include <bioquad/sim/summary.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

namespace bioquad::sim {

/// Writes text to stderr as it is. Messages are diagnostics: a stderr that cannot be written (closed, a
/// pipe whose reader has gone, a full disk) changes neither the run nor its exit status, and in
/// particular raises no SIGPIPE (blocked around the write, a pending one taken back).
void write_stderr(std::string_view text) noexcept;

/// The messages and exits of one program.
class FrontEnd {
 public:
  explicit FrontEnd(const char* program) noexcept : program_(program) {}
  /// "PROGRAM: KIND WHAT" as one line (whatever text from the input `what` holds: escape.hpp's one_line).
  void report(const char* kind, const std::string& what) const noexcept;
  /// report("error: ", what), then returns `status`.
  int error(int status, const std::string& what) const noexcept;
  /// Flushes standard output and checks it reached its descriptor: `status` if it did; otherwise the
  /// error is reported and the exit is `io_status` (a status that said success or bad input) or `status`.
  int finish_stdout(int status, int io_status, int usage_status) const noexcept;
  /// Writes `text` to the output `path` ('-': standard output) of `files`, named `label` in messages, and
  /// commits it alone: 0, or the error reported and `usage_status` (the path is refused) or `io_status`.
  int write_output(OutputSet& files, const std::string& label, const std::string& path, const std::string& text,
                   int usage_status, int io_status) const;

 private:
  const char* program_;
};

/// Installs `handler` for `sig` (sigaction, SA_RESTART) unless the process inherited `sig` ignored (a
/// job started with nohup or in the background of a non-interactive shell): an ignored SIGINT stays
/// ignored. Returns whether the handler was installed.
bool catch_signal(int sig, void (*handler)(int)) noexcept;

/// Runs body(argc, argv) on a stack of at least 8 MiB: when the stack limit (`ulimit -s`) is smaller,
/// in a thread of its own with that stack, and every thread started later (a campaign's workers) gets
/// it too (pthread_setattr_default_np); directly otherwise, or when no such thread can start. A flight
/// needs more than 48 KiB, and a thread's stack is the limit's size by default. The body's status.
int run_with_stack(int (*body)(int, char**), int argc, char** argv) noexcept;

/// The outputs of one flight (bioquad_sim): the trajectory CSV and the summary JSON, each optional,
/// checked against the scenario file and each other and created before the flight, and committed
/// together after it (output.hpp's guarantees).
class FlightOutputs {
 public:
  /// `scenario_file`: the file the run reads ("" for a built-in); `csv`, `summary`: nullptr when not
  /// asked for. The first problem, or nullopt.
  std::optional<std::string> open(const std::string& scenario_file, const std::string* csv, const std::string* summary);
  /// The CSV output, or nullptr.
  OutputFile* csv() const noexcept { return csv_; }
  /// Ends the CSV (written by `writer` into `out`, both null without a CSV), writes the summary, and
  /// commits both only when both were written. "" (every output new) or the first problem (every file
  /// output as it was).
  std::string save(CsvWriter* writer, const BufferedWriter* out, const RunSummary& summary);

 private:
  OutputSet set_;
  OutputFile *csv_ = nullptr, *summary_ = nullptr;
};

/// A flight's progress on stderr ("t = 12.3 / 100 s", when `show`), and its clean stop: on_sample()
/// returns false once `*stop` is set (by a signal handler).
class FlightProgress final : public SampleObserver {
 public:
  FlightProgress(double duration_s, bool show, const volatile std::sig_atomic_t* stop) noexcept
      : duration_s_(duration_s), show_(show), stop_(stop) {}
  ~FlightProgress();
  FlightProgress(const FlightProgress&) = delete;
  FlightProgress& operator=(const FlightProgress&) = delete;
  bool on_sample(const Sample& s) override;

 private:
  double duration_s_;
  bool show_;
  const volatile std::sig_atomic_t* stop_;
  bool printed_ = false;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

/// A campaign's progress on stderr: a bar with rate and ETA on a terminal, a plain line every 10 s
/// otherwise; nothing when quiet.
class RowProgress {
 public:
  RowProgress(long long total, bool quiet) noexcept;
  /// One more row, of `steps` drone-steps.
  void row(long long steps) noexcept;
  /// The final line, if not printed yet.
  void finish() noexcept;

 private:
  void print(std::chrono::steady_clock::time_point now, bool final) noexcept;
  long long total_, done_ = 0, steps_ = 0;
  bool quiet_, tty_, printed_final_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_ = start_;
};

/// The bookkeeping of a campaign run (bioquad_campaign): each row appended to the rows file (a failed
/// write sets `stop`), counted and shown in the progress; a trajectory error counted, the first reported
/// as a warning (the flights go on); the closing lines.
class CampaignTally {
 public:
  CampaignTally(const FrontEnd& program, RowsWriter& rows, long long total, bool quiet, std::atomic<bool>& stop)
      : program_(program), rows_(rows), progress_(total, quiet), total_(total), quiet_(quiet), stop_(stop) {}
  /// CampaignRun::on_row (called one at a time).
  void row(const FlightRow& r);
  /// CampaignRun::on_trajectory_error (called from any worker).
  void trajectory_error(const std::string& e);
  /// After the run: closes the rows file (false and `error` if a row could not be written), then reports
  /// the rows written, the trajectory errors and an interruption.
  bool finish(long long written, const std::string& path, std::string& error);
  long long trajectory_errors() const noexcept { return trajectory_errors_; }
  /// Stopped (a signal) with rows missing: --resume finishes them.
  bool interrupted(long long written) const noexcept { return stop_.load() && written < total_; }

 private:
  const FrontEnd& program_;
  RowsWriter& rows_;
  RowProgress progress_;
  long long total_;
  bool quiet_;
  std::atomic<bool>& stop_;
  long long faults_ = 0, failed_ = 0, invalid_ = 0;
  std::mutex trajectory_lock_;
  long long trajectory_errors_ = 0;
  std::string first_trajectory_error_;
};

}  // namespace bioquad::sim
