#pragma once
/// @file escape.hpp
/// One escaping function per kind of output text (docs/simulator.md, "Escaping"); the JSON summary is
/// written by nlohmann/json, which escapes its strings itself.

#include <string>
#include <string_view>

namespace bioquad::sim {

/// For a message on one terminal line: every control byte (newline, carriage return, ESC, ...), DEL
/// and every byte above 0x7F is shown as \n, \r, \t or \xHH, so input text can neither split the line
/// nor colour or move the terminal. Printable ASCII is unchanged.
std::string one_line(std::string_view text);

/// For the value of a `# key=value` CSV metadata line: as one_line, and a backslash is doubled, so the
/// value is one line and reads back exactly (\\ \n \r \t \xHH are its only escapes).
std::string metadata_value(std::string_view text);

}  // namespace bioquad::sim
