// The rows file of a campaign: reader, validator (shared by --resume and merge) and writer. docs/campaign.md.
#include <bioquad/sim/rows_file.hpp>

#include <bioquad/sim/text.hpp>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fcntl.h>
#include <sstream>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace bioquad::sim {
namespace {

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
/// damaged inside the file (not cut at its end by a kill) would otherwise be kept.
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

bool write_text(int fd, const std::string& text, int& err) { return write_all(fd, text, err); }

/// Takes the rows file for this process (flock, released when it is closed): a second bioquad_campaign on
/// the same file (a --resume while the first still runs: a requeued Slurm task, the same command in two
/// terminals) would append the same flights again. A file system without locks is not an error.
bool lock(int fd) { return ::flock(fd, LOCK_EX | LOCK_NB) == 0 || errno != EWOULDBLOCK; }

std::string busy(const std::string& path) {
  return "--out: '" + path + "' is being written by another bioquad_campaign: let it finish, or stop it and --resume";
}

}  // namespace

std::string RowsFile::meta_value(const std::string& key) const {
  for (const std::string& m : meta)
    if (m.rfind(key + "=", 0) == 0) return m.substr(key.size() + 1);
  return "";
}

RowsFile split_rows(const std::string& text) {
  RowsFile f;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) {
      f.partial = true;
      break;
    }
    std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    f.complete_bytes = pos;
    if (f.header.empty() && line.rfind("# ", 0) == 0) f.meta.push_back(line.substr(2));
    else if (f.header.empty()) f.header = std::move(line);
    else f.rows.push_back(std::move(line));
  }
  return f;
}

std::optional<std::string> check_rows(const RowsFile& f, const std::string& path, const RowsScope& scope,
                                      std::set<RowKey>& keys) {
  const std::size_t columns = column_count(f.header);
  for (std::size_t line = 0; line < f.rows.size(); ++line) {
    const std::string& row = f.rows[line];
    const std::string where = "'" + path + "': line " + std::to_string(f.meta.size() + 2 + line);
    if (!row_shape_ok(row, columns))
      return where +
             " is not a whole row of its header's columns (a damaged file; delete that line to fly it "
             "again): " +
             row.substr(0, 60);
    long long flight = 0;
    std::string name;
    std::size_t ci = scope.controllers.size();
    if (row_key(row, flight, name))
      for (std::size_t i = 0; i < scope.controllers.size(); ++i)
        if (scope.controllers[i] == name) ci = i;
    if (ci == scope.controllers.size() || flight < scope.first || flight >= scope.last)
      return where + " is a row that is not of this campaign (" + scope.flights_text + "): " + row.substr(0, 60);
    if (!keys.emplace(flight, ci).second)
      return where + ": flight " + std::to_string(flight) + " with " + name + " is in more than one row";
  }
  return std::nullopt;
}

std::optional<RowsWriter> RowsWriter::open(const std::string& path, const std::string& header, bool resume,
                                           const RowsScope& scope, std::set<RowKey>& done, std::string& error,
                                           bool& io) {
  io = false;
  int err = 0;
  struct stat st {};
  const bool exists = ::lstat(path.c_str(), &st) == 0;
  if (exists && !resume) {
    error = "--out: '" + path + "' exists: --resume finishes it, or remove it first";
    return std::nullopt;
  }
  if (!exists) {
    UniqueFd fd(::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644));
    if (!fd) {
      error = "--out: cannot create '" + path + "': " + std::strerror(errno);
      return std::nullopt;
    }
    if (!lock(fd.get())) {  // a --resume took it between our create and lock: it is that one's now
      error = busy(path);
      return std::nullopt;
    }
    if (!write_text(fd.get(), header, err)) {
      fd.close();
      ::unlink(path.c_str());  // only the header: nothing of value is lost
      error = "cannot write '" + path + "': " + std::strerror(err);
      io = true;
      return std::nullopt;
    }
    return RowsWriter(std::move(fd));
  }
  if (!S_ISREG(st.st_mode)) {
    error = "--resume: '" + path + "' is not a regular file";
    return std::nullopt;
  }
  // Opened and locked before it is read: what is read is what no other process appends to.
  UniqueFd fd(::open(path.c_str(), O_WRONLY | O_CLOEXEC));
  if (!fd) {
    error = "--resume: cannot open '" + path + "' for appending: " + std::strerror(errno);
    return std::nullopt;
  }
  if (!lock(fd.get())) {
    error = busy(path);
    return std::nullopt;
  }
  const std::optional<std::string> text = read_regular_file(path, error);
  if (!text) {
    error = "--resume: " + error;
    return std::nullopt;
  }
  const RowsFile f = split_rows(*text);
  const RowsFile expected = split_rows(header);
  // A file killed while its header was written is a prefix of the header: written again.
  const bool header_only = header.compare(0, text->size(), *text) == 0;
  if (!header_only && f.meta_value("fingerprint") == expected.meta_value("fingerprint") &&
      f.meta_value("engine") != expected.meta_value("engine")) {
    const std::string engine = f.meta_value("engine").empty() ? "scalar" : f.meta_value("engine");
    error = "--resume: '" + path + "' was flown by the " + engine + " engine: resume it with --engine " + engine;
    return std::nullopt;
  }
  if (!header_only && f.meta == expected.meta && f.header != expected.header) {
    error = "--resume: '" + path + "': its column line is not this campaign's, with the same metadata (a damaged file)";
    return std::nullopt;
  }
  if (!header_only && (f.meta != expected.meta || f.header != expected.header)) {
    error = "--resume: '" + path + "' holds rows of another campaign or shard (fingerprint " +
            f.meta_value("fingerprint") + ", shard " + f.meta_value("shard") + "; this is " +
            expected.meta_value("fingerprint") + ", shard " + expected.meta_value("shard") + ")";
    return std::nullopt;
  }
  if (!header_only)
    if (std::optional<std::string> problem = check_rows(f, path, scope, done)) {
      error = "--resume: " + *problem;
      return std::nullopt;
    }
  // A row cut by the kill is dropped (its flight is flown again).
  const off_t keep = header_only ? 0 : off_t(f.complete_bytes);
  if (::ftruncate(fd.get(), keep) != 0 || ::lseek(fd.get(), 0, SEEK_END) < 0) {
    error = "--resume: cannot open '" + path + "' for appending: " + std::strerror(errno);
    return std::nullopt;
  }
  if (header_only && !write_text(fd.get(), header, err)) {
    error = "cannot write '" + path + "': " + std::strerror(err);
    io = true;
    return std::nullopt;
  }
  return RowsWriter(std::move(fd));
}

bool RowsWriter::append(const std::string& row) {
  if (error_ == 0 && !write_all(fd_.get(), row, error_)) return false;
  return error_ == 0;
}

bool RowsWriter::close() {
  const int err = fd_.close();
  if (error_ == 0) error_ = err;
  return error_ == 0;
}

}  // namespace bioquad::sim

namespace bioquad::sim {

std::optional<std::string> merge_rows(const std::vector<std::pair<std::string, std::string>>& files,
                                      std::string& error) {
  std::vector<RowsFile> parsed;
  RowsScope scope;
  std::set<RowKey> keys;
  for (const auto& [path, text] : files) {
    RowsFile f = split_rows(text);
    if (f.header.empty() || f.meta_value("fingerprint").empty()) {
      error = "'" + path + "' is not a bioquad_campaign rows file";
      return std::nullopt;
    }
    if (f.partial) {
      error = "'" + path + "' ends in a partial row: finish its shard with --resume first";
      return std::nullopt;
    }
    if (parsed.empty()) {
      std::istringstream names(f.meta_value("controllers"));
      for (std::string n; names >> n;) scope.controllers.push_back(n);
      const std::string n = f.meta_value("flights");
      const auto [end, ec] = std::from_chars(n.data(), n.data() + n.size(), scope.last);
      if (ec != std::errc() || end != n.data() + n.size() || scope.last < 1 || scope.controllers.empty()) {
        error = "'" + path + "' is not a bioquad_campaign rows file (its flights or controllers line)";
        return std::nullopt;
      }
      scope.flights_text = "flights [0, " + n + ")";
    } else if (f.meta_value("fingerprint") != parsed.front().meta_value("fingerprint") ||
               f.header != parsed.front().header) {
      error = "'" + path + "' is from another campaign than '" + files.front().first + "' (fingerprint " +
              f.meta_value("fingerprint") + ", not " + parsed.front().meta_value("fingerprint") + ")";
      return std::nullopt;
    }
    if (std::optional<std::string> problem = check_rows(f, path, scope, keys)) {
      error = *problem;
      return std::nullopt;
    }
    parsed.push_back(std::move(f));
  }
  const std::size_t nc = scope.controllers.size();
  const long long expected = scope.last * (long long)nc;
  if ((long long)keys.size() != expected)
    for (long long i = 0; i < scope.last; ++i)
      for (std::size_t c = 0; c < nc; ++c)
        if (keys.count({i, c}) == 0) {
          error = "flight " + std::to_string(i) + " with " + scope.controllers[c] + " is missing (" +
                  std::to_string(expected - (long long)keys.size()) + " of " + std::to_string(expected) +
                  " rows missing in all)";
          return std::nullopt;
        }
  // Every key is there once: each row goes to its place, (flight, controller index).
  std::vector<const std::string*> sorted(std::size_t(expected), nullptr);
  for (const RowsFile& f : parsed)
    for (const std::string& row : f.rows) {
      long long flight = 0;
      std::string name;
      row_key(row, flight, name);
      const std::size_t ci =
          std::size_t(std::find(scope.controllers.begin(), scope.controllers.end(), name) - scope.controllers.begin());
      sorted[std::size_t(flight) * nc + ci] = &row;
    }
  const RowsFile& first = parsed.front();
  std::string out =
      "# bioquad_campaign=" + first.meta_value("bioquad_campaign") + "\n# campaign=" + first.meta_value("campaign") +
      "\n# fingerprint=" + first.meta_value("fingerprint") + "\n# flights=" + std::to_string(scope.last) +
      "\n# controllers=" + text::join(scope.controllers, " ") + "\n# shard=merged\n" +
      (first.meta_value("engine").empty() ? "" : "# engine=" + first.meta_value("engine") + "\n") + first.header + "\n";
  for (const std::string* row : sorted) out += *row + "\n";
  return out;
}

bool add_campaign_inputs(OutputSet& files, const std::string& campaign_file, const Campaign& c, std::string& error) {
  return files.add_input("the campaign file", campaign_file, error) &&
         (c.base_origin.rfind("builtin:", 0) == 0 || files.add_input("the base scenario file", c.base_origin, error));
}

std::optional<std::string> check_campaign_outputs(const std::string& campaign_file, const Campaign& c,
                                                  const CampaignRun& run, const std::string& rows_path, bool& made) {
  made = false;
  OutputSet files;
  std::string error;
  if (rows_path == "-") return "--out: standard output cannot be resumed or merged; name a file";
  if (!add_campaign_inputs(files, campaign_file, c, error) || !files.reserve_output("--out", rows_path, error))
    return error;
  if (run.trajectories == Trajectories::none) return std::nullopt;
  const std::string& dir = run.trajectory_dir;
  struct stat st {};
  if (::stat(dir.c_str(), &st) == 0 ? !S_ISDIR(st.st_mode) : errno != ENOENT)
    return "--trajectory-dir: '" + dir + "' is not a directory";
  made = ::mkdir(dir.c_str(), 0755) == 0;
  if (!made && errno != EEXIST) return "--trajectory-dir: cannot create '" + dir + "': " + std::strerror(errno);
  for (const std::string& path : trajectory_paths(c, run))
    if (!files.reserve_output("the trajectory '" + path + "'", path, error)) return error;
  return std::nullopt;
}

std::optional<RowsWriter> open_campaign_rows(const std::string& campaign_file, const Campaign& c,
                                             const CampaignRun& run, const std::string& rows_path,
                                             const std::string& shard, bool resume, std::set<RowKey>& done,
                                             std::string& error, bool& io) {
  RowsScope scope{{},
                  run.first,
                  run.last,
                  "shard " + shard + ", flights [" + std::to_string(run.first) + ", " + std::to_string(run.last) + ")"};
  for (const CampaignController& k : c.controllers) scope.controllers.push_back(k.name);
  bool made_dir = false;
  std::optional<RowsWriter> rows;
  io = false;
  if (std::optional<std::string> problem = check_campaign_outputs(campaign_file, c, run, rows_path, made_dir))
    error = *problem;
  else rows = RowsWriter::open(rows_path, row_header(c, shard, run.engine), resume, scope, done, error, io);
  if (!rows && made_dir) ::rmdir(run.trajectory_dir.c_str());
  return rows;
}

std::optional<std::string> merge_rows_files(OutputSet& files, const std::vector<std::string>& paths,
                                            std::string& error) {
  std::vector<std::pair<std::string, std::string>> texts;
  for (const std::string& path : paths) {
    if (!files.add_input("shard file '" + path + "'", path, error)) return std::nullopt;
    std::optional<std::string> text = read_regular_file(path, error);
    if (!text) return std::nullopt;
    texts.emplace_back(path, std::move(*text));
  }
  return merge_rows(texts, error);
}

}  // namespace bioquad::sim
