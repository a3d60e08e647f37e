// Initial masses such that the summation depth reproduces the initial depth
// at every particle: solve A m = h with A_ij = W(r_ij) (sparse, symmetric).
// Naive masses (h times the mean area per particle) leave an O(1 %) error
// that the dynamics never remove; the fit removes it at t = 0.
#pragma once

#include "solver/kernel.hpp"
#include "solver/neighbour_list.hpp"
#include "solver/particles.hpp"

#include <vector>

namespace sphsw {

struct MassFitReport {
  int iterations = 0;
  double solver_residual = 0;      // |A m - h| / |h|
  double max_relative_error = 0;   // max_i |h_sum_i - h_i| / max_i h_i
  double min_mass = 0, max_mass = 0;
};

// Sets p.m (owned particles; no ghosts at initialisation) from target depths.
MassFitReport fit_masses(Particles& p, const NeighbourList& list, const SphericalKernel& kernel,
                         double radius, const std::vector<double>& target_depth);

} // namespace sphsw
