#include "solver/output/reconstruction_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sphsw {

std::optional<std::string> depth_reconstruction_problem(const std::vector<double>& grid_h,
                                                        const std::vector<double>& particle_h, double time) {
  if (grid_h.empty() || particle_h.empty()) return std::nullopt;
  const auto [pmin, pmax] = std::minmax_element(particle_h.begin(), particle_h.end());
  double gmin = HUGE_VAL, gmax = -HUGE_VAL;
  for (double h : grid_h)
    if (!std::isnan(h)) {
      gmin = std::min(gmin, h);
      gmax = std::max(gmax, h);
    }
  if (gmin > gmax) return std::nullopt; // every cell a hole: the validation's to flag
  // The margin scales with the particles' range (a field's over- and
  // undershoots do); the floor of 1e-9 of the largest depth is round-off
  // of a constant field, which MLS reproduces exactly.
  const double range = *pmax - *pmin;
  const double margin = reconstruction_margin * range + 1e-9 * std::max(std::abs(*pmax), std::abs(*pmin));
  if (gmin >= *pmin - margin && gmax <= *pmax + margin) return std::nullopt;
  char line[400];
  std::snprintf(line, sizeof line,
                "the output at day %.17g is not a reconstruction of the particles: grid depth h from %.6g to %.6g m, "
                "the particles' from %.6g to %.6g m (the grid may exceed their range by %.3g of it)",
                time / 86400.0, gmin, gmax, *pmin, *pmax, reconstruction_margin);
  return std::string(line);
}

} // namespace sphsw
