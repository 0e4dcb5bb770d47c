#pragma once
/// @file output.hpp
/// Output files written atomically (a temporary file in the same directory, renamed into place when the
/// run ends) and a fixed-size write buffer with shortest round-trip number formatting.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bioquad::sim {

/// A file opened for writing under a temporary name `<path>.tmp.<pid>`, or standard output for "-".
/// commit() renames it into place; destroying it uncommitted removes the temporary file, so an existing
/// file at `path` is never touched unless the run gets as far as commit().
class OutputFile {
 public:
  /// Creates the temporary file now; on failure returns nullopt and sets `error` (one line).
  static std::optional<OutputFile> create(const std::string& path, std::string& error);
  OutputFile(OutputFile&& other) noexcept;
  OutputFile& operator=(OutputFile&& other) noexcept;
  OutputFile(const OutputFile&) = delete;
  ~OutputFile();

  int fd() const noexcept { return fd_; }
  const std::string& path() const noexcept { return path_; }
  /// Closes and renames into place (stdout: nothing to do). False with `error` set on failure.
  bool commit(std::string& error);

 private:
  OutputFile(std::string path, std::string temp_path, int fd) noexcept;
  std::string path_, temp_path_;  ///< temp_path_ empty for stdout or once committed
  int fd_ = -1;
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

}  // namespace bioquad::sim
