// bioquad_campaign: flies a campaign of randomized flights per controller (docs/campaign.md) over the
// campaign library (bioquad/sim/campaign.hpp), and merges shard files.
//   bioquad_campaign FILE.toml --out runs.csv [--threads N] [--shard K/M] [--resume] [--trajectories ...]
//   bioquad_campaign FILE.toml --rerun FLIGHT --controller NAME      (prints the bioquad_sim command)
//   bioquad_campaign merge --out all.csv SHARD.csv...
#include <bioquad/sim/campaign.hpp>
#include <bioquad/sim/escape.hpp>
#include <bioquad/sim/output.hpp>
#include <bioquad/sim/schema.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <new>
#include <set>
#include <sstream>
#include <sys/file.h>
#include <sys/stat.h>
#include <thread>
#include <unistd.h>

namespace {

using namespace bioquad::sim;

/// docs/campaign.md, "Exit status": 2 bad input (nothing written), 3 an output could not be written,
/// 130 interrupted by SIGINT or SIGTERM (--resume finishes it).
constexpr int exit_ok = 0, exit_usage = 2, exit_io = 3, exit_interrupted = 130;

/// Every message of the program goes through here: one line, whatever text from the input it holds.
void report(const char* kind, const std::string& what) {
  std::fprintf(stderr, "bioquad_campaign: %s%s\n", kind, one_line(what).c_str());
}

int usage_error(const std::string& what) {
  report("error: ", what);
  return exit_usage;
}

int io_error(const std::string& what) {
  report("error: ", what);
  return exit_io;
}

/// Standard output is flushed and checked before every exit that wrote to it (as bioquad_sim does).
int finish_stdout(int status) {
  const int err = flush_standard_output();
  if (err == 0) return status;
  report("error: ", std::string("cannot write standard output: ") + std::strerror(err));
  return status == exit_ok || status == exit_usage ? exit_io : status;
}

std::atomic<bool> stop_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");
extern "C" void on_signal(int) { stop_requested.store(true); }

/// "K/M" with 1 <= K <= M, whole numbers, nothing else.
bool parse_shard(const std::string& text, long long& k, long long& m) {
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) return false;
  const char* b = text.data();
  const auto [e1, c1] = std::from_chars(b, b + slash, k);
  const auto [e2, c2] = std::from_chars(b + slash + 1, b + text.size(), m);
  return c1 == std::errc() && c2 == std::errc() && e1 == b + slash && e2 == b + text.size() && slash > 0 &&
         m >= 1 && k >= 1 && k <= m;
}

/// The rows file of a run: metadata, header, rows. Splits the text into its metadata lines (without
/// "# "), the header line and the complete rows; `partial` is set when the last line has no newline.
struct RowsFile {
  std::vector<std::string> meta;
  std::string header;
  std::vector<std::string> rows;
  bool partial = false;
  std::size_t complete_bytes = 0;  ///< length of the text up to the last newline
};

RowsFile split_rows(const std::string& text) {
  RowsFile f;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) {
      f.partial = true;
      break;
    }
    const std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    f.complete_bytes = pos;
    if (f.header.empty() && line.rfind("# ", 0) == 0) f.meta.push_back(line.substr(2));
    else if (f.header.empty()) f.header = line;
    else f.rows.push_back(line);
  }
  return f;
}

std::string meta_value(const RowsFile& f, const std::string& key) {
  for (const std::string& m : f.meta)
    if (m.rfind(key + "=", 0) == 0) return m.substr(key.size() + 1);
  return "";
}

/// (flight, controller) of a row: its first two fields.
bool row_key(const std::string& row, long long& flight, std::string& controller) {
  const std::size_t c1 = row.find(','), c2 = row.find(',', c1 + 1);
  if (c1 == std::string::npos || c2 == std::string::npos) return false;
  const auto [end, ec] = std::from_chars(row.data(), row.data() + c1, flight);
  controller = row.substr(c1 + 1, c2 - c1 - 1);
  return ec == std::errc() && end == row.data() + c1;
}

/// A row as the campaign writes it (campaign.cpp, format_row): the header's number of fields, the last
/// one (the reason) quoted with its quotes doubled, no other field holding a comma or a quote. A row
/// damaged inside the file (not cut at its end by a kill) would otherwise be kept by --resume and merge.
bool row_shape_ok(const std::string& row, std::size_t columns) {
  const std::size_t open = row.find(",\"");
  if (open == std::string::npos || row.size() < open + 3 || row.back() != '"') return false;
  if (std::size_t(std::count(row.begin(), row.begin() + std::ptrdiff_t(open), ',')) + 2 != columns) return false;
  for (std::size_t i = open + 2; i + 1 < row.size(); ++i)
    if (row[i] == '"' && (row[++i] != '"' || i + 1 >= row.size())) return false;
  return true;
}

std::size_t column_count(const std::string& header) {
  return std::size_t(std::count(header.begin(), header.end(), ',')) + 1;
}

std::optional<std::string> read_all(const std::string& path, std::string& error) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) {
    error = "cannot read '" + path + "': " + (errno != 0 ? std::strerror(errno) : "not a regular file");
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) {
    error = "cannot read '" + path + "'";
    return std::nullopt;
  }
  return text.str();
}

bool write_all(int fd, const std::string& s) {
  int err = 0;
  const bool ok = bioquad::sim::write_all(fd, s, err);
  errno = err;
  return ok;
}

/// Progress on stderr: a bar with rate and ETA on a terminal, a plain line every 10 s otherwise.
class Progress {
 public:
  Progress(long long total, bool quiet) : total_(total), quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0) {}
  void row(long long steps) {
    ++done_;
    steps_ += steps;
    if (quiet_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < (tty_ ? std::chrono::milliseconds(200) : std::chrono::milliseconds(10000)) && done_ < total_)
      return;
    last_ = now;
    print(now, done_ == total_);
    printed_final_ = done_ == total_;
  }
  void finish() {
    if (!quiet_ && !printed_final_) print(std::chrono::steady_clock::now(), true);
  }

 private:
  void print(std::chrono::steady_clock::time_point now, bool final) {
    const double s = std::chrono::duration<double>(now - start_).count();
    const double rate = s > 0 ? double(done_) / s : 0;
    const double eta = rate > 0 ? double(total_ - done_) / rate : 0;
    const double pct = total_ > 0 ? 100.0 * double(done_) / double(total_) : 100;
    char line[256];
    if (tty_) {
      char bar[31];
      const int full = int(pct * 30 / 100);
      for (int i = 0; i < 30; ++i) bar[i] = i < full ? '#' : '.';
      bar[30] = 0;
      std::snprintf(line, sizeof line, "\r[%s] %5.1f %% %lld/%lld rows, %.1f rows/s, %.2f M drone-steps/s, ETA %.0f s\033[K",
                    bar, pct, done_, total_, rate, s > 0 ? double(steps_) / s * 1e-6 : 0.0, eta);
      std::fputs(line, stderr);
      if (final) std::fputc('\n', stderr);
    } else {
      std::snprintf(line, sizeof line, "bioquad_campaign: %lld/%lld rows (%.1f %%), %.1f rows/s, %.2f M drone-steps/s, ETA %.0f s\n",
                    done_, total_, pct, rate, s > 0 ? double(steps_) / s * 1e-6 : 0.0, eta);
      std::fputs(line, stderr);
    }
  }
  long long total_, done_ = 0, steps_ = 0;
  bool quiet_, tty_, printed_final_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_ = start_;
};


/// The exit codes of a CLI11 parse: help and version print and exit 0, anything else is bad input.
std::optional<int> parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return finish_stdout(app.exit(e));
  } catch (const CLI::CallForVersion& e) {
    return finish_stdout(app.exit(e));
  } catch (const CLI::ParseError& e) {
    return usage_error(e.what());
  }
  return std::nullopt;
}

const char* const exit_status_help =
    "Exit status: 0 done (flights that fail their criteria are results, not errors); 2 bad input, nothing "
    "written; 3 an output could not be written; 130 interrupted by SIGINT or SIGTERM (a campaign run: --resume "
    "finishes it; merge and --rerun end with the signal's status). "
    "docs/campaign.md";

int merge_main(int argc, char** argv) {
  CLI::App app("bioquad_campaign merge: joins the rows files of a campaign's shards into one, sorted by flight "
               "and controller; refuses a set with a missing or a duplicated flight, or files of different "
               "campaigns",
               "bioquad_campaign merge");
  app.footer(exit_status_help);
  std::string out;
  std::vector<std::string> inputs;
  app.add_option("--out", out, "Merged rows file ('-': standard output); must not exist")->required();
  app.add_option("files", inputs, "Rows files of the shards (any order)")->required();
  if (auto status = parse(app, argc, argv)) return *status;
  if (out.empty()) return usage_error("--out: an empty file name");
  struct Key {
    long long flight;
    std::size_t controller;
    bool operator<(const Key& o) const { return flight != o.flight ? flight < o.flight : controller < o.controller; }
  };
  std::map<Key, std::string> rows;
  std::string fingerprint, header, first, campaign, version;
  std::vector<std::string> controllers;
  long long flights = 0;
  OutputSet files;
  std::string error;
  for (const std::string& path : inputs) {
    if (!files.add_input("shard file '" + path + "'", path, error)) return usage_error(error);
    const std::optional<std::string> text = read_all(path, error);
    if (!text) return usage_error(error);
    const RowsFile f = split_rows(*text);
    if (f.header.empty() || meta_value(f, "fingerprint").empty())
      return usage_error("'" + path + "' is not a bioquad_campaign rows file");
    if (f.partial) return usage_error("'" + path + "' ends in a partial row: finish its shard with --resume first");
    if (first.empty()) {
      first = path;
      fingerprint = meta_value(f, "fingerprint");
      header = f.header;
      campaign = meta_value(f, "campaign");
      version = meta_value(f, "bioquad_campaign");
      std::istringstream names(meta_value(f, "controllers"));
      for (std::string n; names >> n;) controllers.push_back(n);
      const std::string n = meta_value(f, "flights");
      const auto [end, ec] = std::from_chars(n.data(), n.data() + n.size(), flights);
      if (ec != std::errc() || end != n.data() + n.size() || flights < 1 || controllers.empty())
        return usage_error("'" + path + "' is not a bioquad_campaign rows file (its flights or controllers line)");
    } else if (meta_value(f, "fingerprint") != fingerprint || f.header != header) {
      return usage_error("'" + path + "' is from another campaign than '" + first + "' (fingerprint " +
                         meta_value(f, "fingerprint") + ", not " + fingerprint + ")");
    }
    for (std::size_t line = 0; line < f.rows.size(); ++line) {
      const std::string& row = f.rows[line];
      if (!row_shape_ok(row, column_count(header)))
        return usage_error("'" + path + "': line " + std::to_string(f.meta.size() + 2 + line) +
                           " is not a whole row of its header's columns (a damaged file): " + row.substr(0, 60));
      long long flight = 0;
      std::string name;
      std::size_t ci = controllers.size();
      if (row_key(row, flight, name))
        for (std::size_t i = 0; i < controllers.size(); ++i)
          if (controllers[i] == name) ci = i;
      if (ci == controllers.size() || flight < 0 || flight >= flights)
        return usage_error("'" + path + "': a row that is not of this campaign: " + row.substr(0, 60));
      if (!rows.emplace(Key{flight, ci}, row).second)
        return usage_error("flight " + std::to_string(flight) + " with " + name + " is in more than one row ('" +
                           path + "')");
    }
  }
  const long long expected = flights * (long long)controllers.size();
  if ((long long)rows.size() != expected)
    for (long long i = 0; i < flights; ++i)
      for (std::size_t c = 0; c < controllers.size(); ++c)
        if (rows.count(Key{i, c}) == 0)
          return usage_error("flight " + std::to_string(i) + " with " + controllers[c] + " is missing (" +
                             std::to_string(expected - (long long)rows.size()) + " of " + std::to_string(expected) +
                             " rows missing in all)");
  if (out != "-") {
    struct stat st {};
    if (::lstat(out.c_str(), &st) == 0) return usage_error("--out: '" + out + "' exists: remove it first");
  }
  OutputFile* file = files.add_output("--out", out, error);
  if (file == nullptr) return usage_error(error);
  std::string names;
  for (const std::string& n : controllers) names += (names.empty() ? "" : " ") + n;
  BufferedWriter w(file->fd());
  w.put("# bioquad_campaign=" + version + "\n# campaign=" + campaign + "\n# fingerprint=" + fingerprint +
        "\n# flights=" + std::to_string(flights) + "\n# controllers=" + names + "\n# shard=merged\n" + header + "\n");
  for (const auto& [key, row] : rows) w.put(row).put('\n');
  if (!w.flush()) {
    files.abandon();
    return io_error("cannot write '" + out + "': " + std::strerror(w.error()));
  }
  if (!files.commit_all(error)) {
    files.abandon();
    return io_error(error);
  }
  return finish_stdout(exit_ok);
}

struct Options {
  std::string file, out, shard = "1/1", trajectories, trajectory_dir, controller, scenario_out;
  int threads = 0;
  long long rerun = -1;
  bool resume = false, quiet = false;
};

/// Takes the rows file for this process (flock, released when it exits): a second bioquad_campaign on the
/// same --out (a --resume while the first still runs: a requeued Slurm task, the same command in two
/// terminals) would append the same flights again. false (reported) when another process holds it; a
/// file system without locks is not an error.
bool lock_rows(int fd, const std::string& path) {
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0 || errno != EWOULDBLOCK) return true;
  usage_error("--out: '" + path +
              "' is being written by another bioquad_campaign: let it finish, or stop it and --resume");
  return false;
}

/// The rows file of a run: created new (it must not exist), or with --resume reopened for appending after
/// its complete rows, which are returned in `done`. No output may be an input (the campaign file, a base
/// scenario file). Returns the descriptor, or -1 with `status` set (the error was reported).
int open_rows(const Options& o, const Campaign& c, const std::string& header, const std::string& shard_text,
              std::set<std::pair<long long, std::size_t>>& done, int& status) {
  status = exit_usage;
  std::string error;
  if (o.out == "-") {
    usage_error("--out: standard output cannot be resumed or merged; name a file");
    return -1;
  }
  std::vector<std::pair<std::string, std::string>> inputs = {{"the campaign file", o.file}};
  if (c.base_origin.rfind("builtin:", 0) != 0) inputs.emplace_back("the base scenario file", c.base_origin);
  const std::optional<FileIdentity> out_id = identify(o.out, error);
  if (!out_id) {
    usage_error(error);
    return -1;
  }
  for (const auto& [label, path] : inputs) {
    const std::optional<FileIdentity> in_id = identify(path, error);
    if (in_id && same_file(*in_id, *out_id)) {
      usage_error("--out: '" + o.out + "' is " + label + " (an input)");
      return -1;
    }
  }
  struct stat st {};
  const bool exists = ::lstat(o.out.c_str(), &st) == 0;
  if (exists && !o.resume) {
    usage_error("--out: '" + o.out + "' exists: --resume finishes it, or remove it first");
    return -1;
  }
  if (!exists) {
    const int fd = ::open(o.out.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) {
      usage_error("--out: cannot create '" + o.out + "': " + std::strerror(errno));
      return -1;
    }
    if (!lock_rows(fd, o.out)) {  // a --resume took it between our create and lock: it is that one's now
      ::close(fd);
      return -1;
    }
    if (!write_all(fd, header)) {
      const int err = errno;
      ::close(fd);
      ::unlink(o.out.c_str());  // only the header: nothing of value is lost
      status = io_error("cannot write '" + o.out + "': " + std::strerror(err));
      return -1;
    }
    return fd;
  }
  if (!S_ISREG(st.st_mode)) {
    usage_error("--resume: '" + o.out + "' is not a regular file");
    return -1;
  }
  // Opened and locked before it is read: what is read is what no other process appends to.
  const int fd = ::open(o.out.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    usage_error("--resume: cannot open '" + o.out + "' for appending: " + std::strerror(errno));
    return -1;
  }
  if (!lock_rows(fd, o.out)) {
    ::close(fd);
    return -1;
  }
  const std::optional<std::string> text = read_all(o.out, error);
  if (!text) {
    ::close(fd);
    usage_error("--resume: " + error);
    return -1;
  }
  const RowsFile f = split_rows(*text);
  const RowsFile expected = split_rows(header);
  // A file killed while its header was written is a prefix of the header: written again.
  const bool header_only = header.compare(0, text->size(), *text) == 0;
  if (!header_only && f.meta == expected.meta && f.header != expected.header) {
    ::close(fd);
    usage_error("--resume: '" + o.out + "': its column line is not this campaign's, with the same metadata (a damaged file)");
    return -1;
  }
  if (!header_only && (f.meta != expected.meta || f.header != expected.header)) {
    ::close(fd);
    usage_error("--resume: '" + o.out + "' holds rows of another campaign or shard (fingerprint " +
                meta_value(f, "fingerprint") + ", shard " + meta_value(f, "shard") + "; this is " + c.fingerprint +
                ", shard " + shard_text + ")");
    return -1;
  }
  if (!header_only)
    for (std::size_t line = 0; line < f.rows.size(); ++line) {
      const std::string& row = f.rows[line];
      if (!row_shape_ok(row, column_count(f.header))) {
        ::close(fd);
        usage_error("--resume: '" + o.out + "': line " + std::to_string(f.meta.size() + 2 + line) +
                    " is not a whole row of its header's columns (a damaged file; delete that line to fly it again): " +
                    row.substr(0, 60));
        return -1;
      }
      long long flight = 0;
      std::string name;
      std::size_t ci = c.controllers.size();
      if (row_key(row, flight, name))
        for (std::size_t i = 0; i < c.controllers.size(); ++i)
          if (c.controllers[i].name == name) ci = i;
      if (ci == c.controllers.size()) {
        ::close(fd);
        usage_error("--resume: '" + o.out + "' has a row that is not of this campaign: " + row.substr(0, 60));
        return -1;
      }
      if (!done.emplace(flight, ci).second) {
        ::close(fd);
        usage_error("--resume: '" + o.out + "' holds flight " + std::to_string(flight) + " with " + name + " twice");
        return -1;
      }
    }
  // A row cut by the kill is dropped (its flight is flown again).
  const off_t keep = header_only ? 0 : off_t(f.complete_bytes);
  if (::ftruncate(fd, keep) != 0 || ::lseek(fd, 0, SEEK_END) < 0) {
    const int err = errno;
    ::close(fd);
    usage_error("--resume: cannot open '" + o.out + "' for appending: " + std::strerror(err));
    return -1;
  }
  if (header_only && !write_all(fd, header)) {
    const int err = errno;
    ::close(fd);
    status = io_error("cannot write '" + o.out + "': " + std::strerror(err));
    return -1;
  }
  return fd;
}

int run_main(int argc, char** argv) {
  CLI::App app("bioquad_campaign: randomized flights of a scenario per controller, sharded (docs/campaign.md)\n"
               "  bioquad_campaign FILE.toml --out ROWS.csv [--threads N] [--shard K/M] [--resume]\n"
               "  bioquad_campaign FILE.toml --rerun I --controller NAME\n"
               "  bioquad_campaign merge --out ALL.csv SHARD.csv...",
               "bioquad_campaign");
  app.footer(exit_status_help);
  Options o;
  app.add_option("file", o.file, "Campaign file FILE.toml")->required();
  CLI::Option* out_opt = app.add_option("--out", o.out, "Rows file (CSV, one row per flight and controller); must not exist unless --resume");
  app.add_option("--threads", o.threads, "Worker threads (default: the machine's cores)")
      ->check(CLI::Range(1, 1024));
  app.add_option("--shard", o.shard, "Fly shard K of M (1-based), e.g. --shard 3/8")->capture_default_str();
  app.add_flag("--resume", o.resume, "Finish an interrupted --out file: keep its rows, fly the missing ones");
  app.add_option("--trajectories", o.trajectories, "Trajectory CSVs: none, failed or all (default: the file's)")
      ->check(CLI::IsMember({"none", "failed", "all"}));
  app.add_option("--trajectory-dir", o.trajectory_dir, "Where trajectories go (default: OUT.trajectories)");
  CLI::Option* rerun_opt = app.add_option("--rerun", o.rerun, "Print the bioquad_sim command that flies flight I alone, then exit")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--controller", o.controller, "With --rerun: the controller");
  CLI::Option* scenario_out_opt = app.add_option(
      "--scenario-out", o.scenario_out,
      "With --rerun: also write the flight's complete scenario file there ('-': standard output); "
      "bioquad_sim --scenario FILE flies it");
  app.add_flag("--quiet", o.quiet, "No progress on stderr");
  app.set_version_flag("--version", std::string("bioquad_campaign ") + BIOQUAD_VERSION_STRING);
  if (auto status = parse(app, argc, argv)) return *status;
  long long k = 1, m = 1;
  if (!parse_shard(o.shard, k, m))
    return usage_error("--shard: '" + o.shard + "' is not K/M with whole numbers 1 <= K <= M");
  if (rerun_opt->count() > 0 && out_opt->count() > 0)
    return usage_error("--rerun cannot be combined with --out (it only prints, then exits)");
  if (scenario_out_opt->count() > 0 && rerun_opt->count() == 0)
    return usage_error("--scenario-out needs --rerun I --controller NAME");
  std::string error;
  const std::optional<Campaign> c = load_campaign_file(o.file, error);
  if (!c) return usage_error(error);

  if (rerun_opt->count() > 0) {
    if (o.rerun >= c->flights)
      return usage_error("--rerun: flight " + std::to_string(o.rerun) + " is not in [0, " + std::to_string(c->flights) + ")");
    std::size_t ci = c->controllers.size();
    for (std::size_t i = 0; i < c->controllers.size(); ++i)
      if (c->controllers[i].name == o.controller) ci = i;
    if (ci == c->controllers.size())
      return usage_error("--controller: '" + o.controller + "' is not a controller of the campaign");
    const FlightSample f = sample_flight(*c, o.rerun);
    if (scenario_out_opt->count() > 0) {
      install_temp_cleanup();  // SIGINT and SIGTERM too: nothing here to finish, only a temporary to remove
      std::string why;
      const std::optional<Scenario> s = flight_scenario(*c, f, ci, why);
      if (!s) return usage_error("--rerun: flight " + std::to_string(o.rerun) + " is invalid: " + why);
      OutputSet files;
      if (!files.add_input("the campaign file", o.file, error)) return usage_error(error);
      if (c->base_origin.rfind("builtin:", 0) != 0 && !files.add_input("the base scenario file", c->base_origin, error))
        return usage_error(error);
      OutputFile* file = files.add_output("--scenario-out", o.scenario_out, error);
      if (file == nullptr) return usage_error(error);
      BufferedWriter w(file->fd());
      w.put("# flight " + std::to_string(o.rerun) + " of campaign '" + one_line(c->name) + "' (fingerprint " +
            c->fingerprint + ") with " + c->controllers[ci].name + "\n");
      w.put(scenario_toml(*s));
      if (!w.flush()) {
        files.abandon();
        return io_error("cannot write '" + o.scenario_out + "': " + std::strerror(w.error()));
      }
      if (!files.commit_all(error)) {
        files.abandon();
        return io_error(error);
      }
      if (o.scenario_out == "-") return finish_stdout(exit_ok);
    }
    std::printf("%s\n", rerun_command(*c, f, ci).c_str());
    return finish_stdout(exit_ok);
  }
  if (o.out.empty()) return usage_error(out_opt->count() > 0 ? "--out: an empty file name" : "--out is required");

  const std::string shard_text = std::to_string(k) + "/" + std::to_string(m);
  const std::string header = row_header(*c, shard_text);
  std::set<std::pair<long long, std::size_t>> done;
  CampaignRun run;
  shard_range(c->flights, k, m, run.first, run.last);
  run.trajectories = c->trajectories;
  if (!o.trajectories.empty())
    for (Trajectories t : {Trajectories::none, Trajectories::failed, Trajectories::all})
      if (o.trajectories == trajectories_name(t)) run.trajectories = t;
  run.trajectory_dir = o.trajectory_dir.empty() ? o.out + ".trajectories" : o.trajectory_dir;
  // The trajectory directory is made before the rows file, so that one it cannot be made in is bad input
  // with nothing written (and removed again if the rows file is refused).
  bool made_dir = false;
  if (run.trajectories != Trajectories::none) {
    struct stat st {};
    if (::stat(run.trajectory_dir.c_str(), &st) == 0 ? !S_ISDIR(st.st_mode) : errno != ENOENT)
      return usage_error("--trajectory-dir: '" + run.trajectory_dir + "' is not a directory");
    if (::mkdir(run.trajectory_dir.c_str(), 0755) == 0) made_dir = true;
    else if (errno != EEXIST)
      return usage_error("--trajectory-dir: cannot create '" + run.trajectory_dir + "': " + std::strerror(errno));
  }
  int status = exit_ok;
  const int fd = open_rows(o, *c, header, shard_text, done, status);
  if (fd < 0) {
    if (made_dir) ::rmdir(run.trajectory_dir.c_str());
    return status;
  }

  run.threads = o.threads > 0 ? o.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  run.stop = &stop_requested;
  run.done = [&done](long long flight, std::size_t ci) { return done.count({flight, ci}) > 0; };
  const long long total = (run.last - run.first) * (long long)c->controllers.size() - (long long)done.size();
  Progress progress(total, o.quiet);
  bool write_failed = false;
  int write_errno = 0;
  long long faults = 0, failed = 0, invalid = 0;
  run.on_row = [&](const FlightRow& r) {
    if (!write_failed && !write_all(fd, r.csv)) {  // one write(2) per row: a kill loses only flights in flight
      write_failed = true;
      write_errno = errno;
      stop_requested.store(true);
    }
    faults += r.status == "fault";
    invalid += r.status == "invalid";
    failed += !r.pass;
    progress.row(r.samples);
  };
  // A trajectory that cannot be written does not stop the flights (their rows are the results), but the
  // run ends with exit 3; one line for the first, a count at the end (not one line per flight).
  std::mutex trajectory_lock;  // called from the worker threads
  long long trajectory_errors = 0;
  std::string first_trajectory_error;
  run.on_trajectory_error = [&](const std::string& e) {
    const std::lock_guard<std::mutex> guard(trajectory_lock);
    if (trajectory_errors++ == 0) {
      first_trajectory_error = e;
      report("warning: ", e + " (the flights go on; further trajectory errors are counted)");
    }
  };
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
  const long long rows = run_campaign(*c, run);
  progress.finish();
  if (::close(fd) != 0 && !write_failed) {
    write_failed = true;
    write_errno = errno;
  }
  if (write_failed) return io_error("cannot write '" + o.out + "': " + std::strerror(write_errno));
  if (!o.quiet)
    report("", std::to_string(rows) + " rows written to " + o.out + " (" + std::to_string(failed) +
                   " failed the criteria: " + std::to_string(faults) + " faults, " + std::to_string(invalid) +
                   " invalid)");
  if (trajectory_errors > 0)
    report("error: ", std::to_string(trajectory_errors) + " trajectory file" + (trajectory_errors > 1 ? "s" : "") +
                          " could not be written (the first: " + first_trajectory_error +
                          "); the rows are complete, and --rerun I --controller NAME prints a flight's command");
  if (stop_requested.load() && rows < total) {
    report("interrupted: ", std::to_string(total - rows) + " of " + std::to_string(total) +
                                " rows missing; --resume finishes them");
    return exit_interrupted;
  }
  return trajectory_errors > 0 ? exit_io : exit_ok;
}

int run(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "merge") == 0) {
    install_temp_cleanup();  // SIGINT and SIGTERM too: a merge has no flights to finish, only its temporary
    return merge_main(argc - 1, argv + 1);
  }
  return run_main(argc, argv);
}

}  // namespace

int main(int argc, char** argv) {
  guard_standard_descriptors();  // before anything opens a file: a closed stdout must not become one
  // Every terminating signal removes the temporary files (trajectories, merge output) and ends the process;
  // SIGINT and SIGTERM instead stop the campaign cleanly (flights in progress finish, exit 130).
  install_temp_cleanup({SIGINT, SIGTERM});
  try {
    return run(argc, argv);
  } catch (const std::bad_alloc&) {
    report("error: ", "out of memory");
  } catch (const std::exception& e) {
    report("error: ", std::string("internal error: ") + e.what());
  }
  return exit_io;
}
