// Scenario files from disk: the one place the loader touches the file system. Everything else reads text
// (parse_scenario), so a wrapper that bounds input size or depth sits in front of that single function.
#include <bioquad/sim/scenario_file.hpp>
#include <bioquad/sim/input_limits.hpp>

#include <bioquad/sim/source_errors.hpp>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

namespace bioquad::sim {

std::optional<LoadedScenario> load_scenario_file(const std::string& path, std::string& error) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    error = "cannot read scenario '" + path + "': " + std::strerror(errno);
    return std::nullopt;
  }
  if (!S_ISREG(st.st_mode)) {  // a directory, FIFO or device could block or never end
    error = "cannot read scenario '" + path + "': not a regular file";
    return std::nullopt;
  }
  if (std::uintmax_t(st.st_size) > input_limits.max_bytes) {  // not even read
    error = detail::format_error(path, {}, "", size_limit_message(std::uintmax_t(st.st_size)));
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = "cannot read scenario '" + path + "': " + std::strerror(errno);
    return std::nullopt;
  }
  std::ostringstream text;
  text << in.rdbuf();
  std::string name = path.substr(path.find_last_of('/') + 1);
  name = name.substr(0, name.rfind('.'));
  return parse_scenario(text.str(), path, name, error);
}

}  // namespace bioquad::sim
