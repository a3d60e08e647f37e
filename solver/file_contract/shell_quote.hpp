// A command line as a POSIX shell reads it: the words of argv quoted so that
// pasting the recorded command_line (and the CF history attribute) into sh,
// bash or zsh runs the same command with the same words, e.g. a variant
// name with a space (--variant 'u0 doubled') or a path with a quote.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace sphsw::format {

// 'word' unchanged when every character is one no POSIX shell treats
// specially (letters, digits and _ @ % + = : , . / -) and it is not empty;
// otherwise in single quotes, each ' inside written as '\'' (close, an
// escaped quote, reopen): within single quotes nothing else is special.
std::string shell_quote(std::string_view word);

// The words quoted one by one and joined with single spaces.
std::string shell_join(const std::vector<std::string>& words);

} // namespace sphsw::format
