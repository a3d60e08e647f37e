#include "cases/case.hpp"

#include <cmath>
#include <limits>
#include <sstream>

namespace sphsw {

double Case::exact_vorticity(double, const Vec3&) const {
  return std::numeric_limits<double>::quiet_NaN();
}

std::string Case::label() const {
  std::ostringstream s;
  s << id();
  for (const auto& [k, v] : parameters())
    if (k == "alpha" || k == "perturbed") s << ' ' << k << '=' << v;
  return s.str();
}

} // namespace sphsw
