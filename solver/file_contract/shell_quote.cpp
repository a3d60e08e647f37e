#include "solver/file_contract/shell_quote.hpp"

namespace sphsw::format {

namespace {

// Characters that mean nothing to a POSIX shell anywhere in a word. '=' is
// safe but for a first word (an assignment), which argv[0], a program
// path, never is; '~' (home), '#' (comment), '*' '?' '[' (patterns), '!'
// (history) and all blanks are not.
bool plain(unsigned char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '@' ||
         c == '%' || c == '+' || c == '=' || c == ':' || c == ',' || c == '.' || c == '/' || c == '-';
}

} // namespace

std::string shell_quote(std::string_view word) {
  bool needs_quotes = word.empty();
  for (const unsigned char c : word) needs_quotes = needs_quotes || !plain(c);
  if (!needs_quotes) return std::string(word);
  std::string quoted = "'";
  for (const char c : word) {
    if (c == '\'') quoted += "'\\''";
    else quoted += c;
  }
  return quoted + "'";
}

std::string shell_join(const std::vector<std::string>& words) {
  std::string line;
  for (const auto& w : words) {
    if (!line.empty()) line += ' ';
    line += shell_quote(w);
  }
  return line;
}

} // namespace sphsw::format
