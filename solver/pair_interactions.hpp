// Every loop over particle pairs lives here (and nowhere else), over the
// contiguous arrays of Particles and the CSR NeighbourList.
//
// Notation of docs/method.md: n = X / a, r_ij the great-circle distance,
// grad_i W_ij = W'(r_ij) t_ij with t_ij the unit tangent at i pointing away
// from j. With c = n_i . n_j and s = |n_i x n_j|, t_ij = (c n_i - n_j) / s,
// so grad_i W_ij = q_ij e_ij with q_ij = W'(r_ij) / s_ij, e_ij = c n_i - n_j.
// The depth pass caches c_ij and q_ij per pair; later passes reuse them.
#pragma once

#include "solver/instruction_set.hpp"
#include "solver/kernel.hpp"
#include "solver/neighbour_list.hpp"
#include "solver/particles.hpp"
#include "solver/sph_scheme.hpp"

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

// The weights g_ij of the least-squares gradient of degree 'degree' (1-3)
// for the pairs of 'geometry': a weighted fit of f_j - f_i by a polynomial
// in the tangent-plane coordinates at i (local_polynomial_fit.hpp), weights
// W(r_ij). Consistent to O(H^degree) for any regular arrangement, unlike
// the SPH sums, whose error at a fixed neighbour count does not shrink once
// the particles are disordered (docs/solver.md). Fills geometry.gx/gy/gz.
// The fits run eight particles at a time on the instruction set in use
// (instruction_set.hpp); the overload with 'set' names it (the results are
// the same on every set, to the bit).
void least_squares_gradient_weights(const Particles& p, double radius, double smoothing_length, int degree,
                                    PairGeometry& geometry);
void least_squares_gradient_weights(const Particles& p, double radius, double smoothing_length, int degree,
                                    PairGeometry& geometry, InstructionSet set);

// pair_weights() and then least_squares_gradient_weights(), to the bit, in
// one sweep: chunk by chunk of the owned particles, so that each chunk's
// pairs and W_ij are fitted while they are in cache (written by the one and
// read back by the other they came from memory: a fifth of the fit's time).
// On the instruction set in use. With 'divergence', also
// surface_divergence() of the velocities over the new weights, to the bit,
// each chunk's while its weights are in cache (a pass over the weights from
// memory saved: the continuity depth's second half step reads it).
void pair_and_gradient_weights(const Particles& p, const NeighbourList& list, const SphericalKernel& kernel,
                               double radius, double smoothing_length, int degree, PairGeometry& geometry,
                               std::vector<double>* divergence = nullptr);

// Surface divergence of the velocity at the owned particles by the
// least-squares weights: div_s u_i = sum_j g_ij . (u_j - u_i), the trace of
// the tangent gradient of the Cartesian components (exact for tangent u: the
// curvature term u . n vanishes).
void surface_divergence(const Particles& p, const PairGeometry& geometry, std::vector<double>& divergence);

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

// Measures of the particle arrangement at each owned particle, from the
// pairs of 'geometry' and volumes V_j = m_j / h_j: the kernel-sum deviation
// sum_j V_j W_ij - 1 (self included) and H |sum_j V_j grad_i W_ij|, both
// zero on a set where the SPH sums are consistent, and the distance to the
// nearest neighbour [m]. The W6 study (docs/solver.md) tracks them.
void particle_disorder(const Particles& p, const PairGeometry& geometry, double self_weight,
                       double smoothing_length, double radius, std::vector<double>& kernel_sum_deviation,
                       std::vector<double>& first_moment, std::vector<double>& nearest);

struct ForceSettings {
  PressureGradient gradient = PressureGradient::corrected; // least_squares needs geometry.gx/gy/gz
  double gravity = 9.80616;
  double viscosity_alpha = 0, viscosity_beta = 0;
  double smoothing_length = 1; // H [m], the scale in the viscosity's mu_ij
  bool want_vorticity = false;
  // The switch and its per-particle input from the previous evaluation (a
  // lag of one step): the Balsara factor b_i (scaling pair ij by
  // (b_i + b_j) / 2), or the velocity gradient G_i (9 per particle,
  // G(b, c) = d u_c / d x_b at 3 b + c) for the midpoint reconstruction.
  ViscositySwitch viscosity_switch = ViscositySwitch::none;
  const std::vector<double>* balsara = nullptr;
  const std::vector<double>* velocity_gradient = nullptr;
  // Bottom topography hs at every particle (ghosts included), or null when
  // the case has none. The topography term -g grad(hs) is discretised with
  // the same pair operator as -g grad(h), so that the free surface h + hs is
  // differentiated as one smooth field: where hs has kinks (the W5 cone) an
  // exact grad(hs) beside a kernel-smoothed grad(h) leaves a spurious force
  // of the size of the cone's slope in a band one support wide (measured:
  // the W5 zonal wind at 45N fell from 14 to 8.6 m/s in 5 days).
  const std::vector<double>* bottom = nullptr;
  double contact_radius = 0;   // r_c [m]; 0 switches the contact force off
  double contact_strength = 0; // C
};

struct PairForces {
  std::vector<double> ax, ay, az; // tangent accelerations [m/s^2]
  std::vector<double> zeta;       // relative vorticity [1/s] when asked for
  std::vector<double> balsara;           // b_i of this state (Balsara switch)
  std::vector<double> velocity_gradient; // G_i of this state (reconstruction)
};

// Pressure-gradient and viscous accelerations of the owned particles, from
// depths h of all particles (ghosts included).
void pair_forces(const Particles& p, const PairGeometry& geometry,
                 const ForceSettings& settings, double radius, PairForces& out);

} // namespace sphsw
