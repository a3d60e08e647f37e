// The named numerical choices of the SPH discretisation and their defaults
// (the member initialisers below are the only defaults). Each is an option
// of the option table (solver/run/run_settings.hpp), so a campaign can compare
// them: each is a named, documented option (docs/design/method.md).
#pragma once

#include "solver/approximation/kernel.hpp"
#include "solver/base/names.hpp"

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
  // -g sum_j g_ij ((h + hs)_j - (h + hs)_i) with the weights of a cubic
  // least-squares fit in the tangent plane (solver/sph/gradient_weights.hpp):
  // consistent to O(H^3) on any regular arrangement, ordered or not. Also
  // gives the divergence of the continuity depth and the vorticity.
  least_squares,
};

inline const Names<PressureGradient> pressure_gradients{"pressure gradient",
                                                        {{PressureGradient::least_squares, "least-squares"},
                                                         {PressureGradient::corrected, "corrected"},
                                                         {PressureGradient::symmetric, "symmetric"}}};

// How the depth of a particle is known.
enum class DepthEquation {
  // h_i = sum_j m_j W_ij: the SPH density. On a disordered set its implied
  // divergence carries a zeroth-order error that does not shrink with N
  // (docs/measurements/accuracy.md, the W6 study).
  summation,
  // Dh/Dt = -h div_s u integrated along the particle path, with the
  // least-squares divergence; the mass m_i = h_i V_i of each particle stays
  // constant. Needs the least-squares gradient.
  continuity,
};

inline const Names<DepthEquation> depth_equations{"depth equation", {{DepthEquation::continuity, "continuity"},
                                                                     {DepthEquation::summation, "summation"}}};

// How the flow's values are carried onto the reference set at a remap
// (solver/remap/remapping.hpp).
enum class RemapInterpolation {
  // Moving least squares R at the reference points: with more particles in
  // the support than polynomial terms it is a smoothing fit, not an
  // interpolation, so every remap damps the flow by its bias R f - f
  // (O(H^4) even on a regular set: the quartic term). The bias, not the
  // polynomial degree, set W6's and GAL's error (docs/design/solver.md).
  mls,
  // Tukey's twicing (Exploratory Data Analysis, 1977), the first step of an
  // iterated MLS: R (2 f - S f), with S the same fit evaluated at the flow's
  // own particles. The bias b = S f - f is estimated where f is known and
  // removed, leaving O(b^2 / f) + O(H b); twice the fits of one remap.
  twicing,
};

inline const Names<RemapInterpolation> remap_interpolations{
    "remap interpolation", {{RemapInterpolation::twicing, "twicing"}, {RemapInterpolation::mls, "mls"}}};

// How particle values become fields on the output grid.
enum class OutputReconstruction {
  // Quadratic moving least squares (first-order consistent and exact for
  // quadratics): at N = 10242 it cuts W1's interpolation error 7x against
  // Shepard (docs/design/solver.md).
  mls,
  // The same with Tukey's twicing (RemapInterpolation::twicing): MLS of
  // 2 f - S f, S the fit at the particles themselves.
  twicing,
  // Normalised SPH (Shepard) interpolation: exact for constants only.
  shepard,
};

inline const Names<OutputReconstruction> output_reconstructions{
    "output reconstruction",
    {{OutputReconstruction::mls, "mls"}, {OutputReconstruction::twicing, "twicing"}, {OutputReconstruction::shepard, "shepard"}}};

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
  PressureGradient gradient = PressureGradient::least_squares;
  DepthEquation depth = DepthEquation::continuity;
  // Steps between remappings of the flow onto the reference particle set
  // (solver/remap/remapping.hpp; 0: never, purely Lagrangian). Between two, the
  // particles carry the flow. 10 by the W6 measurements of docs/design/solver.md:
  // 20 was more accurate over 3 days but 40 went unstable by day 0.6.
  int remap_every = 10;
  // Degree of the moving-least-squares polynomial that carries h + hs and u
  // onto the reference set at a remap (mls_reconstruction.hpp).
  int remap_degree = 2;
  RemapInterpolation remap_interpolation = RemapInterpolation::twicing;
  OutputReconstruction output = OutputReconstruction::twicing;
  // Monaghan artificial viscosity on the chord velocity difference; it
  // vanishes exactly for any rigid rotation, so steady solid-body states
  // (W2, W5 at t = 0) feel none of it. alpha = beta = 0 switches it off
  // (the default: with the remapping, the least-squares scheme needs no
  // viscosity, and with it W6 lost its wave to damping).
  double viscosity_alpha = 0.0;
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
  // Verlet skin as a fraction of the support: the largest a run uses
  // (Simulation::list_skin() chooses the run's). The results do not depend
  // on it (the pairs inside the support are the same for any valid list); it
  // trades list rebuilds (a search and a migration, 1.5-2 plain steps each)
  // against listed pairs, which every step's pair pass tests. Every remap
  // puts the particles back on the reference set and restores that set's
  // list without a search (NeighbourList's 'remember'), so with remapping a
  // list need only last remap_every steps, and a run takes the skin that
  // lets it for its initial flow, at most this. 1.0 is what W6 needs (0.8
  // still rebuilt once a cycle).
  double skin = 1.0;
  // Explicit del^2 diffusion nu [m^2/s] (0: none, the default: the cases
  // are inviscid but for GAL perturbed). Galewsky et al. (2004) run the
  // unstable jet with nu = 1e5 and the stored T256 reference of that
  // variant diffuses vorticity, divergence and the free surface g (h + hs)
  // with it (reference/spectral/dissipation.hpp); without the same term
  // the SPH run solves another equation than its reference. Adds
  // nu P (lap_s u) to Du/Dt and nu lap_s (h + hs) to Dh/Dt with the
  // least-squares Laplacian (solver/sph/diffusion.hpp), whose weights are
  // computed only when nu > 0: a run without it is unchanged to the bit.
  // Needs the continuity depth (a summation depth has no place for a depth
  // tendency) and limits the step to the diffusive one
  // (Simulation::stable_time_step()).
  double diffusion = 0.0;
};

// The default scheme until the least-squares, continuity and remapping
// scheme replaced it (docs/design/solver.md): summation depth, corrected gradient,
// switched viscosity, no remapping, Shepard output. Kept for comparisons and
// for the tests of its own properties.
inline SchemeOptions summation_sph_scheme(PressureGradient gradient = PressureGradient::corrected) {
  SchemeOptions s;
  s.gradient = gradient;
  s.depth = DepthEquation::summation;
  s.remap_every = 0;
  s.output = OutputReconstruction::shepard;
  s.viscosity_alpha = 1.0;
  return s;
}

} // namespace sphsw
