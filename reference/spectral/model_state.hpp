// The prognostic state of the vorticity-divergence shallow water model
// (Hack & Jakob 1992, NCAR TN-343, sec. 2): relative vorticity zeta,
// divergence delta and the depth geopotential Phi = g h, as spectral
// coefficients of one truncation.
#pragma once

#include "reference/spectral/spectral_truncation.hpp"

namespace sphsw::spectral {

struct ModelState {
  Coefficients vorticity;    // zeta [1/s]
  Coefficients divergence;   // delta [1/s]
  Coefficients geopotential; // Phi = g h [m^2/s^2]

  static ModelState zeros(const Truncation& t) { return {t.zeros(), t.zeros(), t.zeros()}; }
};

} // namespace sphsw::spectral
