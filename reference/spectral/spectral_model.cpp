#include "reference/spectral/spectral_model.hpp"

#include "reference/spectral/lawson_runge_kutta.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace sphsw::spectral {

Dissipation default_dissipation(const Case& c, int truncation) {
  const CatalogSpectral& s = catalog_spectral(c);
  if (s.dissipation == "stswm-hyperdiffusion")
    return Dissipation::hyperdiffusion(Dissipation::stswm_hyperdiffusion(truncation));
  if (s.dissipation == "diffusion") return Dissipation::laplacian(s.coefficient);
  return Dissipation::none();
}

const CatalogSpectral& catalog_spectral(const Case& c) {
  const CatalogVariant* v = c.catalog().variant_of(c.options());
  return v && v->spectral ? *v->spectral : c.catalog().spectral;
}

std::string scheme_name(TimeScheme s) {
  return s == TimeScheme::lawson_rk4 ? "Lawson (integrating-factor) RK4, dissipation integrated exactly"
                                     : "semi-implicit leapfrog, semi-implicit forward first step";
}

double default_time_step(TimeScheme scheme, int truncation, double max_wind_speed, double max_geopotential) {
  const double speed = std::max(max_wind_speed, 50.0);
  const double limit = scheme == TimeScheme::lawson_rk4
                           ? 1.5 * earth::radius / ((std::sqrt(max_geopotential) + speed) * (truncation + 1))
                           : 0.5 * earth::radius / (truncation * speed);
  // Largest divisor of 86400 s not above the limit (86400 = 2^7 3^3 5^2).
  double best = 1.0;
  for (int d = 1; d <= 86400; ++d)
    if (86400 % d == 0 && d <= limit) best = d;
  return best;
}

SpectralModel::SpectralModel(const Case& c, ModelConfig config) : case_(c), config_(config) {
  if (config_.truncation < 1 || config_.truncation > 2000)
    throw std::invalid_argument("truncation must lie in [1, 2000], got " + std::to_string(config_.truncation));
  const Truncation t(config_.truncation);
  transform_ = std::make_unique<HarmonicTransform>(t, RingGrid::alias_free_gaussian(t.T()), earth::radius);
  SpectralCase initial = initial_state(c, *transform_);
  if (config_.dt <= 0)
    config_.dt = default_time_step(config_.scheme, t.T(), initial.max_wind_speed, initial.max_geopotential);
  dynamics_ = std::make_unique<ShallowWaterDynamics>(*transform_, c.rotation_vector(),
                                                     std::move(initial.surface_geopotential));
  // Mean depth geopotential: the l = 0 coefficient times Y_00 = 1/sqrt(4 pi).
  const double mean_geopotential = initial.state.geopotential[0].real() / std::sqrt(4 * std::numbers::pi);
  if (config_.scheme == TimeScheme::lawson_rk4)
    stepper_ = std::make_unique<LawsonRungeKutta>(*dynamics_, config_.dt, config_.dissipation);
  else
    stepper_ = std::make_unique<SemiImplicitLeapfrog>(*dynamics_, config_.dt, config_.dissipation, config_.filter,
                                                      mean_geopotential);
  stepper_->start(initial.state);
}

void SpectralModel::advance_to(double t) {
  const double steps = (t - time()) / config_.dt;
  const long n = std::lround(steps);
  if (n < 0 || std::abs(steps - static_cast<double>(n)) > 1e-9 * std::max(1.0, steps))
    throw std::invalid_argument("time " + std::to_string(t) + " s is not a whole number of steps of " +
                                std::to_string(config_.dt) + " s from " + std::to_string(time()) + " s");
  for (long k = 0; k < n; ++k) stepper_->step();
}

SynthesisedFields SpectralModel::synthesise(const format::LatLonGrid& grid, const ModelState& s) const {
  if (output_grid_ != &grid || !output_transform_) {
    output_transform_ = std::make_unique<HarmonicTransform>(transform_->truncation(), RingGrid::cell_centres(grid),
                                                            earth::radius);
    output_grid_ = &grid;
  }
  const HarmonicTransform& out = *output_transform_;
  SynthesisedFields f;
  Coefficients surface = s.geopotential;
  const Coefficients& Ps = dynamics_->surface_geopotential();
  for (std::size_t i = 0; i < surface.size(); ++i) surface[i] += Ps[i];
  out.synthesise(surface, f.depth);
  for (std::size_t j = 0; j < grid.nlat(); ++j)
    for (std::size_t i = 0; i < grid.nlon(); ++i) {
      const std::size_t k = grid.index(j, i);
      f.depth[k] = f.depth[k] / earth::gravity - case_.topography(grid.position(j, i, earth::radius));
    }
  out.synthesise_wind(s.vorticity, s.divergence, f.east, f.north);
  out.synthesise(s.vorticity, f.vorticity);
  return f;
}

} // namespace sphsw::spectral
