#include <bioquad/sim/input_limits.hpp>

#include <vector>

namespace bioquad::sim {
namespace {

/// A single pass over the TOML text that knows only what the limits need: where strings and comments
/// are (skipped), the nesting of [ and { inside values, and where a key is being read (at the start of
/// a line, inside a [table] header, after { or , in an inline table) so its dots can be counted.
class Scanner {
 public:
  Scanner(std::string_view text, const InputLimits& limits) : text_(text), limits_(limits) {}

  std::optional<InputLimitError> run() {
    if (text_.size() > limits_.max_bytes) return InputLimitError{0, 0, size_limit_message(text_.size(), limits_)};
    in_key_ = true;
    while (i_ < text_.size()) {
      const char c = text_[i_];
      if (c == '#') {
        skip_to_line_end();
      } else if (c == '"' || c == '\'') {
        if (!skip_string()) return std::nullopt;  // unterminated: toml++ reports the syntax error
      } else if (c == '\n') {
        if (stack_.empty()) start_key();
        advance();
      } else if (in_key_ && c == '.') {
        if (++key_parts_ > limits_.max_key_parts)
          return error("a dotted key of more than " + std::to_string(limits_.max_key_parts) + " parts");
        advance();
      } else if (in_key_ && c == '=') {
        in_key_ = false;
        advance();
      } else if (c == '[' || c == '{') {
        if (in_key_ && c == '[' && stack_.empty()) {  // a [table] or [[array of tables]] header
          header_ = true;
          advance();
          if (i_ < text_.size() && text_[i_] == '[') advance();
          key_parts_ = 1;
          continue;
        }
        stack_.push_back(c);
        if (stack_.size() > limits_.max_nesting)
          return error("arrays or inline tables nested more than " + std::to_string(limits_.max_nesting) + " deep");
        advance();
        if (c == '{') start_key();
      } else if (c == ']' || c == '}') {
        if (header_ && stack_.empty()) {
          header_ = false;
          in_key_ = false;
        } else if (!stack_.empty()) {
          stack_.pop_back();
        }
        advance();
      } else if (c == ',' && !stack_.empty() && stack_.back() == '{') {
        start_key();
        advance();
      } else {
        advance();
      }
    }
    return std::nullopt;
  }

 private:
  void start_key() {
    in_key_ = true;
    key_parts_ = 1;
  }
  void advance() {
    if (text_[i_] == '\n') {
      ++line_;
      column_ = 1;
    } else {
      ++column_;
    }
    ++i_;
  }
  void skip_to_line_end() {
    while (i_ < text_.size() && text_[i_] != '\n') advance();
  }
  /// Skips a basic or literal string, single- or multi-line; false when it does not end.
  bool skip_string() {
    const char quote = text_[i_];
    const bool multi = text_.compare(i_, 3, std::string(3, quote)) == 0;
    for (int k = 0; k < (multi ? 3 : 1); ++k) advance();
    while (i_ < text_.size()) {
      const char c = text_[i_];
      if (c == '\\' && quote == '"') {
        advance();
        if (i_ < text_.size()) advance();
        continue;
      }
      if (c == '\n' && !multi) return true;  // a syntax error toml++ will report; go on scanning
      if (c == quote && (!multi || text_.compare(i_, 3, std::string(3, quote)) == 0)) {
        for (int k = 0; k < (multi ? 3 : 1); ++k) advance();
        while (multi && i_ < text_.size() && text_[i_] == quote) advance();  // up to two more quotes belong to it
        return true;
      }
      advance();
    }
    return false;
  }
  InputLimitError error(std::string message) const { return {line_, column_, std::move(message)}; }

  std::string_view text_;
  const InputLimits& limits_;
  std::size_t i_ = 0;
  unsigned line_ = 1, column_ = 1;
  std::vector<char> stack_;  ///< open [ and { inside values
  bool in_key_ = false, header_ = false;
  unsigned key_parts_ = 1;
};

}  // namespace

std::string size_limit_message(std::uintmax_t bytes, const InputLimits& limits) {
  return "the file has " + std::to_string(bytes) + " bytes, more than the limit of " + std::to_string(limits.max_bytes);
}

std::optional<InputLimitError> check_input_limits(std::string_view text, const InputLimits& limits) {
  return Scanner(text, limits).run();
}

}  // namespace bioquad::sim
