// The least-squares gradient weights g_ij of the pairs: the default scheme's
// gradient operator, grad_s f_i = sum_j g_ij (f_j - f_i).
#pragma once

#include "solver/approximation/kernel.hpp"
#include "solver/base/instruction_set.hpp"
#include "solver/neighbours/neighbour_list.hpp"
#include "solver/particles/particle_arrays.hpp"
#include "solver/sph/pair_geometry.hpp"

#include <vector>

namespace sphsw {

// The weights g_ij of the least-squares gradient of degree 'degree' (1-3)
// for the pairs of 'geometry': a weighted fit of f_j - f_i by a polynomial
// in the tangent-plane coordinates at i (local_polynomial_fit.hpp), weights
// W(r_ij). Consistent to O(H^degree) for any regular arrangement, unlike
// the SPH sums, whose error at a fixed neighbour count does not shrink once
// the particles are disordered (docs/design/solver.md). Fills geometry.gx/gy/gz.
// The fits run eight particles at a time on the instruction set in use
// (instruction_set.hpp); the overload with 'set' names it (the results are
// the same on every set, to the bit).
// With 'laplacian' (degree 2 or 3: a run with diffusion) the same fits also
// give the least-squares Laplacian weights L_ij of geometry.lap,
// lap_s f_i = sum_j L_ij (f_j - f_i): the xi^2 and eta^2 coefficients of
// the fit (one factorisation, solved again), 2 (c_xx + c_yy) / H^2. The
// orthographic tangent-plane coordinates have the metric I + O(r^2) at the
// centre (no Christoffel term there), so f_xx + f_yy at the centre is the
// Laplace-Beltrami operator exactly, and the degree-3 fit gives it to
// O(H^2) on any regular arrangement (tests). Without it geometry.lap is
// left empty and nothing else changes, to the bit.
void least_squares_gradient_weights(const Particles& p, double radius, double smoothing_length, int degree,
                                    PairGeometry& geometry, bool laplacian = false);
void least_squares_gradient_weights(const Particles& p, double radius, double smoothing_length, int degree,
                                    PairGeometry& geometry, InstructionSet set, bool laplacian = false);

// pair_weights() and then least_squares_gradient_weights(), to the bit, in
// one sweep: chunk by chunk of the owned particles, so that each chunk's
// pairs and W_ij are fitted while they are in cache (written by the one and
// read back by the other they came from memory: a fifth of the fit's time).
// On the instruction set in use. With 'divergence', also
// surface_divergence() of the velocities over the new weights, to the bit,
// each chunk's while its weights are in cache (a pass over the weights from
// memory saved: the continuity depth's second half step reads it).
// 'laplacian' as for least_squares_gradient_weights().
void pair_and_gradient_weights(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel,
                               double radius, double smoothing_length, int degree, PairGeometry& geometry,
                               std::vector<double>* divergence = nullptr, bool laplacian = false);

} // namespace sphsw
