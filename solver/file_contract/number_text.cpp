#include "solver/file_contract/number_text.hpp"

#include <cstdio>
#include <cstdlib>

namespace sphsw::format {

std::string round_trip_number(double x, int min_digits) {
  char buf[32];
  for (int digits = min_digits; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}

} // namespace sphsw::format
