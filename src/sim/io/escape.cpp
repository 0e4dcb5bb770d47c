#include <bioquad/sim/escape.hpp>

namespace bioquad::sim {
namespace {

std::string escaped(std::string_view text, bool double_backslash) {
  static constexpr char hex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\\' && double_backslash) out += "\\\\";
    else if (c == '\n') out += "\\n";
    else if (c == '\r') out += "\\r";
    else if (c == '\t') out += "\\t";
    else if (c < 0x20 || c >= 0x7f) out += {'\\', 'x', hex[c >> 4], hex[c & 15]};
    else out += ch;
  }
  return out;
}

}  // namespace

std::string one_line(std::string_view text) { return escaped(text, false); }

std::string metadata_value(std::string_view text) { return escaped(text, true); }

}  // namespace bioquad::sim
