// The spectral initial state of a case: the case's grid-point depth, wind
// and topography (cases/, the project's single definition of each case) are
// evaluated on the Gaussian grid and analysed. Fields of degree <= T (W2,
// W6, LSB) come out exact to round-off; the W5 cone is truncated.
#pragma once

#include "cases/case.hpp"
#include "reference/spectral/harmonic_transform.hpp"
#include "reference/spectral/model_state.hpp"

namespace sphsw::spectral {

struct SpectralCase {
  ModelState state;                  // zeta, delta, Phi = g h at time 0
  Coefficients surface_geopotential; // Phi_s = g hs, truncated at T
  double max_wind_speed = 0.0;       // over the grid [m/s], for the default dt
  double max_geopotential = 0.0;     // max g h over the grid [m^2/s^2], likewise
};

SpectralCase initial_state(const Case& c, const HarmonicTransform& transform);

// The same from the case's exact solution at time t (cases that have one):
// for residual tests of a case's formulas against the model's equations.
SpectralCase exact_state(const Case& c, const HarmonicTransform& transform, double t);

} // namespace sphsw::spectral
