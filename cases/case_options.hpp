// Checks shared by the case factories. A case's default options are those
// of its first catalog variant.
#pragma once

#include "cases/case.hpp"

#include <numbers>
#include <stdexcept>
#include <string>

namespace sphsw {

// alpha in [0, pi]; default the first variant's.
inline double checked_alpha(const CaseOptions& o, const CatalogEntry& entry) {
  const auto& first = entry.variants.front().options.alpha;
  if (!o.alpha && !first) throw std::runtime_error(entry.file + ": the first variant of " + entry.id + " needs an alpha");
  const double alpha = o.alpha ? *o.alpha : *first;
  if (!(alpha >= 0.0 && alpha <= std::numbers::pi))
    throw std::invalid_argument("alpha must lie in [0, pi] for " + entry.id + ", got " + std::to_string(alpha));
  return alpha;
}

// A case defined for alpha = 0 only (its [parameters] say alpha = 0).
inline void require_zero_alpha(const CaseOptions& o, const CatalogEntry& entry) {
  if (o.alpha && *o.alpha != 0.0) throw std::invalid_argument("case " + entry.id + " is defined for alpha = 0 only");
}

inline void reject_alpha(const CaseOptions& o, const CatalogEntry& entry) {
  if (o.alpha) throw std::invalid_argument("case " + entry.id + " takes no --alpha");
}
inline void reject_perturbed(const CaseOptions& o, const CatalogEntry& entry) {
  if (o.perturbed) throw std::invalid_argument("case " + entry.id + " takes no --perturbed");
}

} // namespace sphsw
