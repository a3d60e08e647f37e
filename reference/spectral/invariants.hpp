// Global invariants of the shallow water equations (W section 4), by
// Gaussian quadrature on the model grid:
//   mass      I[h]
//   energy    I[(1/2) h |v|^2 + (1/2) g ((h + hs)^2 - hs^2)]
//   enstrophy I[(zeta + f)^2 / (2 h)]   (potential enstrophy)
// Mass and energy are polynomials of degree <= 3T in the grid fields and so
// integrated exactly; the enstrophy's 1/h is not.
#pragma once

#include "reference/spectral/shallow_water_dynamics.hpp"

namespace sphsw::spectral {

struct Invariants {
  double mass = 0, energy = 0, potential_enstrophy = 0;
};

Invariants invariants(const ShallowWaterDynamics& dynamics, const ModelState& state);

} // namespace sphsw::spectral
