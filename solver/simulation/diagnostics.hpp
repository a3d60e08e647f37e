// Global invariants and bounds, one record per diagnostic step
// (docs/user/file_contract.md, group "diagnostics").
#pragma once

#include "solver/particles/particle_arrays.hpp"

#include <mpi.h>

#include <vector>

namespace sphsw {

struct DiagnosticRecord {
  double time = 0;               // [s]
  double mass = 0;               // sum_i m_i [m^3]
  double energy = 0;             // sum_i m_i (|u|^2/2 + g (h_i/2 + hs_i)) [m^5/s^2]
  double enstrophy = 0;          // sum_i V_i (zeta_i + f_i)^2 / (2 h_i) [m/s^2]
  Vec3 angular_momentum = Vec3::Zero(); // sum_i m_i X_i x u_i (rotating frame)
  double h_min = 0, h_max = 0;   // [m]
  double cfl_max = 0;            // dt (sqrt(g h) + |u|) / H of the last step
  // Disorder of the particle arrangement (solver/sph/disorder.hpp,
  // particle_disorder); runs with SPH forces only.
  bool has_disorder = false;
  double kernel_sum_rms = 0, kernel_sum_max = 0;     // |sum_j V_j W_ij - 1|
  double first_moment_rms = 0, first_moment_max = 0; // H |sum_j V_j grad_i W_ij|
  double spacing_min_over_mean = 0; // nearest-neighbour distance, min over particles / mean spacing
  double wall_seconds = 0;
};

// Invariants of the owned particles of every rank of comm (collective).
// zeta: SPH vorticity; hs: topography at the particles (empty when the case
// has none); f: Coriolis parameter. The sums are reproducible_sums(): the
// same bits at any rank count.
DiagnosticRecord measure_invariants(const Particles& p, const std::vector<double>& zeta,
                                    const std::vector<double>& hs, const std::vector<double>& f,
                                    double gravity, MPI_Comm comm);

// Fills the disorder fields of d from per-particle measures of this rank's
// owned particles (collective; rms by reproducible sums, so rank-count
// independent).
void measure_disorder(DiagnosticRecord& d, const std::vector<double>& kernel_sum_deviation,
                      const std::vector<double>& first_moment, const std::vector<double>& nearest,
                      std::size_t global_particles, double mean_spacing, MPI_Comm comm);

} // namespace sphsw
