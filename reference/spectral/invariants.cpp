#include "reference/spectral/invariants.hpp"

#include "cases/case.hpp"

namespace sphsw::spectral {

Invariants invariants(const ShallowWaterDynamics& dynamics, const ModelState& state) {
  GridState grid;
  dynamics.to_grid(state, grid);
  const RingGrid& g = dynamics.transform().grid();
  const double g0 = earth::gravity, a2 = dynamics.transform().radius() * dynamics.transform().radius();
  const GridValues& f = dynamics.coriolis_parameter();
  const GridValues& Ps = dynamics.surface_geopotential_on_grid();
  Invariants s;
  for (std::size_t k = 0; k < g.size(); ++k) {
    const double w = g.weight[k] * a2;
    const double h = grid.geopotential[k] / g0, hs = Ps[k] / g0;
    const double speed2 = grid.east[k] * grid.east[k] + grid.north[k] * grid.north[k];
    const double eta = grid.vorticity[k] + f[k];
    s.mass += w * h;
    s.energy += w * (0.5 * h * speed2 + 0.5 * g0 * ((h + hs) * (h + hs) - hs * hs));
    s.potential_enstrophy += w * eta * eta / (2 * h);
  }
  return s;
}

} // namespace sphsw::spectral
