// Tendencies of the shallow water equations in vorticity-divergence form
// on a sphere of radius a rotating at Omega_vec (any axis: W2 tilts it):
//
//   d zeta / dt  = -div(eta v)
//   d delta / dt =  k . curl(eta v) - lap(E + Phi + Phi_s)
//   d Phi / dt   = -div(Phi v)
//
// with eta = zeta + f the absolute vorticity, f = 2 Omega_vec . X / a,
// E = |v|^2 / 2, Phi = g h and Phi_s = g hs. They follow from
// dv/dt = -eta k x v - grad(E + Phi + Phi_s) by taking the curl and the
// divergence (div(k x w) = -k . curl w). The products are formed on the
// Gaussian grid and transformed back (the transform method): with
// nlon >= 3T + 1 and nlat >= (3T + 1) / 2 each quadratic product is
// analysed without aliasing. Mass (the l = 0 coefficient of Phi) has zero
// tendency exactly, because a divergence has no l = 0 component.
#pragma once

#include "reference/spectral/harmonic_transform.hpp"
#include "reference/spectral/model_state.hpp"

#include <Eigen/Core>

namespace sphsw::spectral {

// Grid-point values of a state (and of the fixed fields) on the model grid.
struct GridState {
  GridValues east, north;       // wind [m/s]
  GridValues vorticity;         // zeta
  GridValues geopotential;      // Phi = g h
};

class ShallowWaterDynamics {
public:
  ShallowWaterDynamics(const HarmonicTransform& transform, const Eigen::Vector3d& rotation_vector,
                       Coefficients surface_geopotential);

  const HarmonicTransform& transform() const { return transform_; }
  const Coefficients& surface_geopotential() const { return surface_geopotential_; } // Phi_s, truncated
  const GridValues& coriolis_parameter() const { return coriolis_; }                // f on the grid
  const GridValues& surface_geopotential_on_grid() const { return surface_geopotential_grid_; }

  // Full tendencies (all terms) at 'state'; the semi-implicit stepper
  // subtracts the linear gravity-wave part itself.
  void tendency(const ModelState& state, ModelState& rate);

  void to_grid(const ModelState& state, GridState& grid) const;

private:
  const HarmonicTransform& transform_;
  Coefficients surface_geopotential_;
  GridValues coriolis_, surface_geopotential_grid_;
  GridState grid_;
  GridValues flux_east_, flux_north_, kinetic_energy_;
  Coefficients kinetic_energy_spectral_, unused_curl_;
};

} // namespace sphsw::spectral
