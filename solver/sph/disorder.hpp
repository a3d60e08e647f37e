// Measures of how disordered the particle arrangement is (diagnostic steps).
#pragma once

#include "solver/particles/particle_arrays.hpp"
#include "solver/sph/pair_geometry.hpp"

#include <vector>

namespace sphsw {

// Measures of the particle arrangement at each owned particle, from the
// pairs of 'geometry' and volumes V_j = m_j / h_j: the kernel-sum deviation
// sum_j V_j W_ij - 1 (self included) and H |sum_j V_j grad_i W_ij|, both
// zero on a set where the SPH sums are consistent, and the distance to the
// nearest neighbour [m]. The W6 study (docs/measurements/accuracy.md) tracks them.
void particle_disorder(const Particles& p, const PairGeometry& geometry, double self_weight,
                       double smoothing_length, double radius, std::vector<double>& kernel_sum_deviation,
                       std::vector<double>& first_moment, std::vector<double>& nearest);

} // namespace sphsw
