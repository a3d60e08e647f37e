// The momentum equation's pair forces: the pressure gradient (three
// discretisations, scheme_options.hpp), the artificial viscosity
// (viscosity.hpp), the contact force, and the velocity gradient the
// vorticity and the viscosity switches read.
#pragma once

#include "solver/particles/particle_arrays.hpp"
#include "solver/sph/pair_geometry.hpp"
#include "solver/sph/scheme_options.hpp"

#include <vector>

namespace sphsw {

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
