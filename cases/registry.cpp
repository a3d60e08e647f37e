#include "cases/registry.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <stdexcept>

namespace sphsw {

namespace {
std::map<std::string, CaseEntry>& entries() {
  static std::map<std::string, CaseEntry> catalog; // constructed on first use
  return catalog;
}
std::string upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::toupper(c); });
  return s;
}
} // namespace

bool register_case(CaseEntry entry) {
  entry.id = upper(entry.id);
  entries()[entry.id] = std::move(entry);
  return true;
}

std::vector<CaseEntry> case_catalog() {
  std::vector<CaseEntry> all;
  for (const auto& [id, e] : entries()) all.push_back(e);
  return all;
}

std::unique_ptr<Case> make_case(const std::string& id, const CaseOptions& options) {
  const auto it = entries().find(upper(id));
  if (it == entries().end()) {
    std::string known;
    for (const auto& [k, e] : entries()) known += (known.empty() ? "" : ", ") + k;
    throw std::invalid_argument("unknown case '" + id + "' (known: " + known + ")");
  }
  if (!it->second.make)
    throw std::invalid_argument("case " + it->first + " is unavailable: " + it->second.availability);
  return it->second.make(options);
}

} // namespace sphsw
