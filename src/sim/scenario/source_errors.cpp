#include <bioquad/sim/source_errors.hpp>

#include <algorithm>
#include <cctype>
#include <vector>

namespace bioquad::sim {
namespace detail {

std::string format_error(const std::string& origin, const SourceLocation& at, const std::string& key,
                         const std::string& message) {
  std::string out = origin;
  if (at.line > 0) out += ":" + std::to_string(at.line) + ":" + std::to_string(at.column);
  return out + ": " + (key.empty() ? "" : key + ": ") + message;
}

namespace {

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

bool key_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' || c == '"' || c == '\'';
}

/// The lines of text, without their line breaks.
std::vector<std::string_view> lines_of(std::string_view text) {
  std::vector<std::string_view> lines;
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

}  // namespace

std::optional<IntegerOverflow> integer_overflow(std::string_view text, const toml::parse_error& e) {
  if (e.description().find("not representable in 64 bits") == std::string_view::npos) return std::nullopt;
  const std::vector<std::string_view> lines = lines_of(text);
  const std::size_t line = e.source().begin.line;
  if (line < 1 || line > lines.size()) return std::nullopt;
  const std::string_view l = lines[line - 1];
  // toml++ places the error just after the literal: the literal is the run of digits (and + - _) before it,
  // its key the bare or dotted key before the '=' that precedes it.
  std::size_t end = std::min<std::size_t>(e.source().begin.column - 1, l.size());
  while (end > 0 && !(std::isdigit(static_cast<unsigned char>(l[end - 1])) || l[end - 1] == '_')) --end;
  std::size_t start = end;
  while (start > 0 && (std::isdigit(static_cast<unsigned char>(l[start - 1])) || l[start - 1] == '_' ||
                       l[start - 1] == '+' || l[start - 1] == '-'))
    --start;
  const std::size_t eq = l.rfind('=', start);
  if (start == end || eq == std::string_view::npos) return std::nullopt;
  std::size_t key_end = eq;
  while (key_end > 0 && (l[key_end - 1] == ' ' || l[key_end - 1] == '\t')) --key_end;
  std::size_t key_start = key_end;
  while (key_start > 0 && key_char(l[key_start - 1])) --key_start;
  IntegerOverflow o;
  o.literal = std::string(l.substr(start, end - start));
  o.at = {unsigned(line), unsigned(start + 1)};
  o.key = std::string(l.substr(key_start, key_end - key_start));
  if (o.key.empty()) return std::nullopt;
  // The table: the nearest header above, "[a.b]" or "[[a.b]]" (then its entry, counted over the file).
  for (std::size_t i = line - 1; i-- > 0;) {
    std::string_view h = trimmed(lines[i].substr(0, lines[i].find('#')));
    if (h.size() < 3 || h.front() != '[' || h.back() != ']') continue;
    const bool array = h.size() > 4 && h[1] == '[' && h[h.size() - 2] == ']';
    const std::string_view name = trimmed(array ? h.substr(2, h.size() - 4) : h.substr(1, h.size() - 2));
    std::string table(name);
    if (array) {
      std::size_t entry = 0;
      for (std::size_t j = 0; j < i; ++j) {
        std::string_view g = trimmed(lines[j].substr(0, lines[j].find('#')));
        if (g.size() > 4 && g.substr(0, 2) == "[[" && g.substr(g.size() - 2) == "]]" &&
            trimmed(g.substr(2, g.size() - 4)) == name)
          ++entry;
      }
      table += "[" + std::to_string(entry) + "]";
    }
    o.key = table + "." + o.key;
    break;
  }
  return o;
}

std::string IntegerOverflow::message() const {
  const bool seed = key == "seed" || (key.size() > 5 && key.compare(key.size() - 5, 5, ".seed") == 0);
  if (seed) return std::string("must be a whole number in ") + seed_range_text + " (got " + literal + ")";
  return literal + " is not a TOML integer (they are signed 64-bit: [-2^63, 2^63 - 1])";
}

/// The one-line description of a failed parse: toml++ gives the position of the syntax error.
std::string syntax_error(const std::string& origin, std::string_view text, const toml::parse_error& e) {
  if (const std::optional<IntegerOverflow> o = integer_overflow(text, e))
    return format_error(origin, o->at, o->key, o->message());
  std::string what(e.description());
  for (char& c : what)
    if (c == '\n') c = ' ';
  return format_error(origin, {e.source().begin.line, e.source().begin.column}, "", "TOML syntax error: " + what);
}

}  // namespace detail

namespace {

/// Strips the last component of a schema path: "a.b[2].c" -> "a.b[2]" -> "a.b" -> "a" -> "".
std::string parent(const std::string& key) {
  const std::size_t cut = key.find_last_of(".[");
  return cut == std::string::npos ? std::string() : key.substr(0, cut);
}

}  // namespace

std::string LoadedScenario::locate(const ScenarioError& e) const {
  for (std::string key = e.key;; key = parent(key)) {
    const auto it = keys.find(key);
    if (it != keys.end()) return detail::format_error(origin, it->second, e.key, e.message);
    if (key.empty()) return detail::format_error(origin, {}, e.key, e.message);
  }
}

}  // namespace bioquad::sim
