#include <bioquad/sim/output.hpp>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace bioquad::sim {
namespace {

std::string describe_errno(const std::string& what, const std::string& path, int err) {
  return what + " '" + path + "': " + std::strerror(err);
}

}  // namespace

std::optional<OutputFile> OutputFile::create(const std::string& path, std::string& error) {
  if (path == "-") return OutputFile(path, "", STDOUT_FILENO);
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    error = "cannot write '" + path + "': it is a directory";
    return std::nullopt;
  }
  std::string temp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) {
    error = describe_errno("cannot create", path, errno);
    return std::nullopt;
  }
  return OutputFile(path, std::move(temp), fd);
}

OutputFile::OutputFile(std::string path, std::string temp_path, int fd) noexcept
    : path_(std::move(path)), temp_path_(std::move(temp_path)), fd_(fd) {}

OutputFile::OutputFile(OutputFile&& other) noexcept
    : path_(std::move(other.path_)), temp_path_(std::move(other.temp_path_)), fd_(other.fd_) {
  other.temp_path_.clear();
  other.fd_ = -1;
}

OutputFile& OutputFile::operator=(OutputFile&& other) noexcept {
  std::swap(path_, other.path_);  // `other` now owns (and removes) what this held
  std::swap(temp_path_, other.temp_path_);
  std::swap(fd_, other.fd_);
  return *this;
}

OutputFile::~OutputFile() {
  if (temp_path_.empty()) return;
  ::close(fd_);
  ::unlink(temp_path_.c_str());
}

bool OutputFile::commit(std::string& error) {
  if (temp_path_.empty()) return true;
  const int closed = ::close(fd_);
  fd_ = -1;
  if (closed != 0 || ::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    error = describe_errno("cannot write", path_, errno);
    ::unlink(temp_path_.c_str());
    temp_path_.clear();
    return false;
  }
  temp_path_.clear();
  return true;
}

BufferedWriter::BufferedWriter(int fd, std::size_t capacity) : fd_(fd), buffer_(capacity) {}

char* BufferedWriter::reserve(std::size_t n) {
  if (used_ + n > buffer_.size()) flush();
  return buffer_.data() + used_;
}

BufferedWriter& BufferedWriter::put(std::string_view text) {
  while (!text.empty()) {
    const std::size_t n = std::min(text.size(), buffer_.size());
    std::memcpy(reserve(n), text.data(), n);
    used_ += n;
    text.remove_prefix(n);
  }
  return *this;
}

BufferedWriter& BufferedWriter::put(char c) {
  *reserve(1) = c;
  ++used_;
  return *this;
}

BufferedWriter& BufferedWriter::put(double x) {
  constexpr std::size_t max_chars = 32;  // "-1.7976931348623157e+308" is 24
  char* p = reserve(max_chars);
  used_ = std::size_t(std::to_chars(p, p + max_chars, x).ptr - buffer_.data());
  return *this;
}

BufferedWriter& BufferedWriter::put(long long n) {
  constexpr std::size_t max_chars = 24;
  char* p = reserve(max_chars);
  used_ = std::size_t(std::to_chars(p, p + max_chars, n).ptr - buffer_.data());
  return *this;
}

bool BufferedWriter::flush() {
  for (std::size_t done = 0; done < used_ && error_ == 0;) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, used_ - done);
    if (n > 0) done += std::size_t(n);
    else if (n == 0) error_ = EIO;
    else if (errno != EINTR) error_ = errno;
  }
  used_ = 0;
  return ok();
}

}  // namespace bioquad::sim
