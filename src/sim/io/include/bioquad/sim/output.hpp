#pragma once
/// @file output.hpp
/// The output layer of the simulator's programs (guarantees: docs/simulator.md, "Outputs and signals"):
/// - every output is either left as it was or replaced by a complete new file: a regular file (or a
///   path that does not exist yet) is written under a temporary name in its own directory and renamed
///   into place; a special file (device, FIFO, socket, /dev/stdout) is written to directly, never replaced;
/// - all outputs of a run are committed together, and only when every one of them was written: every
///   target is checked before the first rename, and a rename that still fails puts back what the earlier
///   ones replaced;
/// - no output may be an input or another output (compared by device and inode through symbolic links,
///   or by the canonical path of a file that does not exist yet), checked before anything is written;
/// - temporary files are removed on every exit path, including the terminating signals (then re-raised);
/// - a closed standard descriptor never lends its number to a file.
/// And a fixed-size write buffer with shortest round-trip number formatting.

#include <deque>
#include <functional>
#include <initializer_list>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <sys/types.h>
#include <vector>

namespace bioquad::sim {

/// Call first in main(): any of the descriptors 0, 1, 2 that is closed is reopened read-only on /dev/null,
/// so no file opened later gets its number (a closed stdout would otherwise receive a file's contents),
/// and a write to a closed stdout or stderr still fails (EBADF) as it would have.
void guard_standard_descriptors() noexcept;
/// Flushes std::cout and stdout and checks that everything written reached the descriptor: 0 if it did,
/// else why not (an errno; EIO when none is known). The apps' last step before an exit that wrote to stdout.
int flush_standard_output() noexcept;
/// Whether guard_standard_descriptors() found standard output closed.
bool standard_output_was_closed() noexcept;

/// Installs, for every terminating signal (SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGPIPE, SIGXFSZ, SIGXCPU,
/// SIGALRM, SIGVTALRM, SIGPROF, SIGUSR1, SIGUSR2) except those in `except`, a handler that removes every
/// temporary file of a live OutputFile and then re-raises the signal with its default action, so the
/// process still ends with that signal's status. Async-signal-safe (unlink, sigaction, raise only).
void install_temp_cleanup(std::initializer_list<int> except = {});
/// Removes every registered temporary file now (async-signal-safe): for a caller's own signal handler.
void remove_temp_files_now() noexcept;

/// Which file a path names: device and inode when it exists, else the canonical path it would have.
struct FileIdentity {
  bool exists = false;
  dev_t device = 0;
  ino_t inode = 0;
  bool character_device = false;  ///< /dev/null, a terminal: writing one twice is harmless
  std::string canonical;          ///< for a file that does not exist yet: realpath(directory)/name
};
/// "-" is standard output. Nullopt with `error` set when the path cannot be resolved.
std::optional<FileIdentity> identify(const std::string& path, std::string& error);
/// The same file (two character devices of the same inode are not counted as the same file).
bool same_file(const FileIdentity& a, const FileIdentity& b) noexcept;

/// A file descriptor owned: closed when it goes out of scope (RAII), unless released.
class UniqueFd {
 public:
  UniqueFd() noexcept = default;
  explicit UniqueFd(int fd) noexcept : fd_(fd) {}
  UniqueFd(UniqueFd&& other) noexcept : fd_(other.release()) {}
  UniqueFd& operator=(UniqueFd&& other) noexcept;
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  ~UniqueFd();
  int get() const noexcept { return fd_; }
  explicit operator bool() const noexcept { return fd_ >= 0; }
  int release() noexcept;
  /// Closes it now: 0, or the errno of a failed close (a write error an NFS server reports late).
  int close() noexcept;

 private:
  int fd_ = -1;
};

/// One output: standard output for "-", a special file opened directly, or a regular file written under a
/// temporary name `.<name>.<pid>.<random>.tmp` beside it. commit() renames it into place; destroying it
/// uncommitted removes the temporary file, so an existing file at `path` is never touched unless the run
/// gets as far as commit().
class OutputFile {
 public:
  enum class Kind { standard_output, special, replaced };
  /// Creates the temporary file (or opens the special file) now; on failure returns nullopt and sets
  /// `error` (one line).
  static std::optional<OutputFile> create(const std::string& path, std::string& error);
  OutputFile(OutputFile&& other) noexcept;
  OutputFile& operator=(OutputFile&& other) noexcept;
  OutputFile(const OutputFile&) = delete;
  ~OutputFile();

  int fd() const noexcept { return fd_; }
  Kind kind() const noexcept { return kind_; }
  const std::string& path() const noexcept { return path_; }
  const std::string& temp_path() const noexcept { return temp_path_; }
  /// Flushes the data to the device (fsync) and closes a temporary file: phase one of a commit.
  bool prepare(std::string& error);
  /// Renames a prepared temporary file into place (prepares it first if needed). False with `error` set
  /// on failure. Standard output and special files: nothing to rename.
  bool commit(std::string& error);
  /// Whether commit() can still succeed, checked without changing anything: the temporary file is still
  /// there and its directory takes the rename (write permission, and in a sticky directory the target is
  /// ours or the directory is). False with `error` set.
  bool check_commit(std::string& error) const;
  /// What commit() renames onto.
  const std::string& target() const noexcept { return target_; }

 private:
  OutputFile(Kind kind, std::string path, std::string target, std::string temp_path, int fd, int slot) noexcept;
  void discard() noexcept;
  Kind kind_ = Kind::standard_output;
  std::string path_;       ///< as given (messages)
  std::string target_;     ///< what is renamed onto: the path, or a symbolic link's resolved target
  std::string temp_path_;  ///< empty for standard output, special files, or once committed
  int fd_ = -1;
  int slot_ = -1;  ///< in the signal clean-up registry
  bool prepared_ = false;
};

/// All the files one run reads and writes: refuses an output that is an input or another output, and
/// commits the outputs together only when all of them succeeded: every output is prepared (flushed and
/// closed) and checked (check_commit), then all are renamed with the terminating signals blocked; a file
/// an earlier rename replaced is kept under a hard link beside it until the last rename succeeded, and
/// put back if one fails. So after commit_all() either every output is new or every one is as it was
/// (a SIGKILL or a power cut inside the renames excepted).
class OutputSet {
 public:
  /// A file the run reads (e.g. the scenario): no output may name it. `label` names it in messages.
  bool add_input(const std::string& label, const std::string& path, std::string& error);
  /// Checks the path against the inputs and the outputs so far (by identity), then creates it. `label`
  /// (e.g. "--out") names it in messages. Returns the file (owned by the set) or nullptr with `error` set.
  OutputFile* add_output(const std::string& label, const std::string& path, std::string& error);
  /// Checks the path as add_output does and records it as an output, without creating anything: for a
  /// file written later by other code (a campaign's rows file and trajectories).
  bool reserve_output(const std::string& label, const std::string& path, std::string& error);
  /// Prepare and check every output, then rename them all; false (and every output as it was) on failure.
  bool commit_all(std::string& error);
  /// Removes every temporary file (the outputs keep their earlier content).
  void abandon() noexcept;
  /// For tests: called with the index of each output just before it is renamed by commit_all().
  std::function<void(std::size_t)> before_rename;

 private:
  struct Entry {
    std::string label, path;
  };
  /// The key of an identity: "d<dev>:<ino>" or "p<canonical path>"; "" for a character device.
  static std::string key_of(const FileIdentity& id);
  bool check(const std::string& label, const std::string& path, std::string& key, std::string& error) const;
  std::map<std::string, Entry> inputs_, outputs_;  ///< by identity key: checking N outputs is N log N
  bool standard_output_ = false;                   ///< "-" is an output
  std::deque<OutputFile> files_;                   ///< a deque: the pointers add_output returned stay valid
};

/// Appends text and numbers into a buffer of fixed capacity, flushed to a file descriptor when full:
/// memory does not grow with the amount written. Numbers use std::to_chars, the shortest text that reads
/// back to the same double. The first write error is kept (errno) and later writes are dropped.
class BufferedWriter {
 public:
  explicit BufferedWriter(int fd, std::size_t capacity = std::size_t(1) << 16);
  BufferedWriter(const BufferedWriter&) = delete;
  BufferedWriter& operator=(const BufferedWriter&) = delete;
  ~BufferedWriter() = default;  // call flush() explicitly: errors must be seen

  BufferedWriter& put(std::string_view text);
  BufferedWriter& put(char c);
  BufferedWriter& put(double x);
  BufferedWriter& put(long long n);
  bool flush();
  bool ok() const noexcept { return error_ == 0; }
  int error() const noexcept { return error_; }

 private:
  char* reserve(std::size_t n);
  int fd_;
  std::vector<char> buffer_;
  std::size_t used_ = 0;
  int error_ = 0;
};

/// Writes all of `text` to fd (retrying short writes and EINTR); false with errno kept in `error`.
bool write_all(int fd, std::string_view text, int& error) noexcept;

}  // namespace bioquad::sim
