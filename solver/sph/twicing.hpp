// Tukey's twicing of fields at the particles over their pairs: what the
// remap reconstructs from (solver/remap/remapping.cpp).
#pragma once

#include "solver/particles/particle_arrays.hpp"
#include "solver/sph/pair_geometry.hpp"

#include <cstddef>
#include <vector>

namespace sphsw {

// Tukey's twicing (MlsReconstruction::twice()) at the owned particles, from
// the pair geometry instead of a search: each field f (values at every
// particle, ghosts included) gives twiced[f][i] = 2 f_i - (S f)_i for owned
// i, S the MLS fit of degree 'degree' with its constant at i's position over
// i itself and its pairs, weights W_ij (self_weight = W(0) for i). The same
// fit as twice()'s, its samples in another order (i first, then the pairs
// in id order) and W_ij from the pair pass's chords: round-off apart. The
// fits run eight particles at a time on the instruction set in use. Returns
// how many fell back below 'degree'.
std::size_t twice_at_particles(const Particles& p, const PairGeometry& geometry, double self_weight, double radius,
                               double smoothing_length, int degree,
                               const std::vector<const std::vector<double>*>& fields,
                               std::vector<std::vector<double>>& twiced);

} // namespace sphsw
