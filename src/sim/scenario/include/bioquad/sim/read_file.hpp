#pragma once
// The one reader of files from disk: scenario files, campaign files and rows files all come through it.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

namespace bioquad::sim {

/// The whole content of the regular file at path; nullopt with a one-line `error` otherwise: "cannot read
/// WHAT 'path': reason" (`what`: "scenario", "campaign", or nullptr for none), or "path: the file has N
/// bytes, more than the limit of M" when it is larger than max_bytes (then not read). A directory, FIFO or
/// device is refused at once (its open does not block), never waited on.
std::optional<std::string> read_regular_file(const std::string& path, std::string& error, const char* what = nullptr,
                                             std::uintmax_t max_bytes = std::numeric_limits<std::uintmax_t>::max());

}  // namespace bioquad::sim
