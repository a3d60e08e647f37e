// Checks shared by the case factories.
#pragma once

#include "cases/case.hpp"

#include <numbers>
#include <stdexcept>
#include <string>

namespace sphsw {

// alpha in [0, pi], default 'fallback'.
inline double checked_alpha(const CaseOptions& o, const std::string& id, double fallback) {
  const double alpha = o.alpha.value_or(fallback);
  if (!(alpha >= 0.0 && alpha <= std::numbers::pi))
    throw std::invalid_argument("alpha must lie in [0, pi] for " + id + ", got " + std::to_string(alpha));
  return alpha;
}

inline void reject_alpha(const CaseOptions& o, const std::string& id) {
  if (o.alpha) throw std::invalid_argument("case " + id + " takes no --alpha");
}
inline void reject_perturbed(const CaseOptions& o, const std::string& id) {
  if (o.perturbed) throw std::invalid_argument("case " + id + " takes no --perturbed");
}

} // namespace sphsw
