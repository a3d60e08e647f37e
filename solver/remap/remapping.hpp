// Periodic remapping of the flow onto the reference particle set (the
// redistribution of De Leffe et al. 2009 that Capecelatro 2018 cites).
//
// Why: a shearing flow carries the particles into an arrangement on which
// every SPH sum, and after a few days even the least-squares fits, lose
// accuracy; the W6 study of docs/measurements/accuracy.md measures it. Every K steps the
// depth and velocity are reconstructed at the reference set (the initial
// set: quasi-uniform, or jittered with --jitter) by quadratic MLS
// (mls_reconstruction.hpp), whose error
// per remap is O(H^3), and the particles start afresh from there; in between
// they carry the flow (the method stays Lagrangian).
//
// Mass: each new particle gets m_k = V_k h_k with V_k the volume of the
// reference set (sum_j V_j W_kj = 1, fitted once), or, for the summation
// depth, masses refitted so that the summation reproduces h. Then every mass
// (and, for the continuity depth, every depth) is scaled by M_old / M_new,
// so the total mass is that of the flow before the remap to round-off; the
// scale factor is recorded (it measures the reconstruction's mass error).
#pragma once

#include "solver/parallel/domain_decomposition.hpp"
#include "solver/approximation/kernel.hpp"
#include "solver/remap/mass_fit.hpp"
#include "solver/point_sets/quasi_uniform_points.hpp"
#include "solver/particles/particle_arrays.hpp"

#include <vector>

namespace sphsw {

// The reference particle set, in global-id order: id k sits at points[k].
struct ReferenceSet {
  std::vector<Vec3> points;    // unit vectors
  std::vector<double> volume;  // V_k [m^2]: sum_j V_j W(r_kj) = 1
  MassFitReport volume_fit;
};

// 'points': the run's initial set (particle_set.hpp initial_points), so a
// jittered run keeps its disorder through the remaps. The volume fit is
// parallel: each rank fits the rows of the points that 'decomposition'
// gives it (ghost depth at least the support times 1 + skin), and the
// volumes are then gathered on every rank, since every rank remaps the
// whole set. Collective over comm; the volumes are bitwise the same at any
// rank count (mass_fit.hpp).
ReferenceSet make_reference_set(std::vector<Vec3> points, const SphericalKernel& kernel, double radius, double skin,
                                const DomainDecomposition& decomposition, MPI_Comm comm);
// The same on this rank alone.
ReferenceSet make_reference_set(std::vector<Vec3> points, const SphericalKernel& kernel, double radius,
                                double skin);
// The same from this rank's particles already at the set's points (owned,
// then ghosts: id k at radius * points[k]) and their neighbour list, as at a
// run's start; their masses are set to the volumes.
ReferenceSet make_reference_set(std::vector<Vec3> points, Particles& at_points, const NeighbourList& list,
                                const SphericalKernel& kernel, double radius, MPI_Comm comm,
                                const GhostRefresh& refresh_ghosts);

struct RemapOutcome {
  double mass_scale = 1; // M_old / M_new, applied
  std::size_t fallbacks = 0;
};

// How the values are carried (sph_scheme.hpp: RemapInterpolation).
struct RemapMethod {
  int degree = 2;         // of the MLS polynomial
  bool twicing = true;    // R (2 f - S f) instead of R f
  bool summation = false; // the summation depth: refit the masses to h
};

// 'flow': every particle of the flow (replicated, owned == size, any order).
// Returns the new particles at the reference set in id order (owned == size),
// with h, u and m. On this rank alone: the whole set.
// With topography, 'flow_bottom' (flow order) and 'reference_bottom' (id
// order) hold hs: the free surface h + hs is reconstructed, not h, because
// it is the smooth field (W5's h has the cone's kinks), and a lake at rest
// stays at rest. A caller that has the surface already (twiced at the
// particles: Simulation::remap, twice_at_particles()) passes it as flow.h,
// 'flow_bottom' empty, 'reference_bottom' still hs at the new particles,
// and a method without twicing.
Particles remap_to_reference_set(const Particles& flow, const ReferenceSet& reference,
                                 const SphericalKernel& kernel, double radius, double smoothing_length,
                                 double skin, const RemapMethod& method, const std::vector<double>& flow_bottom,
                                 const std::vector<double>& reference_bottom, RemapOutcome& outcome);

// The same for this rank's share of the reference set: the particles of
// the ids 'wanted', in that order (owned == wanted.size()), with
// 'wanted_bottom' their hs. Each value is computed as above, bit for bit,
// from the whole flow (still replicated: the MLS of a reference particle
// reads the flow within its support, and twicing the flow within the
// support of those), but each rank reconstructs only its own particles and
// twices only the flow they read. Collective over comm: the ranks' wanted
// ids together are the set, once each, and the mass totals are over all of
// them. Not for the summation depth, whose mass refit needs the whole set.
Particles remap_to_reference_set(const Particles& flow, const ReferenceSet& reference,
                                 const std::vector<std::size_t>& wanted, MPI_Comm comm,
                                 const SphericalKernel& kernel, double radius, double smoothing_length,
                                 double skin, const RemapMethod& method, const std::vector<double>& flow_bottom,
                                 const std::vector<double>& wanted_bottom, RemapOutcome& outcome);

} // namespace sphsw
