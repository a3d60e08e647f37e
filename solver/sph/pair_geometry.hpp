// The pairs of the current state and their kernel geometry: the first pass
// of every step, which the other pair passes (solver/sph/) read. Every loop
// over particle pairs lives in solver/sph/ (and nowhere else), over the
// contiguous arrays of Particles and the CSR NeighbourList.
//
// Notation of docs/design/method.md: n = X / a, r_ij the great-circle distance,
// grad_i W_ij = W'(r_ij) t_ij with t_ij the unit tangent at i pointing away
// from j. With c = n_i . n_j and s = |n_i x n_j|, t_ij = (c n_i - n_j) / s,
// so grad_i W_ij = q_ij e_ij with q_ij = W'(r_ij) / s_ij, e_ij = c n_i - n_j.
// The depth pass caches c_ij and q_ij per pair; later passes reuse them.
#pragma once

#include "solver/approximation/kernel.hpp"
#include "solver/base/instruction_set.hpp"
#include "solver/neighbours/neighbour_list.hpp"
#include "solver/particles/particle_arrays.hpp"

#include <vector>

namespace sphsw {

// The interacting pairs of the current state: the Verlet list compacted to
// the pairs inside the kernel support (CSR over owned i, still in global-id
// order), so that the force pass streams through them without branches.
struct PairGeometry {
  std::vector<std::size_t> start;  // owned + 1
  std::vector<std::uint32_t> index;
  std::vector<double> cos_angle;   // c_ij
  std::vector<double> w;           // W(r_ij)
  std::vector<double> dw_over_sin; // q_ij = W'(r_ij) / s_ij
  // Least-squares gradient weights (least_squares_gradient_weights()):
  // grad_s f_i = sum_j g_ij (f_j - f_i), g_ij tangent at i [1/m]. Empty
  // unless the scheme uses them.
  std::vector<double> gx, gy, gz;
  // Least-squares Laplacian weights from the same fits (a run with
  // diffusion only): lap_s f_i = sum_j lap_ij (f_j - f_i) [1/m^2]. Empty
  // otherwise, so that a run without diffusion computes and keeps nothing.
  std::vector<double> lap;
  // Particles whose fit fell back to a lower degree (singular normal matrix).
  std::size_t fit_fallbacks = 0;
  std::size_t pairs() const { return index.size(); }
  // Whether c_ij and q_ij are there (pair_weights() leaves them out).
  bool complete() const { return cos_angle.size() == index.size() && dw_over_sin.size() == index.size(); }
};

// Summation depth h_i = sum_j m_j W(r_ij) over owned i (self included);
// fills the pair geometry for the other passes.
// Compiled for each instruction set; 'set' names the one to run (the
// results are the same on every set, to the bit).
void summation_depth(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel,
                     double radius, PairGeometry& geometry, std::vector<double>& depth);
void summation_depth(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel,
                     double radius, PairGeometry& geometry, std::vector<double>& depth, InstructionSet set);

// The pairs inside the support and their W_ij alone, without the depth sum
// or c_ij and q_ij: what the least-squares scheme's steps read between
// outputs (its fit weights by W_ij, its force by g_ij). The same pairs and
// W_ij as summation_depth(), to the bit; complete_pair_geometry() adds the
// rest, with summation_depth()'s values.
void pair_weights(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel, double radius,
                  PairGeometry& geometry);
void pair_weights(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel, double radius,
                  PairGeometry& geometry, InstructionSet set);
void complete_pair_geometry(const Particles& p, const SphericalKernel& kernel, double radius,
                            PairGeometry& geometry);


} // namespace sphsw
