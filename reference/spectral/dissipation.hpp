// Scale-selective dissipation  d q / dt = -(-1)^(p) nu_p lap^p q  on the
// prognostic fields (vorticity, divergence, free-surface geopotential):
// p = 2 is the del^4 hyperdiffusion of STSWM (Hack & Jakob 1992, NCAR TN-343)
// used for the W5 and W6 references; p = 1 the Laplacian diffusion of
// Galewsky et al. 2004 (nu = 1e5 m^2/s). The free-surface geopotential
// g (h + hs), not the depth, is diffused, so the dissipation does not wear
// down the mountain's imprint on the depth.
//
// In spectral space lap = -l (l+1) / a^2, so the operator is diagonal and is
// applied implicitly over the step: q <- q / (1 + dt nu_p (l (l+1) / a^2)^p).
// The l = 0 mode (the mass) is never touched.
#pragma once

#include "reference/spectral/spectral_truncation.hpp"

#include <string>

namespace sphsw::spectral {

struct Dissipation {
  int order = 0;            // p: 1 Laplacian, 2 del^4, 0 none
  double coefficient = 0.0; // nu_p [m^(2p)/s]

  static Dissipation none() { return {}; }
  static Dissipation laplacian(double nu) { return {1, nu}; }
  static Dissipation hyperdiffusion(double nu4) { return {2, nu4}; }

  // del^4 coefficient STSWM used at truncation T: 5e15 m^4/s at T42,
  // 3.1e14 at T85 and 8e12 at T213 (the peer runs' attributes, after Jakob-
  // Chien et al. 1995); between and beyond those, log-log interpolation,
  // which is close to the nu_4 ~ T^-4 scaling that keeps the damping rate of
  // the truncation wavenumber fixed.
  static double stswm_hyperdiffusion(int T);

  bool active() const { return order > 0 && coefficient > 0.0; }
  // 1 / (1 + dt nu_p (l (l+1) / a^2)^p) for each coefficient.
  void apply(Coefficients& field, const Truncation& truncation, double dt, double radius) const;

  std::string operator_name() const;   // "del4 hyperdiffusion", "del2 diffusion", "none"
  std::string coefficient_units() const;
};

} // namespace sphsw::spectral
