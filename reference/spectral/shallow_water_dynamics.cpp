#include "reference/spectral/shallow_water_dynamics.hpp"

#include <cmath>

namespace sphsw::spectral {

ShallowWaterDynamics::ShallowWaterDynamics(const HarmonicTransform& transform,
                                           const Eigen::Vector3d& rotation_vector,
                                           Coefficients surface_geopotential)
    : transform_(transform), surface_geopotential_(std::move(surface_geopotential)) {
  const RingGrid& g = transform_.grid();
  coriolis_.resize(g.size());
  for (std::size_t j = 0; j < g.nrings(); ++j)
    for (std::size_t i = 0; i < g.nlon; ++i) {
      const double lat = g.latitude[j], lon = g.longitude(i);
      const Eigen::Vector3d n(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
      coriolis_[g.index(j, i)] = 2.0 * rotation_vector.dot(n);
    }
  transform_.synthesise(surface_geopotential_, surface_geopotential_grid_);
}

void ShallowWaterDynamics::to_grid(const ModelState& state, GridState& grid) const {
  transform_.synthesise_wind(state.vorticity, state.divergence, grid.east, grid.north);
  transform_.synthesise(state.vorticity, grid.vorticity);
  transform_.synthesise(state.geopotential, grid.geopotential);
}

void ShallowWaterDynamics::tendency(const ModelState& state, ModelState& rate) {
  to_grid(state, grid_);
  const std::size_t n = grid_.east.size();
  flux_east_.resize(n);
  flux_north_.resize(n);
  kinetic_energy_.resize(n);

  // Absolute-vorticity flux eta v: its divergence drives zeta, its curl delta.
  for (std::size_t k = 0; k < n; ++k) {
    const double eta = grid_.vorticity[k] + coriolis_[k];
    flux_east_[k] = eta * grid_.east[k];
    flux_north_[k] = eta * grid_.north[k];
    kinetic_energy_[k] = 0.5 * (grid_.east[k] * grid_.east[k] + grid_.north[k] * grid_.north[k]);
  }
  transform_.analyse_divergence_curl(flux_east_, flux_north_, rate.vorticity, rate.divergence);
  transform_.analyse(kinetic_energy_, kinetic_energy_spectral_);

  // Mass flux Phi v.
  for (std::size_t k = 0; k < n; ++k) {
    flux_east_[k] = grid_.geopotential[k] * grid_.east[k];
    flux_north_[k] = grid_.geopotential[k] * grid_.north[k];
  }
  transform_.analyse_divergence_curl(flux_east_, flux_north_, rate.geopotential, unused_curl_);

  const Truncation& t = transform_.truncation();
  const double a2 = transform_.radius() * transform_.radius();
  for (std::size_t i = 0; i < t.size(); ++i) {
    // -lap q = l (l+1) / a^2 q.
    const double minus_laplacian = t.laplacian_eigenvalue(i) / a2;
    rate.vorticity[i] = -rate.vorticity[i];
    rate.divergence[i] += minus_laplacian * (kinetic_energy_spectral_[i] + state.geopotential[i] +
                                             surface_geopotential_[i]);
    rate.geopotential[i] = -rate.geopotential[i];
  }
}

} // namespace sphsw::spectral
