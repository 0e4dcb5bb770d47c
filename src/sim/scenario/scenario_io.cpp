// Files from disk: the one place bioquad reads the file system (read_file.hpp), and scenario files through
// it. Everything else reads text (parse_scenario), so a wrapper that bounds input size or depth sits in
// front of that single function.
#include <bioquad/sim/scenario_file.hpp>
#include <bioquad/sim/input_limits.hpp>
#include <bioquad/sim/read_file.hpp>

#include <bioquad/sim/source_errors.hpp>

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace bioquad::sim {

std::optional<std::string> read_regular_file(const std::string& path, std::string& error, const char* what,
                                             std::uintmax_t max_bytes) {
  const std::string cannot =
      std::string("cannot read ") + (what != nullptr ? std::string(what) + " " : "") + "'" + path + "': ";
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) {
    error = cannot + std::strerror(errno);
    return std::nullopt;
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    error = cannot + std::strerror(errno);
    return std::nullopt;
  }
  if (!S_ISREG(st.st_mode)) {  // a directory, FIFO or device could block or never end
    error = cannot + "not a regular file";
    return std::nullopt;
  }
  if (std::uintmax_t(st.st_size) > max_bytes) {  // not even read
    error = detail::format_error(path, {}, "", size_limit_message(std::uintmax_t(st.st_size)));
    return std::nullopt;
  }
  std::string text;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n > 0) text.append(buffer, std::size_t(n));
    else if (n == 0) break;
    else if (errno != EINTR) {
      error = cannot + std::strerror(errno);
      return std::nullopt;
    }
  }
  return text;
}

std::optional<LoadedScenario> load_scenario_file(const std::string& path, std::string& error) {
  const std::optional<std::string> text = read_regular_file(path, error, "scenario", input_limits.max_bytes);
  if (!text) return std::nullopt;
  std::string name = path.substr(path.find_last_of('/') + 1);
  name = name.substr(0, name.rfind('.'));
  return parse_scenario(*text, path, name, error);
}

}  // namespace bioquad::sim
