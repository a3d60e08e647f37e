// The explicit del^2 diffusion of a run with --diffusion NU (Galewsky et
// al. 2004 run their unstable jet with nu = 1e5 m^2/s; the stored T256
// reference of GAL perturbed has it): the least-squares Laplacian of
// PairGeometry::lap applied to the velocity and to the free surface
// (docs/design/method.md, "Diffusion").
#pragma once

#include "solver/particles/particle_arrays.hpp"
#include "solver/sph/pair_geometry.hpp"

#include <vector>

namespace sphsw {

// lap_s f_i = sum_j L_ij (f_j - f_i) at the owned particles, over their
// pairs in global-id order (so the same bits at any rank count); f has an
// entry per particle, ghosts included.
void surface_laplacian(const Particles& p, const PairGeometry& geometry, const std::vector<double>& f,
                       std::vector<double>& laplacian);

// Adds nu P_i (lap_s u) to the owned particles' accelerations: lap_s of
// each Cartesian component of the velocity, P_i = I - n_i n_i^T the tangent
// projector at particle i (n_i = X_i / radius). For a field tangent to the
// sphere, P (lap_s u_cart) is the Hodge vector Laplacian
// grad(div u) - curl(curl u), whose divergence and curl are lap delta and
// lap zeta: the spectral model's nu lap on vorticity and divergence.
void add_velocity_diffusion(const Particles& p, const PairGeometry& geometry, double nu, double radius,
                            std::vector<double>& ax, std::vector<double>& ay, std::vector<double>& az);

} // namespace sphsw
