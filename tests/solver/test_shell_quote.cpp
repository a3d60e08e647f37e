// The command line a file records (command_line, history) is quoted for a
// POSIX shell (solver/file_contract/shell_quote.hpp): pasted into sh it
// gives back the program's words exactly, whatever they hold.
#include "solver/file_contract/shell_quote.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

using sphsw::format::shell_join;
using sphsw::format::shell_quote;

namespace {

// The words sh makes of 'line': printf prints each argument and a NUL.
std::vector<std::string> words_of(const std::string& line) {
  FILE* sh = ::popen(("printf '%s\\0' " + line).c_str(), "r");
  if (!sh) return {};
  std::string all;
  char buf[256];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, sh)) > 0;) all.append(buf, n);
  ::pclose(sh);
  std::vector<std::string> words;
  for (std::size_t start = 0, end; (end = all.find('\0', start)) != std::string::npos; start = end + 1)
    words.push_back(all.substr(start, end - start));
  return words;
}

} // namespace

TEST(ShellQuote, PlainWordsStayAsTheyAre) {
  // What sphsw's command lines mostly are: the recorded line stays readable.
  for (const std::string w : {"build/solver/sphsw", "run", "--case", "W2", "--alpha", "0.050000000000000003",
                              "--output-days=1,2,5", "-T", "1e-300", "out.nc", "user@host:run_1%.nc", "+x"})
    EXPECT_EQ(shell_quote(w), w);
}

TEST(ShellQuote, OtherWordsAreSingleQuoted) {
  EXPECT_EQ(shell_quote("u0 doubled"), "'u0 doubled'");
  EXPECT_EQ(shell_quote(""), "''");
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
  EXPECT_EQ(shell_quote("~/x"), "'~/x'");
  EXPECT_EQ(shell_join({"sphsw-spectral", "--variant", "u0 doubled"}), "sphsw-spectral --variant 'u0 doubled'");
}

TEST(ShellQuote, TheShellReadsTheSameWordsBack) {
  const std::vector<std::string> words = {
      "--variant", "u0 doubled", "", "it's", "a\"b", "$HOME", "`date`", "$(id)", "a\\b", "*", "?", "[x]", "~",
      "#no comment", "!", "a;b", "a&b", "a|b", "<in", ">out", "(x)", "{x}", "tab\there", "new\nline", "'", "''",
      "\\'", "%s", "--out=my run.nc", "caf\xc3\xa9"};
  EXPECT_EQ(words_of(shell_join(words)), words);
  for (const auto& w : words) EXPECT_EQ(words_of(shell_quote(w)), std::vector<std::string>{w}) << w;
}
