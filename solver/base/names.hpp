// The names of an enumeration's values, declared once per enumeration (next
// to it): the command line, the catalog's [solver] table and the run-file
// attributes all spell a value by its name here.
#pragma once

#include <initializer_list>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace sphsw {

template <class Enum> class Names {
public:
  // 'what' names the choice in messages: "unknown <what> 'x' (known: ...)".
  Names(std::string what, std::initializer_list<std::pair<Enum, const char*>> entries)
      : what_(std::move(what)), entries_(entries.begin(), entries.end()) {}

  Enum from_name(const std::string& name) const {
    for (const auto& [value, n] : entries_)
      if (name == n) return value;
    throw std::invalid_argument("unknown " + what_ + " '" + name + "' (known: " + list(", ") + ")");
  }

  std::string name(Enum value) const {
    for (const auto& [v, n] : entries_)
      if (v == value) return n;
    throw std::logic_error("a " + what_ + " without a name");
  }

  // The names in declaration order, joined by 'separator'.
  std::string list(const std::string& separator) const {
    std::string out;
    for (const auto& [v, n] : entries_) out += (out.empty() ? "" : separator) + std::string(n);
    return out;
  }

private:
  std::string what_;
  std::vector<std::pair<Enum, const char*>> entries_;
};

} // namespace sphsw
