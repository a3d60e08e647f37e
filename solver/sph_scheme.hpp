// The named numerical choices of the SPH discretisation and their defaults
// (the member initialisers below are the only defaults). Each is an option
// of the option table (solver/run_settings.hpp), so a campaign can compare
// them: each is a named, documented option (docs/method.md).
#pragma once

#include "solver/kernel.hpp"
#include "solver/names.hpp"

#include <string>

namespace sphsw {

// How -g grad(h) is discretised at particle i.
enum class PressureGradient {
  // -g sum_j m_j grad_i W_ij: the exact gradient of the summation depth.
  // Pairwise antisymmetric along great circles, so it conserves angular
  // momentum and energy, but at a fixed neighbour count it does not converge.
  symmetric,
  // -g L_i sum_j V_j (h_j - h_i) grad_i W_ij with the tangent-plane
  // renormalisation L_i = (sum_j V_j d_ij (x) grad_i W_ij)^-1: exact for
  // linear fields, so it converges, but it is not conservative.
  corrected,
};

inline const Names<PressureGradient> pressure_gradients{"pressure gradient", {{PressureGradient::symmetric, "symmetric"},
                                                                             {PressureGradient::corrected, "corrected"}}};

// What limits the artificial viscosity to where it is needed.
enum class ViscositySwitch {
  none,          // Monaghan viscosity on every approaching pair
  // Balsara (1995): scale by |div u| / (|div u| + |curl u|). Blind to noise
  // in flows with large background vorticity: in W2 it switches the
  // viscosity off everywhere and lets the noise grow (measured).
  balsara,
  // Linear reconstruction to the pair midpoint, as in CRKSPH (Frontiere,
  // Raskin & Owen 2017): the viscosity sees u_ij - (G_i + G_j)^T x_ij / 2,
  // the part of the velocity difference that the local linear field G does
  // not explain, limited to the same sign and no larger magnitude than
  // u_ij . x_ij. Smooth flows keep O(H^2) of it, noise keeps all of it.
  reconstruction,
};

inline const Names<ViscositySwitch> viscosity_switches{"viscosity switch",
                                                      {{ViscositySwitch::reconstruction, "reconstruction"},
                                                       {ViscositySwitch::balsara, "balsara"},
                                                       {ViscositySwitch::none, "none"}}};

struct SchemeOptions {
  KernelShape kernel = KernelShape::wendland_c2;
  // Smoothing length H = eta * mean spacing, support R = 2 H.
  double eta = 1.5;
  PressureGradient gradient = PressureGradient::corrected;
  // Monaghan artificial viscosity on the chord velocity difference; it
  // vanishes exactly for any rigid rotation, so steady solid-body states
  // (W2, W5 at t = 0) feel none of it. alpha = beta = 0 switches it off.
  double viscosity_alpha = 1.0;
  double viscosity_beta = 0.0;
  ViscositySwitch viscosity_switch = ViscositySwitch::reconstruction;
  // Short-range contact repulsion between particles closer than
  // contact_radius * spacing: a central pair force -g m_j grad Phi(r_ij),
  // Phi = C (1 - r/r_c)^3 / H^2. The corrected gradient sees only depth
  // differences, so a pair of particles that drift together feels no force
  // apart (h_j - h_i ~ 0) and clumps; this stops it. It acts on no pair of a
  // quasi-uniform set (nearest neighbours at >= 0.9 spacing) and so not on
  // rigid motions of one. Pairwise and central: it conserves angular momentum.
  double contact_radius = 0.0;
  double contact_strength = 1.0;
  // Verlet skin as a fraction of the support. The results do not depend on
  // it (the pairs inside the support are the same for any valid list); it
  // trades list rebuilds against listed pairs: at N = 40962 (W6, one core)
  // 0.3 ran 10 % faster than 0.15 (rebuilds every 4 steps instead of 2).
  double skin = 0.3;
};

} // namespace sphsw
