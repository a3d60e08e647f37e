#include "solver/file_contract/output_days.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace sphsw::format {

namespace {

std::string listed(const std::vector<double>& days) {
  std::string s;
  for (const double d : days) {
    // The shortest text that reads back as the day itself: exactly the
    // days the file will hold, as the user would write them.
    char buf[32];
    for (int digits = 1; digits <= 17; ++digits) {
      std::snprintf(buf, sizeof buf, "%.*g", digits, d);
      if (std::strtod(buf, nullptr) == d) break;
    }
    if (!s.empty()) s += ',';
    s += buf;
  }
  return s;
}

} // namespace

std::string make_output_days_increasing(std::vector<double>& days) {
  const std::vector<double> given = days;
  std::sort(days.begin(), days.end());
  days.erase(std::unique(days.begin(), days.end()), days.end());
  if (days == given) return "";
  return "--output-days " + listed(given) + " taken as " + listed(days) + " (sorted, repeats removed)";
}

} // namespace sphsw::format
