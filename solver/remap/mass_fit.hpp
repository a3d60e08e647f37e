// Initial masses such that the summation depth reproduces the initial depth
// at every particle: solve A m = h with A_ij = W(r_ij) (sparse, symmetric).
// Naive masses (h times the mean area per particle) leave an O(1 %) error
// that the dynamics never remove; the fit removes it at t = 0.
#pragma once

#include "solver/approximation/kernel.hpp"
#include "solver/neighbours/neighbour_list.hpp"
#include "solver/particles/particle_arrays.hpp"

#include <mpi.h>

#include <functional>
#include <vector>

namespace sphsw {

struct MassFitReport {
  int iterations = 0;
  double solver_residual = 0;      // |A m - h| / |h|
  double max_relative_error = 0;   // max_i |h_sum_i - h_i| / max_i h_i
  double min_mass = 0, max_mass = 0;
};

// Copies the owners' values of a per-particle array (owned, then ghosts)
// into its ghost entries; empty when the particles have no ghosts.
using GhostRefresh = std::function<void(std::vector<double>&)>;

// Sets p.m of the owned particles and their ghosts from the owned target
// depths. Collective over comm: each rank holds its owned rows (the list's
// neighbours may be ghosts); the masses are bitwise the same at any rank
// count, and the same on one rank with comm = MPI_COMM_SELF and no ghosts.
MassFitReport fit_masses(Particles& p, const NeighbourList& list, const SphericalKernel& kernel, double radius,
                         const std::vector<double>& target_depth, MPI_Comm comm = MPI_COMM_SELF,
                         const GhostRefresh& refresh_ghosts = {});

} // namespace sphsw
